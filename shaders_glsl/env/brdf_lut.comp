#version 460
// The split-sum BRDF table (include/ibl.glsl) over (n.v, roughness) at texel centres.
// env.a.x: samples per texel.
#include "env_step.glsl"
#include "ibl.glsl"

layout(set = 0, binding = 1, rgba16f) uniform writeonly image2D dst;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(dst);
    if (any(greaterThanEqual(p, size))) {
        return;
    }
    float n_dot_v = (float(p.x) + 0.5) / float(size.x);
    float roughness = (float(p.y) + 0.5) / float(size.y);
    imageStore(dst, p, vec4(split_sum_ab(n_dot_v, roughness, uint(env.a.x)), 0.0, 0.0));
}
