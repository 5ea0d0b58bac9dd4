#version 460
// Light culling (compute), the first half of the lighting pass's split form
// (`light_pass=split`): one invocation per TILE x TILE tile, with no shared memory and no
// barriers (a CPU driver runs a workgroup's invocations in turn, and each barrier and shared
// atomic there costs more than the shading). It reads the tile's depths for their range, tests
// every light's sphere against the tile's frustum slice (tile_cull.glsl, the fused form's test)
// and writes the survivors, in ascending order, into the tile's block of `tile_lists`
// (tile_list.glsl).
#include "frame.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
#include "tile_list.glsl"

layout(set = 1, binding = 0) uniform sampler2D g_depth;
layout(set = 1, binding = 1, r32ui) uniform writeonly uimage2D tile_lists;

// Set 0 bindings 5 and 6: statistics (LIGHT_STAT_* words, zeroed per frame) and each light's
// bounding sphere in view space (xyz centre, w radius).
layout(set = 0, binding = 5, std430) buffer LightStats {
    uint words[];
} light_stats;
layout(set = 0, binding = 6, std430) readonly buffer LightSpheres {
    vec4 spheres[];
} light_spheres;

#include "shading_key.glsl"
#include "tile_cull.glsl"

void main() {
    uvec2 tiles = (frame.viewport.xy + TILE - 1u) / TILE;
    uvec2 tile = gl_GlobalInvocationID.xy;
    if (any(greaterThanEqual(tile, tiles))) {
        return;
    }
    ivec2 lo = ivec2(tile * TILE);
    ivec2 hi = min(lo + ivec2(TILE), ivec2(frame.viewport.xy));
    // The depth range over pixels with geometry (sky is depth 0), as the fused form finds it.
    float d_far = 1.0;
    float d_near = 0.0;
    uint lit = 0u;
    for (int y = lo.y; y < hi.y; y++) {
        for (int x = lo.x; x < hi.x; x++) {
            float depth = texelFetch(g_depth, ivec2(x, y), 0).r;
            if (depth > 0.0) {
                d_far = min(d_far, depth);
                d_near = max(d_near, depth);
                lit++;
            }
        }
    }
    ivec2 base = tile_list_base(tile);
    uint found = 0u;
    if (lit > 0u) {
        TileFrustum tf = tile_frustum(vec2(lo), vec2(hi), d_near, d_far);
        bool box_test = key_culling() == CULLING_TILED;
        uint light_count = frame.lights.x;
        for (uint i = 0u; i < light_count; i++) {
            vec4 sphere = light_spheres.spheres[i];
            if (sphere.w > 0.0 && sphere_in_tile(sphere.xyz, sphere.w, tf, box_test)) {
                if (found < LIST_CAPACITY) {
                    imageStore(tile_lists, tile_list_entry(base, found + 1u), uvec4(i));
                }
                found++;
            }
        }
        count_tile(found, min(found, LIST_CAPACITY), lit, true, LIST_CAPACITY);
    }
    imageStore(tile_lists, base, uvec4(found));
}
