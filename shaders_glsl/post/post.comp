#version 460
// Post-processing in compute (post=compute), one step per dispatch (POST_STEP_*), each writing
// a storage RGBA8 UNORM image of sRGB-encoded values:
// - tonemap: the HDR image (+ bloom) to display values (tonemap.glsl's post_display), at the
//   render size, or at the output's when it is the last step;
// - fxaa: fxaa.glsl over the tonemapped image, at its size;
// - upscale: the render-sized image to the output's size, Catmull-Rom bicubic in nine bilinear
//   taps (the two middle taps of each axis, whose weights are both positive, folded into one),
//   or one bilinear tap (upscale=bilinear: a third of the step's time on lavapipe).
// The last step swizzles to BGRA when the output is BGRA (a copy then moves the bytes as they
// are into the output).
#include "frame.glsl"
#include "tonemap.glsl"
#include "fxaa.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// Each step is a pipeline of its own, specialised: lavapipe runs every side of a branch on a
// push constant, so one shader of three modes cost the sum of all three.
layout(constant_id = 0) const uint MODE = POST_STEP_TONEMAP;
layout(constant_id = 1) const uint PRESET = 0;   // FXAA's: 0 low, 1 medium, 2 high
layout(constant_id = 2) const uint SWIZZLE = 0;  // 1: write BGRA (the last step, into a BGRA output)
layout(constant_id = 3) const uint BILINEAR = 0; // 1: the upscale takes one bilinear tap (upscale=bilinear)

layout(set = 1, binding = 0) uniform sampler2D src;       // linear, clamped
layout(set = 1, binding = 1) uniform sampler2D bloom_in;  // tonemap with the bloom effect (else never read)
layout(set = 1, binding = 2, rgba8) uniform writeonly image2D dst;

vec3 catmull_rom(vec2 uv) {
    vec2 size = vec2(textureSize(src, 0));
    vec2 pos = uv * size;
    vec2 centre = floor(pos - 0.5) + 0.5;
    vec2 f = pos - centre;
    vec2 w0 = f * (-0.5 + f * (1.0 - 0.5 * f));
    vec2 w1 = 1.0 + f * f * (-2.5 + 1.5 * f);
    vec2 w2 = f * (0.5 + f * (2.0 - 1.5 * f));
    vec2 w3 = f * f * (-0.5 + 0.5 * f);
    vec2 w12 = w1 + w2;
    vec2 t0 = (centre - 1.0) / size;
    vec2 t12 = (centre + w2 / w12) / size;
    vec2 t3 = (centre + 2.0) / size;
    vec3 c = vec3(0.0);
    c += (textureLod(src, vec2(t0.x, t0.y), 0.0).rgb * w0.x + textureLod(src, vec2(t12.x, t0.y), 0.0).rgb * w12.x
          + textureLod(src, vec2(t3.x, t0.y), 0.0).rgb * w3.x) * w0.y;
    c += (textureLod(src, vec2(t0.x, t12.y), 0.0).rgb * w0.x + textureLod(src, vec2(t12.x, t12.y), 0.0).rgb * w12.x
          + textureLod(src, vec2(t3.x, t12.y), 0.0).rgb * w3.x) * w12.y;
    c += (textureLod(src, vec2(t0.x, t3.y), 0.0).rgb * w0.x + textureLod(src, vec2(t12.x, t3.y), 0.0).rgb * w12.x
          + textureLod(src, vec2(t3.x, t3.y), 0.0).rgb * w3.x) * w3.y;
    // The negative lobes can overshoot at hard edges.
    return clamp(c, 0.0, 1.0);
}

void main() {
    ivec2 size = imageSize(dst);
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(p, size))) {
        return;
    }
    vec2 uv = (vec2(p) + 0.5) / vec2(size);
    vec3 c;
    if (MODE == POST_STEP_TONEMAP) {
        c = linear_to_srgb(post_display(texelFetch(src, p, 0).rgb, bloom_in, uv));
    } else if (MODE == POST_STEP_FXAA) {
        // FXAA works in the source's texels (it and the destination have one size here).
        c = fxaa(src, uv, 1.0 / vec2(textureSize(src, 0)), PRESET);
    } else if (BILINEAR != 0u) {
        c = textureLod(src, uv, 0.0).rgb;
    } else {
        c = catmull_rom(uv);
    }
    imageStore(dst, p, SWIZZLE != 0u ? vec4(c.bgr, 1.0) : vec4(c, 1.0));
}
