// Image-based lighting's split-sum table (Karis 2013), for our specular BRDF: GGX with the
// height-correlated Smith visibility of brdf.glsl. For (n.v, roughness) it gives (A, B) with
// the specular lobe's integral against a constant white environment = F0 A + B (Schlick
// Fresnel), by importance sampling `count` GGX half vectors (Hammersley points).
#ifndef IBL_GLSL
#define IBL_GLSL

#include "brdf.glsl"
#include "cube.glsl"

vec2 split_sum_ab(float n_dot_v, float roughness, uint count) {
    float a = roughness * roughness;
    vec3 n = vec3(0.0, 0.0, 1.0);
    vec3 v = vec3(sqrt(max(1.0 - n_dot_v * n_dot_v, 0.0)), 0.0, n_dot_v);
    vec2 ab = vec2(0.0);
    for (uint i = 0u; i < count; i++) {
        vec3 h = importance_sample_ggx(hammersley(i, count), n, a);
        vec3 l = 2.0 * dot(v, h) * h - v;
        float n_dot_l = l.z;
        float n_dot_h = max(h.z, 0.0);
        float v_dot_h = max(dot(v, h), 0.0);
        if (n_dot_l > 0.0 && n_dot_h > 0.0) {
            // BRDF cos / pdf with pdf = D (n.h) / (4 v.h): Vis 4 (n.l) (v.h) / (n.h).
            float g_vis = v_smith_ggx_correlated(n_dot_v, n_dot_l, a) * 4.0 * n_dot_l * v_dot_h / n_dot_h;
            float fc = pow(1.0 - v_dot_h, 5.0);
            ab += vec2((1.0 - fc) * g_vis, fc * g_vis);
        }
    }
    return ab / float(count);
}

#endif
