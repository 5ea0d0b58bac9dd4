//! Posing a scene's rigs each frame: every rig's pose into world transforms, the joint palette
//! of every skin (laid out as the skinned G-buffer vertex shader reads it, set 0 binding 1),
//! and the model matrices of animated unskinned draws. Scenes without rigs have no animator
//! and pay nothing.

use glam::Mat4;

use super::pose::Pose;
use super::rig::{DrawAnim, Rig};

/// What animating a scene takes from it: its rigs, and which draws move with them. The scene
/// (`scene::Scene`) implements it, so that animation depends on nothing above it.
pub trait Animated {
    fn rigs(&self) -> &[Rig];
    /// (draw, how it moves) for every draw that moves with a rig, in draw order.
    fn animated_draws(&self) -> Vec<(usize, DrawAnim)>;
}

/// Where each skin's joints start in the palette: `[rig][skin]`.
pub fn joint_bases(scene: &impl Animated) -> Vec<Vec<u32>> {
    let mut next = 0u32;
    scene
        .rigs()
        .iter()
        .map(|r| {
            r.skins
                .iter()
                .map(|s| {
                    let base = next;
                    next += s.joints.len() as u32;
                    base
                })
                .collect()
        })
        .collect()
}

/// Joints over every skin of every rig.
pub fn joint_count(scene: &impl Animated) -> usize {
    scene.rigs().iter().flat_map(|r| &r.skins).map(|s| s.joints.len()).sum()
}

pub struct Animator {
    rigs: Vec<Rig>,
    /// (scene draw, how it moves) for every animated draw.
    draws: Vec<(usize, DrawAnim)>,
    bases: Vec<Vec<u32>>,
    joints: usize,
}

/// One frame's result: model matrices for animated unskinned draws, by scene draw, and the
/// joint palette.
pub struct Posed {
    pub models: Vec<(usize, Mat4)>,
    pub palette: Vec<Mat4>,
}

impl Animator {
    /// None for a scene with nothing animated.
    pub fn new(scene: &impl Animated) -> Option<Animator> {
        if scene.rigs().is_empty() {
            return None;
        }
        let draws = scene.animated_draws();
        Some(Animator { rigs: scene.rigs().to_vec(), draws, bases: joint_bases(scene), joints: joint_count(scene) })
    }

    pub fn joint_count(&self) -> usize {
        self.joints
    }

    pub fn rig_count(&self) -> usize {
        self.rigs.len()
    }

    /// Places rig `rig` anew (a figure the game moves); a placement that is not finite is
    /// ignored, so the figure stays where it was.
    pub fn set_placement(&mut self, rig: usize, placement: Mat4) {
        if let Some(r) = self.rigs.get_mut(rig) {
            if placement.is_finite() {
                r.placement = placement;
            }
        }
    }

    /// Each rig playing `clip` (or its first clip) at `t` seconds, looping.
    pub fn clip_poses(&self, clip: Option<&str>, t: f32) -> Vec<Pose> {
        self.rigs.iter().map(|r| r.pose_at(clip, t)).collect()
    }

    /// Evaluates `poses` (one per rig; missing ones are the rest pose).
    pub fn evaluate(&self, poses: &[Pose]) -> Posed {
        let rest = Pose::new();
        let worlds: Vec<Vec<Mat4>> =
            self.rigs.iter().enumerate().map(|(i, r)| r.world(poses.get(i).unwrap_or(&rest))).collect();
        let mut palette = vec![Mat4::IDENTITY; self.joints];
        for (r, rig) in self.rigs.iter().enumerate() {
            for s in 0..rig.skins.len() {
                let base = self.bases[r][s] as usize;
                for (k, m) in rig.joint_matrices(s, &worlds[r]).into_iter().enumerate() {
                    // A joint matrix that is not finite would smear NaN across the frame.
                    palette[base + k] = if m.is_finite() { m } else { Mat4::IDENTITY };
                }
            }
        }
        let models = self
            .draws
            .iter()
            .filter(|(_, a)| a.skin.is_none())
            .filter_map(|(d, a)| Some((*d, *worlds.get(a.rig)?.get(a.node)?)))
            .filter(|(_, m)| m.is_finite())
            .collect();
        Posed { models, palette }
    }
}
