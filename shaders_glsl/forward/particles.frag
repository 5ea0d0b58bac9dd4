#version 460
// Forward pass, particles: a soft round sprite, premultiplied (alpha 0 adds light, like fire;
// alpha above 0 also covers what is behind, like dust). Depth-tested against the G-buffer, so
// walls hide flames behind them; never lit. Debug views show no particles.
#include "frame.glsl"

layout(location = 0) in vec2 in_corner;
layout(location = 1) in vec4 in_color;

layout(location = 0) out vec4 out_color;

void main() {
    uint view = frame.viewport.z;
    float r2 = dot(in_corner, in_corner);
    if (r2 > 1.0 || !(view == VIEW_LIT || view == VIEW_LIT_NO_POST || view == VIEW_BLOOM)) {
        discard;
    }
    float falloff = (1.0 - r2) * (1.0 - r2);
    // Finite and bounded whatever the buffer holds.
    vec4 c = clamp(in_color, vec4(0.0), vec4(1000.0, 1000.0, 1000.0, 1.0));
    out_color = c * falloff;
}
