//! Particle effects (`particles` effect) the forward pass draws over the lit image: flames and
//! embers over each of the scene's fire lights (torches, braziers), dust drifting around the
//! camera, and bursts of sparks the game spawns (`spawn_sparks`). The project's own, in place
//! of the original engine's Effekseer.
//!
//! Simulated on the CPU, deterministically (a seeded generator; 1/60 s per frame headless), and
//! only what is visible or alive: an emitter outside the view, or farther than
//! `EMITTER_DISTANCE`, spawns nothing, and what it spawned before finishes its life. The stats
//! count emitters, visible emitters and live particles, so this can be checked.

use glam::{Mat4, Vec3, Vec4};
use serde::Serialize;

use crate::scene::Scene;

/// Most live particles; spawning stops at the cap (counted in the stats).
pub const MAX_PARTICLES: usize = 16384;
/// Emitters farther than this from the camera spawn nothing (m).
pub const EMITTER_DISTANCE: f32 = 60.0;
/// Bounding radius of a flame emitter's particles, for the visibility test (m).
const EMITTER_RADIUS: f32 = 1.0;

/// One particle as the shaders read it (set 0 binding 7): centre and half-size, then linear
/// premultiplied colour with coverage in alpha (0: purely additive, like fire).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuParticle {
    pub position_size: [f32; 4],
    pub color: [f32; 4],
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Flame,
    Ember,
    Spark,
    Dust,
}

#[derive(Clone, Copy, Debug)]
struct Particle {
    kind: Kind,
    position: Vec3,
    velocity: Vec3,
    age: f32,
    life: f32,
    size: f32,
    /// Brightness of the emitter it came from.
    strength: f32,
}

#[derive(Clone, Copy, Debug)]
struct Emitter {
    position: Vec3,
    /// Relative brightness (the light's intensity, normalised).
    strength: f32,
    /// Fractional particles owed to the spawn rates.
    flame_debt: f32,
    ember_debt: f32,
}

#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct ParticleStats {
    /// Fire emitters in the scene.
    pub emitters: u32,
    /// Of them, those in view and in range this frame (the only ones that spawned).
    pub visible_emitters: u32,
    /// Particles alive after this frame's step (each one simulated and drawn), and of them
    /// the dust motes (the rest are fire: flames, embers, sparks).
    pub alive: u32,
    pub alive_dust: u32,
    /// Particles not spawned because the cap was reached, since the start.
    pub dropped: u64,
}

#[derive(Clone)]
pub struct ParticleSystem {
    emitters: Vec<Emitter>,
    particles: Vec<Particle>,
    rng: u64,
    dust_debt: f32,
    pub stats: ParticleStats,
}

/// Is a light a fire? Warm colour: red well above blue.
fn is_fire(color: Vec3) -> bool {
    color.x > 0.5 && color.x > 1.6 * color.z
}

/// Whether a sphere may reach inside every plane (`culling::clip_planes`).
fn sphere_visible(planes: &[Vec4], c: Vec3, radius: f32) -> bool {
    planes.iter().all(|p| p.truncate().dot(c) + p.w >= -radius)
}

impl ParticleSystem {
    pub fn from_scene(scene: &Scene) -> ParticleSystem {
        let max = scene.lights.iter().map(|l| l.intensity).fold(0.0f32, f32::max).max(1e-6);
        let emitters: Vec<Emitter> = scene
            .lights
            .iter()
            .filter(|l| is_fire(l.color) && l.spot.is_none())
            .map(|l| Emitter {
                position: l.position,
                strength: (l.intensity / max).sqrt().clamp(0.3, 1.0),
                flame_debt: 0.0,
                ember_debt: 0.0,
            })
            .collect();
        let stats = ParticleStats { emitters: emitters.len() as u32, ..Default::default() };
        ParticleSystem { emitters, particles: Vec::new(), rng: 0x9e37_79b9_7f4a_7c15, dust_debt: 0.0, stats }
    }

    /// Uniform in [0, 1) (xorshift64*: fast, seeded, the same on every machine).
    fn random(&mut self) -> f32 {
        self.rng ^= self.rng >> 12;
        self.rng ^= self.rng << 25;
        self.rng ^= self.rng >> 27;
        ((self.rng.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32) / (1u64 << 24) as f32
    }

    fn signed(&mut self) -> f32 {
        self.random() * 2.0 - 1.0
    }

    fn spawn(&mut self, p: Particle) {
        if self.particles.len() < MAX_PARTICLES {
            self.particles.push(p);
        } else {
            self.stats.dropped += 1;
        }
    }

    /// A burst of `count` sparks at `position` (a sword hitting a shield, say).
    pub fn spawn_sparks(&mut self, position: Vec3, count: u32) {
        for _ in 0..count {
            let dir = Vec3::new(self.signed(), self.random() * 1.2, self.signed()).normalize_or(Vec3::Y);
            let speed = 3.0 + 4.0 * self.random();
            let life = 0.3 + 0.4 * self.random();
            self.spawn(Particle {
                kind: Kind::Spark,
                position,
                velocity: dir * speed,
                age: 0.0,
                life,
                size: 0.015,
                strength: 1.0,
            });
        }
    }

    /// Advances by `dt` seconds: emitters in view spawn, every live particle moves and ages.
    pub fn step(&mut self, dt: f32, camera: Vec3, view_proj: Mat4) {
        let dt = if dt.is_finite() { dt.clamp(0.0, 0.1) } else { 0.0 };
        let planes = super::culling::clip_planes(view_proj, false);
        let mut visible = 0;
        for i in 0..self.emitters.len() {
            let e = self.emitters[i];
            if e.position.distance(camera) > EMITTER_DISTANCE || !sphere_visible(&planes, e.position, EMITTER_RADIUS) {
                continue;
            }
            visible += 1;
            // Flames: 50 a second, rising and shrinking for about half a second.
            let mut flames = e.flame_debt + 50.0 * dt;
            while flames >= 1.0 {
                flames -= 1.0;
                let offset = Vec3::new(self.signed() * 0.05, self.random() * 0.04, self.signed() * 0.05);
                let life = 0.35 + 0.3 * self.random();
                let velocity = Vec3::new(self.signed() * 0.1, 0.7 + 0.5 * self.random(), self.signed() * 0.1);
                let size = 0.07 + 0.05 * self.random();
                self.spawn(Particle {
                    kind: Kind::Flame,
                    position: e.position + offset,
                    velocity,
                    age: 0.0,
                    life,
                    size,
                    strength: e.strength,
                });
            }
            // Embers: 3 a second, small and long-lived, drifting up and sideways.
            let mut embers = e.ember_debt + 3.0 * dt;
            while embers >= 1.0 {
                embers -= 1.0;
                let life = 1.5 + 1.5 * self.random();
                let velocity = Vec3::new(self.signed() * 0.3, 0.5 + 0.6 * self.random(), self.signed() * 0.3);
                self.spawn(Particle {
                    kind: Kind::Ember,
                    position: e.position + Vec3::new(0.0, 0.1, 0.0),
                    velocity,
                    age: 0.0,
                    life,
                    size: 0.012,
                    strength: e.strength,
                });
            }
            self.emitters[i].flame_debt = flames;
            self.emitters[i].ember_debt = embers;
        }
        // Dust: 40 motes a second around the camera, hanging in the air for seconds.
        let mut dust = self.dust_debt + 40.0 * dt;
        while dust >= 1.0 {
            dust -= 1.0;
            let offset = Vec3::new(self.signed(), self.signed() * 0.5, self.signed()) * 6.0;
            let position = camera + offset;
            if position.y < 0.05 {
                continue;
            }
            let velocity = Vec3::new(self.signed(), self.signed() * 0.3, self.signed()) * 0.05;
            let (life, size) = (4.0 + 3.0 * self.random(), 0.008 + 0.006 * self.random());
            self.spawn(Particle { kind: Kind::Dust, position, velocity, age: 0.0, life, size, strength: 1.0 });
        }
        self.dust_debt = dust;
        // Move and age; the dead go.
        for p in &mut self.particles {
            p.age += dt;
            match p.kind {
                Kind::Flame => p.velocity *= 1.0 - 0.8 * dt,
                Kind::Ember => p.velocity += Vec3::new(0.0, -0.05, 0.0) * dt,
                Kind::Spark => {
                    p.velocity += Vec3::new(0.0, -9.81, 0.0) * dt;
                    p.velocity *= 1.0 - 1.5 * dt;
                }
                Kind::Dust => {}
            }
            p.position += p.velocity * dt;
        }
        self.particles.retain(|p| p.age < p.life && p.position.is_finite());
        self.stats.visible_emitters = visible;
        self.stats.alive = self.particles.len() as u32;
        self.stats.alive_dust = self.particles.iter().filter(|p| p.kind == Kind::Dust).count() as u32;
    }

    /// The live particles for the GPU, farthest first (blending over the image needs
    /// back-to-front order).
    pub fn gpu_particles(&self, view: Mat4) -> Vec<GpuParticle> {
        let mut keyed: Vec<(f32, GpuParticle)> = self
            .particles
            .iter()
            .map(|p| {
                let t = (p.age / p.life).clamp(0.0, 1.0);
                let (size, color) = match p.kind {
                    // Yellow-white at the base to deep red, fading out; additive.
                    Kind::Flame => {
                        let hot = Vec3::new(1.0, 0.55, 0.15).lerp(Vec3::new(0.8, 0.12, 0.02), t);
                        (p.size * (1.0 - 0.6 * t), (hot * 6.0 * p.strength * (1.0 - t) * (1.0 - t)).extend(0.0))
                    }
                    Kind::Ember => {
                        let glow = 8.0 * p.strength * (1.0 - t);
                        (p.size, (Vec3::new(1.0, 0.35, 0.08) * glow).extend(0.0))
                    }
                    Kind::Spark => (p.size, (Vec3::new(1.0, 0.75, 0.35) * 12.0 * (1.0 - t)).extend(0.0)),
                    // Faint grey motes, blended rather than added, fading in and out.
                    Kind::Dust => {
                        let a = 0.35 * (1.0 - (2.0 * t - 1.0).abs());
                        (p.size, (Vec3::splat(0.05) * a).extend(a))
                    }
                };
                let depth = view.transform_point3(p.position).z;
                (depth, GpuParticle { position_size: p.position.extend(size).to_array(), color: color.to_array() })
            })
            .collect();
        // View space looks down -z: the most negative z is the farthest.
        keyed.sort_by(|a, b| a.0.total_cmp(&b.0));
        keyed.into_iter().map(|(_, g)| g).collect()
    }
}

pub fn as_bytes(p: &[GpuParticle]) -> &[u8] {
    // SAFETY: repr(C), f32 fields only, no padding.
    unsafe { std::slice::from_raw_parts(p.as_ptr().cast::<u8>(), std::mem::size_of_val(p)) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::frame_data::Camera;
    use crate::scene::PointLight;

    fn scene_with_torches(positions: &[Vec3]) -> Scene {
        let mut s = crate::scene::demo::demo();
        s.lights = positions
            .iter()
            .map(|p| PointLight {
                position: *p,
                color: Vec3::new(1.0, 0.6, 0.3),
                intensity: 5.0,
                radius: 8.0,
                spot: None,
            })
            .collect();
        // A cold light is not a fire.
        s.lights.push(PointLight {
            position: Vec3::ZERO,
            color: Vec3::new(0.4, 0.5, 1.0),
            intensity: 5.0,
            radius: 8.0,
            spot: None,
        });
        s
    }

    fn view_proj(c: &Camera) -> Mat4 {
        c.projection(16.0 / 9.0) * c.view()
    }

    #[test]
    fn only_emitters_in_view_spawn_and_the_rest_die_out() {
        let s = scene_with_torches(&[Vec3::new(0.0, 2.0, -5.0), Vec3::new(0.0, 2.0, 5.0), Vec3::new(0.0, 2.0, -200.0)]);
        let mut ps = ParticleSystem::from_scene(&s);
        assert_eq!(ps.stats.emitters, 3);
        let ahead = Camera::looking_at(Vec3::new(0.0, 2.0, 0.0), Vec3::new(0.0, 2.0, -10.0), 60.0);
        for _ in 0..60 {
            ps.step(1.0 / 60.0, ahead.position, view_proj(&ahead));
        }
        // The torch ahead spawns; the one behind and the one 200 m away do not.
        assert_eq!(ps.stats.visible_emitters, 1);
        assert!(ps.stats.alive > 20, "{:?}", ps.stats);
        assert!(ps.particles.iter().filter(|p| p.kind != Kind::Dust).all(|p| p.position.z < 0.0));
        // Looking away: nothing spawns any more, and within the longest life all fire is gone.
        let away = Camera::looking_at(ahead.position, Vec3::new(0.0, 12.0, 1.0), 60.0);
        for _ in 0..(60 * 4) {
            ps.step(1.0 / 60.0, away.position, view_proj(&away));
        }
        assert_eq!(ps.stats.visible_emitters, 0);
        assert!(ps.particles.iter().all(|p| p.kind == Kind::Dust), "only dust remains");
    }

    #[test]
    fn the_same_steps_give_the_same_particles_sorted_far_to_near() {
        let s = scene_with_torches(&[Vec3::new(0.0, 1.0, -3.0), Vec3::new(1.0, 1.0, -9.0)]);
        let cam = Camera::looking_at(Vec3::new(0.0, 1.5, 2.0), Vec3::new(0.0, 1.0, -5.0), 60.0);
        let run = || {
            let mut ps = ParticleSystem::from_scene(&s);
            for _ in 0..30 {
                ps.step(1.0 / 60.0, cam.position, view_proj(&cam));
            }
            ps.spawn_sparks(Vec3::new(0.0, 1.0, -2.0), 20);
            ps.step(1.0 / 60.0, cam.position, view_proj(&cam));
            ps.gpu_particles(cam.view())
        };
        let (a, b) = (run(), run());
        assert_eq!(a, b, "deterministic");
        let depths: Vec<f32> =
            a.iter().map(|p| cam.view().transform_point3(Vec3::from_slice(&p.position_size[..3])).z).collect();
        assert!(depths.windows(2).all(|w| w[0] <= w[1]), "back to front");
        assert!(a.iter().all(|p| p.position_size.iter().chain(&p.color).all(|x| x.is_finite())));
    }

    #[test]
    fn the_cap_holds_and_bad_steps_are_harmless() {
        let s = scene_with_torches(&[Vec3::new(0.0, 1.0, -3.0)]);
        let cam = Camera::looking_at(Vec3::new(0.0, 1.5, 2.0), Vec3::new(0.0, 1.0, -5.0), 60.0);
        let mut ps = ParticleSystem::from_scene(&s);
        ps.spawn_sparks(Vec3::ZERO, MAX_PARTICLES as u32 + 100);
        assert_eq!(ps.particles.len(), MAX_PARTICLES);
        assert_eq!(ps.stats.dropped, 100);
        for dt in [f32::NAN, f32::INFINITY, -1.0, 1e9] {
            ps.step(dt, cam.position, view_proj(&cam));
            assert!(ps.particles.iter().all(|p| p.position.is_finite()));
        }
    }
}
