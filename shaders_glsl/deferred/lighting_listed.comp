#version 460
// Lighting pass (compute), the second half of the split form (`light_pass=split`): one
// invocation per pixel, no shared memory and no barriers. Each pixel reads its tile's list
// from `tile_lists` (light_cull.comp) and is shaded exactly as the fused form shades it
// (deferred_shade.glsl), over the same lights in the same order.
#include "frame.glsl"
#include "brdf.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
// As light_cull.comp's.
layout(constant_id = 0) const uint TILE = TILE_SIZE;
layout(constant_id = 1) const uint LIST_WIDTH = 32;
layout(constant_id = 2) const uint LIST_CAPACITY = MAX_LIGHTS_PER_TILE;

// Set 1 (per pass).
layout(set = 1, binding = 0) uniform sampler2D g_depth;
layout(set = 1, binding = 1) uniform sampler2D g_albedo;
layout(set = 1, binding = 2) uniform sampler2D g_normal;
layout(set = 1, binding = 3) uniform sampler2D g_material;
layout(set = 1, binding = 4, rgba16f) uniform writeonly image2D hdr_out;
layout(set = 1, binding = 5) uniform sampler2D g_emission;
layout(set = 1, binding = 6) uniform sampler2D g_position;  // position=stored only
// The sun's shadow map (shadows effect): blurred VSM moments through a linear sampler, or the
// depth map for the hard and PCF tests. Without shadows, a placeholder never read.
layout(set = 1, binding = 7) uniform sampler2D shadow_map;
#include "sun_shadow.glsl"
// Image-based lighting (ibl effect): the sky cube with its plain mips, the GGX-prefiltered
// cube (roughness by level), diffuse irradiance, the split-sum table (n.v, roughness) -> (A, B).
layout(set = 1, binding = 8) uniform samplerCube sky_cube;
layout(set = 1, binding = 9) uniform samplerCube prefiltered_cube;
layout(set = 1, binding = 10) uniform samplerCube irradiance_cube;
layout(set = 1, binding = 11) uniform sampler2D brdf_lut;
// The lights, three RGBA32F texels each (light_data.glsl).
layout(set = 1, binding = 12) uniform sampler2D light_data;
// The tiles' light lists light_cull.comp wrote: per tile a block LIST_WIDTH entries wide, entry
// 0 the count found, then the indices.
layout(set = 1, binding = 13) uniform usampler2D tile_lists;


ivec2 list_base;

uint listed_light(uint k) {
    uint e = k + 1u;
    return texelFetch(tile_lists, list_base + ivec2(e % LIST_WIDTH, e / LIST_WIDTH), 0).r;
}
#include "deferred_shade.glsl"

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (!all(lessThan(uvec2(pixel), frame.viewport.xy))) {
        return;
    }
    float depth = texelFetch(g_depth, pixel, 0).r;
    uint rows = (LIST_CAPACITY + LIST_WIDTH) / LIST_WIDTH;
    list_base = (pixel / int(TILE)) * ivec2(LIST_WIDTH, rows);
    uint listed = depth > 0.0 ? min(texelFetch(tile_lists, list_base, 0).r, LIST_CAPACITY) : 0u;
    vec3 result;
    if (shade_pixel(pixel, depth, listed, true, result)) {
        imageStore(hdr_out, pixel, vec4(result, 1.0));
    }
}
