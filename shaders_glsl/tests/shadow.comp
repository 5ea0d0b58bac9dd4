#version 460
// Test harness for shadow.glsl (tests/shader_brdf.rs): each input row is (mean, mean square,
// receiver depth, min variance); the output is the bound without bleeding reduction and with a
// reduction of 0.3, for exact moments (roundoff 0) and then for moments stored at 16 bits.
#include "shadow.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };

void main() {
    uint row = gl_GlobalInvocationID.x;
    if (row >= uint(inputs.length())) {
        return;
    }
    vec4 i = inputs[row];
    float u16 = moment_roundoff(16u);
    outputs[row] = vec4(chebyshev_upper_bound(i.xy, i.z, i.w, 0.0, 0.0), chebyshev_upper_bound(i.xy, i.z, i.w, 0.3, 0.0),
                        chebyshev_upper_bound(i.xy, i.z, i.w, 0.0, u16), chebyshev_upper_bound(i.xy, i.z, i.w, 0.3, u16));
}
