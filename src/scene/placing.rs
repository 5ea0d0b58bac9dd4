//! Placing a loaded model in a scene: its draws, rigs and lights added under a placement,
//! its meshes and images shared by every placement of the same file, and the placement
//! recorded (`PlacedModel`) so that the game can find what is whose.

use glam::Mat4;

use super::{PlacedModel, Scene};

impl Scene {
    /// Adds every draw, rig and light of `model` (a loaded glTF), placed by `placement`, and
    /// records the placement in `models`. `file` names it there; a file placed before (by
    /// name) shares the earlier placement's meshes and images.
    pub fn place(&mut self, file: &str, model: &Scene, placement: Mat4) -> &PlacedModel {
        let earlier = self.models.iter().find(|m| m.file == file).map(|m| (m.mesh_base, m.image_base));
        self.place_sharing(file, model, placement, earlier)
    }

    /// `place`, with the caller saying where an earlier placement of the same file put its
    /// meshes and images (`shared`: mesh base, image base); None adds them.
    pub fn place_sharing(
        &mut self,
        file: &str,
        model: &Scene,
        placement: Mat4,
        shared: Option<(usize, usize)>,
    ) -> &PlacedModel {
        let (draws, rigs) = (self.draws.len(), self.rigs.len());
        let (mesh_base, image_base) = append(self, model, placement, shared);
        self.models.push(PlacedModel {
            file: file.to_string(),
            placement,
            draws: draws..self.draws.len(),
            rigs: rigs..self.rigs.len(),
            mesh_base,
            image_base,
        });
        self.models.last().expect("just pushed")
    }
}

/// Adds `model`'s draws to `scene`, placed by `placement`. Its meshes and images are added
/// on the file's first placement only (`offsets` is None then); later placements reuse them.
/// Returns where they start in `scene`.
fn append(scene: &mut Scene, model: &Scene, placement: Mat4, offsets: Option<(usize, usize)>) -> (usize, usize) {
    let (mesh_base, image_base) = offsets.unwrap_or_else(|| {
        let o = (scene.meshes.len(), scene.images.len());
        scene.meshes.extend(model.meshes.iter().cloned());
        scene.images.extend(model.images.iter().cloned());
        o
    });
    let first_draw = scene.draws.len();
    // Every placement of an animated file is a rig of its own (it moves independently).
    let rig_base = scene.rigs.len();
    for r in &model.rigs {
        let mut r = r.clone();
        r.placement = placement * r.placement;
        scene.rigs.push(r);
    }
    scene.collision_draws.extend(model.collision_draws.iter().map(|i| i + first_draw));
    for l in &model.lights {
        let mut l = *l;
        l.position = placement.transform_point3(l.position);
        // Ranges scale with the model (by its largest axis, a bound for non-uniform scale).
        let s = placement.to_scale_rotation_translation().0.abs().max_element();
        l.radius *= s;
        l.intensity *= s * s;
        if let Some((dir, inner, outer)) = l.spot {
            l.spot = Some((placement.transform_vector3(dir).normalize_or(dir), inner, outer));
        }
        scene.lights.push(l);
    }
    for d in &model.draws {
        let mut d = d.clone();
        d.mesh += mesh_base;
        if let Some(a) = &mut d.anim {
            a.rig += rig_base;
        }
        d.transform = placement * d.transform;
        for t in d.material.textures_mut().into_iter().flatten() {
            t.image += image_base;
        }
        scene.draws.push(d);
    }
    (mesh_base, image_base)
}
