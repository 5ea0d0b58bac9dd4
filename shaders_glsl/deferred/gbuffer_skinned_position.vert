#version 460
// G-buffer pass, vertex stage for skinned meshes with position=stored.
#define SKINNED 1
#define STORE_POSITION 1
#include "gbuffer_vertex.glsl"
