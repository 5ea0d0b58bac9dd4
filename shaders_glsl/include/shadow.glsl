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
float chebyshev_upper_bound(vec2 moments, float d, float min_variance, float bleed_reduction) {
    if (any(isnan(moments)) || any(isinf(moments)) || isnan(d) || isinf(d)) {
        return 1.0;
    }
    float mean = moments.x;
    if (d <= mean) {
        return 1.0;
    }
    float variance = max(moments.y - mean * mean, max(min_variance, 0.0));
    float t = d - mean;
    float p = variance / (variance + t * t);
    float r = clamp(bleed_reduction, 0.0, 0.999);
    return clamp((p - r) / (1.0 - r), 0.0, 1.0);
}

#endif
