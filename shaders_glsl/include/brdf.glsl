// The one BRDF every shading pass uses: Burley ("Disney") diffuse with its Fresnel terms,
// Cook-Torrance specular with the GGX distribution, height-correlated Smith visibility and
// Schlick Fresnel, in the metallic workflow. Lights: point and spot lights with a finite radius
// and a windowed inverse-square falloff that reaches exactly zero at the radius; the sun.
//
// Documented clamps (tests/shader_brdf.rs drives them): perceptual roughness to
// [BRDF_MIN_ROUGHNESS, 1]; N.V to at least 1e-4 (back-facing normal-mapped pixels stay
// finite); the light distance to at least LIGHT_MIN_DISTANCE m.
#ifndef BRDF_GLSL
#define BRDF_GLSL

const float PI = 3.14159265358979;
const float BRDF_MIN_ROUGHNESS = 0.045;
const float LIGHT_MIN_DISTANCE = 0.01;

float d_ggx(float n_dot_h, float a) {
    float a2 = a * a;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PI * d * d);
}

// Height-correlated Smith G2 divided by 4 N.L N.V (Heitz 2014).
float v_smith_ggx_correlated(float n_dot_v, float n_dot_l, float a) {
    float a2 = a * a;
    float gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    float gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    return 0.5 / max(gv + gl, 1e-9);
}

vec3 f_schlick(vec3 f0, float u) {
    float m = 1.0 - u;
    float m2 = m * m;
    return f0 + (1.0 - f0) * (m2 * m2 * m);
}

float f_schlick_scalar(float f0, float f90, float u) {
    float m = 1.0 - u;
    float m2 = m * m;
    return f0 + (f90 - f0) * (m2 * m2 * m);
}

// Burley 2012 diffuse with its two Fresnel terms, renormalised as in Frostbite (Lagarde and
// de Rousiers 2014: energy bias and factor), divided by pi. Burley's retro-reflection still
// returns up to ~6% more than it receives at grazing view on rough surfaces; the factor
// 1 / (1 + 0.1 roughness (1 - N.V)^5) removes that, so the white furnace stays <= 1
// (tests/shader_brdf.rs integrates it).
float fd_burley(float n_dot_v, float n_dot_l, float l_dot_h, float roughness) {
    float energy_bias = 0.5 * roughness;
    float energy_factor = mix(1.0, 1.0 / 1.51, roughness);
    float f90 = energy_bias + 2.0 * roughness * l_dot_h * l_dot_h;
    float m = 1.0 - n_dot_v;
    float m2 = m * m;
    float grazing = 1.0 / (1.0 + 0.1 * roughness * (m2 * m2 * m));
    return f_schlick_scalar(1.0, f90, n_dot_l) * f_schlick_scalar(1.0, f90, n_dot_v) * energy_factor * grazing / PI;
}

// Which diffuse term brdf_times_cos uses: 0 Burley (above), 1 Lambert (1 / pi, the simpler
// reference the bench compares it with: `--set diffuse=lambert`). Shading passes set it once
// from the frame's uniforms; test shaders leave Burley.
uint g_diffuse_model = 0u;

struct Surface {
    vec3 n;           // unit normal
    vec3 v;           // unit vector to the eye
    vec3 base_color;  // linear
    float metallic;
    float roughness;  // perceptual
};

// Reflected radiance per unit irradiance along l (BRDF x N.L), for a unit l.
vec3 brdf_times_cos(Surface s, vec3 l) {
    float n_dot_l = dot(s.n, l);
    if (!(n_dot_l > 0.0)) {
        return vec3(0.0);
    }
    float n_dot_v = max(dot(s.n, s.v), 1e-4);
    vec3 hv = l + s.v;
    vec3 h = hv * inversesqrt(max(dot(hv, hv), 1e-12));
    float n_dot_h = clamp(dot(s.n, h), 0.0, 1.0);
    float l_dot_h = clamp(dot(l, h), 0.0, 1.0);
    float rough = clamp(s.roughness, BRDF_MIN_ROUGHNESS, 1.0);
    float a = rough * rough;
    float metal = clamp(s.metallic, 0.0, 1.0);
    vec3 base = clamp(s.base_color, 0.0, 1.0);
    vec3 f0 = mix(vec3(0.04), base, metal);
    vec3 f = f_schlick(f0, l_dot_h);
    vec3 specular = d_ggx(n_dot_h, a) * v_smith_ggx_correlated(n_dot_v, n_dot_l, a) * f;
    // Light the specular lobe reflects does not also enter the diffuse one.
    float fd = g_diffuse_model == 1u ? 1.0 / PI : fd_burley(n_dot_v, n_dot_l, l_dot_h, rough);
    vec3 diffuse = base * (1.0 - metal) * (1.0 - f) * fd;
    return (diffuse + specular) * n_dot_l;
}

// Windowed inverse-square falloff (Karis 2013): exactly zero at and beyond the radius.
float light_falloff(float dist, float radius) {
    if (!(radius > 0.0) || dist >= radius) {
        return 0.0;
    }
    float r = dist / radius;
    float r2 = r * r;
    float window = clamp(1.0 - r2 * r2, 0.0, 1.0);
    float d = max(dist, LIGHT_MIN_DISTANCE);
    return window * window / (d * d);
}

// A point or spot light as the lighting pass stores it (GpuLight in src/render/lights.rs).
struct Light {
    vec4 position_radius;  // xyz: world position; w: radius (m)
    vec4 color;            // rgb: linear colour x intensity (cd); w: cos of the spot's outer angle, or -2 for a point light
    vec4 direction;        // xyz: unit direction the spot points in; w: cos of the inner angle
};

// Radiance a light sends to the eye from surface point p.
vec3 shade_light(Surface s, vec3 p, Light light) {
    vec3 to_light = light.position_radius.xyz - p;
    float dist = length(to_light);
    float atten = light_falloff(dist, light.position_radius.w);
    if (atten <= 0.0) {
        return vec3(0.0);
    }
    vec3 l = dist > 1e-6 ? to_light / dist : s.n;
    if (light.color.w > -1.5) {
        float cd = dot(-l, light.direction.xyz);
        atten *= smoothstep(light.color.w, max(light.direction.w, light.color.w + 1e-4), cd);
    }
    return light.color.rgb * atten * brdf_times_cos(s, l);
}

#endif
