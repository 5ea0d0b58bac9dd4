#version 460
// Overlay pass: the atlas's coverage (alpha) times the quad's colour, premultiplied, blended
// over the finished frame. Colours are linear; an UNORM target gets them sRGB-encoded here.

layout(set = 1, binding = 0) uniform sampler2D atlas;

layout(push_constant) uniform Push {
    vec2 size;
    uint srgb_target;
    uint pad;
} pc;

layout(location = 0) in vec2 in_uv;
layout(location = 1) in vec4 in_color;
layout(location = 0) out vec4 out_color;

vec3 encode_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    float a = clamp(texture(atlas, in_uv).a * in_color.a, 0.0, 1.0);
    vec3 c = clamp(in_color.rgb, 0.0, 1.0);
    if (pc.srgb_target == 0u) {
        c = encode_srgb(c);
    }
    out_color = vec4(c * a, a);
}
