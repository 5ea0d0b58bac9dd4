#version 460
// FXAA pass (raster, post=raster; fxaa effect): fxaa.glsl over the tonemapped, sRGB-encoded
// LDR target into the output.
#include "frame.glsl"
#include "fxaa.glsl"

layout(set = 1, binding = 0) uniform sampler2D ldr_in;  // bilinear, clamp to edge

layout(push_constant, std430) uniform Fxaa {
    uint to_linear;  // 1 when the target is an _SRGB format: hand back linear values
    uint preset;     // 0 low, 1 medium, 2 high
} pc;

layout(location = 0) out vec4 out_color;

vec3 srgb_to_linear(vec3 c) {
    return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

void main() {
    vec2 inv = 1.0 / vec2(frame.viewport.xy);
    vec3 c = fxaa(ldr_in, gl_FragCoord.xy * inv, inv, pc.preset);
    out_color = vec4(pc.to_linear != 0u ? srgb_to_linear(c) : c, 1.0);
}
