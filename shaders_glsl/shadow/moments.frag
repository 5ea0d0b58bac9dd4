#version 460
// Shadow map pass for variance shadow maps: the depth's first two moments. The light's
// projection is orthographic, so window depth is already linear in distance.
#include "shadow.glsl"

layout(location = 0) out vec2 out_moments;

void main() {
    float z = gl_FragCoord.z;
    out_moments = vsm_moments(z, dFdx(z), dFdy(z));
}
