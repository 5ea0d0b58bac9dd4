#version 460
// Tonemap pass (raster, post=raster): HDR target -> display target. Exposure, a tonemapping
// curve (Narkowicz's ACES fit, or Khronos PBR Neutral), then the output encoding; the mapping
// itself is tonemap.glsl's post_display, shared with the compute post pass.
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

void main() {
    vec3 hdr = texelFetch(hdr_in, ivec2(gl_FragCoord.xy), 0).rgb;
    vec3 c = post_display(hdr, bloom_in, gl_FragCoord.xy / vec2(frame.viewport.xy));
    if (pc.encode_srgb != 0u) {
        c = linear_to_srgb(c);
    }
    out_color = vec4(c, 1.0);
}
