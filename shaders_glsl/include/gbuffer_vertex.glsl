// G-buffer pass, vertex stage, shared by gbuffer.vert and gbuffer_skinned.vert (which defines
// SKINNED): morph targets first (weighted displacements), then the world transform from the
// draw's model matrix, or for skinned meshes from the weighted joint matrices of the frame's
// palette (linear blend skinning). The shadow map's casters (SHADOW_CASTER) place the same
// vertices with the sun's projection and pass nothing on.
#include "frame.glsl"
#include "draw.glsl"

layout(location = 0) in vec3 in_position;
#ifndef SHADOW_CASTER
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec4 in_uv;  // xy: TEXCOORD_0, zw: TEXCOORD_1
layout(location = 3) in vec4 in_color;
layout(location = 4) in vec4 in_tangent;
#endif
#ifdef SKINNED
layout(location = 5) in uvec4 in_joints;
layout(location = 6) in vec4 in_weights;

// Set 0 binding 1: every skinned draw's joint matrices for this frame, bind space -> world.
layout(set = 0, binding = 1, std430) readonly buffer JointPalette {
    mat4 joints[];
} palette;
#endif

// Set 0 bindings 2 and 3: morph target displacements (position, normal: two vec4 per vertex
// per target) and this frame's target weights. Draws without targets never read them.
layout(set = 0, binding = 2, std430) readonly buffer MorphTargets {
    vec4 deltas[];
} morph;
layout(set = 0, binding = 3, std430) readonly buffer MorphWeights {
    float weights[];
} morph_weights;

#ifndef SHADOW_CASTER
layout(location = 0) out vec3 out_normal;
layout(location = 1) out vec4 out_uv;
layout(location = 2) out vec4 out_color;
layout(location = 3) out vec4 out_tangent;
#endif
#ifdef STORE_POSITION
layout(location = 4) out vec3 out_world;
#endif

void main() {
    vec3 position = in_position;
#ifndef SHADOW_CASTER
    vec3 normal = in_normal;
#endif
    uint targets = draw.skin.w & 0xffu;
    if (targets > 0u) {
        // skin.y was offset by the draw's vertex offset, so this is the vertex's index into
        // the first target's displacements; targets follow every skin.z vertices.
        uint first = uint(gl_VertexIndex) + draw.skin.y;
        uint first_weight = draw.skin.w >> 8;
        for (uint t = 0u; t < targets; t++) {
            float w = morph_weights.weights[first_weight + t];
            if (w != 0.0) {
                uint i = 2u * (first + t * draw.skin.z);
                position += w * morph.deltas[i].xyz;
#ifndef SHADOW_CASTER
                normal += w * morph.deltas[i + 1u].xyz;
#endif
            }
        }
    }
#ifdef SKINNED
    uint base = draw.skin.x;
    mat4 model = in_weights.x * palette.joints[base + in_joints.x]
               + in_weights.y * palette.joints[base + in_joints.y]
               + in_weights.z * palette.joints[base + in_joints.z]
               + in_weights.w * palette.joints[base + in_joints.w];
#else
    mat4 model = draw.model;
#endif
    vec4 world = model * vec4(position, 1.0);
#ifdef SHADOW_CASTER
    gl_Position = frame.shadow_view_proj * world;
#else
    // The inverse transpose keeps normals right under non-uniform scale.
    mat3 m = mat3(model);
    out_normal = transpose(inverse(m)) * normal;
    out_uv = in_uv;
    out_color = in_color;
    // Tangents move with the surface (not the inverse transpose); a mirroring transform flips
    // the bitangent's handedness.
    out_tangent = vec4(m * in_tangent.xyz, in_tangent.w * (determinant(m) < 0.0 ? -1.0 : 1.0));
#ifdef STORE_POSITION
    out_world = world.xyz;
#endif
    gl_Position = frame.view_proj * world;
#endif
}
