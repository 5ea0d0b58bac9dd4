// A night-sky gradient for pixels that no geometry covers (depth == 0 with reversed Z).
// The physically based sky comes with the forward pass; this one only has to read as "sky".
#ifndef SKY_GLSL
#define SKY_GLSL

vec3 sky_radiance(vec3 dir, vec3 sun_dir, vec3 sun_color) {
    float up = clamp(dir.y, -1.0, 1.0);
    vec3 horizon = vec3(0.10, 0.09, 0.12);
    vec3 zenith = vec3(0.015, 0.02, 0.05);
    vec3 ground = vec3(0.02, 0.018, 0.016);
    vec3 c = up >= 0.0 ? mix(horizon, zenith, sqrt(up)) : mix(horizon, ground, sqrt(-up));
    float sun = max(dot(dir, sun_dir), 0.0);
    c += sun_color * (pow(sun, 900.0) * 20.0 + pow(sun, 12.0) * 0.05);
    return c;
}

#endif
