#version 460
// Lighting pass (compute), the second half of the split form (`light_pass=split`): one
// invocation per pixel, no shared memory and no barriers. Each pixel reads its tile's list
// from `tile_lists` (light_cull.comp) and is shaded by the fused form's code
// (deferred_shade.glsl) over the same lights, in ascending order (the fused form sums them in
// the order its invocations found them; up to MAX_LIGHTS_PER_TILE a tile, the same set).
#include "frame.glsl"
#include "brdf.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
#include "tile_list.glsl"
#include "lighting_inputs.glsl"
// The tiles' light lists light_cull.comp wrote (tile_list.glsl).
layout(set = 1, binding = 13) uniform usampler2D tile_lists;

ivec2 list_base;

uint listed_light(uint k) {
    return texelFetch(tile_lists, tile_list_entry(list_base, k + 1u), 0).r;
}
#include "deferred_shade.glsl"

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (!all(lessThan(uvec2(pixel), frame.viewport.xy))) {
        return;
    }
    float depth = texelFetch(g_depth, pixel, 0).r;
    list_base = tile_list_base(uvec2(pixel) / TILE);
    uint listed = depth > 0.0 ? min(texelFetch(tile_lists, list_base, 0).r, LIST_CAPACITY) : 0u;
    vec3 result;
    if (shade_pixel(pixel, depth, listed, true, result)) {
        imageStore(hdr_out, pixel, vec4(result, 1.0));
    }
}
