#version 460
// VSM moments blur, one direction, into RG32F moments (see include/shadow_blur.glsl).
#define MOMENTS_FORMAT rg32f
#include "shadow_blur.glsl"
