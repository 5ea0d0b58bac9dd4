#version 460
// The night sky as a cube map, level 0: the gradient of sky.glsl, stars, and a red moon in
// the direction the scene's moonlight comes from, with a halo. env.a.xyz: towards the moon.
#include "env_step.glsl"
#include "cube.glsl"
#include "sky.glsl"

layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray dst;

void main() {
    ivec3 p = ivec3(gl_GlobalInvocationID);
    int size = imageSize(dst).x;
    if (p.x >= size || p.y >= size) {
        return;
    }
    vec3 dir = cube_direction(uint(p.z), (vec2(p.xy) + 0.5) / float(size));
    imageStore(dst, p, vec4(night_sky(dir, normalize(env.a.xyz)), 1.0));
}
