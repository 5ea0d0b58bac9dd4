#version 460
// Forward pass, particles: one camera-facing quad per particle (six vertices, no vertex
// buffer), from this frame's sorted particle list (set 0 binding 7: centre and half-size, then
// premultiplied colour). Instance i is the i-th farthest, so blending goes back to front.
#include "frame.glsl"

layout(set = 0, binding = 7, std430) readonly buffer Particles {
    vec4 data[];
} particles;

layout(location = 0) out vec2 out_corner;
layout(location = 1) out vec4 out_color;

const vec2 CORNERS[6] = vec2[6](vec2(-1, -1), vec2(1, -1), vec2(1, 1), vec2(-1, -1), vec2(1, 1), vec2(-1, 1));

void main() {
    vec4 position_size = particles.data[2 * gl_InstanceIndex];
    vec4 color = particles.data[2 * gl_InstanceIndex + 1];
    vec2 c = CORNERS[gl_VertexIndex];
    // The camera's right and up in world space: the view matrix's first two rows.
    vec3 right = vec3(frame.view[0][0], frame.view[1][0], frame.view[2][0]);
    vec3 up = vec3(frame.view[0][1], frame.view[1][1], frame.view[2][1]);
    vec3 world = position_size.xyz + (right * c.x + up * c.y) * position_size.w;
    gl_Position = frame.view_proj * vec4(world, 1.0);
    out_corner = c;
    out_color = color;
}
