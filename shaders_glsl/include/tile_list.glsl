// The split lighting form's per-tile light lists (src/render/features.rs LightLists): a block
// LIST_WIDTH entries wide per tile of the `light.tiles` image, entry 0 the count the culling
// test found, entries 1..LIST_CAPACITY the light indices. Written by light_cull.comp, read by
// lighting_listed.comp; the specialization constants are light_cull::constants.
#ifndef TILE_LIST_GLSL
#define TILE_LIST_GLSL

// Tile edge in pixels; block width in entries; lights kept per tile (<= MAX_LIGHTS_PER_TILE).
layout(constant_id = 0) const uint TILE = TILE_SIZE;
layout(constant_id = 1) const uint LIST_WIDTH = 32;
layout(constant_id = 2) const uint LIST_CAPACITY = MAX_LIGHTS_PER_TILE;

// The first texel of a tile's block.
ivec2 tile_list_base(uvec2 tile) {
    uint rows = (LIST_CAPACITY + LIST_WIDTH) / LIST_WIDTH;
    return ivec2(tile) * ivec2(LIST_WIDTH, rows);
}

// Entry `e` of the block at `base` (0: the count).
ivec2 tile_list_entry(ivec2 base, uint e) {
    return base + ivec2(e % LIST_WIDTH, e / LIST_WIDTH);
}

#endif
