#version 460
// Tonemap pass: HDR target -> display target. Exposure, a tonemapping curve (Narkowicz's ACES
// fit, or Khronos PBR Neutral), then the output encoding.
#include "frame.glsl"

layout(set = 1, binding = 0) uniform sampler2D hdr_in;
layout(set = 1, binding = 1) uniform sampler2D bloom_in;  // bloom effect only (else never read)

// encode_srgb = 1 when the target is a UNORM format, so the shader must apply the sRGB curve
// itself; 0 when the target is an _SRGB format that encodes on store.
layout(push_constant, std430) uniform Tonemap {
    uint encode_srgb;
} pc;

layout(location = 0) out vec4 out_color;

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

vec3 linear_to_srgb(vec3 c) {
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, greaterThan(c, vec3(0.0031308)));
}

void main() {
    vec3 hdr = texelFetch(hdr_in, ivec2(gl_FragCoord.xy), 0).rgb;
    if ((frame.viewport.w & FRAME_FLAG_BLOOM) != 0u && (frame.viewport.z == VIEW_LIT || frame.viewport.z == VIEW_BLOOM)) {
        // The up chain's top level holds every level's light summed: averaged over the levels,
        // scaled by the intensity, added before exposure (bloom is light, not a filter).
        vec2 uv = gl_FragCoord.xy / vec2(frame.viewport.xy);
        vec3 bloom = textureLod(bloom_in, uv, 0.0).rgb * (frame.post.x / max(frame.post.w, 1.0));
        hdr = frame.viewport.z == VIEW_BLOOM ? bloom : hdr + bloom;
    }
    // NaN or Inf must never reach a pixel: replace them with a loud magenta in debug views and
    // black in the lit view (max() drops NaN on every GPU we target, isnan catches the rest).
    bool bad = any(isnan(hdr)) || any(isinf(hdr));
    vec3 c;
    if (frame.viewport.z == VIEW_LIT || frame.viewport.z == VIEW_BLOOM) {
        vec3 exposed = max(hdr, vec3(0.0)) * frame.params.x;
        c = bad ? vec3(0.0) : (uint(frame.params.w) == TONEMAP_NEUTRAL ? pbr_neutral(exposed) : aces_fitted(exposed));
    } else {
        c = bad ? vec3(1.0, 0.0, 1.0) : clamp(hdr, 0.0, 1.0);
    }
    if (pc.encode_srgb != 0u) {
        c = linear_to_srgb(c);
    }
    out_color = vec4(c, 1.0);
}
