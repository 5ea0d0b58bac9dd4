#version 460
// Test harness for brdf.glsl (tests/shader_brdf.rs): each input row is one case; the outputs
// are what the renderer's own functions return for it.
//   row 0: n (xyz), roughness        row 1: v (xyz), metallic
//   row 2: l (xyz), (unused)         row 3: base colour (rgb), (unused)
//   row 4: light distance, radius, (unused)
// outputs per case: brdf_times_cos (rgb), d_ggx; v_smith, fd_burley, light_falloff, f_schlick(0.04).r
#include "brdf.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };

const uint ROWS = 5u;

void main() {
    uint row = gl_GlobalInvocationID.x;
    if (row >= uint(inputs.length())) {
        return;
    }
    // Every ROWS-th invocation evaluates one case and writes its two output rows; the
    // others write nothing (rows 2 to 4 of a case's outputs are left as they are).
    if (row % ROWS != 0u) {
        return;
    }
    vec4 a = inputs[row];
    vec4 b = inputs[row + 1u];
    vec4 c = inputs[row + 2u];
    vec4 d = inputs[row + 3u];
    vec4 e = inputs[row + 4u];
    Surface s;
    s.n = a.xyz;
    s.v = b.xyz;
    s.base_color = d.rgb;
    s.metallic = b.w;
    s.roughness = a.w;
    vec3 l = c.xyz;
    vec3 f = brdf_times_cos(s, l);
    float rough = clamp(s.roughness, BRDF_MIN_ROUGHNESS, 1.0);
    float alpha = rough * rough;
    vec3 h = normalize(l + s.v);
    float n_dot_h = clamp(dot(s.n, h), 0.0, 1.0);
    float n_dot_l = dot(s.n, l);
    float n_dot_v = max(dot(s.n, s.v), 1e-4);
    outputs[row] = vec4(f, d_ggx(n_dot_h, alpha));
    outputs[row + 1u] = vec4(v_smith_ggx_correlated(n_dot_v, max(n_dot_l, 0.0), alpha),
                             fd_burley(n_dot_v, max(n_dot_l, 0.0), clamp(dot(l, h), 0.0, 1.0), rough),
                             light_falloff(e.x, e.y), f_schlick(vec3(0.04), clamp(dot(l, h), 0.0, 1.0)).r);
}
