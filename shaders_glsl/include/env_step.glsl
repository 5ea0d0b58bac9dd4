// The interface every environment compute step shares (src/render/environment.rs): a source
// cube (all levels, linear filtering), a destination level written as six layers (or the 2D
// BRDF table), and two vec4s of parameters.
#ifndef ENV_STEP_GLSL
#define ENV_STEP_GLSL

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;

layout(push_constant, std430) uniform EnvStep {
    vec4 a;
    vec4 b;
} env;

#endif
