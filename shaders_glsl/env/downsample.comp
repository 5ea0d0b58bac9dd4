#version 460
// One level of the sky's mip chain from the level above: one bilinear tap at the texel's
// centre direction in the level above is the mean of its 2x2 texels. env.a.x: that level.
#include "env_step.glsl"
#include "cube.glsl"

layout(set = 0, binding = 0) uniform samplerCube src;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray dst;

void main() {
    ivec3 p = ivec3(gl_GlobalInvocationID);
    int size = imageSize(dst).x;
    if (p.x >= size || p.y >= size) {
        return;
    }
    vec3 dir = cube_direction(uint(p.z), (vec2(p.xy) + 0.5) / float(size));
    imageStore(dst, p, vec4(textureLod(src, dir, env.a.x).rgb, 1.0));
}
