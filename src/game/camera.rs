//! The third-person camera: orbits the hero, never enters a wall (a ball cast from the
//! hero's head pulls it in), eases back out, and shakes from seeded noise, decaying, when
//! the boss lands or roars (so replays shake identically). Locked on an enemy it swings
//! round behind the hero to frame both, and looks at a point between them.

use glam::Vec3;

use super::physics::Physics;
use super::rng::noise;

pub const DISTANCE: f32 = 4.6;
pub const PITCH_RANGE: (f32, f32) = (-0.35, 1.1);
/// Radians per tick of full stick.
pub const LOOK_RATE: f32 = 0.045;
const HEAD: f32 = 1.55;
const BALL: f32 = 0.25;

#[derive(Clone, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The camera sits at the hero plus (sin yaw, _, cos yaw) * distance.
    pub yaw: f32,
    pub pitch: f32,
    /// Current distance after pull-in and easing.
    pub distance: f32,
    /// Shake energy in [0, 1]; the offset grows with its square.
    pub trauma: f32,
    pub eye: Vec3,
    pub target: Vec3,
    time: f32,
    seed: u64,
    /// Locked on: how far the look point has moved from the hero's head towards the enemy
    /// (0 to 1, eased), and where that enemy's chest was.
    framing: f32,
    focus: Vec3,
}

/// Locked on, the camera turns at most this fast (rad/s) to put the enemy ahead, and looks
/// this far of the way from the hero's head to the enemy's chest.
const FRAME_TURN: f32 = 5.0;
const FRAME_SHARE: f32 = 0.35;

impl OrbitCamera {
    pub fn new(hero_feet: Vec3, yaw: f32, seed: u64) -> OrbitCamera {
        let mut c = OrbitCamera {
            yaw,
            pitch: 0.3,
            distance: DISTANCE,
            trauma: 0.0,
            eye: Vec3::ZERO,
            target: hero_feet,
            time: 0.0,
            seed,
            framing: 0.0,
            focus: hero_feet,
        };
        c.place(hero_feet, None);
        c
    }

    pub fn shake(&mut self, amount: f32) {
        if amount.is_finite() {
            self.trauma = (self.trauma + amount).clamp(0.0, 1.0);
        }
    }

    /// One tick: turn by `look` (stick units), follow the hero, avoid walls, shake.
    pub fn update(&mut self, dt: f32, look: glam::Vec2, hero_feet: Vec3, physics: Option<&Physics>) {
        self.update_framing(dt, look, hero_feet, None, physics);
    }

    /// `update`, locked on the enemy whose chest is at `focus` (if any): the camera turns
    /// itself to keep the enemy ahead of the hero (the stick's turning is the lock's, to
    /// switch targets), and its look point leans towards the enemy.
    pub fn update_framing(
        &mut self,
        dt: f32,
        look: glam::Vec2,
        hero_feet: Vec3,
        focus: Option<Vec3>,
        physics: Option<&Physics>,
    ) {
        self.time += dt;
        let ahead = focus.map(|f| Vec3::new(f.x - hero_feet.x, 0.0, f.z - hero_feet.z)).filter(|d| d.length() > 0.3);
        match (focus, ahead) {
            (Some(f), Some(d)) if f.is_finite() => {
                // Behind the hero, looking along the line to the enemy: forward is
                // -(sin yaw, cos yaw), so the yaw is that of -d.
                let want = (-d.x).atan2(-d.z);
                self.yaw = super::hero::turn_towards(self.yaw, want, FRAME_TURN * dt);
                self.pitch += (0.32 - self.pitch) * (3.0 * dt).min(1.0);
                self.framing = (self.framing + 3.0 * dt).min(1.0);
                self.focus = f;
            }
            _ => {
                self.yaw = (self.yaw - look.x * LOOK_RATE) % std::f32::consts::TAU;
                self.pitch = (self.pitch + look.y * LOOK_RATE).clamp(PITCH_RANGE.0, PITCH_RANGE.1);
                self.framing = (self.framing - 3.0 * dt).max(0.0);
            }
        }
        self.trauma = (self.trauma - 1.4 * dt).max(0.0);
        self.place(hero_feet, physics.map(|p| (p, dt)));
    }

    fn place(&mut self, hero_feet: Vec3, physics: Option<(&Physics, f32)>) {
        let head = hero_feet + Vec3::Y * HEAD;
        // Locked on, the look point leans towards the enemy (at most a few metres, so a far
        // enemy does not pull the camera away from the hero).
        let lean = ((self.focus - head) * FRAME_SHARE).clamp_length_max(3.0);
        let target = if self.framing > 0.0 && lean.is_finite() { head + lean * self.framing } else { head };
        let dir = Vec3::new(self.yaw.sin() * self.pitch.cos(), self.pitch.sin(), self.yaw.cos() * self.pitch.cos());
        let allowed = match physics {
            Some((p, _)) => DISTANCE * p.clear_fraction(target, target + dir * DISTANCE, BALL),
            None => DISTANCE,
        };
        // In at once (never through a wall), out gently.
        self.distance = match physics {
            Some((_, dt)) if allowed > self.distance => (self.distance + 3.0 * dt).min(allowed),
            _ => allowed,
        }
        .max(0.4);
        let k = self.trauma * self.trauma;
        let shake = Vec3::new(
            noise(self.seed, 0, self.time * 18.0),
            noise(self.seed, 1, self.time * 18.0),
            noise(self.seed, 2, self.time * 18.0),
        ) * 0.35
            * k;
        self.target = target + shake * 0.5;
        self.eye = target + dir * self.distance + shake;
        if !self.eye.is_finite() {
            self.eye = target + Vec3::new(0.0, 1.0, DISTANCE);
            self.target = target;
        }
    }
}
