// Shadow-map filtering functions shared by the shading passes and their tests.
#ifndef SHADOW_GLSL
#define SHADOW_GLSL

// Variance shadow maps (Donnelly and Lauritzen 2006): the fraction of light reaching a
// receiver at depth `d` given the filtered moments (E[z], E[z^2]) of the occluders' depths.
// Chebyshev's one-sided bound p = var / (var + (d - mean)^2) where the receiver is behind the
// mean, 1 otherwise. `min_variance` keeps flat occluders (variance 0) from acne and division by
// zero; `bleed_reduction` in [0, 1) cuts the bound's low tail (light bleeding where occluders
// overlap): p' = clamp((p - r) / (1 - r), 0, 1). Non-finite moments count as fully lit rather
// than spreading NaN.
//
// `roundoff` is the unit roundoff of the moments' storage (`moment_roundoff`). Each stored
// moment is within roundoff times itself of its value, so m2 - m1^2 over a flat occluder (true
// variance 0) comes out anywhere within roundoff * (m2 + 2 m1^2): at 16 bits about 1e-3 of the
// map's depth range squared, far above the variance at a contact, and light leaks through
// (tests/shadows.rs counted 26 leaking pixels at 16 bits before this). That much is taken off
// the variance. The mean, rounded in the moments pass and in each blur pass, may also sit up to
// VSM_MEAN_ROUNDINGS roundings in front of a lit receiver: the minimum variance is raised to
// 99 (that error)^2, which keeps such a receiver at p >= 0.99. At 32 bits both terms are below
// 1e-11 and the user's minimum variance rules.
#define VSM_MEAN_ROUNDINGS 4.0

float moment_roundoff(uint bits) {
    // 11 significant bits in a half float, 24 in a float.
    return bits == 16u ? 1.0 / 2048.0 : 1.0 / 16777216.0;
}

float chebyshev_upper_bound(vec2 moments, float d, float min_variance, float bleed_reduction, float roundoff) {
    if (any(isnan(moments)) || any(isinf(moments)) || isnan(d) || isinf(d)) {
        return 1.0;
    }
    float mean = moments.x;
    if (d <= mean) {
        return 1.0;
    }
    float u = clamp(roundoff, 0.0, 0.01);
    float noise = u * (abs(moments.y) + 2.0 * mean * mean);
    float mean_error = VSM_MEAN_ROUNDINGS * u * abs(mean);
    float floor_variance = max(max(min_variance, 0.0), 99.0 * mean_error * mean_error);
    float variance = max(moments.y - mean * mean - noise, floor_variance);
    float t = d - mean;
    float p = variance / (variance + t * t);
    float r = clamp(bleed_reduction, 0.0, 0.999);
    return clamp((p - r) / (1.0 - r), 0.0, 1.0);
}

// Most the depth-slope term may add to a VSM second moment (normalised depth squared).
#define VSM_MAX_SLOPE_VARIANCE 0.01

bool finite(float x) {
    return !isnan(x) && !isinf(x);
}

// The moments one fragment writes: (z, z^2) plus a quarter of the squared depth slope across
// the pixel (Lauritzen's bias: the depth varies within the texel, and a tilted plane is not a
// flat occluder). Depth outside [0, 1], NaN or Inf is clamped first, and the slope term is
// capped, so nothing degenerate becomes a huge moment the blur would smear.
vec2 vsm_moments(float z, float dzdx, float dzdy) {
    z = finite(z) ? clamp(z, 0.0, 1.0) : 1.0;
    float dx = finite(dzdx) ? dzdx : 0.0;
    float dy = finite(dzdy) ? dzdy : 0.0;
    float slope = min(0.25 * (dx * dx + dy * dy), VSM_MAX_SLOPE_VARIANCE);
    return vec2(z, min(z * z + slope, 1.0));
}

// Gaussian weight of the texel `i` away from the centre for a blur of `radius` texels each
// side (sigma = radius / 2, so the kernel ends at two sigma); unnormalised.
float blur_weight(int i, int radius) {
    float sigma = max(float(radius), 1.0) * 0.5;
    return exp(-float(i * i) / (2.0 * sigma * sigma));
}

// Accumulates one blur tap: (weighted sum, total weight). A tap with a NaN or Inf in it is
// dropped, with its weight, so one bad texel never spreads over its neighbours.
void blur_tap(vec2 moments, float weight, inout vec3 acc) {
    if (finite(moments.x) && finite(moments.y)) {
        acc += vec3(moments * weight, weight);
    }
}

// The blurred moments: the weighted mean of the finite taps, or "far and lit" if none was.
vec2 blur_resolve(vec3 acc) {
    return acc.z > 0.0 ? acc.xy / acc.z : vec2(1.0, 1.0);
}

#endif
