#version 460
// G-buffer pass, vertex stage: world transform from the draw's push constants.
#include "frame.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;
layout(location = 3) in vec4 in_color;

// Set 2 (per draw) is push constants for now: one model matrix and one material per draw.
layout(push_constant, std430) uniform Draw {
    mat4 model;
    vec4 base_color;  // rgb: linear base colour; a: occlusion
    vec4 material;    // x: metallic; y: roughness; z: 1 = unlit
    vec4 emissive;    // rgb: emitted radiance
} draw;

layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec2 out_uv;
layout(location = 2) out vec3 out_color;

void main() {
    vec4 world = draw.model * vec4(in_position, 1.0);
    // The inverse transpose keeps normals right under non-uniform scale.
    out_normal = transpose(inverse(mat3(draw.model))) * in_normal;
    out_uv = in_uv;
    out_color = in_color.rgb;
    gl_Position = frame.view_proj * world;
}
