#version 460
// Tonemap pass: HDR target -> display target. Exposure, a tonemapping curve (Narkowicz's ACES
// fit, or Khronos PBR Neutral), then the output encoding.
#include "frame.glsl"
#include "tonemap.glsl"

layout(set = 1, binding = 0) uniform sampler2D hdr_in;
layout(set = 1, binding = 1) uniform sampler2D bloom_in;  // bloom effect only (else never read)

// encode_srgb = 1 when the target is a UNORM format, so the shader must apply the sRGB curve
// itself; 0 when the target is an _SRGB format that encodes on store.
layout(push_constant, std430) uniform Tonemap {
    uint encode_srgb;
} pc;

layout(location = 0) out vec4 out_color;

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
    vec3 c;
    if (frame.viewport.z == VIEW_LIT || frame.viewport.z == VIEW_BLOOM) {
        c = tonemap_lit(hdr, frame.params.x, uint(frame.params.w));
    } else {
        // NaN or Inf in a data view is a bug to see: a loud magenta.
        bool bad = any(isnan(hdr)) || any(isinf(hdr));
        c = bad ? vec3(1.0, 0.0, 1.0) : clamp(hdr, 0.0, 1.0);
    }
    if (pc.encode_srgb != 0u) {
        c = linear_to_srgb(c);
    }
    out_color = vec4(c, 1.0);
}
