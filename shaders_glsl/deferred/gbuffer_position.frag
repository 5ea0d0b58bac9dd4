#version 460
// G-buffer pass, fragment stage for position=stored: also writes the world position.
#define STORE_POSITION 1
#include "gbuffer_fragment.glsl"
