// Tonemapping curves and the lit view's mapping from HDR radiance to display values
// (post/tonemap.frag and post/post.comp), shared with their tests (tests/radiance.comp).
// Included after frame.glsl, it also gives the post passes' whole display mapping.
#ifndef TONEMAP_GLSL
#define TONEMAP_GLSL

#include "radiance.glsl"

// Narkowicz's fit of the ACES filmic curve.
vec3 aces_fitted(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// Khronos PBR Neutral (2024): colours below the compression start pass through unchanged
// (after a small black-level offset), brighter ones roll off towards white with a little
// desaturation, so base colours of PBR materials show as authored.
vec3 pbr_neutral(vec3 c) {
    const float start = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(c.r, min(c.g, c.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    c -= offset;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < start) {
        return clamp(c, 0.0, 1.0);
    }
    float d = 1.0 - start;
    float new_peak = 1.0 - d * d / (peak + d - start);
    c *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return clamp(mix(c, vec3(new_peak), g), 0.0, 1.0);
}

// The lit view's display value of `hdr`: radiance made finite first (NaN is no light; an
// infinity, which a half-float target holds when a blend overflowed, is the brightest light and
// so white, never black), then exposure and the curve. Always in [0, 1].
vec3 tonemap_lit(vec3 hdr, float exposure, uint curve) {
    vec3 exposed = finite_radiance(hdr) * exposure;
    return curve == TONEMAP_NEUTRAL ? pbr_neutral(exposed) : aces_fitted(exposed);
}

// sRGB's encoding curve, for targets of UNORM formats (_SRGB ones encode on store).
vec3 linear_to_srgb(vec3 c) {
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

#ifdef FRAME_GLSL
// The display value (linear, in [0, 1]) of the HDR pixel `hdr` at `uv` in the frame's view,
// the one source of both post paths (post/tonemap.frag, post/post.comp). In the lit and bloom
// views the up chain's top level (`bloom_in`, read only with the bloom effect), which holds
// every level's light summed, is averaged over the levels, scaled by the intensity and added
// before exposure (bloom is light, not a filter). Data views show their values clamped.
vec3 post_display(vec3 hdr, sampler2D bloom_in, vec2 uv) {
    uint view = frame.viewport.z;
    if ((frame.viewport.w & FRAME_FLAG_BLOOM) != 0u && (view == VIEW_LIT || view == VIEW_BLOOM)) {
        vec3 bloom = textureLod(bloom_in, uv, 0.0).rgb * (frame.post.x / max(frame.post.w, 1.0));
        hdr = view == VIEW_BLOOM ? bloom : hdr + bloom;
    }
    if (view == VIEW_LIT || view == VIEW_BLOOM) {
        return tonemap_lit(hdr, frame.params.x, uint(frame.params.w));
    }
    // NaN or Inf in a data view is a bug to see: a loud magenta.
    bool bad = any(isnan(hdr)) || any(isinf(hdr));
    return bad ? vec3(1.0, 0.0, 1.0) : clamp(hdr, 0.0, 1.0);
}
#endif

#endif
