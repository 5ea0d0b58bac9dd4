#version 460
// Lighting pass (compute), the fused form (`light_pass=fused`): one workgroup per TILE x TILE
// tile finds the tile's depth range (shared memory, barriers), culls every point light against
// the tile's frustum slice (tile_cull.glsl: plane test, then a tighter view-space box test),
// keeps the survivors in a shared list (capped at MAX_LIGHTS_PER_TILE, overflow counted), and
// shades each pixel over that list only, plus the sun and ambient (deferred_shade.glsl).
// `culling=none` (CULLING_NONE) is the reference: every light at every pixel, the same shading
// code. The split form (light_cull.comp, then lighting_listed.comp) does the same work in two
// dispatches without shared memory.
#include "frame.glsl"
#include "brdf.glsl"

// The tile edge is a specialization constant (`--set tile=8|16|32`; TILE_SIZE by default).
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE, local_size_x_id = 0, local_size_y_id = 1) in;
#define TILE gl_WorkGroupSize.x

#include "lighting_inputs.glsl"

// Set 0 binding 5: statistics (LIGHT_STAT_* words, zeroed per frame).
layout(set = 0, binding = 5, std430) buffer LightStats {
    uint words[];
} light_stats;
// Set 0 binding 6: each light's bounding sphere in view space (xyz centre, w radius), made on
// the CPU once a frame.
layout(set = 0, binding = 6, std430) readonly buffer LightSpheres {
    vec4 spheres[];
} light_spheres;

shared uint tile_min_depth;  // float bits; depths are >= 0, so uint order is float order
shared uint tile_max_depth;
shared uint tile_count;
shared uint tile_lit_pixels;
shared uint tile_lights[MAX_LIGHTS_PER_TILE];

#include "tile_cull.glsl"

uint listed_light(uint k) {
    return tile_lights[k];
}
#include "deferred_shade.glsl"

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    bool inside = all(lessThan(uvec2(pixel), frame.viewport.xy));
    float depth = inside ? texelFetch(g_depth, pixel, 0).r : 0.0;
    uint light_count = frame.lights.x;
    uint culling = key_culling();
    bool tiled = culling == CULLING_TILED || culling == CULLING_PLANES;
    bool box_test = culling == CULLING_TILED;
    uint local = gl_LocalInvocationIndex;

    // 1. The tile's depth range over pixels with geometry (sky is depth 0).
    if (local == 0u) {
        tile_min_depth = floatBitsToUint(1.0);
        tile_max_depth = 0u;
        tile_count = 0u;
        tile_lit_pixels = 0u;
    }
    barrier();
    if (inside && depth > 0.0) {
        atomicMin(tile_min_depth, floatBitsToUint(depth));
        atomicMax(tile_max_depth, floatBitsToUint(depth));
        atomicAdd(tile_lit_pixels, 1u);
    }
    barrier();
    bool has_geometry = tile_max_depth > 0u;

    // 2. Cull: each invocation tests every (TILE x TILE)-th light.
    if (tiled && has_geometry) {
        float d_near = uintBitsToFloat(tile_max_depth);  // reversed Z: larger is nearer
        float d_far = uintBitsToFloat(tile_min_depth);
        vec2 lo = vec2(gl_WorkGroupID.xy * TILE);
        vec2 hi = min(lo + vec2(TILE), vec2(frame.viewport.xy));
        TileFrustum tf = tile_frustum(lo, hi, d_near, d_far);
        for (uint i = local; i < light_count; i += TILE * TILE) {
            vec4 sphere = light_spheres.spheres[i];
            float r = sphere.w;
            if (!(r > 0.0)) {
                continue;
            }
            if (sphere_in_tile(sphere.xyz, r, tf, box_test)) {
                uint slot = atomicAdd(tile_count, 1u);
                if (slot < MAX_LIGHTS_PER_TILE) {
                    tile_lights[slot] = i;
                }
            }
        }
    }
    barrier();
    uint listed = tiled ? min(tile_count, MAX_LIGHTS_PER_TILE) : light_count;
    if (local == 0u && has_geometry) {
        count_tile(tile_count, listed, tile_lit_pixels, tiled, MAX_LIGHTS_PER_TILE);
    }
    if (!inside) {
        return;
    }

    vec3 result;
    if (shade_pixel(pixel, depth, listed, tiled, result)) {
        imageStore(hdr_out, pixel, vec4(result, 1.0));
    }
}
