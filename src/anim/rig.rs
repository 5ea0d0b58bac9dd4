//! Animated models in a scene: a rig is one placed glTF file's node hierarchy with its skins
//! and clips. Posing a rig gives every node's world transform; a skinned draw gets its joint
//! matrices from them, an animated unskinned draw its model matrix.

use std::sync::Arc;

use glam::{Mat4, Quat, Vec3};

use super::clip::Clip;
use super::pose::Pose;

/// One node of a rig in its rest state (glTF's local TRS).
#[derive(Clone, Debug, PartialEq)]
pub struct RigNode {
    pub parent: Option<usize>,
    pub translation: Vec3,
    pub rotation: Quat,
    pub scale: Vec3,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// Rig node of each joint.
    pub joints: Vec<usize>,
    /// Per joint: from the mesh's bind space to the joint's space.
    pub inverse_bind: Vec<Mat4>,
}

#[derive(Clone, Debug)]
pub struct Rig {
    pub name: String,
    /// glTF node order; parents may come after children.
    pub nodes: Vec<RigNode>,
    pub skins: Vec<Skin>,
    pub clips: Arc<Vec<Clip>>,
    /// From the file's space into the scene's (a scene file's model placement).
    pub placement: Mat4,
}

/// How a draw moves: which rig, which node it hangs from, and its skin if it has one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawAnim {
    pub rig: usize,
    pub node: usize,
    pub skin: Option<usize>,
}

/// The longest chain of parents followed; deeper means a cycle (the loader refuses those).
const MAX_DEPTH: usize = 256;

impl Rig {
    /// Every node's transform into scene space for `pose` (nodes the pose leaves alone keep
    /// their rest values).
    pub fn world(&self, pose: &Pose) -> Vec<Mat4> {
        let local: Vec<Mat4> = self
            .nodes
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let p = pose.get(&i);
                let t = p.and_then(|p| p.translation).unwrap_or(n.translation);
                let r = p.and_then(|p| p.rotation).unwrap_or(n.rotation);
                let s = p.and_then(|p| p.scale).unwrap_or(n.scale);
                Mat4::from_scale_rotation_translation(s, r, t)
            })
            .collect();
        let mut world: Vec<Option<Mat4>> = vec![None; self.nodes.len()];
        for i in 0..self.nodes.len() {
            // Walk up to the nearest computed ancestor, then back down.
            let mut chain = vec![i];
            while let Some(p) = self.nodes[*chain.last().unwrap_or(&i)].parent {
                if world[p].is_some() || chain.len() > MAX_DEPTH {
                    break;
                }
                chain.push(p);
            }
            let top = *chain.last().unwrap_or(&i);
            let mut m = match self.nodes[top].parent.and_then(|p| world[p]) {
                Some(pw) => pw,
                None => self.placement,
            };
            for n in chain.iter().rev() {
                if let Some(w) = world[*n] {
                    m = w;
                    continue;
                }
                m *= local[*n];
                world[*n] = Some(m);
            }
        }
        world.into_iter().map(|m| m.unwrap_or(self.placement)).collect()
    }

    /// A skin's joint matrices (scene space) from world transforms.
    pub fn joint_matrices(&self, skin: usize, world: &[Mat4]) -> Vec<Mat4> {
        let s = &self.skins[skin];
        s.joints.iter().zip(&s.inverse_bind).map(|(j, ibm)| world[*j] * *ibm).collect()
    }

    /// The clip named `name`, or the first clip when `name` is None.
    pub fn clip(&self, name: Option<&str>) -> Option<&Clip> {
        match name {
            Some(n) => self.clips.iter().find(|c| c.name == n),
            None => self.clips.first(),
        }
    }

    /// The pose of `clip` at `t` seconds, looping.
    pub fn pose_at(&self, clip: Option<&str>, t: f32) -> Pose {
        match self.clip(clip) {
            Some(c) if c.duration > 0.0 => c.sample(t.rem_euclid(c.duration)),
            Some(c) => c.sample(0.0),
            None => Pose::new(),
        }
    }
}

/// Per-vertex skinning data, beside `Vertex` for skinned meshes only.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinVertex {
    /// Indices into the draw's skin joints.
    pub joints: [u16; 4],
    /// Sum to 1.
    pub weights: [f32; 4],
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::pose::NodePose;

    fn rig() -> Rig {
        Rig {
            name: "test".into(),
            // Node 0 is the child of node 1, listed first.
            nodes: vec![
                RigNode { parent: Some(1), translation: Vec3::Y, rotation: Quat::IDENTITY, scale: Vec3::ONE },
                RigNode { parent: None, translation: Vec3::X, rotation: Quat::IDENTITY, scale: Vec3::ONE },
            ],
            skins: vec![Skin {
                joints: vec![1, 0],
                inverse_bind: vec![Mat4::from_translation(-Vec3::X), Mat4::from_translation(-Vec3::new(1.0, 1.0, 0.0))],
            }],
            clips: Arc::new(Vec::new()),
            placement: Mat4::from_translation(Vec3::Z * 10.0),
        }
    }

    #[test]
    fn world_transforms_follow_parents_in_any_order() {
        let r = rig();
        let w = r.world(&Pose::new());
        assert!(w[0].transform_point3(Vec3::ZERO).abs_diff_eq(Vec3::new(1.0, 1.0, 10.0), 1e-6));
        // In the rest pose, joint matrices are the placement alone.
        for m in r.joint_matrices(0, &w) {
            assert!(m.abs_diff_eq(r.placement, 1e-6));
        }
        // Turning the root a quarter about Z carries the child round.
        let mut pose = Pose::new();
        pose.insert(
            1,
            NodePose { rotation: Some(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2)), ..Default::default() },
        );
        let w = r.world(&pose);
        assert!(w[0].transform_point3(Vec3::ZERO).abs_diff_eq(Vec3::new(0.0, 0.0, 10.0), 1e-6));
    }
}
