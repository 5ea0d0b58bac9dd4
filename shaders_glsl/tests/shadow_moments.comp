#version 460
// Test harness for shadow.glsl (tests/shadows.rs): each input row is (z, dz/dx, dz/dy, -);
// the output is (vsm_moments of the row, then the blur's accumulation over the rows' (x, y)
// as moments: the row and its neighbours with weights 1, 2, 1).
#include "shadow.glsl"

layout(local_size_x = 64) in;
layout(set = 0, binding = 0, std430) readonly buffer Inputs { vec4 inputs[]; };
layout(set = 0, binding = 1, std430) writeonly buffer Outputs { vec4 outputs[]; };

void main() {
    int row = int(gl_GlobalInvocationID.x);
    int rows = int(inputs.length());
    if (row >= rows) {
        return;
    }
    vec4 i = inputs[row];
    vec3 acc = vec3(0.0);
    for (int k = -1; k <= 1; k++) {
        int j = row + k;
        if (j >= 0 && j < rows) {
            blur_tap(inputs[j].xy, k == 0 ? 2.0 : 1.0, acc);
        }
    }
    outputs[row] = vec4(vsm_moments(i.x, i.y, i.z), blur_resolve(acc));
}
