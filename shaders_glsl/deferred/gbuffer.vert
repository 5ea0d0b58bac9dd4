#version 460
// G-buffer pass, vertex stage for static meshes (see include/gbuffer_vertex.glsl).
#include "gbuffer_vertex.glsl"
