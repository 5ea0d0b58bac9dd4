#version 460
// Bloom (compute), one step of its chains per dispatch (BLOOM_STEP_*):
// - prefilter: the HDR image to the first (half-size) level: sanitised, bright-passed with a
//   soft knee, 13-tap downsampled with Karis's average against fireflies;
// - down: one level to the next, 13-tap;
// - up: a level of the up chain = the down level of its size + a 3x3 tent upsample of the
//   (smaller) level below it.
#include "frame.glsl"
#include "bloom.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// The step (BLOOM_STEP_*), one pipeline each (bloom.rs).
layout(constant_id = 0) const uint MODE = BLOOM_STEP_DOWN;

layout(set = 1, binding = 0) uniform sampler2D src;  // linear, clamped
layout(set = 1, binding = 1) uniform sampler2D add;  // up steps: the down level of dst's size
layout(set = 1, binding = 2, rgba16f) uniform writeonly image2D dst;

vec3 tap(vec2 uv) {
    return bloom_sanitize(textureLod(src, uv, 0.0).rgb);
}

void main() {
    ivec2 size = imageSize(dst);
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, size))) {
        return;
    }
    vec2 uv = (vec2(p) + 0.5) / vec2(size);
    vec2 t = 1.0 / vec2(textureSize(src, 0));
    vec3 result;
    if (MODE == BLOOM_STEP_UP) {
        vec3 s = tap(uv + t * vec2(-1, -1)) + 2.0 * tap(uv + t * vec2(0, -1)) + tap(uv + t * vec2(1, -1))
               + 2.0 * tap(uv + t * vec2(-1, 0)) + 4.0 * tap(uv) + 2.0 * tap(uv + t * vec2(1, 0))
               + tap(uv + t * vec2(-1, 1)) + 2.0 * tap(uv + t * vec2(0, 1)) + tap(uv + t * vec2(1, 1));
        result = bloom_sanitize(texelFetch(add, p, 0).rgb) + s / 16.0;
    } else {
        vec3 a = tap(uv + t * vec2(-2, -2)), b = tap(uv + t * vec2(0, -2)), c = tap(uv + t * vec2(2, -2));
        vec3 d = tap(uv + t * vec2(-2, 0)), e = tap(uv), f = tap(uv + t * vec2(2, 0));
        vec3 g = tap(uv + t * vec2(-2, 2)), h = tap(uv + t * vec2(0, 2)), i = tap(uv + t * vec2(2, 2));
        vec3 j = tap(uv + t * vec2(-1, -1)), k = tap(uv + t * vec2(1, -1));
        vec3 l = tap(uv + t * vec2(-1, 1)), m = tap(uv + t * vec2(1, 1));
        vec3 boxes[5] = vec3[5]((j + k + l + m) * 0.25, (a + b + d + e) * 0.25, (b + c + e + f) * 0.25,
                                (d + e + g + h) * 0.25, (e + f + h + i) * 0.25);
        bool first = MODE == BLOOM_STEP_PREFILTER;
        if (first) {
            for (int n = 0; n < 5; n++) {
                boxes[n] = bloom_bright_pass(boxes[n], frame.post.y, frame.post.z);
            }
        }
        result = bloom_combine(boxes, first);
    }
    imageStore(dst, p, vec4(bloom_sanitize(result), 1.0));
}
