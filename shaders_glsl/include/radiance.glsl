// Radiance as the HDR targets can hold it. They are half floats: the largest finite value is
// 65504 and anything from 65520 up rounds to infinity on store, which tonemapping would then
// have to guess about. So every sum written to an HDR target goes through these: NaN is no
// light, each term and the total are clamped to HDR_MAX (src/render/shared_constants.rs), and
// a pixel that should be white stays white.
#ifndef RADIANCE_GLSL
#define RADIANCE_GLSL

#include "shared_constants.glsl"

// `c` with NaN as 0 and every component in [0, HDR_MAX] (+Inf becomes HDR_MAX).
vec3 finite_radiance(vec3 c) {
    return clamp(mix(c, vec3(0.0), isnan(c)), vec3(0.0), vec3(HDR_MAX));
}

// The lighting pass's sum: direct light, ambient light and emission, each made finite, and
// their total clamped where it is made (three terms near HDR_MAX would overflow together).
vec3 radiance_sum(vec3 direct, vec3 ambient, vec3 emission) {
    return finite_radiance(finite_radiance(direct) + finite_radiance(ambient) + finite_radiance(emission));
}

#endif
