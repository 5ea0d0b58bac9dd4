// FXAA, after FXAA 3.11's quality path: find pixels on a luma edge, walk along the edge both
// ways to its ends, and resample across the edge by how far the pixel is from the nearer end;
// blend sub-pixel aliasing by local contrast. Works on the tonemapped, sRGB-encoded image
// (luma in gamma space, as FXAA expects). One source for both post paths (post/fxaa.frag,
// post/post.comp).
#ifndef FXAA_GLSL
#define FXAA_GLSL

float fxaa_luma(vec3 c) {
    return dot(c, vec3(0.299, 0.587, 0.114));
}

// Step lengths along the edge search, in texels.
const float FXAA_SEARCH_STEPS[12] = float[12](1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0);

// The anti-aliased (gamma-space) colour at `uv`, the centre of a texel of `ldr_in` (bilinear,
// clamped to edge) whose texel size is `inv`; `preset` 0 low, 1 medium, 2 high.
vec3 fxaa(sampler2D ldr_in, vec2 uv, vec2 inv, uint preset) {
    float edge_threshold = preset == 0u ? 0.25 : (preset == 1u ? 0.166 : 0.125);
    float edge_threshold_min = preset == 0u ? 0.0833 : (preset == 1u ? 0.0625 : 0.0312);
    int steps = preset == 0u ? 4 : (preset == 1u ? 8 : 12);
    const float subpixel_quality = 0.75;

    vec3 rgb_m = textureLod(ldr_in, uv, 0.0).rgb;
    float l_m = fxaa_luma(rgb_m);
    float l_n = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(0, -1)).rgb);
    float l_s = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(0, 1)).rgb);
    float l_e = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(1, 0)).rgb);
    float l_w = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(-1, 0)).rgb);
    float l_max = max(l_m, max(max(l_n, l_s), max(l_e, l_w)));
    float l_min = min(l_m, min(min(l_n, l_s), min(l_e, l_w)));
    float range = l_max - l_min;
    // Not an edge: most pixels leave here unchanged.
    if (range < max(edge_threshold_min, l_max * edge_threshold)) {
        return rgb_m;
    }
    float l_nw = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(-1, -1)).rgb);
    float l_ne = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(1, -1)).rgb);
    float l_sw = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(-1, 1)).rgb);
    float l_se = fxaa_luma(textureLodOffset(ldr_in, uv, 0.0, ivec2(1, 1)).rgb);

    // Sub-pixel aliasing: how far this pixel is from its neighbourhood's average.
    float neighbourhood = (2.0 * (l_n + l_s + l_e + l_w) + (l_nw + l_ne + l_sw + l_se)) / 12.0;
    float sub = smoothstep(0.0, 1.0, clamp(abs(neighbourhood - l_m) / range, 0.0, 1.0));
    float subpixel_offset = sub * sub * subpixel_quality;

    // Horizontal or vertical edge, from second differences.
    float edge_h = abs(l_nw + l_ne - 2.0 * l_n) + 2.0 * abs(l_w + l_e - 2.0 * l_m) + abs(l_sw + l_se - 2.0 * l_s);
    float edge_v = abs(l_nw + l_sw - 2.0 * l_w) + 2.0 * abs(l_n + l_s - 2.0 * l_m) + abs(l_ne + l_se - 2.0 * l_e);
    bool horizontal = edge_h >= edge_v;
    float step_across = horizontal ? inv.y : inv.x;
    float l_1 = horizontal ? l_n : l_w;
    float l_2 = horizontal ? l_s : l_e;
    float g_1 = abs(l_1 - l_m);
    float g_2 = abs(l_2 - l_m);
    float gradient = 0.25 * max(g_1, g_2);
    float edge_luma;
    if (g_1 >= g_2) {
        step_across = -step_across;
        edge_luma = 0.5 * (l_1 + l_m);
    } else {
        edge_luma = 0.5 * (l_2 + l_m);
    }

    // Walk along the edge (half a texel across it) until the luma leaves the edge's.
    vec2 on_edge = uv + (horizontal ? vec2(0.0, 0.5 * step_across) : vec2(0.5 * step_across, 0.0));
    vec2 along = horizontal ? vec2(inv.x, 0.0) : vec2(0.0, inv.y);
    vec2 uv_1 = on_edge - along;
    vec2 uv_2 = on_edge + along;
    float d_1 = fxaa_luma(textureLod(ldr_in, uv_1, 0.0).rgb) - edge_luma;
    float d_2 = fxaa_luma(textureLod(ldr_in, uv_2, 0.0).rgb) - edge_luma;
    bool done_1 = abs(d_1) >= gradient;
    bool done_2 = abs(d_2) >= gradient;
    for (int i = 1; i < steps && !(done_1 && done_2); i++) {
        if (!done_1) {
            uv_1 -= along * FXAA_SEARCH_STEPS[i];
            d_1 = fxaa_luma(textureLod(ldr_in, uv_1, 0.0).rgb) - edge_luma;
            done_1 = abs(d_1) >= gradient;
        }
        if (!done_2) {
            uv_2 += along * FXAA_SEARCH_STEPS[i];
            d_2 = fxaa_luma(textureLod(ldr_in, uv_2, 0.0).rgb) - edge_luma;
            done_2 = abs(d_2) >= gradient;
        }
    }
    float dist_1 = horizontal ? uv.x - uv_1.x : uv.y - uv_1.y;
    float dist_2 = horizontal ? uv_2.x - uv.x : uv_2.y - uv.y;
    bool nearer_1 = dist_1 < dist_2;
    float edge_length = max(dist_1 + dist_2, 1e-6);
    float pixel_offset = 0.5 - min(dist_1, dist_2) / edge_length;
    // Only when the nearer end's luma lies on the other side of the edge from this pixel.
    bool centre_darker = l_m < edge_luma;
    bool valid = ((nearer_1 ? d_1 : d_2) < 0.0) != centre_darker;
    float offset = max(valid ? pixel_offset : 0.0, subpixel_offset);
    vec2 final_uv = uv + (horizontal ? vec2(0.0, offset * step_across) : vec2(offset * step_across, 0.0));
    return textureLod(ldr_in, final_uv, 0.0).rgb;
}

#endif
