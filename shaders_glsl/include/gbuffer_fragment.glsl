// G-buffer pass, fragment stage (shared by gbuffer.frag and gbuffer_position.frag, which
// defines STORE_POSITION and also writes the world position): writes surface attributes; lighting happens later in compute.
#include "frame.glsl"
#include "octahedral.glsl"

#include "draw.glsl"

// Set 2 (per material). Untextured materials get 1x1 white textures, so factors pass through.
layout(set = 2, binding = 0) uniform sampler2D base_color_tex;          // sRGB
layout(set = 2, binding = 1) uniform sampler2D metallic_roughness_tex;  // G: roughness, B: metallic
layout(set = 2, binding = 2) uniform sampler2D emissive_tex;            // sRGB
layout(set = 2, binding = 3) uniform sampler2D normal_tex;              // tangent space, linear
layout(set = 2, binding = 4) uniform sampler2D occlusion_tex;           // R: ambient occlusion
// KHR_texture_transform of each texture above, in binding order: rows 2i and 2i + 1 hold
// texture i's affine map, u' = dot(rows[2i].xyz, (u, v, 1)), v' = dot(rows[2i + 1].xyz, ...).
// Read only by draws with DRAW_FLAG_UV_TRANSFORM (`MaterialUvTransforms` in scene_gpu.rs).
layout(set = 2, binding = 5, std140) uniform MaterialUvTransforms {
    vec4 rows[2 * MATERIAL_TEXTURES];
} uv_transforms;

layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec4 in_uv;  // xy: TEXCOORD_0, zw: TEXCOORD_1
layout(location = 2) in vec4 in_color;
layout(location = 3) in vec4 in_tangent;

layout(location = 0) out vec4 out_albedo;    // R8G8B8A8_SRGB: base colour, occlusion
layout(location = 1) out vec2 out_normal;    // R16G16_SFLOAT: octahedral world normal
layout(location = 2) out vec4 out_material;  // R8G8B8A8_UNORM: metallic, roughness, unlit
layout(location = 3) out vec4 out_emission;  // R16G16B16A16_SFLOAT: emitted radiance
#ifdef STORE_POSITION
layout(location = 4) in vec3 in_world;
layout(location = 4) out vec4 out_position;  // R32G32B32A32_SFLOAT: world position (position=stored)
#endif

// Flags packed in emissive.w (see DrawPush in src/render/scene_gpu.rs).
uint draw_flags() {
    return uint(draw.emissive.w);
}

// The UVs texture binding `slot` of set 2 samples at: its UV set, through its transform when
// the material has any (the flag is the same for the whole draw, so the branch is uniform).
vec2 uv_for(uint slot) {
    uint flags = draw_flags();
    vec2 uv = ((flags >> slot) & 1u) != 0u ? in_uv.zw : in_uv.xy;
    if ((flags & DRAW_FLAG_UV_TRANSFORM) != 0u) {
        vec3 p = vec3(uv, 1.0);
        uv = vec2(dot(uv_transforms.rows[2u * slot].xyz, p), dot(uv_transforms.rows[2u * slot + 1u].xyz, p));
    }
    return uv;
}

// 4x4 ordered-dither threshold in (0, 1) for this pixel (screen-door transparency).
float dither_threshold() {
    const float bayer[16] = float[16](0.0, 8.0, 2.0, 10.0, 12.0, 4.0, 14.0, 6.0, 3.0, 11.0, 1.0, 9.0, 15.0, 7.0, 13.0, 5.0);
    uvec2 p = uvec2(gl_FragCoord.xy) & 3u;
    return (bayer[p.y * 4u + p.x] + 0.5) / 16.0;
}

void main() {
    vec3 n = normalize(gl_FrontFacing ? in_normal : -in_normal);
    // Normal mapping (glTF: bitangent = cross(normal, tangent) * w). A degenerate tangent, or
    // a NaN from a broken mesh, leaves the geometric normal.
    vec3 t = in_tangent.xyz - n * dot(n, in_tangent.xyz);
    if (dot(t, t) > 1e-12) {
        t = normalize(t);
        vec3 b = cross(n, t) * (in_tangent.w < 0.0 ? -1.0 : 1.0);
        vec3 tn = texture(normal_tex, uv_for(3u)).xyz * 2.0 - 1.0;
        tn.xy *= draw.material.w;
        vec3 mapped = t * tn.x + b * tn.y + n * tn.z;
        if (dot(mapped, mapped) > 1e-12) {
            n = normalize(mapped);
        }
    }
    vec4 base_tex = texture(base_color_tex, uv_for(0u));
    // Alpha modes: MASK cuts at the cutoff; BLEND (no blending in a G-buffer) keeps a
    // dithered share of the pixels, as many as its coverage.
    uint flags = draw_flags();
    uint alpha_mode = (flags >> 5) & 3u;
    if (alpha_mode != 0u) {
        float alpha = float((flags >> 15) & 255u) / 255.0 * base_tex.a * in_color.a;
        float cutoff = alpha_mode == 1u ? float((flags >> 7) & 255u) / 255.0 : dither_threshold();
        if (!(alpha >= cutoff)) {
            discard;
        }
    }
    vec3 base = draw.base_color.rgb * base_tex.rgb * in_color.rgb;
    vec4 mr = texture(metallic_roughness_tex, uv_for(1u));
    // glTF: occlusion = 1 + strength * (sampled - 1); the strength travels in base_color.a.
    float ao = 1.0 + clamp(draw.base_color.a, 0.0, 1.0) * (texture(occlusion_tex, uv_for(4u)).r - 1.0);
    out_albedo = vec4(clamp(base, 0.0, 1.0), clamp(ao, 0.0, 1.0));
    out_normal = oct_encode(n);
    out_material = vec4(clamp(draw.material.x * mr.b, 0.0, 1.0), clamp(draw.material.y * mr.g, 0.0, 1.0), 0.0, 1.0);
    // Finite and non-negative whatever the material says: NaN must never reach a pixel.
    vec3 e = max(draw.emissive.rgb * texture(emissive_tex, uv_for(2u)).rgb, vec3(0.0));
    if (draw.material.z > 0.5) {
        // Unlit: the base colour is the result; no light may add to it.
        e += base;
        out_albedo.rgb = vec3(0.0);
        out_material = vec4(0.0, 1.0, 1.0, 1.0);  // z = 1 marks the pixel unlit
    }
    out_emission = vec4(min(e, vec3(HDR_MAX)), 1.0);
#ifdef STORE_POSITION
    out_position = vec4(in_world, 1.0);
#endif
}
