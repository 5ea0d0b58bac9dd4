// Push constants of one G-buffer draw; must match `DrawPush` in src/render/scene_gpu.rs (the
// test `shader_layouts` checks the size).
#ifndef DRAW_GLSL
#define DRAW_GLSL

layout(push_constant, std430) uniform Draw {
    mat4 model;       // identity for skinned draws: the joint matrices place them
    vec4 base_color;  // rgb: linear base colour; a: occlusion strength
    vec4 material;    // x: metallic; y: roughness; z: 1 = unlit; w: normal-map scale
    vec4 emissive;    // rgb: emitted radiance; w: packed flags (DrawPush in scene_gpu.rs)
    uvec4 skin;       // x: first joint of the draw's skin in the frame's joint palette
} draw;

#endif
