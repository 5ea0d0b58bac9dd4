// Light culling against a screen tile, shared by the lighting pass's two forms (the fused
// deferred/lighting.comp and the separate deferred/light_cull.comp): the tile's frustum slice
// from its pixel rectangle and depth range, the sphere test, and the per-tile statistics.
// The includer includes frame.glsl and declares `light_stats` (set 0 binding 5).
#ifndef TILE_CULL_GLSL
#define TILE_CULL_GLSL

// View-space position of a pixel corner at a depth (reversed Z).
vec3 view_point(vec2 pixel, float depth) {
    vec2 ndc = pixel / vec2(frame.viewport.xy) * 2.0 - 1.0;
    vec4 w = frame.inv_view_proj * vec4(ndc, depth, 1.0);
    return (frame.view * vec4(w.xyz / w.w, 1.0)).xyz;
}

// A tile's frustum slice in view space: the four side planes' outward unit normals (through
// the eye, the origin), the slice's depth range and its bounding box.
struct TileFrustum {
    vec3 planes[4];
    float z_near;
    float z_far;
    vec3 box_min;
    vec3 box_max;
};

// The slice over pixels [lo, hi) between depths d_near and d_far (reversed Z: d_near >= d_far).
TileFrustum tile_frustum(vec2 lo, vec2 hi, float d_near, float d_far) {
    vec2 px[4] = vec2[4](lo, vec2(hi.x, lo.y), hi, vec2(lo.x, hi.y));
    vec3 corners[8];
    for (int k = 0; k < 4; k++) {
        corners[k] = view_point(px[k], d_near);
        corners[k + 4] = view_point(px[k], d_far);
    }
    // Winding of the side planes: make their normals point out of the tile.
    vec3 centre_dir = normalize(corners[0] + corners[2]);
    if (dot(normalize(cross(corners[0], corners[1])), centre_dir) > 0.0) {
        vec3 t = corners[1];
        corners[1] = corners[3];
        corners[3] = t;
    }
    TileFrustum f;
    f.box_min = corners[0];
    f.box_max = corners[0];
    for (int k = 1; k < 8; k++) {
        f.box_min = min(f.box_min, corners[k]);
        f.box_max = max(f.box_max, corners[k]);
    }
    f.z_near = f.box_max.z;
    f.z_far = f.box_min.z;
    // The side planes once per tile, not once per light.
    for (int k = 0; k < 4; k++) {
        f.planes[k] = normalize(cross(corners[k], corners[(k + 1) % 4]));
    }
    return f;
}

// Does a sphere (view space) reach the tile's frustum slice? Side planes, the slice's depth
// range, then the slice's bounding box, which removes the plane test's false positives near
// corners and across depth discontinuities. `box` false stops after the plane and depth tests
// (`culling=planes`, what most tiled renderers do), to measure what the box test removes.
bool sphere_in_tile(vec3 c, float r, TileFrustum f, bool box) {
    if (c.z - r > f.z_near || c.z + r < f.z_far) {
        return false;
    }
    for (int i = 0; i < 4; i++) {
        if (dot(f.planes[i], c) > r) {
            return false;
        }
    }
    if (!box) {
        return true;
    }
    vec3 q = clamp(c, f.box_min, f.box_max);
    vec3 d = q - c;
    return dot(d, d) <= r * r;
}

// Statistics of one tile with geometry: overflow, evaluations (64-bit as two words), lights
// per tile and their histogram. `found` lights passed the test, `listed` were kept of a list
// holding `capacity`.
void count_tile(uint found, uint listed, uint lit_pixels, bool tiled, uint capacity) {
    if (tiled && found > capacity) {
        atomicAdd(light_stats.words[LIGHT_STAT_OVERFLOW_TILES], 1u);
    }
    uint evals = listed * lit_pixels;
    uint before = atomicAdd(light_stats.words[LIGHT_STAT_EVALS_LOW], evals);
    if (before > 0xffffffffu - evals) {
        atomicAdd(light_stats.words[LIGHT_STAT_EVALS_HIGH], 1u);
    }
    atomicMax(light_stats.words[LIGHT_STAT_MAX_PER_TILE], listed);
    atomicAdd(light_stats.words[LIGHT_STAT_SUM_PER_TILE], listed);
    atomicAdd(light_stats.words[LIGHT_STAT_TILES], 1u);
    uint bin = listed == 0u ? 0u : min(findMSB(listed) + 1u, LIGHT_STATS_BINS - 1u);
    atomicAdd(light_stats.words[LIGHT_STAT_HISTOGRAM + bin], 1u);
}

#endif
