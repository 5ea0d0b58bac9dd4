//! The node hierarchy walked from the scene's roots: world transforms, KHR_lights_punctual
//! lights, the first perspective camera, EXT_mesh_gpu_instancing instances, and the draws of
//! each mesh node, within the draw, vertex and index budgets of `gltf_io.rs`.

use glam::{Mat4, Vec3};

use super::Builder;
use crate::anim::DrawAnim;
use crate::assets::{accessor, gltf_io, AssetError};
use crate::scene::{CameraStart, Draw, PointLight, Sun};

/// Deep enough for any real file; a cycle (invalid glTF) would otherwise recurse forever.
const MAX_NODE_DEPTH: usize = 64;

/// Whether a node's extras hold `"<key>": true`.
fn extras_flag(extras: &gltf::json::Extras, key: &str) -> bool {
    extras
        .as_ref()
        .and_then(|raw| serde_json::from_str::<serde_json::Value>(raw.get()).ok())
        .is_some_and(|v| v.get(key) == Some(&serde_json::Value::Bool(true)))
}

impl Builder<'_> {
    /// KHR_lights_punctual: point and spot lights join the scene's lights; the first
    /// directional light becomes the sun (glTF lights point down their node's -Z).
    fn light(&mut self, light: &gltf::khr_lights_punctual::Light<'_>, world: Mat4) {
        use gltf::khr_lights_punctual::Kind;
        let color = Vec3::from(light.color());
        let intensity = light.intensity();
        let position = world.transform_point3(Vec3::ZERO);
        let direction = world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z);
        if !(color.is_finite() && intensity.is_finite() && position.is_finite()) {
            log::warn!("{}: light {} has non-finite values; ignored", self.path.display(), light.index());
            return;
        }
        let radius =
            light.range().filter(|r| r.is_finite() && *r > 0.0).unwrap_or_else(|| PointLight::radius_for(intensity));
        match light.kind() {
            Kind::Directional => {
                if self.sun.is_none() {
                    self.sun = Some(Sun { direction: -direction, color, ambient: 1.0 });
                }
            }
            Kind::Point => self.lights.push(PointLight { position, color, intensity, radius, spot: None }),
            Kind::Spot { inner_cone_angle, outer_cone_angle } => self.lights.push(PointLight {
                position,
                color,
                intensity,
                radius,
                spot: Some((direction, inner_cone_angle.cos(), outer_cone_angle.cos())),
            }),
        }
    }

    pub(super) fn visit(
        &mut self,
        node: &gltf::Node<'_>,
        parent: Mat4,
        depth: usize,
        collision: bool,
    ) -> Result<(), AssetError> {
        if depth > MAX_NODE_DEPTH {
            return Err(
                self.err(format!("nodes[{}]: the node hierarchy is deeper than {MAX_NODE_DEPTH} levels", node.index()))
            );
        }
        let collision = collision || extras_flag(node.extras(), "collision");
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(self.err(format!("node {} has a non-finite transform", node.index())));
        }
        if let Some(light) = node.light() {
            self.light(&light, world);
        }
        if let (Some(camera), None) = (node.camera(), self.camera) {
            if let gltf::camera::Projection::Perspective(p) = camera.projection() {
                let eye = world.transform_point3(Vec3::ZERO);
                let forward = world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z);
                let fov = p.yfov().to_degrees();
                if eye.is_finite() && fov.is_finite() && fov > 1.0 && fov < 179.0 {
                    self.camera = Some(CameraStart { position: eye, target: eye + forward, fov_y_degrees: fov });
                }
            }
        }
        if let Some(mesh) = node.mesh() {
            let instanced = self.instancing.contains_key(&node.index());
            for instance in self.instances(node.index(), mesh.primitives().len())? {
                self.mesh_node(node, &mesh, world * instance, collision, instanced)?;
            }
        }
        for child in node.children() {
            self.visit(&child, world, depth + 1, collision)?;
        }
        Ok(())
    }

    /// EXT_mesh_gpu_instancing: one transform per instance (identity for ordinary nodes).
    /// Instances become draws of their own, sharing the mesh.
    /// The draw budget is checked first, from the accessors' counts, before any is read.
    fn instances(&self, node: usize, primitives: usize) -> Result<Vec<Mat4>, AssetError> {
        let Some(attrs) = self.instancing.get(&node) else { return Ok(vec![Mat4::IDENTITY]) };
        let declared = attrs.iter().flatten().filter_map(|i| self.doc.accessors().nth(*i)).map(|a| a.count()).max();
        let draws = declared.unwrap_or(1).saturating_mul(primitives);
        if self.draws.len().saturating_add(draws) > gltf_io::MAX_DRAWS {
            return Err(self.err(format!(
                "nodes[{node}].extensions.EXT_mesh_gpu_instancing: {} instances of {primitives} primitive(s) take the scene above {} draws",
                declared.unwrap_or(1),
                gltf_io::MAX_DRAWS
            )));
        }
        // The indices those draws would take, from the primitives' accessor counts (three per
        // triangle, as built): a few bytes of instancing must not multiply a mesh's triangles
        // past the budget before anything is read.
        let per_instance: u64 = self.doc.nodes().nth(node).and_then(|n| n.mesh()).map_or(0, |mesh| {
            mesh.primitives()
                .map(|p| {
                    use gltf::mesh::Mode;
                    let count =
                        p.indices().or_else(|| p.get(&gltf::Semantic::Positions)).map_or(0, |a| a.count() as u64);
                    match p.mode() {
                        Mode::Triangles => count / 3 * 3,
                        Mode::TriangleStrip | Mode::TriangleFan => count.saturating_sub(2).saturating_mul(3),
                        _ => 0,
                    }
                })
                .fold(0u64, u64::saturating_add)
        });
        let instances = declared.unwrap_or(1) as u64;
        if self.drawn_indices.saturating_add(per_instance.saturating_mul(instances)) > gltf_io::MAX_DRAWN_INDICES {
            return Err(self.err(format!(
                "nodes[{node}].extensions.EXT_mesh_gpu_instancing: {instances} instances of {per_instance} indices take the scene above {} drawn indices",
                gltf_io::MAX_DRAWN_INDICES
            )));
        }
        let read = |i: Option<usize>, name: &str| -> Result<Option<Vec<[f32; 4]>>, AssetError> {
            let Some(acc) = i.and_then(|i| self.doc.accessors().nth(i)) else { return Ok(None) };
            let e = |m: String| {
                self.err(format!("nodes[{node}].extensions.EXT_mesh_gpu_instancing.attributes.{name}: {m}"))
            };
            let v: Vec<[f32; 4]> = if name == "ROTATION" {
                accessor::read_f32::<4>(&acc, self.buffers).map_err(e)?
            } else {
                accessor::read_f32::<3>(&acc, self.buffers)
                    .map_err(e)?
                    .into_iter()
                    .map(|[x, y, z]| [x, y, z, 0.0])
                    .collect()
            };
            Ok(Some(v))
        };
        let (t, r, s) = (read(attrs[0], "TRANSLATION")?, read(attrs[1], "ROTATION")?, read(attrs[2], "SCALE")?);
        let count = [&t, &r, &s].iter().filter_map(|a| a.as_ref().map(Vec::len)).max().unwrap_or(1);
        let mut out = Vec::with_capacity(count);
        for i in 0..count {
            let tr = t.as_ref().and_then(|v| v.get(i)).map_or(Vec3::ZERO, |v| Vec3::new(v[0], v[1], v[2]));
            let ro = r
                .as_ref()
                .and_then(|v| v.get(i))
                .map_or(glam::Quat::IDENTITY, |v| glam::Quat::from_array(*v).normalize());
            let sc = s.as_ref().and_then(|v| v.get(i)).map_or(Vec3::ONE, |v| Vec3::new(v[0], v[1], v[2]));
            let m = Mat4::from_scale_rotation_translation(sc, ro, tr);
            if !m.is_finite() {
                return Err(self.err(format!("nodes[{node}]: instance {i} has a non-finite transform")));
            }
            out.push(m);
        }
        Ok(out)
    }

    /// The draws of one mesh node (or one instance of it) at `world`.
    /// (Instances do not follow node animation: their draws keep the transform made here.)
    fn mesh_node(
        &mut self,
        node: &gltf::Node<'_>,
        mesh: &gltf::Mesh<'_>,
        world: Mat4,
        collision: bool,
        instanced: bool,
    ) -> Result<(), AssetError> {
        // A skinned mesh ignores its node's transform: the joints place it.
        let skin = node.skin().filter(|_| self.rig.is_some());
        let skin_joints = skin.as_ref().map(|s| s.joints().count());
        // A mirroring transform flips triangle winding; build the mesh with it flipped back.
        let mirrored = skin.is_none() && world.determinant() < 0.0;
        let anim = self.rig.as_ref().filter(|_| !instanced || skin.is_some()).map(|_| DrawAnim {
            rig: 0,
            node: node.index(),
            skin: skin.as_ref().map(|s| s.index()),
        });
        let transform = if skin.is_some() { Mat4::IDENTITY } else { world };
        // Morph weights when no animation drives them: the node's, else the mesh's.
        let default_weights: Vec<f32> = node.weights().or(mesh.weights()).map(<[f32]>::to_vec).unwrap_or_default();
        for prim in mesh.primitives() {
            let key = (mesh.index(), prim.index(), mirrored, skin_joints);
            let index = match self.cache.get(&key) {
                Some(i) => Some(*i),
                None => {
                    let m = self.primitive(mesh, &prim, mirrored, skin_joints)?;
                    m.map(|m| {
                        self.meshes.push(m);
                        self.cache.insert(key, self.meshes.len() - 1);
                        self.meshes.len() - 1
                    })
                }
            };
            if let Some(mesh_index) = index {
                let targets = self.meshes[mesh_index].morph_targets.len();
                if self.draws.len() >= gltf_io::MAX_DRAWS {
                    return Err(self.err(format!(
                        "nodes[{}]: the hierarchy and its meshes take the scene above {} draws",
                        node.index(),
                        gltf_io::MAX_DRAWS
                    )));
                }
                let what =
                    || format!("nodes[{}] (meshes[{}].primitives[{}])", node.index(), mesh.index(), prim.index());
                self.drawn_vertices += self.meshes[mesh_index].vertices.len() as u64;
                self.drawn_indices += self.meshes[mesh_index].indices.len() as u64;
                for (drawn, budget, of) in [
                    (self.drawn_vertices, gltf_io::MAX_DRAWN_VERTICES, "vertices"),
                    (self.drawn_indices, gltf_io::MAX_DRAWN_INDICES, "indices"),
                ] {
                    if drawn > budget {
                        return Err(self.err(format!(
                            "{}: the scene would draw more than {budget} {of} (meshes repeated by the hierarchy or instancing)",
                            what()
                        )));
                    }
                }
                self.charge(std::mem::size_of::<Draw>() as u64 + 4 * targets as u64, what)?;
                let mut morph_weights = default_weights.clone();
                morph_weights.resize(targets, 0.0);
                for w in &mut morph_weights {
                    if !w.is_finite() {
                        *w = 0.0;
                    }
                }
                let material = self.material(&prim.material())?;
                if collision {
                    self.collision_draws.push(self.draws.len());
                }
                self.draws.push(Draw { anim, mesh: mesh_index, transform, material, morph_weights });
            }
        }
        Ok(())
    }
}
