// The sun's visibility at a surface point from its shadow map, by the selected filter
// (frame.shadow_mode): the lighting pass's sun term. The includer declares `shadow_map` (the
// blurred VSM moments through a linear sampler, or the depth map) and includes frame.glsl.
#ifndef SUN_SHADOW_GLSL
#define SUN_SHADOW_GLSL
#include "shadow.glsl"
#include "shading_key.glsl"

// 1 where the receiver at shadow-map depth `d` is in front of the map's texel (lit), 0 behind.
// Texels outside the map clamp to its border.
float shadow_test(ivec2 texel, float d) {
    int last = int(frame.shadow_mode.y) - 1;
    return d <= texelFetch(shadow_map, clamp(texel, ivec2(0), ivec2(last)), 0).r ? 1.0 : 0.0;
}

// Percentage-closer filtering with bilinear weights at `st` (texel units, centres at .5):
// the four nearest depth tests blended by the position between them.
float pcf_bilinear(vec2 st, float d) {
    vec2 base = floor(st - 0.5);
    vec2 f = st - 0.5 - base;
    ivec2 b = ivec2(base);
    float s00 = shadow_test(b, d);
    float s10 = shadow_test(b + ivec2(1, 0), d);
    float s01 = shadow_test(b + ivec2(0, 1), d);
    float s11 = shadow_test(b + ivec2(1, 1), d);
    return mix(mix(s00, s10, f.x), mix(s01, s11, f.x), f.y);
}

// Where `p` (world space, surface normal `n`) falls in the shadow map: (uv, depth), or z < 0
// when outside the map (lit). The normal offset moves the lookup off the surface by about a
// texel, against acne on surfaces the light grazes.
vec3 shadow_coords(vec3 p, vec3 n) {
    vec3 q = p + n * frame.shadow_params.z;
    vec4 c = frame.shadow_view_proj * vec4(q, 1.0);
    vec3 s = c.xyz / c.w;
    vec2 uv = s.xy * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0))) || !(s.z < 1.0)) {
        return vec3(0.0, 0.0, -1.0);
    }
    return vec3(uv, max(s.z, 0.0));
}

// The sun's visibility at a surface point: 1 lit, 0 in shadow, by the selected filter.
float sun_visibility(vec3 p, vec3 n) {
    if ((key_flags() & FRAME_FLAG_SHADOWS) == 0u) {
        return 1.0;
    }
    vec3 c = shadow_coords(p, n);
    if (c.z < 0.0) {
        return 1.0;
    }
    uint filter_mode = key_shadow_filter();
    if (filter_mode == SHADOW_FILTER_VSM) {
        vec2 m = textureLod(shadow_map, c.xy, 0.0).rg;
        float roundoff = moment_roundoff(frame.shadow_mode.z);
        return chebyshev_upper_bound(m, c.z, frame.shadow_params.x, frame.shadow_params.y, roundoff);
    }
    // Slope-scaled bias: a surface at angle theta to the light changes depth by tan(theta)
    // texel depths per texel, and a kernel reaching k texels away compares against texels that
    // much nearer the light: the bias grows with both (capped at grazing angles).
    int r = filter_mode == SHADOW_FILTER_PCF5 ? 2 : 0;
    float ndl = clamp(dot(n, frame.sun_dir.xyz), 0.05, 1.0);
    float tan_theta = min(sqrt(1.0 - ndl * ndl) / ndl, 8.0);
    float reach = filter_mode == SHADOW_FILTER_HARD ? 1.0 : float(r) + 1.0;
    float d = c.z - frame.shadow_params.w * (1.0 + reach * tan_theta);
    vec2 st = c.xy * float(frame.shadow_mode.y);
    if (filter_mode == SHADOW_FILTER_HARD) {
        return shadow_test(ivec2(floor(st)), d);
    }
    float sum = 0.0;
    for (int j = -r; j <= r; j++) {
        for (int i = -r; i <= r; i++) {
            sum += pcf_bilinear(st + vec2(i, j), d);
        }
    }
    return sum / float((2 * r + 1) * (2 * r + 1));
}

#endif
