#version 460
// Test harness for octahedral.glsl (tests/shader_brdf.rs): each input row is a normal; the
// output is that normal after the G-buffer's round trip: octahedral encoding, storage as
// RG16F (half precision), decoding.
#include "octahedral.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };

void main() {
    uint row = gl_GlobalInvocationID.x;
    if (row >= uint(inputs.length())) {
        return;
    }
    vec2 e = oct_encode(inputs[row].xyz);
    vec2 stored = unpackHalf2x16(packHalf2x16(e));
    outputs[row] = vec4(oct_decode(stored), 0.0);
}
