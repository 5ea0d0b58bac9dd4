//! The third-person camera: orbits the hero, never enters a wall (a ball cast from the
//! hero's head pulls it in), eases back out, and shakes from seeded noise, decaying, when
//! the boss lands or roars (so replays shake identically).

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
}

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
        self.time += dt;
        self.yaw = (self.yaw - look.x * LOOK_RATE) % std::f32::consts::TAU;
        self.pitch = (self.pitch + look.y * LOOK_RATE).clamp(PITCH_RANGE.0, PITCH_RANGE.1);
        self.trauma = (self.trauma - 1.4 * dt).max(0.0);
        self.place(hero_feet, physics.map(|p| (p, dt)));
    }

    fn place(&mut self, hero_feet: Vec3, physics: Option<(&Physics, f32)>) {
        let target = hero_feet + Vec3::Y * HEAD;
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
