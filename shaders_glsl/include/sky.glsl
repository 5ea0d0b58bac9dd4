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

// A hash of a 3D cell to [0, 1): the stars' positions and brightness.
float sky_hash(vec3 p) {
    p = fract(p * vec3(0.1031, 0.1030, 0.0973));
    p += dot(p, p.yxz + 33.33);
    return fract((p.x + p.y) * p.z);
}

// The night sky the cube map holds: the gradient above (without its sun), stars above the
// horizon, and a large red moon towards `moon_dir` with a darker limb, dark seas and a halo.
// Radiance is linear; the moon's disc is bright enough to bloom and to show in polished floors.
vec3 night_sky(vec3 dir, vec3 moon_dir) {
    vec3 c = sky_radiance(dir, moon_dir, vec3(0.0));
    if (dir.y > 0.0) {
        vec3 cell = floor(dir * 180.0);
        float h = sky_hash(cell);
        if (h > 0.9985) {
            // One star per lit cell, at the cell's centre, fading with angular distance.
            vec3 centre = normalize((cell + 0.5) / 180.0);
            float d = 1.0 - dot(dir, centre);
            float twinkle = 0.5 + 0.5 * sky_hash(cell + 7.0);
            c += vec3(0.8, 0.85, 1.0) * twinkle * 1.5 * exp(-d * 1.5e6) * smoothstep(0.0, 0.15, dir.y);
        }
    }
    float cos_angle = dot(dir, moon_dir);
    const float MOON_RADIUS = 0.045;  // radians: about five times the real moon
    float angle = acos(clamp(cos_angle, -1.0, 1.0));
    vec3 red = vec3(1.0, 0.16, 0.07);
    // Halo: a wide red glow falling off with angle.
    c += red * 0.35 * exp(-angle * 9.0) * step(0.0, cos_angle);
    if (angle < MOON_RADIUS) {
        float r = angle / MOON_RADIUS;
        float limb = sqrt(max(1.0 - r * r, 0.0));
        // Seas: low-frequency darker patches fixed on the disc.
        vec3 q = (dir - moon_dir) / MOON_RADIUS * 3.0;
        float seas = 0.65 + 0.35 * smoothstep(0.3, 0.7, sky_hash(floor(q * 1.7)));
        float edge = smoothstep(1.0, 0.96, r);
        c = mix(c, red * 6.0 * (0.55 + 0.45 * limb) * seas, edge);
    }
    return c;
}

#endif
