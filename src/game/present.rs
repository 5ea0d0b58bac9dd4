//! From the world to what is drawn: each figure's placement and blended pose, gates where
//! they have risen to, picked-up potions hidden, sparks, as a plain `FrameInput` the app hands
//! the renderer (the game does not know the renderer).

use glam::{Mat4, Quat, Vec3};

use super::level::Level;
use super::world::{GameEvent, World};
use crate::anim::{NodePose, Pose};
use crate::frame_input::{Camera, FrameInput};

/// The game camera's vertical field of view.
const FOV_DEGREES: f32 = 60.0;

/// Seconds a figure takes to cross-fade from one clip to the next.
const BLEND: f32 = 0.15;

#[derive(Clone, Debug, Default)]
struct FigureAnim {
    clip: String,
    time: f32,
    looping: bool,
    /// The clip faded out, its time, and how far the fade has got (1: done).
    previous: Option<(String, f32, bool)>,
    fade: f32,
}

impl FigureAnim {
    /// Follows `clip`: a new clip starts a cross-fade; looping clips run on the presenter's
    /// clock, one-shot clips at the simulation's time.
    fn follow(&mut self, clip: &str, t: f32, looping: bool, dt: f32) {
        if clip != self.clip {
            self.previous = Some((std::mem::take(&mut self.clip), self.time, self.looping));
            self.clip = clip.to_string();
            self.fade = 0.0;
            self.time = 0.0;
        }
        self.looping = looping;
        self.time = if looping { self.time + dt } else { t };
        self.fade = (self.fade + dt / BLEND).min(1.0);
        if self.fade >= 1.0 {
            self.previous = None;
        }
    }
}

/// Blends two poses node by node: translations and scales linearly, rotations by slerp.
pub fn blend(a: &Pose, b: &Pose, w: f32) -> Pose {
    let mut out = Pose::new();
    for (node, pb) in b {
        let p = match a.get(node) {
            None => pb.clone(),
            Some(pa) => NodePose {
                translation: mix(pa.translation, pb.translation, |x, y| x.lerp(y, w)),
                rotation: mix(pa.rotation, pb.rotation, |x, y| x.slerp(y, w)),
                scale: mix(pa.scale, pb.scale, |x, y| x.lerp(y, w)),
                weights: pb.weights.clone(),
            },
        };
        out.insert(*node, p);
    }
    for (node, pa) in a {
        out.entry(*node).or_insert_with(|| pa.clone());
    }
    out
}

fn mix<T: Copy>(a: Option<T>, b: Option<T>, f: impl Fn(T, T) -> T) -> Option<T> {
    match (a, b) {
        (Some(x), Some(y)) => Some(f(x, y)),
        (x, y) => y.or(x),
    }
}

/// A figure shown this frame: its model, whose it is (an enemy's id, 0 the hero), feet,
/// facing, lift, clip (name, time, looping) and kind.
type Shown = (usize, u32, Vec3, f32, f32, (&'static str, f32, bool), &'static str);

pub struct Presenter {
    /// Per scene model: its figure's animation, who it shows (an enemy's id, 0 the hero),
    /// and whether it is hidden (a spare figure, or a despawned enemy's).
    anims: Vec<FigureAnim>,
    owner: Vec<Option<u32>>,
    hidden: Vec<bool>,
    fov: f32,
}

impl Presenter {
    pub fn new(level: &Level) -> Presenter {
        let n = level.scene.models.len();
        Presenter {
            anims: vec![FigureAnim::default(); n],
            owner: vec![None; n],
            hidden: vec![false; n],
            fov: FOV_DEGREES,
        }
    }

    /// The model showing enemy `i` of the world's list: its level figure, or the spare
    /// figure of its spawn slot.
    fn figure_of(level: &Level, i: usize, e: &super::enemy::Enemy) -> Option<usize> {
        match e.spawn_slot {
            Some(slot) => level.spares.get(e.kind.name()).and_then(|v| v.get(slot as usize)).copied(),
            None => level.figures.get(i + 1).copied(),
        }
    }

    /// The camera for this frame.
    pub fn camera(&self, world: &World) -> Camera {
        Camera::looking_at(world.camera.eye, world.camera.target, self.fov)
    }

    /// The camera a presenter shows `world` through (its field of view is the game's).
    pub fn camera_of(world: &World) -> Camera {
        Camera::looking_at(world.camera.eye, world.camera.target, FOV_DEGREES)
    }

    /// Poses, places and shows everything for one frame `dt` seconds after the last; the
    /// overlay's quads are the caller's to add.
    pub fn apply(&mut self, level: &Level, world: &World, dt: f32) -> FrameInput {
        let scene = &level.scene;
        let mut out = FrameInput::default();
        let mut poses: Vec<Pose> = vec![Pose::new(); scene.rigs.len()];
        // Who each figure shows this frame: the hero, every enemy still in the game.
        let mut shown: Vec<Shown> = Vec::new();
        if let Some(&m) = level.figures.first() {
            let (c, t, l) = world.hero.clip();
            shown.push((m, 0, world.hero.feet, world.hero.yaw, 0.0, (c, t, l), "hero"));
        }
        for (i, e) in world.enemies.iter().enumerate() {
            if e.despawned {
                continue;
            }
            if let Some(m) = Self::figure_of(level, i, e) {
                shown.push((m, e.id, e.feet, e.yaw, e.lift, e.clip, e.kind.name()));
            }
        }
        let mut visible = vec![false; scene.models.len()];
        for &(m, ..) in &shown {
            if let Some(v) = visible.get_mut(m) {
                *v = true;
            }
        }
        // Figures of no one (spares, the despawned) are hidden; a figure taken again shows.
        let figures = level.figures.iter().chain(level.spares.values().flatten());
        for &m in figures {
            let hide = !visible.get(m).copied().unwrap_or(false);
            if hide || self.hidden.get(m).copied().unwrap_or(false) {
                for d in scene.models[m].draws.clone() {
                    out.draw_transforms.push((d, (!hide).then(|| scene.draws[d].transform)));
                }
            }
            if let Some(h) = self.hidden.get_mut(m) {
                *h = hide;
            }
        }
        for (model, id, feet, yaw, lift, clip, kind) in shown {
            let m = &scene.models[model];
            let placement = Mat4::from_rotation_translation(Quat::from_rotation_y(yaw), feet + Vec3::Y * lift);
            if self.owner[model] != Some(id) {
                // A spare figure taken by a new enemy starts its animation afresh.
                self.owner[model] = Some(id);
                self.anims[model] = FigureAnim::default();
            }
            let anim = &mut self.anims[model];
            anim.follow(clip.0, clip.1, clip.2, dt);
            let durations = world.durations.get(kind);
            let sample = |rig: &crate::anim::Rig, name: &str, t: f32, looping: bool| {
                let len = durations.and_then(|d| d.get(name)).copied().unwrap_or(1.0);
                // One-shot clips hold their last pose instead of looping back.
                let t = if looping { t } else { t.min(len * 0.999) };
                rig.pose_at(Some(name), t)
            };
            for r in m.rigs.clone() {
                out.rig_placements.push((r, placement));
                let rig = &scene.rigs[r];
                let now = sample(rig, &anim.clip, anim.time, anim.looping);
                poses[r] = match &anim.previous {
                    Some((c, t, l)) => blend(&sample(rig, c, *t, *l), &now, anim.fade),
                    None => now,
                };
            }
        }
        out.poses = Some(poses);
        for (g, gate) in world.gates.iter().enumerate() {
            let offset = world.gate_offset(g);
            for d in gate.draws.clone() {
                out.draw_transforms.push((d, Some(offset * scene.draws[d].transform)));
            }
        }
        for p in world.potions.iter().filter(|p| p.taken) {
            for d in p.draws.clone().into_iter().flatten() {
                out.draw_transforms.push((d, None));
            }
        }
        for e in &world.events {
            if let GameEvent::Sparks(at) = e {
                out.sparks.push((*at, 24));
            }
        }
        out
    }
}

/// The numbers a HUD shows, as one line (the window's title carries it until the overlay
/// pass exists).
pub fn status_line(world: &World) -> String {
    let mut s = format!(
        "HP {:.0}/{:.0}  stamina {:.0}  potions {}",
        world.hero.hp,
        super::hero::MAX_HP,
        world.hero.stamina,
        world.hero.potions
    );
    if world.phase == super::world::Phase::BossFight {
        if let Some(b) = world.boss() {
            s.push_str(&format!("  |  {}: {:.0}", b.kind.title(), b.hp));
        }
    }
    match world.phase {
        super::world::Phase::Victory => s.push_str("  |  VICTORY"),
        super::world::Phase::Death => s.push_str("  |  YOU DIED"),
        _ => {}
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blending_halfway_is_between_and_keeps_unshared_nodes() {
        let mut a = Pose::new();
        let mut b = Pose::new();
        a.insert(0, NodePose { translation: Some(Vec3::ZERO), rotation: Some(Quat::IDENTITY), ..Default::default() });
        b.insert(
            0,
            NodePose { translation: Some(Vec3::X), rotation: Some(Quat::from_rotation_y(1.0)), ..Default::default() },
        );
        a.insert(1, NodePose { scale: Some(Vec3::splat(2.0)), ..Default::default() });
        let m = blend(&a, &b, 0.5);
        assert_eq!(m[&0].translation, Some(Vec3::new(0.5, 0.0, 0.0)));
        assert!((m[&0].rotation.unwrap().angle_between(Quat::from_rotation_y(0.5))).abs() < 1e-5);
        assert_eq!(m[&1].scale, Some(Vec3::splat(2.0)));
    }
}
