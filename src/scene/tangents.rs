//! Tangents by MikkTSpace (the `mikktspace` crate), the convention glTF normal maps are baked
//! in, for meshes that do not supply their own.

use super::Mesh;

struct Indexed<'a>(&'a mut Mesh);

impl mikktspace::Geometry for Indexed<'_> {
    fn num_faces(&self) -> usize {
        self.0.indices.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0.vertices[self.0.indices[face * 3 + vert] as usize].position
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.0.vertices[self.0.indices[face * 3 + vert] as usize].normal
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        // glTF's v points down the image; MikkTSpace (and the tools that bake glTF normal
        // maps with it) work with v up. Without this flip every bitangent comes out mirrored
        // (the Khronos NormalTangentTest shows it as the "flipped Y" failure).
        let [u, v] = self.0.vertices[self.0.indices[face * 3 + vert] as usize].uv;
        [u, 1.0 - v]
    }
    fn set_tangent_encoded(&mut self, tangent: [f32; 4], face: usize, vert: usize) {
        // MikkTSpace gives corners with identical position, normal and UV the same tangent,
        // so writing per shared vertex loses nothing.
        let i = self.0.indices[face * 3 + vert] as usize;
        if tangent.iter().all(|t| t.is_finite()) {
            self.0.vertices[i].tangent = tangent;
        }
    }
}

/// Fills every vertex's tangent (xyz, and w = bitangent sign). Degenerate UVs keep the
/// default tangent rather than failing: the normal map is then merely unoriented there. The
/// mikktspace crate can panic on fully degenerate geometry (every position equal); then
/// every vertex gets a tangent perpendicular to its normal instead.
pub fn generate(mesh: &mut Mesh) {
    if mesh.indices.len() < 3 {
        return;
    }
    let mut copy = mesh.clone();
    let ok = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        mikktspace::generate_tangents(&mut Indexed(&mut copy))
    }));
    if ok.is_ok() {
        *mesh = copy;
        return;
    }
    for v in &mut mesh.vertices {
        let n = glam::Vec3::from(v.normal);
        let t = n.any_orthonormal_vector();
        v.tangent = if t.is_finite() { [t.x, t.y, t.z, 1.0] } else { [1.0, 0.0, 0.0, 1.0] };
    }
}
