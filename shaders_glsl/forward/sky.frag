#version 460
// Forward pass, the sky: the night-sky cube map behind everything. The full-screen triangle
// lies on the far plane (depth 0, reversed Z) and is depth-tested against the G-buffer's depth
// (GREATER_OR_EQUAL, no writes), so it covers exactly the pixels no geometry reached; it is
// never lit. Debug views show those pixels black.
#include "frame.glsl"

layout(set = 1, binding = 0) uniform samplerCube sky_cube;

layout(location = 0) out vec4 out_color;

void main() {
    vec3 c = vec3(0.0);
    if (frame.viewport.z == VIEW_LIT || frame.viewport.z == VIEW_LIT_NO_POST || frame.viewport.z == VIEW_BLOOM) {
        vec2 uv = gl_FragCoord.xy / vec2(frame.viewport.xy);
        vec4 far_point = frame.inv_view_proj * vec4(uv * 2.0 - 1.0, 1e-7, 1.0);
        vec3 dir = normalize(far_point.xyz / far_point.w - frame.camera_pos.xyz);
        c = textureLod(sky_cube, dir, 0.0).rgb;
    }
    out_color = vec4(c, 1.0);
}
