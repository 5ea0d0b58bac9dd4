#version 460
// Test harness for ibl.glsl (tests/ibl.rs): each input row is (n.v, roughness, samples, -);
// the output is (A, B, -, -) of the split-sum table.
#include "ibl.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };

void main() {
    uint row = gl_GlobalInvocationID.x;
    if (row >= uint(inputs.length())) {
        return;
    }
    vec4 i = inputs[row];
    outputs[row] = vec4(split_sum_ab(i.x, i.y, uint(i.z)), 0.0, 0.0);
}
