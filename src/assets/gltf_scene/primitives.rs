//! Mesh primitives as meshes: positions, normals (flat ones when absent), both UV sets,
//! colours, indices from lists, strips and fans, supplied or MikkTSpace tangents, skin joints
//! and weights, morph targets; each mesh's size charged to the scene budget before it is read.

use glam::Vec3;

use super::Builder;
use crate::anim::SkinVertex;
use crate::assets::{accessor, AssetError};
use crate::scene::{Mesh, MorphTarget, Vertex};

impl Builder<'_> {
    /// Our mesh for one primitive, or None for primitives we do not draw (points, lines, or
    /// no positions).
    pub(super) fn primitive(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        prim: &gltf::Primitive<'_>,
        mirrored: bool,
        skin_joints: Option<usize>,
    ) -> Result<Option<Mesh>, AssetError> {
        use gltf::mesh::Mode;
        let what = format!("meshes[{}].primitives[{}]", mesh.index(), prim.index());
        let mode = prim.mode();
        if matches!(mode, Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
            self.skipped_modes += 1;
            return Ok(None);
        }
        let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else { return Ok(None) };
        // What this mesh will take, from the accessors' counts, before any is read: vertices
        // (one per triangle corner when flat shaded), indices, morph targets, skin data.
        let positions_count = pos_acc.count() as u64;
        let index_count = prim.indices().map_or(positions_count, |a| a.count() as u64);
        let corners = match mode {
            Mode::TriangleStrip | Mode::TriangleFan => index_count.saturating_sub(2).saturating_mul(3),
            _ => index_count / 3 * 3,
        };
        let vertex_count = if prim.get(&gltf::Semantic::Normals).is_some() { positions_count } else { corners };
        let per_vertex = std::mem::size_of::<Vertex>() as u64
            + 24 * prim.morph_targets().count() as u64
            + if skin_joints.is_some() { std::mem::size_of::<SkinVertex>() as u64 } else { 0 };
        let estimate = vertex_count.saturating_mul(per_vertex).saturating_add(corners.saturating_mul(4));
        self.charge(estimate, || what.clone())?;
        // Attributes in any component type (KHR_mesh_quantization), normalized or not.
        let read3 = |acc: &gltf::Accessor<'_>, name: &str| {
            accessor::read_f32::<3>(acc, self.buffers).map_err(|m| self.err(format!("{what}: {name} {m}")))
        };
        let reader = prim.reader(|b| self.buffers.get(b.index()).map(|d| &d.0[..]));
        let positions: Vec<[f32; 3]> = read3(&pos_acc, "POSITION")?;
        if positions.iter().flatten().any(|v| !v.is_finite()) {
            return Err(self.err(format!("{what}: POSITION holds NaN or infinity")));
        }
        let normals: Option<Vec<[f32; 3]>> = match prim.get(&gltf::Semantic::Normals) {
            Some(acc) => {
                let n = read3(&acc, "NORMAL")?;
                Some(self.per_vertex(&what, "NORMAL", n, positions.len())?)
            }
            None => None,
        };
        // A UV set in any of its allowed types (float, or normalized u8/u16), coordinates that
        // are not finite as (0, 0); a count that does not match the positions is an error.
        let read_uvs = |set: u32| -> Result<Option<Vec<[f32; 2]>>, AssetError> {
            let Some(acc) = prim.get(&gltf::Semantic::TexCoords(set)) else { return Ok(None) };
            let name = format!("TEXCOORD_{set}");
            let t = accessor::read_f32::<2>(&acc, self.buffers).map_err(|m| self.err(format!("{what}: {name} {m}")))?;
            let uv = self.per_vertex(&what, &name, t, positions.len())?;
            Ok(Some(
                uv.into_iter().map(|[u, v]| if u.is_finite() && v.is_finite() { [u, v] } else { [0.0, 0.0] }).collect(),
            ))
        };
        // No TEXCOORD_0 means (0, 0) everywhere; without TEXCOORD_1, the second set repeats
        // the first.
        let uvs: Vec<[f32; 2]> = read_uvs(0)?.unwrap_or_else(|| vec![[0.0, 0.0]; positions.len()]);
        let uvs1: Vec<[f32; 2]> = read_uvs(1)?.unwrap_or_else(|| uvs.clone());
        let colors: Vec<[f32; 4]> = match reader.read_colors(0) {
            Some(c) => {
                let c = self.per_vertex(&what, "COLOR_0", c.into_rgba_f32().collect(), positions.len())?;
                c.into_iter().map(|c| c.map(|x| if x.is_finite() { x.clamp(0.0, 1.0) } else { 1.0 })).collect()
            }
            None => vec![[1.0; 4]; positions.len()],
        };
        let list: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..positions.len() as u32).collect(),
        };
        // Every index names a vertex the primitive has (the GPU would read past them).
        if let Some((at, bad)) = list.iter().enumerate().find(|(_, i)| **i as usize >= positions.len()) {
            let accessor = prim.indices().map_or(String::new(), |a| format!(" (accessors[{}])", a.index()));
            return Err(self.err(format!(
                "{what}.indices{accessor}: index {bad} at position {at} is not below the vertex count {}",
                positions.len()
            )));
        }
        let mut triangles = to_triangle_list(mode, &list);
        if mirrored {
            for t in triangles.chunks_exact_mut(3) {
                t.swap(1, 2);
            }
        }
        // Supplied tangents are used as given (mirrored UVs keep their w); only with normals,
        // since flat shading re-creates the vertices.
        let tangents: Option<Vec<[f32; 4]>> = match (&normals, prim.get(&gltf::Semantic::Tangents)) {
            (Some(_), Some(acc)) => {
                let t: Vec<[f32; 4]> = accessor::read_f32::<4>(&acc, self.buffers).unwrap_or_default();
                // Quantized tangents come back unnormalised; w keeps only its sign.
                let t: Vec<[f32; 4]> = t
                    .into_iter()
                    .map(|[x, y, z, w]| {
                        let v = Vec3::new(x, y, z).normalize_or_zero();
                        [v.x, v.y, v.z, if w < 0.0 { -1.0 } else { 1.0 }]
                    })
                    .collect();
                (t.len() == positions.len() && t.iter().all(|t| t[..3] != [0.0; 3] && t.iter().all(|x| x.is_finite())))
                    .then_some(t)
            }
            _ => None,
        };
        // Joints and weights, for a mesh drawn with a skin: weights normalised to sum to 1,
        // every weighted joint inside the skin.
        let skin: Vec<SkinVertex> = match (skin_joints, reader.read_joints(0), reader.read_weights(0)) {
            (Some(joints), Some(j), Some(w)) => {
                let j: Vec<[u16; 4]> = self.per_vertex(&what, "JOINTS_0", j.into_u16().collect(), positions.len())?;
                let w: Vec<[f32; 4]> = self.per_vertex(&what, "WEIGHTS_0", w.into_f32().collect(), positions.len())?;
                let mut out = Vec::with_capacity(j.len());
                for (j, w) in j.into_iter().zip(w) {
                    let sum: f32 = w.iter().sum();
                    let weights = if sum.is_finite() && sum > 1e-6 && w.iter().all(|x| *x >= 0.0) {
                        w.map(|x| x / sum)
                    } else {
                        [1.0, 0.0, 0.0, 0.0]
                    };
                    if let Some(bad) = (0..4).find(|k| weights[*k] > 0.0 && j[*k] as usize >= joints) {
                        return Err(self.err(format!("{what}: JOINTS_0 names joint {} of a skin of {joints}", j[bad])));
                    }
                    // Unweighted slots may hold any index: point them at joint 0.
                    let joints = [0, 1, 2, 3].map(|k| if weights[k] > 0.0 { j[k] } else { 0 });
                    out.push(SkinVertex { joints, weights });
                }
                out
            }
            _ => Vec::new(),
        };
        let name = format!("{} #{}", mesh.name().unwrap_or("mesh"), prim.index());
        let flat = normals.is_none();
        let mut m = match normals {
            Some(n) => Mesh {
                name,
                vertices: positions
                    .iter()
                    .zip(&n)
                    .zip(&uvs)
                    .zip(&colors)
                    .zip(&uvs1)
                    .map(|((((p, n), uv), c), uv1)| Vertex {
                        position: *p,
                        normal: safe_normal(*n),
                        uv: *uv,
                        uv1: *uv1,
                        color: *c,
                        tangent: [1.0, 0.0, 0.0, 1.0],
                    })
                    .collect(),
                indices: triangles.clone(),
                skin: Vec::new(),
                morph_targets: Vec::new(),
            },
            None => flat_shaded(name, &positions, [&uvs, &uvs1], &colors, &triangles),
        };
        // Flat shading gives each triangle corner its own vertex, in triangle order.
        let expand = |v: Vec<[f32; 3]>| if flat { triangles.iter().map(|i| v[*i as usize]).collect() } else { v };
        for (t, target) in prim.morph_targets().enumerate() {
            let p: Vec<[f32; 3]> = match target.positions() {
                Some(acc) => {
                    let name = format!("target {t} POSITION");
                    self.per_vertex(&what, &name, read3(&acc, &name)?, positions.len())?
                }
                None => vec![[0.0; 3]; positions.len()],
            };
            let n: Vec<[f32; 3]> = match target.normals() {
                Some(acc) => {
                    let name = format!("target {t} NORMAL");
                    self.per_vertex(&what, &name, read3(&acc, &name)?, positions.len())?
                }
                None => vec![[0.0; 3]; positions.len()],
            };
            if p.iter().chain(&n).flatten().any(|x| !x.is_finite()) {
                return Err(self.err(format!("{what}: morph target {t} holds NaN or infinity")));
            }
            m.morph_targets.push(MorphTarget { positions: expand(p), normals: expand(n) });
        }
        if !skin.is_empty() {
            m.skin = if flat { triangles.iter().map(|i| skin[*i as usize]).collect() } else { skin };
        }
        match tangents {
            Some(t) => {
                for (v, t) in m.vertices.iter_mut().zip(t) {
                    v.tangent = t;
                }
            }
            None => crate::scene::tangents::generate(&mut m),
        }
        Ok(Some(m))
    }
}

fn safe_normal(n: [f32; 3]) -> [f32; 3] {
    let v = Vec3::from(n);
    if v.is_finite() && v.length_squared() > 1e-12 {
        v.normalize().to_array()
    } else {
        [0.0, 1.0, 0.0]
    }
}

/// Strips and fans to a plain triangle list, keeping every triangle counter-clockwise.
pub fn to_triangle_list(mode: gltf::mesh::Mode, idx: &[u32]) -> Vec<u32> {
    use gltf::mesh::Mode;
    match mode {
        Mode::TriangleStrip => (2..idx.len())
            .flat_map(|i| if i % 2 == 0 { [idx[i - 2], idx[i - 1], idx[i]] } else { [idx[i - 1], idx[i - 2], idx[i]] })
            .collect(),
        Mode::TriangleFan => (2..idx.len()).flat_map(|i| [idx[0], idx[i - 1], idx[i]]).collect(),
        _ => idx[..idx.len() / 3 * 3].to_vec(),
    }
}

/// No NORMAL attribute: the spec asks for flat normals, so every triangle gets its own three
/// vertices with the face normal.
fn flat_shaded(
    name: String,
    positions: &[[f32; 3]],
    uvs: [&[[f32; 2]]; 2],
    colors: &[[f32; 4]],
    triangles: &[u32],
) -> Mesh {
    let mut m = Mesh { name, ..Default::default() };
    for t in triangles.chunks_exact(3) {
        let p = |i: u32| Vec3::from(positions[i as usize]);
        let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
        let n = safe_normal(n.to_array());
        for i in t {
            m.indices.push(m.vertices.len() as u32);
            let i = *i as usize;
            m.vertices.push(Vertex {
                position: positions[i],
                normal: n,
                uv: uvs[0][i],
                uv1: uvs[1][i],
                color: colors[i],
                tangent: [1.0, 0.0, 0.0, 1.0],
            });
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use gltf::mesh::Mode;

    #[test]
    fn strips_and_fans_become_ccw_triangles() {
        assert_eq!(to_triangle_list(Mode::TriangleStrip, &[0, 1, 2, 3, 4]), vec![0, 1, 2, 2, 1, 3, 2, 3, 4]);
        assert_eq!(to_triangle_list(Mode::TriangleFan, &[0, 1, 2, 3]), vec![0, 1, 2, 0, 2, 3]);
        assert_eq!(to_triangle_list(Mode::Triangles, &[0, 1, 2, 3]), vec![0, 1, 2]);
        assert!(to_triangle_list(Mode::TriangleStrip, &[0, 1]).is_empty());
    }

    #[test]
    fn flat_normals_face_out_of_ccw_triangles() {
        let m = flat_shaded(
            "t".into(),
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            [&[[0.0; 2]; 3], &[[0.0; 2]; 3]],
            &[[1.0; 4]; 3],
            &[0, 1, 2],
        );
        assert_eq!(m.vertices.len(), 3);
        assert!(m.vertices.iter().all(|v| v.normal == [0.0, 0.0, 1.0]));
    }
}
