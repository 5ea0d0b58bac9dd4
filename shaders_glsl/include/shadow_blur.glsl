// The VSM moments blur (shadow/blur*.comp): one direction of a separable Gaussian over
// RADIUS texels each side, 2 RADIUS + 1 texelFetch reads clamped to the map's edge.
// MOMENTS_FORMAT is the destination's image format qualifier. A dispatch writes the
// rectangle `region` names (the whole map, or what the shadow cache re-blurs): each texel's
// value depends only on its position and the source texels within RADIUS, never on the
// rectangle.
//
// Fetches rather than the linear-sampling trick (RADIUS + 1 bilinear taps): on lavapipe at
// 2048^2 RG32F the vertical pass took 44 ms against 142, the horizontal 127 against 141
// (fortress 640x360, medians of 3 runs of 10 frames, a loaded 2-core machine), and the
// weights are the Gaussian's exactly rather than the filter's 8-bit fractions.
#include "shadow.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 0) const int RADIUS = 4;
layout(constant_id = 1) const int VERTICAL = 0;

layout(set = 1, binding = 0) uniform sampler2D src;  // read with texelFetch
layout(set = 1, binding = 1, MOMENTS_FORMAT) uniform writeonly image2D dst;

layout(push_constant) uniform Region {
    uvec2 origin;
    uvec2 extent;
} region;

void main() {
    ivec2 size = imageSize(dst);
    if (any(greaterThanEqual(gl_GlobalInvocationID.xy, region.extent))) {
        return;
    }
    ivec2 p = ivec2(region.origin + gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, size))) {
        return;
    }
    ivec2 dir = VERTICAL != 0 ? ivec2(0, 1) : ivec2(1, 0);
    vec3 acc = vec3(0.0);
    for (int i = -RADIUS; i <= RADIUS; i++) {
        ivec2 q = clamp(p + dir * i, ivec2(0), size - 1);
        blur_tap(texelFetch(src, q, 0).rg, blur_weight(abs(i), RADIUS), acc);
    }
    imageStore(dst, p, vec4(blur_resolve(acc), 0.0, 0.0));
}
