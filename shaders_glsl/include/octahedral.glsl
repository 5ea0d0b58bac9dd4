// Octahedral unit-vector encoding (Meyer et al. 2010): two numbers in [-1, 1] per normal.
#ifndef OCTAHEDRAL_GLSL
#define OCTAHEDRAL_GLSL

vec2 sign_not_zero(vec2 v) {
    return vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0);
}

vec2 oct_encode(vec3 n) {
    // A zero vector (degenerate mesh) would divide by zero: fall back to +Z.
    float l1 = abs(n.x) + abs(n.y) + abs(n.z);
    if (!(l1 > 1e-20)) {
        return vec2(0.0);
    }
    vec2 p = n.xy / l1;
    return n.z <= 0.0 ? (1.0 - abs(p.yx)) * sign_not_zero(p) : p;
}

vec3 oct_decode(vec2 e) {
    vec3 v = vec3(e, 1.0 - abs(e.x) - abs(e.y));
    if (v.z < 0.0) {
        v.xy = (1.0 - abs(v.yx)) * sign_not_zero(v.xy);
    }
    return normalize(v);
}

#endif
