#version 460
// Overlay pass: one screen-space quad per instance (six vertices, no vertex buffer), from this
// frame's quad list (set 0 binding 8; ui/canvas.rs `Quad`): pixel rectangle, atlas rectangle,
// multiply colour. Quads are drawn in list order, later ones over earlier ones.

struct OverlayQuad {
    vec4 rect;
    vec4 uv;
    vec4 color;
};

layout(set = 0, binding = 8, std430) readonly buffer Overlay {
    OverlayQuad quads[];
} overlay;

layout(push_constant) uniform Push {
    vec2 size;
    uint srgb_target;
    uint pad;
} pc;

layout(location = 0) out vec2 out_uv;
layout(location = 1) out vec4 out_color;

const vec2 CORNERS[6] = vec2[6](vec2(0, 0), vec2(1, 0), vec2(1, 1), vec2(0, 0), vec2(1, 1), vec2(0, 1));

void main() {
    OverlayQuad q = overlay.quads[gl_InstanceIndex];
    vec2 c = CORNERS[gl_VertexIndex];
    vec2 p = mix(q.rect.xy, q.rect.zw, c);
    out_uv = mix(q.uv.xy, q.uv.zw, c);
    // Pixels (y down) to clip space (Vulkan's y is down too).
    gl_Position = vec4(p / max(pc.size, vec2(1.0)) * 2.0 - 1.0, 0.0, 1.0);
    out_color = q.color;
}
