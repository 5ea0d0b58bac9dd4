// The lights as the lighting pass reads them: three RGBA32F texels a light in the `light.data`
// image (src/render/passes/light_data.rs copies the light buffer there each frame),
// LIGHTS_PER_ROW lights a row. The includer declares `light_data` and includes brdf.glsl.
#ifndef LIGHT_DATA_GLSL
#define LIGHT_DATA_GLSL

Light light_at(uint i) {
    ivec2 t = ivec2((i % LIGHTS_PER_ROW) * 3u, i / LIGHTS_PER_ROW);
    Light l;
    l.position_radius = texelFetch(light_data, t, 0);
    l.color = texelFetch(light_data, t + ivec2(1, 0), 0);
    l.direction = texelFetch(light_data, t + ivec2(2, 0), 0);
    return l;
}

#endif
