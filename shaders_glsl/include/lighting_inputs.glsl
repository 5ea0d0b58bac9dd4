// Set 1 of the lighting pass's shading shaders (deferred/lighting.comp, lighting_listed.comp;
// src/render/passes/lighting.rs declares the same bindings): the G-buffer, the HDR target, the
// sun's shadow map, the environment and the lights. The split form adds its tile lists.
#ifndef LIGHTING_INPUTS_GLSL
#define LIGHTING_INPUTS_GLSL

layout(set = 1, binding = 0) uniform sampler2D g_depth;
layout(set = 1, binding = 1) uniform sampler2D g_albedo;
layout(set = 1, binding = 2) uniform sampler2D g_normal;
layout(set = 1, binding = 3) uniform sampler2D g_material;
layout(set = 1, binding = 4, rgba16f) uniform writeonly image2D hdr_out;
layout(set = 1, binding = 5) uniform sampler2D g_emission;
layout(set = 1, binding = 6) uniform sampler2D g_position;  // position=stored only
// The sun's shadow map (shadows effect): blurred VSM moments through a linear sampler, or the
// depth map for the hard and PCF tests. Without shadows, a placeholder never read.
layout(set = 1, binding = 7) uniform sampler2D shadow_map;
#include "sun_shadow.glsl"
// Image-based lighting (ibl effect): the sky cube with its plain mips, the GGX-prefiltered
// cube (roughness by level), diffuse irradiance, the split-sum table (n.v, roughness) -> (A, B).
layout(set = 1, binding = 8) uniform samplerCube sky_cube;
layout(set = 1, binding = 9) uniform samplerCube prefiltered_cube;
layout(set = 1, binding = 10) uniform samplerCube irradiance_cube;
layout(set = 1, binding = 11) uniform sampler2D brdf_lut;
// The lights, three RGBA32F texels each (light_data.glsl).
layout(set = 1, binding = 12) uniform sampler2D light_data;

#endif
