// The lighting pass's configuration as specialization constants (ShadingKey in
// src/render/features.rs sets them), so that a driver compiles only the branches this renderer
// takes: a CPU driver runs every branch of an `if` under a mask, taken or not, so every debug
// view, shadow filter and ambient model would otherwise cost every pixel. KEY_FROM_FRAME (the
// default) reads the frame's uniforms instead, which carry the same values: the debug views'
// pipeline leaves the view to the frame.
#ifndef SHADING_KEY_GLSL
#define SHADING_KEY_GLSL

const uint KEY_FROM_FRAME = 0xffffffffu;
layout(constant_id = 10) const uint KEY_VIEW = KEY_FROM_FRAME;
layout(constant_id = 11) const uint KEY_FLAGS = KEY_FROM_FRAME;
layout(constant_id = 12) const uint KEY_CULLING = KEY_FROM_FRAME;
layout(constant_id = 13) const uint KEY_STORED_POSITION = KEY_FROM_FRAME;
layout(constant_id = 14) const uint KEY_SHADING_OFF = KEY_FROM_FRAME;
layout(constant_id = 15) const uint KEY_SHADOW_FILTER = KEY_FROM_FRAME;
layout(constant_id = 16) const uint KEY_IBL = KEY_FROM_FRAME;
layout(constant_id = 17) const uint KEY_DIFFUSE = KEY_FROM_FRAME;

// VIEW_*.
uint key_view() {
    return KEY_VIEW != KEY_FROM_FRAME ? KEY_VIEW : frame.viewport.z;
}
// FRAME_FLAG_*.
uint key_flags() {
    return KEY_FLAGS != KEY_FROM_FRAME ? KEY_FLAGS : frame.viewport.w;
}
// CULLING_*.
uint key_culling() {
    return KEY_CULLING != KEY_FROM_FRAME ? KEY_CULLING : frame.lights.y;
}
// World positions stored in the G-buffer (position=stored).
bool key_stored_position() {
    return (KEY_STORED_POSITION != KEY_FROM_FRAME ? KEY_STORED_POSITION : frame.lights.z) != 0u;
}
// shading=off: the light loops are skipped (a measurement mode).
bool key_shading_off() {
    return (KEY_SHADING_OFF != KEY_FROM_FRAME ? KEY_SHADING_OFF : frame.lights.w) != 0u;
}
// SHADOW_FILTER_*.
uint key_shadow_filter() {
    return KEY_SHADOW_FILTER != KEY_FROM_FRAME ? KEY_SHADOW_FILTER : frame.shadow_mode.x;
}
// IBL_*.
uint key_ibl() {
    return KEY_IBL != KEY_FROM_FRAME ? KEY_IBL : frame.env.x;
}
// 0 Burley, 1 Lambert (brdf.glsl's g_diffuse_model).
uint key_diffuse() {
    return KEY_DIFFUSE != KEY_FROM_FRAME ? KEY_DIFFUSE : frame.env.w;
}

#endif
