// Set 0 (per frame): the frame's uniforms. Must match `FrameUniforms` in src/render/frame_data.rs;
// the test `shader_layouts` checks every member offset against the SPIR-V, so they cannot drift.
#ifndef FRAME_GLSL
#define FRAME_GLSL

#include "shared_constants.glsl"

layout(set = 0, binding = 0, std140) uniform FrameUniforms {
    mat4 view_proj;      // world -> clip, reversed Z (near = 1, far = 0), Vulkan Y-down
    mat4 inv_view_proj;  // clip -> world
    vec4 camera_pos;     // xyz: eye in world space
    vec4 sun_dir;        // xyz: unit vector towards the sun; w: sun illuminance
    vec4 sun_color;      // rgb: sun colour; w: ambient intensity
    uvec4 viewport;      // x, y: size in pixels; z: debug view; w: FRAME_FLAG_* bits
    vec4 params;         // x: exposure multiplier; y: time in seconds; z: camera near plane (m); w: TONEMAP_* curve
    mat4 view;           // world -> view (camera looks down -Z)
    uvec4 lights;        // x: point/spot lights; y: CULLING_* mode; z: 1 = stored positions; w: 1 = skip light loops
    mat4 shadow_view_proj;  // world -> the sun's shadow-map clip space (depth 0..1, not reversed)
    vec4 shadow_params;  // x: VSM min variance; y: bleeding reduction; z: normal offset (m); w: depth bias
    uvec4 shadow_mode;   // x: SHADOW_FILTER_*; y: map edge in texels; z: bits per VSM moment (16, 32)
    vec4 post;           // x: bloom intensity; y: bright-pass threshold; z: knee; w: bloom levels
    uvec4 env;           // x: IBL_* mode; y: sky cube levels; z: prefiltered cube levels; w: 1 = Lambert diffuse
} frame;

#endif
