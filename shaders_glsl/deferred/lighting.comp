#version 460
// Lighting pass (compute), tiled: one workgroup per TILE x TILE tile. It finds the
// tile's depth range (shared memory, barriers), culls every point light against the tile's
// frustum slice (plane test, then a tighter view-space box test), keeps the survivors in a
// shared list (capped at MAX_LIGHTS_PER_TILE, overflow counted), and shades each pixel with
// the BRDF over that list only, plus the sun and ambient. `culling=none` (CULLING_NONE) is the
// reference: every light at every pixel, the same shading code.
#include "frame.glsl"
#include "octahedral.glsl"
#include "brdf.glsl"
#include "radiance.glsl"

// The tile edge is a specialization constant (`--set tile=8|16|32`; TILE_SIZE by default).
layout(local_size_x = TILE_SIZE, local_size_y = TILE_SIZE, local_size_x_id = 0, local_size_y_id = 1) in;
#define TILE gl_WorkGroupSize.x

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

// Set 0 bindings 4 and 5: the lights, and statistics (LIGHT_STAT_* words, zeroed per frame).
layout(set = 0, binding = 4, std430) readonly buffer Lights {
    Light lights[];
} light_buffer;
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

vec3 world_position(ivec2 pixel, float depth) {
    if (frame.lights.z != 0u) {
        return texelFetch(g_position, pixel, 0).xyz;
    }
    vec2 uv = (vec2(pixel) + 0.5) / vec2(frame.viewport.xy);
    vec4 clip = vec4(uv * 2.0 - 1.0, depth, 1.0);
    vec4 w = frame.inv_view_proj * clip;
    return w.xyz / w.w;
}

// Data views (normals, depth, roughness...) should show value v as the byte v * 255, but the
// output target applies the sRGB curve: undo it here so what is seen is the number stored.
vec3 data_view(vec3 v) {
    v = clamp(v, 0.0, 1.0);
    return mix(v / 12.92, pow((v + 0.055) / 1.055, vec3(2.4)), greaterThan(v, vec3(0.04045)));
}
float data_view(float v) {
    return data_view(vec3(v)).x;
}

// View-space position of a pixel corner at a depth (reversed Z).
vec3 view_point(vec2 pixel, float depth) {
    vec2 ndc = pixel / vec2(frame.viewport.xy) * 2.0 - 1.0;
    vec4 w = frame.inv_view_proj * vec4(ndc, depth, 1.0);
    return (frame.view * vec4(w.xyz / w.w, 1.0)).xyz;
}

// Does a sphere (view space) reach the tile's frustum slice? Side planes through the eye and
// the tile's corner rays, the slice's depth range, then the slice's bounding box, which
// removes the plane test's false positives near corners and across depth discontinuities.
// `planes` are the four side planes' outward unit normals (through the eye, the origin).
// `box` false stops after the plane and depth tests (`culling=planes`, what most tiled
// renderers do), to measure what the box test removes.
bool sphere_in_tile(vec3 c, float r, vec3 planes[4], float z_near, float z_far, vec3 box_min, vec3 box_max, bool box) {
    if (c.z - r > z_near || c.z + r < z_far) {
        return false;
    }
    for (int i = 0; i < 4; i++) {
        if (dot(planes[i], c) > r) {
            return false;
        }
    }
    if (!box) {
        return true;
    }
    vec3 q = clamp(c, box_min, box_max);
    vec3 d = q - c;
    return dot(d, d) <= r * r;
}

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    bool inside = all(lessThan(uvec2(pixel), frame.viewport.xy));
    float depth = inside ? texelFetch(g_depth, pixel, 0).r : 0.0;
    uint view = frame.viewport.z;
    uint light_count = frame.lights.x;
    bool tiled = frame.lights.y == CULLING_TILED || frame.lights.y == CULLING_PLANES;
    bool box_test = frame.lights.y == CULLING_TILED;
    g_diffuse_model = frame.env.w;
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
        vec3 box_min = corners[0];
        vec3 box_max = corners[0];
        for (int k = 1; k < 8; k++) {
            box_min = min(box_min, corners[k]);
            box_max = max(box_max, corners[k]);
        }
        float z_near = box_max.z;
        float z_far = box_min.z;
        // The side planes once per tile, not once per light.
        vec3 planes[4];
        for (int k = 0; k < 4; k++) {
            planes[k] = normalize(cross(corners[k], corners[(k + 1) % 4]));
        }
        for (uint i = local; i < light_count; i += TILE * TILE) {
            vec4 sphere = light_spheres.spheres[i];
            float r = sphere.w;
            if (!(r > 0.0)) {
                continue;
            }
            if (sphere_in_tile(sphere.xyz, r, planes, z_near, z_far, box_min, box_max, box_test)) {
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
        // Statistics: overflow, evaluations (64-bit as two words), lights per tile.
        if (tiled && tile_count > MAX_LIGHTS_PER_TILE) {
            atomicAdd(light_stats.words[LIGHT_STAT_OVERFLOW_TILES], 1u);
        }
        uint evals = listed * tile_lit_pixels;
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
    if (!inside) {
        return;
    }

    if (view == VIEW_DEPTH) {
        // With infinite reversed Z, depth = near / distance. Show distance on a log scale,
        // white at the camera to black at 128 m and beyond (sky).
        float dist = depth > 0.0 ? frame.params.z / depth : 1e30;
        float d = clamp(1.0 - log2(1.0 + dist) / 7.0, 0.0, 1.0);
        imageStore(hdr_out, pixel, vec4(vec3(data_view(d)), 1.0));
        return;
    }
    if (depth <= 0.0) {
        // Nothing was drawn here. The sky pass fills these pixels when the scene has a sky.
        if ((frame.viewport.w & FRAME_FLAG_SKY_PASS) == 0u) {
            imageStore(hdr_out, pixel, vec4(0.0, 0.0, 0.0, 1.0));
        }
        return;
    }

    vec4 albedo_ao = texelFetch(g_albedo, pixel, 0);
    vec3 n = oct_decode(texelFetch(g_normal, pixel, 0).rg);
    vec3 material = texelFetch(g_material, pixel, 0).rgb;
    vec2 metal_rough = material.rg;
    bool unlit = material.b > 0.5;

    vec3 result;
    if (view == VIEW_ALBEDO) {
        result = albedo_ao.rgb;
    } else if (view == VIEW_NORMAL) {
        result = data_view(n * 0.5 + 0.5);
    } else if (view == VIEW_ROUGHNESS) {
        result = data_view(vec3(metal_rough.y));
    } else if (view == VIEW_METALLIC) {
        result = data_view(vec3(metal_rough.x));
    } else if (view == VIEW_EMISSION) {
        result = texelFetch(g_emission, pixel, 0).rgb;
    } else if (view == VIEW_POSITION) {
        result = data_view(fract(world_position(pixel, depth) / 4.0));
    } else if (view == VIEW_LIGHT_HEATMAP) {
        // Lights per tile: blue (few) through green and yellow to red (64 or more).
        float t = clamp(log2(1.0 + float(listed)) / 6.0, 0.0, 1.0);
        vec3 heat = t < 0.5 ? mix(vec3(0.0, 0.1, 0.8), vec3(0.0, 0.9, 0.2), t * 2.0)
                            : mix(vec3(0.9, 0.9, 0.0), vec3(1.0, 0.05, 0.0), t * 2.0 - 1.0);
        result = listed == 0u ? vec3(0.02) : heat;
    } else if (view == VIEW_SHADOW) {
        result = data_view(vec3(sun_visibility(world_position(pixel, depth), n)));
    } else if (view == VIEW_SHADOW_MAP) {
        // The map stretched over the screen: VSM mean depth (red) and standard deviation x 20
        // (green), or the depth map (grey).
        vec2 uv = (vec2(pixel) + 0.5) / vec2(frame.viewport.xy);
        vec2 m = textureLod(shadow_map, uv, 0.0).rg;
        bool vsm = frame.shadow_mode.x == SHADOW_FILTER_VSM;
        float sd = sqrt(max(m.y - m.x * m.x, 0.0));
        result = (frame.viewport.w & FRAME_FLAG_SHADOWS) == 0u ? vec3(0.0)
                 : vsm ? data_view(vec3(m.x, min(sd * 20.0, 1.0), 0.0)) : data_view(vec3(m.x));
    } else if (unlit) {
        // KHR_materials_unlit: its colour was written as emission; no light adds to it.
        result = texelFetch(g_emission, pixel, 0).rgb;
    } else {
        vec3 p = world_position(pixel, depth);
        Surface surf;
        surf.n = n;
        surf.v = normalize(frame.camera_pos.xyz - p);
        surf.base_color = albedo_ao.rgb;
        surf.metallic = metal_rough.x;
        surf.roughness = metal_rough.y;
        // The sun (or moon) as a directional light.
        vec3 direct = vec3(0.0);
        if (dot(n, frame.sun_dir.xyz) > 0.0 && frame.sun_dir.w > 0.0) {
            direct = frame.sun_color.rgb * frame.sun_dir.w * brdf_times_cos(surf, frame.sun_dir.xyz)
                   * sun_visibility(p, n);
        }
        if (frame.lights.w != 0u) {
            // shading=off (a measurement mode): culling ran, the light loops do not.
        } else if (tiled) {
            for (uint k = 0u; k < listed; k++) {
                direct += shade_light(surf, p, light_buffer.lights[tile_lights[k]]);
            }
        } else {
            for (uint k = 0u; k < light_count; k++) {
                direct += shade_light(surf, p, light_buffer.lights[k]);
            }
        }
        vec3 diffuse_color = albedo_ao.rgb * (1.0 - metal_rough.x);
        vec3 f0 = mix(vec3(0.04), albedo_ao.rgb, metal_rough.x);
        vec3 r = reflect(-surf.v, n);
        float rough = clamp(metal_rough.y, 0.0, 1.0);
        vec3 ambient_light;
        uint ibl = frame.env.x;
        if (ibl == IBL_PREFILTERED) {
            // Split sum: the prefiltered sky at this roughness times F0 A + B, and the
            // irradiance cube for the diffuse part.
            float n_dot_v = clamp(dot(n, surf.v), 1e-4, 1.0);
            vec2 ab = textureLod(brdf_lut, vec2(n_dot_v, rough), 0.0).rg;
            vec3 spec = textureLod(prefiltered_cube, r, rough * float(frame.env.z - 1u)).rgb;
            vec3 irr = textureLod(irradiance_cube, n, 0.0).rgb;
            ambient_light = diffuse_color * irr + spec * (f0 * ab.x + ab.y);
        } else if (ibl == IBL_MIP) {
            // The original engine's reflections: the sky's plain (box-filtered) mip chain, the
            // level chosen by roughness, tinted by F0; its smallest level for the diffuse part.
            float top = float(frame.env.y - 1u);
            vec3 spec = textureLod(sky_cube, r, rough * top).rgb;
            vec3 irr = textureLod(sky_cube, n, top).rgb;
            ambient_light = diffuse_color * irr + spec * f0;
        } else {
            // Hemispherical ambient, brighter from above; metals reflect it along the mirror
            // direction: what scenes without the ibl effect get.
            vec3 sky_amb = vec3(0.10, 0.11, 0.16);
            vec3 ground_amb = vec3(0.03, 0.025, 0.02);
            vec3 diffuse_amb = mix(ground_amb, sky_amb, 0.5 + 0.5 * n.y);
            vec3 spec_amb = mix(ground_amb, sky_amb, smoothstep(-0.2, 0.4, r.y)) * (1.0 - 0.6 * metal_rough.y);
            ambient_light = diffuse_color * diffuse_amb + f0 * spec_amb * 2.0;
        }
        vec3 ambient = frame.sun_color.w * albedo_ao.a * ambient_light;
        // Finite and storable whatever the inputs (principle: no NaN or Inf reaches a pixel).
        result = radiance_sum(direct, ambient, texelFetch(g_emission, pixel, 0).rgb);
    }
    imageStore(hdr_out, pixel, vec4(result, 1.0));
}
