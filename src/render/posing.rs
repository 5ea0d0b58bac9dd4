//! Where the scene's draws are this frame: rigs posed (the game's poses, or each rig's clip)
//! into model matrices and the joint palette, morph weights animated, draws the game moved or
//! hid. The renderer writes the results into the frame slot's buffers.

use super::scene_gpu::SceneGpu;
use crate::anim::Animator;
use crate::anim::DrawAnim;
use crate::anim::Pose;
use crate::scene::Scene;

pub struct Posing {
    animator: Option<Animator>,
    /// Poses the game set for the rigs; without them each rig plays a clip (settings).
    poses: Option<Vec<Pose>>,
    /// Scene draw -> GPU draw.
    gpu_draw_of: Vec<Option<usize>>,
    /// GPU draws the game hid (a potion picked up): drawn nowhere, shadows included.
    pub hidden: Vec<bool>,
    /// Morph target weights of every morphed draw (defaults, then animation).
    pub morph_weights: Vec<f32>,
    /// Each scene draw's rig and node, for animated morph weights.
    scene_draws_anim: Vec<Option<DrawAnim>>,
}

/// What one frame's posing produced for the slot's buffers.
pub struct Posed {
    /// The joint palette (empty without rigs).
    pub palette: Vec<glam::Mat4>,
}

impl Posing {
    pub fn new(scene: &Scene, gpu: &SceneGpu) -> Posing {
        let mut gpu_draw_of = vec![None; scene.draws.len()];
        for (i, d) in gpu.draws.iter().enumerate() {
            gpu_draw_of[d.scene_draw] = Some(i);
        }
        let mut morph_weights = vec![0.0f32; gpu.morph_weight_count];
        for (_, first, defaults) in &gpu.morph_draws {
            morph_weights[*first..*first + defaults.len()].copy_from_slice(defaults);
        }
        Posing {
            animator: Animator::new(scene),
            poses: None,
            gpu_draw_of,
            hidden: Vec::new(),
            morph_weights,
            scene_draws_anim: scene.draws.iter().map(|d| d.anim).collect(),
        }
    }

    pub fn joint_count(&self) -> usize {
        self.animator.as_ref().map_or(0, Animator::joint_count)
    }

    /// Moves rig `rig` (a figure) to `placement` (its model's space into the scene's).
    pub fn set_rig_placement(&mut self, rig: usize, placement: glam::Mat4) {
        if let Some(a) = &mut self.animator {
            a.set_placement(rig, placement);
        }
    }

    /// Sets the model matrix of a scene draw that no rig moves, or hides it (`None`).
    pub fn set_draw_transform(&mut self, scene: &mut SceneGpu, scene_draw: usize, transform: Option<glam::Mat4>) {
        let Some(g) = self.gpu_draw_of.get(scene_draw).copied().flatten() else { return };
        if self.hidden.len() < scene.draws.len() {
            self.hidden.resize(scene.draws.len(), false);
        }
        match transform {
            Some(m) if m.is_finite() => {
                scene.draws[g].push.model = m.to_cols_array();
                self.hidden[g] = false;
            }
            Some(_) => {}
            None => self.hidden[g] = true,
        }
    }

    /// The rigs' poses (one per rig, in scene order) in place of clip playback.
    pub fn set_poses(&mut self, poses: Vec<Pose>) {
        self.poses = Some(poses);
    }

    /// Poses the rigs at time `t` (the game's poses, or each rig's `clip`), moving the draws
    /// they carry and animating morph weights.
    pub fn pose(&mut self, scene: &mut SceneGpu, clip: Option<&str>, t: f32) -> Posed {
        let Some(animator) = &self.animator else { return Posed { palette: Vec::new() } };
        let poses = match &self.poses {
            Some(p) => p.clone(),
            None => animator.clip_poses(clip, t),
        };
        let posed = animator.evaluate(&poses);
        for (d, m) in posed.models {
            if let Some(g) = self.gpu_draw_of.get(d).copied().flatten() {
                scene.draws[g].push.model = m.to_cols_array();
            }
        }
        // Animated morph weights (a `weights` channel on the draw's node); others keep theirs.
        for (g, first, defaults) in &scene.morph_draws {
            let Some(a) = self.scene_draws_anim.get(scene.draws[*g].scene_draw).copied().flatten() else {
                continue;
            };
            let animated = poses.get(a.rig).and_then(|p| p.get(&a.node)).and_then(|p| p.weights.as_ref());
            let w = animated.map(Vec::as_slice).unwrap_or(defaults);
            for (k, slot_w) in self.morph_weights[*first..*first + defaults.len()].iter_mut().enumerate() {
                *slot_w = w.get(k).copied().filter(|x| x.is_finite()).unwrap_or(0.0);
            }
        }
        Posed { palette: posed.palette }
    }
}
