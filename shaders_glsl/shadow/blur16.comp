#version 460
// VSM moments blur, one direction, into RG16F moments (`--set shadow_moments=16`).
#define MOMENTS_FORMAT rg16f
#include "shadow_blur.glsl"
