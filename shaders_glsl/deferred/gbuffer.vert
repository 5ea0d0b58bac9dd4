#version 460
// G-buffer pass, vertex stage: world transform from the draw's push constants.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_color;
layout(location = 4) in vec4 in_tangent;

// Set 2 (per draw) is push constants for now: one model matrix and one material per draw.
layout(push_constant, std430) uniform Draw {
    mat4 model;
    vec4 base_color;  // rgb: linear base colour; a: occlusion
    vec4 material;    // x: metallic; y: roughness; z: 1 = unlit; w: normal-map scale
    vec4 emissive;    // rgb: emitted radiance
} draw;

layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec2 out_uv;
layout(location = 2) out vec3 out_color;
layout(location = 3) out vec4 out_tangent;

void main() {
    vec4 world = draw.model * vec4(in_position, 1.0);
    // The inverse transpose keeps normals right under non-uniform scale.
    out_normal = transpose(inverse(mat3(draw.model))) * in_normal;
    out_uv = in_uv;
    out_color = in_color.rgb;
    // Tangents move with the surface (not the inverse transpose); a mirroring transform flips
    // the bitangent's handedness.
    mat3 m = mat3(draw.model);
    out_tangent = vec4(m * in_tangent.xyz, in_tangent.w * (determinant(m) < 0.0 ? -1.0 : 1.0));
    gl_Position = frame.view_proj * world;
}
