// The VSM moments blur (shadow/blur*.comp): one direction of a separable Gaussian over
// RADIUS texels each side, sampled with the linear-filtering trick (two texels per bilinear
// tap, at the offset that weights them as the Gaussian does), so RADIUS + 1 taps instead of
// 2 RADIUS + 1. MOMENTS_FORMAT is the destination's image format qualifier.
#include "shadow.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(constant_id = 0) const int RADIUS = 4;
layout(constant_id = 1) const int VERTICAL = 0;

layout(set = 1, binding = 0) uniform sampler2D src;  // linear filtering, clamped to the edge
layout(set = 1, binding = 1, MOMENTS_FORMAT) uniform writeonly image2D dst;

void main() {
    ivec2 size = imageSize(dst);
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, size))) {
        return;
    }
    vec2 texel = 1.0 / vec2(size);
    vec2 dir = VERTICAL != 0 ? vec2(0.0, texel.y) : vec2(texel.x, 0.0);
    vec2 uv = (vec2(p) + 0.5) * texel;
    vec3 acc = vec3(0.0);
    blur_tap(textureLod(src, uv, 0.0).rg, blur_weight(0, RADIUS), acc);
    for (int i = 1; i <= RADIUS; i += 2) {
        float wa = blur_weight(i, RADIUS);
        float wb = i + 1 <= RADIUS ? blur_weight(i + 1, RADIUS) : 0.0;
        float w = wa + wb;
        float o = (float(i) * wa + float(i + 1) * wb) / w;
        blur_tap(textureLod(src, uv + dir * o, 0.0).rg, w, acc);
        blur_tap(textureLod(src, uv - dir * o, 0.0).rg, w, acc);
    }
    imageStore(dst, p, vec4(blur_resolve(acc), 0.0, 0.0));
}
