//! The lock-on: which enemies the hero can lock on (in range, in view, in sight), taking the
//! nearest, switching with a button or a flick of the look stick, and letting go.

use glam::Vec3;

use super::{GameEvent, World};
use crate::game::enemy::Enemy;
use crate::game::input::{self, InputFrame};

/// Lock-on: the farthest enemy it takes (in view, in sight), and the distance it lets go.
pub const LOCK_RANGE: f32 = 15.0;
pub const LOCK_BREAK: f32 = 20.0;
/// How hard the look stick must be pushed, locked on, to switch to the next enemy that way.
const SWITCH_FLICK: f32 = 0.7;

impl World {
    /// The enemy the hero is locked on, while it is a target.
    pub fn locked(&self) -> Option<&Enemy> {
        let id = self.lock?;
        self.enemies.iter().find(|e| e.id == id && e.alive() && e.active)
    }

    /// Enemies the hero can lock on: awake, alive, within LOCK_RANGE, in front of the camera
    /// (or close), and in sight. With each, its distance and its bearing from the camera's
    /// forward (radians, positive to the right).
    fn lock_candidates(&self) -> Vec<(u32, f32, f32)> {
        let (forward, right) = crate::game::hero::camera_basis(self.camera.yaw);
        let eye = self.hero.feet + Vec3::Y * 1.5;
        self.enemies
            .iter()
            .filter(|e| e.alive() && e.active && !e.despawned)
            .filter_map(|e| {
                let d = e.feet - self.hero.feet;
                let flat = Vec3::new(d.x, 0.0, d.z);
                let dist = flat.length();
                let dir = flat.normalize_or_zero();
                let in_view = dir.dot(forward) > 0.1 || dist < 4.0;
                let chest = e.feet + Vec3::Y * e.body.centre_offset();
                let seen =
                    self.nav.as_ref().is_none_or(|n| n.shape.clear_line(eye, chest, &self.surroundings.gates_closed));
                (dist <= LOCK_RANGE && in_view && seen).then(|| (e.id, dist, dir.dot(right).atan2(dir.dot(forward))))
            })
            .collect()
    }

    /// LOCK takes the nearest enemy in view (or lets go); SWITCH, or a flick of the look
    /// stick, moves to the next one to the right (a flick left: to the left). A target that
    /// dies, goes or gets too far is let go.
    pub(super) fn follow_lock(&mut self, input: &InputFrame, pressed: u16) {
        if self.lock.is_some() {
            let keep = self.locked().is_some_and(|e| e.distance_to(self.hero.feet) <= LOCK_BREAK);
            if !keep || pressed & input::LOCK != 0 {
                self.lock = None;
                self.events.push(GameEvent::Locked(None));
                return;
            }
            let before = self.last_look_x;
            let flick = if input.look.x > SWITCH_FLICK && before <= SWITCH_FLICK {
                1.0
            } else if input.look.x < -SWITCH_FLICK && before >= -SWITCH_FLICK {
                -1.0
            } else if pressed & input::SWITCH != 0 {
                1.0
            } else {
                0.0
            };
            self.last_look_x = input.look.x;
            if flick != 0.0 {
                let candidates = self.lock_candidates();
                let now = candidates.iter().find(|c| Some(c.0) == self.lock).map_or(0.0, |c| c.2);
                // The nearest bearing past the current one that way, else wrap round.
                let ahead = |c: &&(u32, f32, f32)| (c.2 - now) * flick;
                let lock = self.lock;
                // The other candidates `past` allows, the one least far ahead that way.
                let nearest_ahead = |past: fn(f32) -> bool| {
                    candidates
                        .iter()
                        .filter(|c| Some(c.0) != lock && past(ahead(c)))
                        .min_by(|a, b| ahead(a).total_cmp(&ahead(b)))
                };
                let next = nearest_ahead(|a| a > 0.0).or_else(|| nearest_ahead(|_| true));
                if let Some(n) = next {
                    self.lock = Some(n.0);
                    self.events.push(GameEvent::Locked(self.lock));
                }
            }
        } else if pressed & input::LOCK != 0 {
            // The nearest, weighted towards the middle of the view.
            let best = self
                .lock_candidates()
                .into_iter()
                .min_by(|a, b| (a.1 * (1.0 + a.2.abs())).total_cmp(&(b.1 * (1.0 + b.2.abs()))));
            self.lock = best.map(|c| c.0);
            self.last_look_x = input.look.x;
            self.events.push(GameEvent::Locked(self.lock));
        }
    }
}
