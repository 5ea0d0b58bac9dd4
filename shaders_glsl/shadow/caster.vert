#version 460
// Shadow map pass, vertex stage for static meshes: the G-buffer's vertex code (morph targets
// included) with the sun's projection (see include/gbuffer_vertex.glsl).
#define SHADOW_CASTER 1
#include "gbuffer_vertex.glsl"
