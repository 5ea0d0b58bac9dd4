#version 460
// Lighting pass (compute): one directional light and ambient over the G-buffer, written to the
// HDR target. Issue 4 replaces this with tiled PBR; the inputs and output stay the same.
#include "frame.glsl"
#include "octahedral.glsl"

layout(local_size_x = SCREEN_GROUP_SIZE, local_size_y = SCREEN_GROUP_SIZE) in;

// Set 1 (per pass).
layout(set = 1, binding = 0) uniform sampler2D g_depth;
layout(set = 1, binding = 1) uniform sampler2D g_albedo;
layout(set = 1, binding = 2) uniform sampler2D g_normal;
layout(set = 1, binding = 3) uniform sampler2D g_material;
layout(set = 1, binding = 4, rgba16f) uniform writeonly image2D hdr_out;
layout(set = 1, binding = 5) uniform sampler2D g_emission;

vec3 world_position(ivec2 pixel, float depth) {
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

void main() {
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(uvec2(pixel), frame.viewport.xy))) {
        return;
    }
    float depth = texelFetch(g_depth, pixel, 0).r;
    uint view = frame.viewport.z;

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
    } else if (unlit) {
        // KHR_materials_unlit: its colour was written as emission; no light adds to it.
        result = texelFetch(g_emission, pixel, 0).rgb;
    } else {
        vec3 p = world_position(pixel, depth);
        vec3 v = normalize(frame.camera_pos.xyz - p);
        vec3 l = frame.sun_dir.xyz;
        float n_dot_l = max(dot(n, l), 0.0);
        vec3 diffuse_color = albedo_ao.rgb * (1.0 - metal_rough.x);
        // Blinn-Phong stand-in for the specular lobe until the PBR BRDF arrives.
        // l + v is zero when looking straight into the sun: avoid normalize(0) = NaN.
        vec3 lv = l + v;
        vec3 h = lv * inversesqrt(max(dot(lv, lv), 1e-12));
        float shininess = exp2(12.0 * (1.0 - metal_rough.y) + 1.0);
        vec3 f0 = mix(vec3(0.04), albedo_ao.rgb, metal_rough.x);
        vec3 spec = f0 * pow(max(dot(n, h), 0.0), shininess) * (shininess + 8.0) / 25.13274;
        vec3 sun = frame.sun_color.rgb * frame.sun_dir.w * n_dot_l;
        // Hemispherical ambient, brighter from above; metals reflect it along the mirror
        // direction. A stand-in for image-based lighting.
        vec3 sky_amb = vec3(0.10, 0.11, 0.16);
        vec3 ground_amb = vec3(0.03, 0.025, 0.02);
        vec3 diffuse_amb = mix(ground_amb, sky_amb, 0.5 + 0.5 * n.y);
        vec3 r = reflect(-v, n);
        vec3 spec_amb = mix(ground_amb, sky_amb, smoothstep(-0.2, 0.4, r.y)) * (1.0 - 0.6 * metal_rough.y);
        vec3 ambient = frame.sun_color.w * albedo_ao.a * (diffuse_color * diffuse_amb + f0 * spec_amb * 2.0);
        result = (diffuse_color / 3.14159265) * sun + spec * sun + ambient + texelFetch(g_emission, pixel, 0).rgb;
    }
    imageStore(hdr_out, pixel, vec4(result, 1.0));
}
