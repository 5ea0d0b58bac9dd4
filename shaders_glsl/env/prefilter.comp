#version 460
// One level of the prefiltered specular cube (split-sum, Karis 2013): the sky convolved with
// the GGX lobe of the level's roughness, assuming n = v = r, by importance sampling; each
// sample reads the sky's mip whose texels match the sample's solid angle (filtered importance
// sampling, Krivanek and Colbert 2008), so few samples give no fireflies.
// env.a: x roughness, y samples, z the sky's level-0 face size, w the sky's levels.
#include "env_step.glsl"
#include "cube.glsl"
#include "brdf.glsl"

layout(set = 0, binding = 0) uniform samplerCube src;
layout(set = 0, binding = 1, rgba16f) uniform writeonly image2DArray dst;

void main() {
    ivec3 p = ivec3(gl_GlobalInvocationID);
    int size = imageSize(dst).x;
    if (p.x >= size || p.y >= size) {
        return;
    }
    vec3 n = cube_direction(uint(p.z), (vec2(p.xy) + 0.5) / float(size));
    float roughness = env.a.x;
    if (roughness <= 0.0) {
        imageStore(dst, p, vec4(textureLod(src, n, 0.0).rgb, 1.0));
        return;
    }
    float a = roughness * roughness;
    uint count = uint(env.a.y);
    float texel_solid_angle = 4.0 * 3.14159265 / (6.0 * env.a.z * env.a.z);
    vec3 sum = vec3(0.0);
    float weight = 0.0;
    for (uint i = 0u; i < count; i++) {
        vec3 h = importance_sample_ggx(hammersley(i, count), n, a);
        vec3 l = 2.0 * dot(n, h) * h - n;
        float n_dot_l = dot(n, l);
        if (n_dot_l > 0.0) {
            float n_dot_h = clamp(dot(n, h), 0.0, 1.0);
            // pdf of l = D(h) (n.h) / (4 v.h), with v = n.
            float pdf = d_ggx(n_dot_h, a) * 0.25;
            float sample_solid_angle = 1.0 / (float(count) * pdf + 1e-6);
            float lod = clamp(0.5 * log2(sample_solid_angle / texel_solid_angle) + 1.0, 0.0, env.a.w - 1.0);
            sum += textureLod(src, l, lod).rgb * n_dot_l;
            weight += n_dot_l;
        }
    }
    imageStore(dst, p, vec4(sum / max(weight, 1e-6), 1.0));
}
