// The lighting pass's per-pixel work, shared by its two forms (deferred/lighting.comp culls in
// shared memory and shades in one dispatch; deferred/lighting_listed.comp shades from the
// lists deferred/light_cull.comp wrote): the debug views, the sun with its shadow, the point
// lights of the pixel's list, ambient or image-based lighting. The compute forms store the
// result.
//
// The includer declares the G-buffer and environment bindings (g_depth ... brdf_lut,
// shadow_map before sun_shadow.glsl), `light_data` (light_data.glsl), and `uint listed_light(uint k)`: the
// light index of the k-th entry of the pixel's tile list.
#ifndef DEFERRED_SHADE_GLSL
#define DEFERRED_SHADE_GLSL
#include "octahedral.glsl"
#include "brdf.glsl"
#include "radiance.glsl"
#include "shading_key.glsl"
#include "light_data.glsl"

vec3 world_position(ivec2 pixel, float depth) {
    if (key_stored_position()) {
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

// Shades `pixel` (G-buffer depth `depth`) into `result`; false where the pixel is left to the
// sky pass (nothing drawn there). `tiled`: the lights are the `listed` entries of the tile's
// list (listed_light); otherwise every light (culling=none). Finite whatever the inputs.
bool shade_pixel(ivec2 pixel, float depth, uint listed, bool tiled, out vec3 result) {
    uint view = key_view();
    uint light_count = frame.lights.x;
    g_diffuse_model = key_diffuse();
    if (view == VIEW_DEPTH) {
        // With infinite reversed Z, depth = near / distance. Show distance on a log scale,
        // white at the camera to black at 128 m and beyond (sky).
        float dist = depth > 0.0 ? frame.params.z / depth : 1e30;
        float d = clamp(1.0 - log2(1.0 + dist) / 7.0, 0.0, 1.0);
        result = vec3(data_view(d));
        return true;
    }
    if (depth <= 0.0) {
        // Nothing was drawn here. The sky pass fills these pixels when the scene has a sky.
        result = vec3(0.0);
        return (key_flags() & FRAME_FLAG_SKY_PASS) == 0u;
    }

    vec4 albedo_ao = texelFetch(g_albedo, pixel, 0);
    vec3 n = oct_decode(texelFetch(g_normal, pixel, 0).rg);
    vec3 material = texelFetch(g_material, pixel, 0).rgb;
    vec2 metal_rough = material.rg;
    bool unlit = material.b > 0.5;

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
        bool vsm = key_shadow_filter() == SHADOW_FILTER_VSM;
        float sd = sqrt(max(m.y - m.x * m.x, 0.0));
        result = (key_flags() & FRAME_FLAG_SHADOWS) == 0u ? vec3(0.0)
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
        if (key_shading_off()) {
            // shading=off (a measurement mode): culling ran, the light loops do not.
        } else if (tiled) {
            for (uint k = 0u; k < listed; k++) {
                direct += shade_light(surf, p, light_at(listed_light(k)));
            }
        } else {
            for (uint k = 0u; k < light_count; k++) {
                direct += shade_light(surf, p, light_at(k));
            }
        }
        vec3 diffuse_color = albedo_ao.rgb * (1.0 - metal_rough.x);
        vec3 f0 = mix(vec3(0.04), albedo_ao.rgb, metal_rough.x);
        vec3 r = reflect(-surf.v, n);
        float rough = clamp(metal_rough.y, 0.0, 1.0);
        vec3 ambient_light;
        uint ibl = key_ibl();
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
    return true;
}

#endif
