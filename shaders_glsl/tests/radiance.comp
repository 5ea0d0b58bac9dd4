#version 460
// Test harness for radiance.glsl and tonemap.glsl (tests/radiance.rs): each input is three
// rows, (direct, exposure), (ambient, curve), (emission, a value to tonemap alone). Outputs per case: (the lighting
// pass's sum, -), (that sum stored in a half float and read back, as the HDR target does, -),
// (the lit view's display value of the stored sum, -), (the display value of that lone value, -).
#include "radiance.glsl"
#include "tonemap.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };

vec3 through_half(vec3 c) {
    return vec3(unpackHalf2x16(packHalf2x16(c.rg)), unpackHalf2x16(packHalf2x16(vec2(c.b, 0.0))).x);
}

void main() {
    uint case_index = gl_GlobalInvocationID.x;
    if (case_index * 3u + 2u >= uint(inputs.length())) {
        return;
    }
    vec4 direct = inputs[case_index * 3u];
    vec4 ambient = inputs[case_index * 3u + 1u];
    vec4 emission = inputs[case_index * 3u + 2u];
    vec3 sum = radiance_sum(direct.rgb, ambient.rgb, emission.rgb);
    vec3 stored = through_half(sum);
    uint curve = uint(ambient.w);
    // Three outputs per input row (run_table's layout): case k uses rows 3k..3k+2.
    outputs[case_index * 9u] = vec4(sum, 0.0);
    outputs[case_index * 9u + 1u] = vec4(stored, 0.0);
    outputs[case_index * 9u + 2u] = vec4(tonemap_lit(stored, direct.w, curve), 0.0);
    outputs[case_index * 9u + 3u] = vec4(tonemap_lit(vec3(emission.w), direct.w, curve), 0.0);
}
