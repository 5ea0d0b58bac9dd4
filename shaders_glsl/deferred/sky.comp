#version 460
// Sky pass (compute, only when the scene lists the `sky` effect): fills the pixels no geometry
// covered (depth 0 with reversed Z). Without it the lighting pass leaves them black.
#include "frame.glsl"
#include "sky.glsl"

layout(local_size_x = SCREEN_GROUP_SIZE, local_size_y = SCREEN_GROUP_SIZE) in;

layout(set = 1, binding = 0) uniform sampler2D g_depth;
layout(set = 1, binding = 1, rgba16f) uniform writeonly image2D hdr_out;

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(pixel), frame.viewport.xy))) {
        return;
    }
    if (texelFetch(g_depth, pixel, 0).r > 0.0) {
        return;
    }
    vec3 c = vec3(0.0);
    if (frame.viewport.z == VIEW_LIT) {
        vec2 uv = (vec2(pixel) + 0.5) / vec2(frame.viewport.xy);
        vec4 far_point = frame.inv_view_proj * vec4(uv * 2.0 - 1.0, 1e-7, 1.0);
        vec3 dir = normalize(far_point.xyz / far_point.w - frame.camera_pos.xyz);
        c = sky_radiance(dir, frame.sun_dir.xyz, frame.sun_color.rgb);
    }
    imageStore(hdr_out, pixel, vec4(c, 1.0));
}
