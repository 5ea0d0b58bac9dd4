#version 460
// Shadow map pass, vertex stage for skinned meshes (see include/gbuffer_vertex.glsl).
#define SHADOW_CASTER 1
#define SKINNED 1
#include "gbuffer_vertex.glsl"
