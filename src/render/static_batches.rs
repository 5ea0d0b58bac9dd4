//! Static batches: draws of one placed model that share a material and a cell of space,
//! merged at upload into one draw of vertices already placed in the world.
//!
//! Why: on lavapipe a draw costs 40 to 120 us whatever it holds; the fortress's ~200 small
//! draws were 9-17 ms of the G-buffer pass even at 64x36 (docs/perf.md), so a level built of
//! many small static pieces paid for its draw count, not for its triangles.
//!
//! A batch stands in for its members only while it is *intact*: every member where it was
//! merged (its model matrix unchanged, bit for bit) and none hidden. A member the game moves
//! or hides (a gate, a potion) breaks its batch, whose members are then drawn one by one
//! until it is whole again, so batching never changes what is drawn, only how many draw
//! calls it takes. A pass draws an intact batch in place of its members when it would draw
//! at least one of them and the batch holds none the pass must leave out (the shadow cache
//! leaves moving casters to the moving pass); members the pass culled are drawn with it,
//! harmlessly: culling only removes what lies outside the pass's frustum.

use glam::{Mat3, Mat4, Vec3};

use super::scene_gpu::GpuDraw;
use crate::scene::{Scene, Vertex};

/// Edge of the cells of space a batch stays within (metres): the G-buffer still culls the
/// level room by room, and a batch's extra vertices (members outside the view) stay few.
pub const CELL_METRES: f32 = 32.0;

/// Members with more vertices than this are drawn alone: a large mesh gains nothing from
/// merging, and its copy would cost memory.
pub const MAX_MEMBER_VERTICES: usize = 4096;

/// The most vertices all batches copy (about 90 MB): a scene of many small meshes keeps the
/// rest unmerged rather than doubling its geometry without bound.
pub const MAX_BATCHED_VERTICES: usize = 1 << 20;

/// One merged draw and the draws it stands for.
pub struct StaticBatch {
    /// The merged draw: its indices and pre-placed vertices (identity model), the members'
    /// shared material and push constants.
    pub draw: GpuDraw,
    /// GPU draws merged, in draw order; the batch is recorded where its first member was.
    pub members: Vec<usize>,
    /// Each member's model matrix when merged (bits): intact while they are unchanged.
    /// Empty for skinned casters, whose joints place them (their model matrix is unused).
    models: Vec<[u32; 16]>,
    /// A figure's skinned parts merged for the shadow passes only (their materials differ):
    /// the G-buffer draws the members.
    pub casters_only: bool,
}

/// The scene's batches, and which batch each GPU draw belongs to.
#[derive(Default)]
pub struct StaticBatches {
    pub batches: Vec<StaticBatch>,
    /// Per GPU draw: its batch, if merged.
    pub batch_of: Vec<Option<usize>>,
}

/// Which batches each scene-drawing pass records this frame in place of their members.
#[derive(Clone, Debug, Default)]
pub struct BatchUse {
    pub gbuffer: Vec<bool>,
    /// The shadow map drawing every caster (`shadow_cache=off`).
    pub shadow: Vec<bool>,
    /// The cache's static casters (on its redraws).
    pub shadow_static: Vec<bool>,
    /// The moving casters over the cache (the skinned figures).
    pub shadow_moving: Vec<bool>,
}

/// What the batches add to the scene's buffers (appended after the meshes' own data).
pub struct BatchGeometry {
    pub vertices: Vec<Vertex>,
    /// The skinned casters' joints and weights, one per vertex of theirs (appended to the
    /// skin buffer).
    pub skin: Vec<crate::anim::SkinVertex>,
    /// Indices local to each batch's vertices (the batch's `vertex_offset` places them).
    pub indices: Vec<u32>,
}

/// What a draw must share with another to be merged with it: its placed model, pipeline,
/// material set and push constants other than the model matrix, and its cell of space.
#[derive(Clone, PartialEq, Eq, Hash)]
struct GroupKey {
    model: usize,
    double_sided: bool,
    material_set: u64,
    push: [u32; 16],
    cell: [i32; 3],
}

fn bits(m: &[f32; 16]) -> [u32; 16] {
    m.map(f32::to_bits)
}

/// The push constants other than the model matrix, as bits.
fn push_key(d: &GpuDraw) -> [u32; 16] {
    let p = &d.push;
    let mut k = [0u32; 16];
    for (i, v) in p.base_color.iter().chain(&p.material).chain(&p.emissive).enumerate() {
        k[i] = v.to_bits();
    }
    k[12..].copy_from_slice(&p.skin);
    k
}

/// The vertex as the G-buffer's vertex shader would place it with `model` (gbuffer_vertex.glsl:
/// the position through the model, the normal through its inverse transpose, the tangent
/// through the model with the bitangent's sign flipped by a mirroring transform).
fn place(v: &Vertex, model: Mat4, normal_matrix: Mat3, mirror: bool) -> Vertex {
    let m3 = Mat3::from_mat4(model);
    let t = m3 * Vec3::from_slice(&v.tangent[..3]);
    Vertex {
        position: model.transform_point3(Vec3::from_array(v.position)).to_array(),
        normal: (normal_matrix * Vec3::from_array(v.normal)).to_array(),
        tangent: [t.x, t.y, t.z, if mirror { -v.tangent[3] } else { v.tangent[3] }],
        ..*v
    }
}

/// Per scene draw: the placed model it belongs to (`usize::MAX`: none).
fn models_of(scene: &Scene) -> Vec<usize> {
    let mut of = vec![usize::MAX; scene.draws.len()];
    for (m, model) in scene.models.iter().enumerate() {
        let n = of.len();
        let start = model.draws.start.min(n);
        for slot in &mut of[start..model.draws.end.clamp(start, n)] {
            *slot = m;
        }
    }
    of
}

/// Whether merging `members` keeps the copied vertices (`copied` so far) within
/// `MAX_BATCHED_VERTICES`.
fn within_budget(scene: &Scene, draws: &[GpuDraw], members: &[usize], copied: usize) -> bool {
    let added: usize =
        members.iter().map(|&g| scene.meshes[scene.draws[draws[g].scene_draw].mesh].vertices.len()).sum();
    copied + added <= MAX_BATCHED_VERTICES
}

impl StaticBatches {
    /// Groups `draws` (the GPU draws of `scene`) into batches of at least two members:
    /// static draws (no skin, morph targets or rig) of one placed model with one material,
    /// in one cell; and, for the shadow passes, the skinned parts of one figure (one model,
    /// rig and skin, no morph targets). Returns the batches and the geometry to append;
    /// `base` is where that geometry will start in the scene's buffers (vertices, indices,
    /// skin vertices).
    pub fn build(scene: &Scene, draws: &[GpuDraw], base: (usize, usize, usize)) -> (Self, BatchGeometry) {
        let (vertex_base, index_base, skin_base) = base;
        let model_of = models_of(scene);
        let mut groups: Vec<(GroupKey, Vec<usize>)> = Vec::new();
        let mut group_index = std::collections::HashMap::new();
        for (g, d) in draws.iter().enumerate() {
            let Some(sd) = scene.draws.get(d.scene_draw) else { continue };
            let Some(mesh) = scene.meshes.get(sd.mesh) else { continue };
            let model = Mat4::from_cols_array(&d.push.model);
            let movable = sd.anim.is_some() || d.skinned.is_some() || d.push.skin[3] & 0xff != 0;
            let Some(bounds) = d.local_bounds.filter(|_| !movable) else { continue };
            // A singular model (a zero scale) has no normal matrix: drawn alone, as it was.
            let invertible = Mat3::from_mat4(model).determinant().abs() > f32::MIN_POSITIVE;
            if mesh.vertices.len() > MAX_MEMBER_VERTICES || !model.is_finite() || !invertible || d.index_count == 0 {
                continue;
            }
            let (lo, hi) = super::culling::world_bounds(model, bounds);
            let centre = (lo + hi) * 0.5 / CELL_METRES;
            if !centre.is_finite() {
                continue;
            }
            let key = GroupKey {
                model: model_of.get(d.scene_draw).copied().unwrap_or(usize::MAX),
                double_sided: d.double_sided,
                material_set: ash::vk::Handle::as_raw(d.material_set),
                push: push_key(d),
                cell: centre.floor().as_ivec3().to_array(),
            };
            let at = *group_index.entry(key.clone()).or_insert_with(|| {
                groups.push((key, Vec::new()));
                groups.len() - 1
            });
            groups[at].1.push(g);
        }
        let mut out = StaticBatches { batches: Vec::new(), batch_of: vec![None; draws.len()] };
        let mut geometry = BatchGeometry { vertices: Vec::new(), indices: Vec::new(), skin: Vec::new() };
        for (_, members) in groups.into_iter().filter(|(_, m)| m.len() >= 2) {
            if !within_budget(scene, draws, &members, geometry.vertices.len()) {
                continue;
            }
            let first_vertex = geometry.vertices.len();
            let first_index = geometry.indices.len();
            let mut models = Vec::with_capacity(members.len());
            for &g in &members {
                let d = &draws[g];
                let mesh = &scene.meshes[scene.draws[d.scene_draw].mesh];
                let model = Mat4::from_cols_array(&d.push.model);
                let m3 = Mat3::from_mat4(model);
                let (normal_matrix, mirror) = (m3.inverse().transpose(), m3.determinant() < 0.0);
                let local_base = (geometry.vertices.len() - first_vertex) as u32;
                geometry.vertices.extend(mesh.vertices.iter().map(|v| place(v, model, normal_matrix, mirror)));
                geometry.indices.extend(mesh.indices.iter().map(|i| i + local_base));
                models.push(bits(&d.push.model));
                out.batch_of[g] = Some(out.batches.len());
            }
            let lead = &draws[members[0]];
            let mut push = lead.push;
            push.model = Mat4::IDENTITY.to_cols_array();
            out.batches.push(StaticBatch {
                draw: GpuDraw {
                    first_index: (index_base + first_index) as u32,
                    index_count: (geometry.indices.len() - first_index) as u32,
                    vertex_offset: (vertex_base + first_vertex) as i32,
                    push,
                    material_set: lead.material_set,
                    double_sided: lead.double_sided,
                    scene_draw: lead.scene_draw,
                    skinned: None,
                    local_bounds: None,
                },
                members,
                models,
                casters_only: false,
            });
        }
        out.add_skinned_casters(scene, draws, (vertex_base, index_base, skin_base), &mut geometry);
        (out, geometry)
    }

    /// The skinned casters of one figure merged: same model, rig, skin and joint base.
    fn add_skinned_casters(
        &mut self,
        scene: &Scene,
        draws: &[GpuDraw],
        (vertex_base, index_base, skin_base): (usize, usize, usize),
        geometry: &mut BatchGeometry,
    ) {
        let model_of = models_of(scene);
        // (placed model, rig, skin, first joint in the palette) and the members.
        type CasterKey = (usize, usize, Option<usize>, u32);
        let mut groups: Vec<(CasterKey, Vec<usize>)> = Vec::new();
        for (g, d) in draws.iter().enumerate() {
            let Some(sd) = scene.draws.get(d.scene_draw) else { continue };
            let (Some(anim), Some(mesh)) = (sd.anim, scene.meshes.get(sd.mesh)) else { continue };
            let skinned = d.skinned.is_some() && mesh.skin.len() == mesh.vertices.len();
            if !skinned || d.push.skin[3] & 0xff != 0 || d.index_count == 0 || mesh.vertices.len() > MAX_MEMBER_VERTICES
            {
                continue;
            }
            let key = (model_of.get(d.scene_draw).copied().unwrap_or(usize::MAX), anim.rig, anim.skin, d.push.skin[0]);
            match groups.iter_mut().find(|(k, _)| *k == key) {
                Some((_, members)) => members.push(g),
                None => groups.push((key, vec![g])),
            }
        }
        for (_, members) in groups.into_iter().filter(|(_, m)| m.len() >= 2) {
            if !within_budget(scene, draws, &members, geometry.vertices.len()) {
                continue;
            }
            let (first_vertex, first_index, first_skin) =
                (geometry.vertices.len(), geometry.indices.len(), geometry.skin.len());
            for &g in &members {
                let mesh = &scene.meshes[scene.draws[draws[g].scene_draw].mesh];
                let local_base = (geometry.vertices.len() - first_vertex) as u32;
                geometry.vertices.extend_from_slice(&mesh.vertices);
                geometry.skin.extend_from_slice(&mesh.skin);
                geometry.indices.extend(mesh.indices.iter().map(|i| i + local_base));
                self.batch_of[g] = Some(self.batches.len());
            }
            let lead = &draws[members[0]];
            let vertex_bytes = ((vertex_base + first_vertex) * std::mem::size_of::<Vertex>()) as u64;
            let skin_bytes = ((skin_base + first_skin) * std::mem::size_of::<crate::anim::SkinVertex>()) as u64;
            self.batches.push(StaticBatch {
                draw: GpuDraw {
                    first_index: (index_base + first_index) as u32,
                    index_count: (geometry.indices.len() - first_index) as u32,
                    vertex_offset: 0,
                    push: lead.push,
                    material_set: lead.material_set,
                    double_sided: lead.double_sided,
                    scene_draw: lead.scene_draw,
                    skinned: Some((vertex_bytes, skin_bytes)),
                    local_bounds: None,
                },
                members,
                models: Vec::new(),
                casters_only: true,
            });
        }
    }

    /// Per batch: whole this frame (every member at its merged place, none hidden).
    pub fn intact(&self, draws: &[GpuDraw], hidden: &[bool]) -> Vec<bool> {
        self.batches
            .iter()
            .map(|b| {
                let shown = b.members.iter().all(|&g| !hidden.get(g).copied().unwrap_or(false));
                let placed = b.casters_only
                    || b.members
                        .iter()
                        .zip(&b.models)
                        .all(|(&g, m)| draws.get(g).is_some_and(|d| bits(&d.push.model) == *m));
                shown && placed
            })
            .collect()
    }

    /// Per batch: a pass drawing the GPU draws `which` (and none of `left_out`) draws the
    /// batch in place of its members: it is of a kind the pass takes (`shading`: the
    /// G-buffer, which needs the members' one material; casters-only batches otherwise),
    /// intact, holds a draw the pass draws, and none it must leave out.
    pub fn usable(&self, intact: &[bool], which: &[bool], left_out: Option<&[bool]>, shading: bool) -> Vec<bool> {
        let flag = |v: &[bool], g: usize| v.get(g).copied().unwrap_or(false);
        self.batches
            .iter()
            .zip(intact)
            .map(|(b, &whole)| {
                !(shading && b.casters_only)
                    && whole
                    && b.members.iter().any(|&g| flag(which, g))
                    && left_out.is_none_or(|l| b.members.iter().all(|&g| !flag(l, g)))
            })
            .collect()
    }

    /// The draws a pass records, in order, for the GPU draws `which` with the batches
    /// `usable` (from `usable`; empty: none) standing in for their members.
    pub fn recorded<'a>(
        &'a self,
        draws: &'a [GpuDraw],
        which: &'a [bool],
        usable: &'a [bool],
    ) -> impl Iterator<Item = &'a GpuDraw> + 'a {
        draws.iter().enumerate().filter_map(move |(g, d)| {
            match self.batch_of.get(g).copied().flatten().filter(|b| usable.get(*b).copied().unwrap_or(false)) {
                Some(b) => (self.batches[b].members[0] == g).then(|| &self.batches[b].draw),
                // Culled draws are skipped; a missing flag draws (never lose geometry).
                None => which.get(g).copied().unwrap_or(true).then_some(d),
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene_gpu::DrawPush;
    use ash::vk::{self, Handle};

    /// GPU draws for `scene` as the upload makes them: one per scene draw, each material its
    /// own "set" (the index of the first draw with an equal material), meshes back to back.
    fn gpu_draws(scene: &Scene) -> Vec<GpuDraw> {
        let mut first_index = Vec::new();
        let mut vertex_offset = Vec::new();
        let (mut i, mut v) = (0u32, 0i32);
        for m in &scene.meshes {
            first_index.push(i);
            vertex_offset.push(v);
            i += m.indices.len() as u32;
            v += m.vertices.len() as i32;
        }
        scene
            .draws
            .iter()
            .enumerate()
            .map(|(k, d)| {
                let set = scene.draws.iter().position(|e| e.material == d.material).unwrap_or(k);
                let m = &d.material;
                GpuDraw {
                    first_index: first_index[d.mesh],
                    index_count: scene.meshes[d.mesh].indices.len() as u32,
                    vertex_offset: vertex_offset[d.mesh],
                    push: DrawPush {
                        model: d.transform.to_cols_array(),
                        base_color: [m.base_color.x, m.base_color.y, m.base_color.z, m.occlusion],
                        material: [m.metallic, m.roughness, 0.0, m.normal_scale],
                        emissive: [0.0; 4],
                        skin: [0; 4],
                    },
                    material_set: vk::DescriptorSet::from_raw(set as u64 + 1),
                    double_sided: m.double_sided,
                    scene_draw: k,
                    skinned: None,
                    local_bounds: scene.meshes[d.mesh].bounds(),
                }
            })
            .collect()
    }

    #[test]
    fn batches_merge_only_draws_that_share_everything_but_their_place() {
        let scene = crate::scene::demo::demo();
        let draws = gpu_draws(&scene);
        let (b, geometry) = StaticBatches::build(&scene, &draws, (1000, 2000, 0));
        assert!(!b.batches.is_empty());
        for batch in b.batches.iter().filter(|x| !x.casters_only) {
            assert!(batch.members.len() >= 2);
            let lead = &draws[batch.members[0]];
            let mut indices = 0;
            for &g in &batch.members {
                let d = &draws[g];
                assert_eq!(b.batch_of[g], Some(b.batches.iter().position(|x| std::ptr::eq(x, batch)).unwrap()));
                assert_eq!(
                    (d.material_set, d.double_sided, push_key(d)),
                    (lead.material_set, lead.double_sided, push_key(lead))
                );
                indices += d.index_count;
            }
            assert_eq!(batch.draw.index_count, indices);
            assert_eq!(batch.draw.push.model, Mat4::IDENTITY.to_cols_array());
            // Every index of the batch names one of its own vertices.
            let at = batch.draw.first_index as usize - 2000;
            let base = batch.draw.vertex_offset as usize - 1000;
            let own = &geometry.indices[at..at + indices as usize];
            let next = b
                .batches
                .iter()
                .filter(|x| !x.casters_only)
                .map(|x| x.draw.vertex_offset as usize - 1000)
                .filter(|o| *o > base)
                .min();
            let end = next.unwrap_or(geometry.vertices.len());
            assert!(own.iter().all(|i| base + (*i as usize) < end), "an index outside its batch");
        }
        // The pillars share a material: they are merged by cell of space (x = -6 and 6 fall
        // in two; the front pair, at z = 2, each alone in its cell, stay unmerged).
        let pillars = 1..11;
        let cells: std::collections::BTreeSet<_> = pillars.clone().filter_map(|g| b.batch_of[g]).collect();
        assert_eq!(pillars.filter(|g| b.batch_of[*g].is_some()).count(), 8);
        assert_eq!(cells.len(), 2);
    }

    #[test]
    fn moving_drawing_and_large_draws_stay_alone() {
        let mut scene = crate::scene::demo::demo();
        let mut draws = gpu_draws(&scene);
        // Pillar 1 skinned, pillar 2 morphed, pillar 3 carried by a rig: none may be merged.
        draws[1].skinned = Some((0, 0));
        draws[2].push.skin[3] = 1;
        scene.draws[3].anim = Some(crate::anim::DrawAnim { rig: 0, node: 0, skin: None });
        let (b, _) = StaticBatches::build(&scene, &draws, (0, 0, 0));
        assert_eq!(&b.batch_of[1..4], &[None, None, None]);
        // The spheres (48 x 24 segments) are small enough; a mesh past the limit is not.
        let sphere = scene.draws.iter().position(|d| d.mesh == 2).unwrap();
        assert!(scene.meshes[2].vertices.len() <= MAX_MEMBER_VERTICES);
        let v = scene.meshes[2].vertices[0];
        scene.meshes[2].vertices.resize(MAX_MEMBER_VERTICES + 1, v);
        let draws = gpu_draws(&scene);
        let (b, _) = StaticBatches::build(&scene, &draws, (0, 0, 0));
        assert_eq!(b.batch_of[sphere], None);
    }

    #[test]
    fn a_batch_stands_in_only_while_whole_and_wanted() {
        let scene = crate::scene::demo::demo();
        let mut draws = gpu_draws(&scene);
        let (b, _) = StaticBatches::build(&scene, &draws, (0, 0, 0));
        let k = b.batch_of.iter().position(Option::is_some).unwrap();
        let batch = b.batch_of[k].unwrap();
        let members = b.batches[batch].members.clone();
        let n = draws.len();
        let all = vec![true; n];
        let calls = |draws: &[GpuDraw], which: &[bool], usable: &[bool]| b.recorded(draws, which, usable).count();
        let intact = b.intact(&draws, &[]);
        assert!(intact.iter().all(|i| *i));
        let usable = b.usable(&intact, &all, None, true);
        let merged: usize = b.batches.iter().map(|x| x.members.len() - 1).sum();
        assert_eq!(calls(&draws, &all, &usable), n - merged);
        // Only one member wanted (the rest culled): the batch still stands in for it.
        let mut one = vec![false; n];
        one[members[1]] = true;
        let u = b.usable(&intact, &one, None, true);
        assert!(u[batch]);
        assert_eq!(b.recorded(&draws, &one, &u).map(|d| d.index_count).sum::<u32>(), b.batches[batch].draw.index_count);
        // A member the pass leaves out: the members are drawn one by one.
        let mut out = vec![false; n];
        out[members[0]] = true;
        assert!(!b.usable(&intact, &all, Some(&out), true)[batch]);
        // Hidden, or moved: broken; moved back: whole again.
        let mut hidden = vec![false; n];
        hidden[members[0]] = true;
        assert!(!b.intact(&draws, &hidden)[batch]);
        let rest = draws[members[0]].push.model;
        draws[members[0]].push.model[12] += 0.5;
        let broken = b.intact(&draws, &[]);
        assert!(!broken[batch] && broken.iter().filter(|i| !**i).count() == 1);
        let u = b.usable(&broken, &all, None, true);
        assert_eq!(calls(&draws, &all, &u), n - merged + members.len() - 1);
        draws[members[0]].push.model = rest;
        assert!(b.intact(&draws, &[])[batch]);
    }

    #[test]
    fn vertices_are_placed_as_the_vertex_shader_places_them() {
        let v = Vertex {
            position: [1.0, 2.0, 3.0],
            normal: [0.0, 1.0, 0.0],
            uv: [0.25, 0.5],
            uv1: [0.25, 0.5],
            color: [1.0; 4],
            tangent: [1.0, 0.0, 0.0, 1.0],
        };
        // Non-uniform scale and a mirror in x.
        let model = Mat4::from_scale_rotation_translation(
            Vec3::new(-2.0, 0.5, 1.0),
            glam::Quat::from_rotation_y(0.3),
            Vec3::new(5.0, 0.0, -1.0),
        );
        let m3 = Mat3::from_mat4(model);
        let p = place(&v, model, m3.inverse().transpose(), m3.determinant() < 0.0);
        let world = model * glam::Vec4::new(1.0, 2.0, 3.0, 1.0);
        assert!(Vec3::from_array(p.position).distance(world.truncate()) < 1e-5);
        // The normal stays perpendicular to the placed surface's tangent directions.
        assert!(Vec3::from_array(p.normal).dot(m3 * Vec3::X).abs() < 1e-5);
        assert!(Vec3::from_array(p.normal).dot(m3 * Vec3::Z).abs() < 1e-5);
        assert_eq!(p.tangent[3], -1.0, "a mirror flips the bitangent");
        assert_eq!((p.uv, p.color), (v.uv, v.color));
    }
}
