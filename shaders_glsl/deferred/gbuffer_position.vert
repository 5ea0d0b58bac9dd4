#version 460
// G-buffer pass, vertex stage for static meshes with position=stored.
#define STORE_POSITION 1
#include "gbuffer_vertex.glsl"
