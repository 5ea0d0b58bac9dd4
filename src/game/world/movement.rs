//! Moving the characters after their turns: the hero by its intent and gravity through the
//! character controller, the enemies over the navigation grid (a leap's flight drawn on
//! top), and the net under the level (`FALL_LIMIT`).

use glam::Vec3;

use super::World;
use crate::game::enemy::EnemyEvent;

/// Metres per second squared, on the hero and the enemies in the air.
const GRAVITY: f32 = 20.0;
/// Below this the hero is put back where it last stood (the level is closed; this is a net).
const FALL_LIMIT: f32 = -8.0;

impl World {
    /// Moves the hero (at `hero_velocity`) and every active enemy (at the velocity its turn
    /// asked for) by one tick of `dt` seconds.
    pub(super) fn move_characters(&mut self, hero_velocity: Vec3, dt: f32) {
        // The hero: horizontal intent plus gravity.
        let h = &mut self.hero;
        // On the ground the controller's snap keeps it there (down stairs too); gravity acts
        // only in the air, so a standing character does not cast into the floor every tick.
        let grounded = h.last_ground == h.feet;
        h.vertical = if grounded { 0.0 } else { (h.vertical - GRAVITY * dt).max(-30.0) };
        let walk = if h.push == Vec3::ZERO { hero_velocity } else { hero_velocity + h.take_push(dt) };
        let desired = walk * dt + Vec3::Y * h.vertical * dt;
        let moved = self.physics.move_character(&self.hero_body, h.feet, desired, dt);
        h.feet = moved.feet;
        if moved.grounded {
            h.vertical = 0.0;
            h.last_ground = h.feet;
        }
        if h.feet.y < FALL_LIMIT || !h.feet.is_finite() {
            h.feet = h.last_ground;
            h.vertical = 0.0;
        }
        self.physics.place_character(&self.hero_body, self.hero.feet);

        // The enemies walk on the navigation grid for their size, kept apart from each other
        // and the hero (`crowd/`); the character controller only where there is no grid or
        // an enemy is off it (docs/perf.md, "The crowd's movement"). The gates as they stand
        // now: `look_around` brought them up to date this tick, and they move only later.
        for e in &mut self.enemies {
            if !e.active || !e.alive() {
                continue;
            }
            if e.despawned {
                continue;
            }
            let mut desired = e.velocity * dt;
            e.lift = 0.0;
            if let (Some((from, to, flight, height)), Some(a)) = (e.leap, &e.attack) {
                // The leap: straight over the ground (walls still stop it), with a parabolic
                // lift drawn on top.
                let start = a.def.window.0 - flight;
                let s = ((a.t - start) / flight).clamp(0.0, 1.0);
                let goal = from + (to - from) * s;
                desired = Vec3::new(goal.x - e.feet.x, 0.0, goal.z - e.feet.z);
                e.lift = 4.0 * height * s * (1.0 - s);
                if s >= 1.0 {
                    e.leap = None;
                    e.events.push(EnemyEvent::Shake(0.85));
                    e.events.push(EnemyEvent::Sound("land"));
                }
            } else if e.attack.is_none() {
                e.leap = None;
            }
            if e.grounded && desired.length_squared() < 1e-12 {
                // Standing still on the ground: nothing to resolve (idle soldiers cost nothing).
                continue;
            }
            e.vertical = if e.grounded { 0.0 } else { (e.vertical - GRAVITY * dt).max(-30.0) };
            desired.y += e.vertical * dt;
            let nav = self.nav.as_deref();
            let gates_closed = &self.surroundings.gates_closed;
            let on_grid = nav.and_then(|n| self.physics.move_on_grid(&e.body, e.feet, desired, n, gates_closed));
            let moved = on_grid.unwrap_or_else(|| self.physics.move_character(&e.body, e.feet, desired, dt));
            e.grounded = moved.grounded;
            if moved.feet.is_finite() && moved.feet.y > FALL_LIMIT {
                e.feet = moved.feet;
            }
            if moved.grounded {
                e.vertical = 0.0;
            }
            self.physics.place_character(&e.body, e.feet);
        }
    }
}
