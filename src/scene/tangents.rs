//! Tangents by MikkTSpace (the `mikktspace` crate), the convention glTF normal maps are baked
//! in, for meshes that do not supply their own.
//!
//! MikkTSpace is quadratic in places: corners at one position are welded pairwise, triangles
//! sharing an edge are matched pairwise, and every corner of a degenerate triangle is looked
//! for among all the good triangles' corners. A few kilobytes of coincident or degenerate
//! triangles would then cost minutes, and a fan of many triangles around one vertex recurses
//! once per triangle. [`mikktspace_cost`] bounds that work from the mesh, in linear time,
//! before MikkTSpace runs; a mesh above [`allowed_cost`] (no real model comes near it) gets
//! per-vertex tangents accumulated in one pass instead.

use std::collections::HashMap;

use super::Mesh;

/// Corners at one position that MikkTSpace handles: its 4-rule grouping recurses once per
/// triangle around a vertex, so this also bounds that recursion's depth.
pub const MAX_CORNERS_AT_ONE_POSITION: u64 = 4096;

/// What MikkTSpace's quadratic steps may cost on `mesh`, in comparisons, and the most corners
/// sharing one position. Corners at one position (the sum of their squares) bound the
/// welding, the edge matching and the per-vertex grouping: MikkTSpace welds and groups only
/// corners that share a position. Its search for each degenerate triangle's corners (two
/// corners at one position) among the good triangles' corners is counted as it runs: up to
/// the first good corner welded to it (same position, normal and UV), else through them all.
pub fn mikktspace_cost(mesh: &Mesh) -> (u64, u64) {
    // Values compared as MikkTSpace compares them (float ==): -0.0 is 0.0.
    let bits = |x: f32| if x == 0.0 { 0u32 } else { x.to_bits() };
    let vertex = |i: u32| mesh.vertices.get(i as usize);
    let weld = |i: u32| {
        vertex(i).map(|v| {
            let [x, y, z] = v.position.map(bits);
            let [a, b, c] = v.normal.map(bits);
            [x, y, z, a, b, c, bits(v.uv[0]), bits(1.0 - v.uv[1])]
        })
    };
    let mut at: HashMap<[u32; 3], u64> = HashMap::new();
    let mut first_good: HashMap<[u32; 8], u64> = HashMap::new();
    let mut degenerate = Vec::new();
    let mut good_corners = 0u64;
    for tri in mesh.indices.chunks_exact(3) {
        let p = [0, 1, 2].map(|k| vertex(tri[k]).map(|v| v.position));
        for q in p.into_iter().flatten() {
            *at.entry(q.map(bits)).or_insert(0) += 1;
        }
        if p[0] == p[1] || p[0] == p[2] || p[1] == p[2] {
            degenerate.push([tri[0], tri[1], tri[2]]);
        } else {
            for &i in tri {
                if let Some(w) = weld(i) {
                    first_good.entry(w).or_insert(good_corners);
                }
                good_corners += 1;
            }
        }
    }
    let grouped = at.values().fold(0u64, |s, k| s.saturating_add(k.saturating_mul(*k)));
    let searched = degenerate
        .iter()
        .flatten()
        .map(|&i| weld(i).and_then(|w| first_good.get(&w).copied()).unwrap_or(good_corners))
        .fold(0u64, u64::saturating_add);
    let largest = at.values().copied().max().unwrap_or(0);
    (grouped.saturating_add(searched), largest)
}

/// The MikkTSpace cost allowed for a mesh of `corners` (3 per triangle): 64 comparisons a
/// corner (a smooth mesh has about 6 corners at each position, so about 6 a corner; hard
/// edges and UV seams a few times that) plus 2^22 for a few poles and degenerate triangles.
/// A debug build does some 10^8 comparisons a second.
pub fn allowed_cost(corners: u64) -> u64 {
    corners.saturating_mul(64).saturating_add(1 << 22)
}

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
/// every vertex gets a tangent perpendicular to its normal instead. A mesh MikkTSpace would
/// take quadratic time on (see [`mikktspace_cost`]) gets [`accumulate`]d tangents.
pub fn generate(mesh: &mut Mesh) {
    if mesh.indices.len() < 3 {
        return;
    }
    let corners = mesh.indices.len() as u64 / 3 * 3;
    let (cost, largest) = mikktspace_cost(mesh);
    if cost > allowed_cost(corners) || largest > MAX_CORNERS_AT_ONE_POSITION {
        log::warn!(
            "mesh '{}': {} triangles with up to {largest} corners at one position would cost MikkTSpace \
             {cost} steps (allowed {}); tangents accumulated per vertex instead",
            mesh.name,
            corners / 3,
            allowed_cost(corners)
        );
        accumulate(mesh);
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

/// Per-vertex tangents in one pass over the triangles: each triangle's UV-space tangent and
/// bitangent, weighted by its area, summed at its corners' vertices, then made perpendicular
/// to the normal. Linear in the triangles; used where MikkTSpace would be quadratic, so the
/// result is close to MikkTSpace's on ordinary geometry but not identical.
pub fn accumulate(mesh: &mut Mesh) {
    use glam::{Vec2, Vec3};
    let mut sums = vec![(Vec3::ZERO, Vec3::ZERO); mesh.vertices.len()];
    for tri in mesh.indices.chunks_exact(3) {
        let i = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        let Some(v) = i.iter().map(|&i| mesh.vertices.get(i)).collect::<Option<Vec<_>>>() else { continue };
        // The same v flip as the MikkTSpace path, so both agree on the bitangent's sign.
        let uv = |k: usize| Vec2::new(v[k].uv[0], 1.0 - v[k].uv[1]);
        let (e1, e2) = (
            Vec3::from(v[1].position) - Vec3::from(v[0].position),
            Vec3::from(v[2].position) - Vec3::from(v[0].position),
        );
        let (d1, d2) = (uv(1) - uv(0), uv(2) - uv(0));
        let det = d1.x * d2.y - d2.x * d1.y;
        if det == 0.0 || !det.is_finite() {
            continue;
        }
        // Scaled by |det| (the UV area) so that the sum weights triangles by area, not by
        // how finely they map the texture.
        let s = det.signum();
        let t = (e1 * d2.y - e2 * d1.y) * s;
        let b = (e2 * d1.x - e1 * d2.x) * s;
        if !(t.is_finite() && b.is_finite()) {
            continue;
        }
        for k in i {
            sums[k].0 += t;
            sums[k].1 += b;
        }
    }
    for (v, (t, b)) in mesh.vertices.iter_mut().zip(sums) {
        let n = Vec3::from(v.normal);
        let ortho = (t - n * n.dot(t)).normalize_or_zero();
        let tangent = if ortho != Vec3::ZERO && ortho.is_finite() { ortho } else { n.any_orthonormal_vector() };
        let tangent = if tangent.is_finite() { tangent } else { Vec3::X };
        let w = if n.cross(tangent).dot(b) < 0.0 { -1.0 } else { 1.0 };
        v.tangent = [tangent.x, tangent.y, tangent.z, w];
    }
}
