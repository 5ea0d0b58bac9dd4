#version 460
// G-buffer pass, vertex stage for skinned meshes (see include/gbuffer_vertex.glsl).
#define SKINNED 1
#include "gbuffer_vertex.glsl"
