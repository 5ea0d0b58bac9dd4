#version 460
// The diffuse irradiance cube: the sky's radiance over the hemisphere around each direction,
// cosine-weighted (E / pi, so a Lambertian albedo times it is the reflected radiance), on a
// regular grid of 64 x 16 directions read from a small level of the sky (its texels are wider
// than the grid's steps, so the sum does not alias). env.a.x: that level.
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
    vec3 n = cube_direction(uint(p.z), (vec2(p.xy) + 0.5) / float(size));
    vec3 up = abs(n.y) < 0.999 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0);
    vec3 t = normalize(cross(up, n));
    vec3 b = cross(n, t);
    const int PHI = 64;
    const int THETA = 16;
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (int j = 0; j < THETA; j++) {
        float theta = (float(j) + 0.5) / float(THETA) * 1.5707963;
        float w = cos(theta) * sin(theta);
        for (int i = 0; i < PHI; i++) {
            float phi = (float(i) + 0.5) / float(PHI) * 6.2831853;
            vec3 d = t * (cos(phi) * sin(theta)) + b * (sin(phi) * sin(theta)) + n * cos(theta);
            sum += textureLod(src, d, env.a.x).rgb * w;
            weight += w;
        }
    }
    // The mean of L cos over the hemisphere is E / pi (the weights sum to the cosine lobe).
    imageStore(dst, p, vec4(sum / weight, 1.0));
}
