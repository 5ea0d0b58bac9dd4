// Bloom's filters (post/bloom.comp), shared with their tests.
#ifndef BLOOM_GLSL
#define BLOOM_GLSL

#include "shared_constants.glsl"

float bloom_luma(vec3 c) {
    return dot(c, vec3(0.2126, 0.7152, 0.0722));
}

// What bloom may read from a pixel: NaN and Inf become black, radiance is capped at
// half-float's range, so one bad pixel can never spread over the screen.
vec3 bloom_sanitize(vec3 c) {
    bvec3 bad = bvec3(isnan(c.r) || isinf(c.r), isnan(c.g) || isinf(c.g), isnan(c.b) || isinf(c.b));
    return clamp(mix(c, vec3(0.0), bad), vec3(0.0), vec3(HDR_MAX));
}

// The bright pass with a soft knee: nothing below threshold - knee, everything above
// threshold + knee minus the threshold, a quadratic blend between (continuous, and so
// continuous in time as brightness changes). Scales the colour by its brightest channel's
// response, keeping its hue.
vec3 bloom_bright_pass(vec3 c, float threshold, float knee) {
    float peak = max(c.r, max(c.g, c.b));
    float k = max(knee, 1e-5);
    float soft = clamp(peak - threshold + k, 0.0, 2.0 * k);
    soft = soft * soft / (4.0 * k);
    float response = max(soft, peak - threshold);
    return c * (response / max(peak, 1e-5));
}

// Karis's average weight: boxes are weighted by 1 / (1 + luma), so a lone very bright pixel
// (a firefly) counts about as much as a pixel of luma 1 instead of flaring.
float bloom_karis_weight(vec3 c) {
    return 1.0 / (1.0 + bloom_luma(c));
}

// The 13-tap downsample (Jimenez 2014) as five overlapping 2x2 boxes of bilinear taps: the
// centre box weighs 0.5, the four corner boxes 0.125 each. `boxes` hold each box's mean;
// with `karis` (the first level) each is also weighted by its Karis weight, renormalised.
vec3 bloom_combine(vec3 boxes[5], bool karis) {
    float w[5] = float[5](0.5, 0.125, 0.125, 0.125, 0.125);
    vec3 sum = vec3(0.0);
    float total = 0.0;
    for (int i = 0; i < 5; i++) {
        float wi = w[i] * (karis ? bloom_karis_weight(boxes[i]) : 1.0);
        sum += boxes[i] * wi;
        total += wi;
    }
    return sum / max(total, 1e-8);
}

#endif
