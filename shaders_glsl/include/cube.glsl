// Cube-map faces as Vulkan lays them out (the spec's cube map face selection, inverted): the
// world direction through texel `uv` (0..1) of face `face` (+X, -X, +Y, -Y, +Z, -Z).
#ifndef CUBE_GLSL
#define CUBE_GLSL

vec3 cube_direction(uint face, vec2 uv) {
    vec2 p = uv * 2.0 - 1.0;
    vec3 d;
    if (face == 0u) {
        d = vec3(1.0, -p.y, -p.x);
    } else if (face == 1u) {
        d = vec3(-1.0, -p.y, p.x);
    } else if (face == 2u) {
        d = vec3(p.x, 1.0, p.y);
    } else if (face == 3u) {
        d = vec3(p.x, -1.0, -p.y);
    } else if (face == 4u) {
        d = vec3(p.x, -p.y, 1.0);
    } else {
        d = vec3(-p.x, -p.y, -1.0);
    }
    return normalize(d);
}

// Van der Corput / Hammersley point i of n, for quasi-random hemisphere sampling.
vec2 hammersley(uint i, uint n) {
    uint b = bitfieldReverse(i);
    return vec2(float(i) / float(n), float(b) * 2.3283064365386963e-10);
}

// A GGX-distributed half vector around n (alpha = roughness^2).
vec3 importance_sample_ggx(vec2 xi, vec3 n, float a) {
    float phi = 6.28318530718 * xi.x;
    float cos_theta = sqrt((1.0 - xi.y) / (1.0 + (a * a - 1.0) * xi.y));
    float sin_theta = sqrt(max(1.0 - cos_theta * cos_theta, 0.0));
    vec3 h = vec3(cos(phi) * sin_theta, sin(phi) * sin_theta, cos_theta);
    vec3 up = abs(n.z) < 0.999 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
    vec3 t = normalize(cross(up, n));
    vec3 b = cross(n, t);
    return normalize(t * h.x + b * h.y + n * h.z);
}

#endif
