#version 460
// G-buffer pass, fragment stage (see include/gbuffer_fragment.glsl).
#include "gbuffer_fragment.glsl"
