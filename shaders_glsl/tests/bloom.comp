#version 460
// Test harness for bloom.glsl (tests/post_effects.rs): each input row is (r, g, b, threshold);
// outputs per row: (sanitised colour, -), (its bright pass with a knee of 0.5, -), (the 13-tap
// combination with Karis weights of five boxes: the colour in the centre box, the others
// black; luma of the first box as w), (the same without Karis weights).
#include "bloom.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };

void main() {
    uint row = gl_GlobalInvocationID.x;
    if (row >= uint(inputs.length())) {
        return;
    }
    vec4 i = inputs[row];
    vec3 c = bloom_sanitize(i.rgb);
    vec3 boxes[5] = vec3[5](c, vec3(0.0), vec3(0.0), vec3(0.0), vec3(0.0));
    outputs[row * 4u] = vec4(c, 0.0);
    outputs[row * 4u + 1u] = vec4(bloom_bright_pass(c, i.w, 0.5), 0.0);
    outputs[row * 4u + 2u] = vec4(bloom_combine(boxes, true), bloom_luma(c));
    outputs[row * 4u + 3u] = vec4(bloom_combine(boxes, false), 0.0);
}
