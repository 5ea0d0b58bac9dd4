//! The game's figures, skinned and animated, made in code: the hero (sword and shield, with
//! wood and metal parts of their own materials), the soldier, and the boss (large, horned,
//! with jump, swipe and scream clips). One humanoid skeleton of 16 joints serves all three;
//! body parts are rigid pieces bound to one joint each, and clips are sampled at 30 keys per
//! second from closed-form poses (LINEAR rotation and translation channels).
//!
//! Model space: +Y up, the figure faces +Z (glTF's convention for an asset's front), its left
//! hand is at +X. Feet stand on y = 0.

use std::f32::consts::{PI, TAU};

use glam::{Mat4, Quat, Vec3};
use serde_json::json;

use super::gltf_writer::{AnimChannel, AnimValues, GltfWriter, MaterialDesc, PrimitiveData};
use super::shapes::{add_box, add_cylinder, add_sphere, bind_rigid};
use super::textures::{self, png_bytes};

/// The joints: (name, parent, head position in the rest pose for a 1.8 m figure).
const BONES: [(&str, Option<usize>, [f32; 3]); 16] = [
    ("root", None, [0.0, 0.0, 0.0]),
    ("hips", Some(0), [0.0, 0.95, 0.0]),
    ("spine", Some(1), [0.0, 1.12, 0.0]),
    ("chest", Some(2), [0.0, 1.32, 0.0]),
    ("head", Some(3), [0.0, 1.56, 0.0]),
    ("upper_arm_l", Some(3), [0.24, 1.47, 0.0]),
    ("forearm_l", Some(5), [0.24, 1.19, 0.0]),
    ("hand_l", Some(6), [0.24, 0.94, 0.0]),
    ("upper_arm_r", Some(3), [-0.24, 1.47, 0.0]),
    ("forearm_r", Some(8), [-0.24, 1.19, 0.0]),
    ("hand_r", Some(9), [-0.24, 0.94, 0.0]),
    ("thigh_l", Some(1), [0.1, 0.92, 0.0]),
    ("shin_l", Some(11), [0.1, 0.5, 0.0]),
    ("thigh_r", Some(1), [-0.1, 0.92, 0.0]),
    ("shin_r", Some(13), [-0.1, 0.5, 0.0]),
    ("neck_dummy", Some(4), [0.0, 1.8, 0.0]),
];

const ROOT: usize = 0;
const HIPS: usize = 1;
const SPINE: usize = 2;
const CHEST: usize = 3;
const HEAD: usize = 4;
const UPPER_ARM_L: usize = 5;
const FOREARM_L: usize = 6;
const HAND_L: usize = 7;
const UPPER_ARM_R: usize = 8;
const FOREARM_R: usize = 9;
const HAND_R: usize = 10;
const THIGH_L: usize = 11;
const SHIN_L: usize = 12;
const THIGH_R: usize = 13;
const SHIN_R: usize = 14;

/// A pose: each joint's rotation relative to the rest pose, and the hips' offset.
#[derive(Clone)]
struct Pose {
    rot: [Quat; 16],
    hips: Vec3,
}

impl Pose {
    fn rest() -> Pose {
        Pose { rot: [Quat::IDENTITY; 16], hips: Vec3::ZERO }
    }
    /// Rotates a joint about X (positive swings a hanging limb backwards, a raised one down).
    fn x(&mut self, j: usize, a: f32) -> &mut Self {
        self.rot[j] *= Quat::from_rotation_x(a);
        self
    }
    fn y(&mut self, j: usize, a: f32) -> &mut Self {
        self.rot[j] *= Quat::from_rotation_y(a);
        self
    }
    fn z(&mut self, j: usize, a: f32) -> &mut Self {
        self.rot[j] *= Quat::from_rotation_z(a);
        self
    }
}

/// A clip: name, length in seconds, and the pose at each time.
struct ClipDef {
    name: &'static str,
    length: f32,
    pose: fn(f32, f32) -> Pose,
}

fn smooth(x: f32) -> f32 {
    let t = x.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A bump from 0 up to 1 between `a` and `b` and back to 0 at `c` (times as clip fractions).
fn envelope(u: f32, a: f32, b: f32, c: f32) -> f32 {
    if u < b {
        smooth((u - a) / (b - a))
    } else {
        1.0 - smooth((u - b) / (c - b))
    }
}

fn idle(t: f32, len: f32) -> Pose {
    let s = (t / len * TAU).sin();
    let mut p = Pose::rest();
    p.x(CHEST, 0.03 * s).x(HEAD, -0.02 * s);
    p.z(UPPER_ARM_L, 0.12 + 0.02 * s).z(UPPER_ARM_R, -0.12 - 0.02 * s);
    p.x(FOREARM_R, -0.5).x(FOREARM_L, -0.7);
    p.hips = Vec3::new(0.0, -0.01 + 0.008 * s, 0.0);
    p
}

fn gait(t: f32, len: f32, stride: f32, lean: f32) -> Pose {
    let ph = t / len * TAU;
    let (s, c) = (ph.sin(), ph.cos());
    let mut p = Pose::rest();
    p.x(THIGH_L, -stride * s).x(THIGH_R, stride * s);
    // Knees bend on the leg that swings forward.
    p.x(SHIN_L, stride * 1.2 * (0.5 + 0.5 * (ph + 1.2).sin()).powi(2));
    p.x(SHIN_R, stride * 1.2 * (0.5 + 0.5 * (ph + 1.2 + PI).sin()).powi(2));
    p.x(UPPER_ARM_L, stride * 0.6 * s).x(UPPER_ARM_R, -stride * 0.6 * s);
    p.z(UPPER_ARM_L, 0.1).z(UPPER_ARM_R, -0.1);
    p.x(FOREARM_L, -0.6).x(FOREARM_R, -0.5 - 0.3 * stride);
    p.x(SPINE, lean).y(CHEST, 0.15 * stride * s);
    p.hips = Vec3::new(0.0, -0.03 * stride + 0.04 * stride * (2.0 * c * c - 1.0).abs(), 0.0);
    p
}

fn walk(t: f32, len: f32) -> Pose {
    gait(t, len, 0.45, 0.05)
}

fn run(t: f32, len: f32) -> Pose {
    gait(t, len, 0.8, 0.25)
}

fn roll(t: f32, len: f32) -> Pose {
    let u = t / len;
    let mut p = Pose::rest();
    let tuck = envelope(u, 0.0, 0.25, 1.0);
    // A full forward turn of the body about the hips, low to the ground.
    p.x(HIPS, -TAU * smooth(u));
    p.x(SPINE, -0.6 * tuck).x(CHEST, -0.3 * tuck).x(HEAD, -0.4 * tuck);
    p.x(THIGH_L, -1.6 * tuck).x(THIGH_R, -1.5 * tuck).x(SHIN_L, 2.2 * tuck).x(SHIN_R, 2.1 * tuck);
    p.x(UPPER_ARM_L, -tuck).x(UPPER_ARM_R, -tuck).x(FOREARM_L, -1.2 * tuck).x(FOREARM_R, -1.2 * tuck);
    p.hips = Vec3::new(0.0, -0.5 * tuck, 0.0);
    p
}

/// A sword swing: wind up (raise the arm), strike (down and across), recover. `across`
/// turns the swing from overhead (0) to horizontal (1); `twist` is the chest's turn.
fn swing(u: f32, across: f32, twist: f32, strength: f32) -> Pose {
    let wind = envelope(u, 0.0, 0.3, 0.45);
    let strike = envelope(u, 0.3, 0.5, 1.0);
    let mut p = Pose::rest();
    p.y(CHEST, twist * (wind - strike)).x(SPINE, 0.15 * strike * strength);
    p.x(UPPER_ARM_R, -2.4 * wind * (1.0 - across) - 1.2 * strike);
    p.z(UPPER_ARM_R, -1.3 * wind * across + 0.4 * strike * across);
    p.x(FOREARM_R, -0.8 * wind + 0.3 * strike);
    p.x(UPPER_ARM_L, -0.5).z(UPPER_ARM_L, 0.3).x(FOREARM_L, -1.0);
    p.x(THIGH_R, 0.3 * strike).x(THIGH_L, -0.35 * strike).x(SHIN_R, 0.3 * strike);
    p.hips = Vec3::new(0.0, -0.06 * strike, 0.1 * strike * strength);
    p
}

fn attack1(t: f32, len: f32) -> Pose {
    swing(t / len, 0.0, 0.4, 1.0)
}
fn attack2(t: f32, len: f32) -> Pose {
    swing(t / len, 1.0, 0.9, 1.0)
}
fn attack3(t: f32, len: f32) -> Pose {
    swing(t / len, 0.3, 0.6, 1.6)
}

fn hit(t: f32, len: f32) -> Pose {
    let k = envelope(t / len, 0.0, 0.2, 1.0);
    let mut p = Pose::rest();
    p.x(SPINE, 0.35 * k).x(CHEST, 0.25 * k).x(HEAD, 0.4 * k);
    p.x(UPPER_ARM_L, -0.6 * k).x(UPPER_ARM_R, -0.5 * k).x(FOREARM_R, -0.5).x(FOREARM_L, -0.7);
    p.hips = Vec3::new(0.0, -0.05 * k, -0.12 * k);
    p
}

fn death(t: f32, len: f32) -> Pose {
    let u = t / len;
    let fall = smooth(u / 0.7);
    let mut p = Pose::rest();
    // Knees give, then the body falls back and lies flat.
    let kneel = envelope(u, 0.0, 0.35, 0.8);
    p.x(THIGH_L, -1.2 * kneel).x(THIGH_R, -kneel).x(SHIN_L, 1.8 * kneel).x(SHIN_R, 1.6 * kneel);
    p.x(HIPS, 1.5 * fall);
    p.x(HEAD, 0.3 * fall).z(UPPER_ARM_L, 1.2 * fall).z(UPPER_ARM_R, -1.1 * fall);
    p.hips = Vec3::new(0.0, -0.8 * fall, -0.2 * fall);
    p
}

fn jump_attack(t: f32, len: f32) -> Pose {
    let u = t / len;
    let crouch = envelope(u, 0.0, 0.2, 0.3) + envelope(u, 0.7, 0.78, 1.0);
    let air = envelope(u, 0.25, 0.48, 0.72);
    let mut p = Pose::rest();
    p.x(THIGH_L, -crouch - 0.4 * air).x(THIGH_R, -crouch - 0.4 * air);
    p.x(SHIN_L, 1.6 * crouch + 0.6 * air).x(SHIN_R, 1.6 * crouch + 0.6 * air);
    p.x(SPINE, -0.4 * crouch);
    let raise = envelope(u, 0.2, 0.5, 0.75);
    p.x(UPPER_ARM_L, -2.8 * raise).x(UPPER_ARM_R, -2.8 * raise);
    p.hips = Vec3::new(0.0, -0.35 * crouch + 1.6 * air, 0.0);
    p
}

fn swipe_attack(t: f32, len: f32) -> Pose {
    let u = t / len;
    let wind = envelope(u, 0.0, 0.35, 0.5);
    let strike = envelope(u, 0.35, 0.55, 1.0);
    let mut p = Pose::rest();
    p.y(SPINE, 0.6 * wind - 0.9 * strike);
    p.z(UPPER_ARM_R, -1.5 * wind).x(UPPER_ARM_R, -1.4 * strike).z(UPPER_ARM_L, 0.4 * strike);
    p.x(FOREARM_R, -0.5 * wind);
    p.hips = Vec3::new(0.0, -0.05 * strike, 0.0);
    p
}

fn scream(t: f32, len: f32) -> Pose {
    let u = t / len;
    let k = envelope(u, 0.0, 0.25, 1.0);
    let shake = (t * 40.0).sin() * 0.04 * k;
    let mut p = Pose::rest();
    p.x(SPINE, 0.25 * k).x(CHEST, 0.2 * k + shake).x(HEAD, 0.5 * k);
    p.z(UPPER_ARM_L, 1.3 * k).z(UPPER_ARM_R, -1.3 * k).x(FOREARM_L, -0.8 * k).x(FOREARM_R, -0.8 * k);
    p
}

const HERO_CLIPS: &[ClipDef] = &[
    ClipDef { name: "idle", length: 2.0, pose: idle },
    ClipDef { name: "walk", length: 1.0, pose: walk },
    ClipDef { name: "run", length: 0.66, pose: run },
    ClipDef { name: "roll", length: 0.8, pose: roll },
    ClipDef { name: "attack1", length: 0.55, pose: attack1 },
    ClipDef { name: "attack2", length: 0.55, pose: attack2 },
    ClipDef { name: "attack3", length: 0.75, pose: attack3 },
    ClipDef { name: "hit", length: 0.4, pose: hit },
    ClipDef { name: "death", length: 1.4, pose: death },
];

const SOLDIER_CLIPS: &[ClipDef] = &[
    ClipDef { name: "idle", length: 2.4, pose: idle },
    ClipDef { name: "walk", length: 1.1, pose: walk },
    ClipDef { name: "run", length: 0.7, pose: run },
    ClipDef { name: "attack", length: 0.9, pose: attack1 },
    ClipDef { name: "hit", length: 0.45, pose: hit },
    ClipDef { name: "death", length: 1.5, pose: death },
];

const BOSS_CLIPS: &[ClipDef] = &[
    ClipDef { name: "idle", length: 3.0, pose: idle },
    ClipDef { name: "walk", length: 1.6, pose: walk },
    ClipDef { name: "run", length: 1.0, pose: run },
    ClipDef { name: "jump_attack", length: 2.0, pose: jump_attack },
    ClipDef { name: "swipe_attack", length: 1.2, pose: swipe_attack },
    ClipDef { name: "scream", length: 2.0, pose: scream },
    ClipDef { name: "hit", length: 0.6, pose: hit },
    ClipDef { name: "death", length: 2.5, pose: death },
];

/// Materials a figure is dressed in.
struct Dress {
    cloth: usize,
    metal: usize,
    wood: usize,
    leather: usize,
    skin: usize,
    /// Emissive eyes (the boss only).
    glow: usize,
}

/// Which figure, with its size and build.
#[derive(Clone, Copy, PartialEq)]
pub enum Figure {
    Hero,
    Soldier,
    Boss,
}

impl Figure {
    pub const ALL: [Figure; 3] = [Figure::Hero, Figure::Soldier, Figure::Boss];

    pub fn name(self) -> &'static str {
        match self {
            Figure::Hero => "hero",
            Figure::Soldier => "soldier",
            Figure::Boss => "boss",
        }
    }

    /// Uniform scale of the skeleton, and extra girth of the body parts.
    fn build(self) -> (f32, f32) {
        match self {
            Figure::Hero => (1.0, 1.0),
            Figure::Soldier => (1.02, 1.1),
            Figure::Boss => (2.6, 1.5),
        }
    }

    fn clips(self) -> &'static [ClipDef] {
        match self {
            Figure::Hero => HERO_CLIPS,
            Figure::Soldier => SOLDIER_CLIPS,
            Figure::Boss => BOSS_CLIPS,
        }
    }
}

fn head(j: usize, scale: f32) -> Vec3 {
    Vec3::from(BONES[j].2) * scale
}

/// The figure's rigid parts: (joint, primitive, material).
fn parts(fig: Figure, scale: f32, girth: f32, d: &Dress) -> Vec<(usize, PrimitiveData, usize)> {
    let mut out: Vec<(usize, PrimitiveData, usize)> = Vec::new();
    let mut part = |j: usize, m: usize, f: &dyn Fn(&mut PrimitiveData)| {
        let mut p = PrimitiveData::default();
        f(&mut p);
        out.push((j, p, m));
    };
    let s = scale;
    let g = girth * scale;
    let q = Quat::IDENTITY;
    let bx = |p: &mut PrimitiveData, c: Vec3, h: Vec3| add_box(p, c * s, h, q, 0.4 * s);
    // Limbs: a box from a joint's head halfway to the next one down.
    let limb = |p: &mut PrimitiveData, a: usize, b: usize, w: f32| {
        let (ha, hb) = (head(a, s), head(b, s));
        add_box(p, (ha + hb) * 0.5, Vec3::new(w * g, (ha - hb).length() * 0.5 + 0.02 * s, w * g), q, 0.4 * s);
    };
    let (body, armour) = match fig {
        Figure::Hero => (d.cloth, d.metal),
        Figure::Soldier => (d.leather, d.metal),
        Figure::Boss => (d.skin, d.metal),
    };
    part(HIPS, body, &|p| bx(p, Vec3::new(0.0, 0.98, 0.0), Vec3::new(0.16 * g, 0.09 * g, 0.1 * g)));
    part(SPINE, body, &|p| bx(p, Vec3::new(0.0, 1.2, 0.0), Vec3::new(0.15 * g, 0.1 * g, 0.09 * g)));
    part(CHEST, armour, &|p| bx(p, Vec3::new(0.0, 1.42, 0.01), Vec3::new(0.2 * g, 0.13 * g, 0.12 * g)));
    part(HEAD, if fig == Figure::Boss { d.skin } else { armour }, &|p| {
        add_sphere(p, Vec3::new(0.0, 1.68, 0.0) * s, Vec3::new(0.11, 0.13, 0.12) * g, 12, 8);
    });
    for (up, fore, hand, side) in [(UPPER_ARM_L, FOREARM_L, HAND_L, 1.0f32), (UPPER_ARM_R, FOREARM_R, HAND_R, -1.0)] {
        part(up, body, &|p| limb(p, up, fore, 0.05));
        part(fore, armour, &|p| limb(p, fore, hand, 0.046));
        part(hand, d.leather, &|p| bx(p, head(hand, 1.0) - Vec3::Y * 0.05, Vec3::splat(0.04 * g)));
        // Shoulder guards.
        part(up, armour, &|p| {
            add_sphere(p, head(up, s) + Vec3::new(0.02 * side, 0.02, 0.0) * s, Vec3::new(0.08, 0.06, 0.08) * g, 8, 4)
        });
        if fig == Figure::Boss {
            // Claws.
            part(hand, d.metal, &|p| {
                for k in [-1.0f32, 0.0, 1.0] {
                    add_cylinder(
                        p,
                        (head(hand, 1.0) + Vec3::new(0.02 * k, -0.12, 0.03)) * s,
                        0.012 * g,
                        0.0,
                        0.12 * s,
                        6,
                        0.2,
                    );
                }
            });
        }
    }
    for (thigh, shin, side) in [(THIGH_L, SHIN_L, 1.0f32), (THIGH_R, SHIN_R, -1.0)] {
        part(thigh, body, &|p| limb(p, thigh, shin, 0.075));
        part(shin, armour, &|p| {
            let (a, b) = (head(shin, s), Vec3::new(0.1 * side, 0.1, 0.0) * s);
            add_box(p, (a + b) * 0.5, Vec3::new(0.062 * g, (a - b).length() * 0.5, 0.065 * g), q, 0.4 * s);
            // The foot.
            add_box(p, Vec3::new(0.1 * side, 0.045, 0.05) * s, Vec3::new(0.06 * g, 0.045 * s, 0.12 * s), q, 0.4 * s);
        });
    }
    match fig {
        Figure::Hero | Figure::Soldier => {
            // The sword in the right hand, pointing forward: wooden grip, iron guard and blade.
            let hand = head(HAND_R, s) - Vec3::Y * 0.05 * s;
            part(HAND_R, d.wood, &|p| add_box(p, hand, Vec3::new(0.018, 0.018, 0.08) * s, q, 0.2));
            part(HAND_R, d.metal, &|p| {
                add_box(p, hand + Vec3::Z * 0.09 * s, Vec3::new(0.1, 0.02, 0.015) * s, q, 0.2);
                let len = if fig == Figure::Hero { 0.45 } else { 0.4 };
                add_box(p, hand + Vec3::Z * (0.1 + len) * s, Vec3::new(0.008, 0.035, len) * s, q, 0.2);
            });
            // The helmet's visor and nose guard.
            part(HEAD, d.metal, &|p| {
                let centre = Vec3::new(0.0, 1.68 * s, 0.0);
                add_box(p, centre + Vec3::new(0.0, 0.02, 0.105) * g, Vec3::new(0.1, 0.018, 0.03) * g, q, 0.4);
                add_box(p, centre + Vec3::new(0.0, -0.03, 0.12) * g, Vec3::new(0.012, 0.05, 0.015) * g, q, 0.4);
            });
            if fig == Figure::Hero {
                // A round wooden shield with an iron rim and boss on the left forearm.
                let c = (head(FOREARM_L, s) + head(HAND_L, s)) * 0.5 + Vec3::X * 0.09 * s;
                let turn = Quat::from_rotation_z(-std::f32::consts::FRAC_PI_2);
                part(FOREARM_L, d.wood, &|p| {
                    let mut disc = PrimitiveData::default();
                    add_cylinder(&mut disc, Vec3::ZERO, 0.27 * s, 0.27 * s, 0.03 * s, 20, 0.3);
                    transform_into(p, &disc, Mat4::from_rotation_translation(turn, c));
                });
                part(FOREARM_L, d.metal, &|p| {
                    let mut rim = PrimitiveData::default();
                    add_cylinder(&mut rim, Vec3::Y * 0.03 * s, 0.08 * s, 0.05 * s, 0.04 * s, 12, 0.3);
                    for i in 0..12 {
                        let a = TAU * i as f32 / 12.0;
                        let at = Vec3::new(a.cos() * 0.26, 0.015, a.sin() * 0.26) * s;
                        add_box(&mut rim, at, Vec3::new(0.03, 0.022, 0.075) * s, Quat::from_rotation_y(-a), 0.3);
                    }
                    transform_into(p, &rim, Mat4::from_rotation_translation(turn, c));
                });
            } else {
                // The soldier's helmet crest.
                part(HEAD, d.cloth, &|p| bx(p, Vec3::new(0.0, 1.82, -0.02), Vec3::new(0.02 * g, 0.05 * g, 0.12 * g)));
            }
        }
        Figure::Boss => {
            // Glowing eyes.
            part(HEAD, d.glow, &|p| {
                // On the head sphere's front (its radius grows with girth, not only scale).
                for side in [-1.0f32, 1.0] {
                    let at = Vec3::new(0.0, 1.68 * s, 0.0) + Vec3::new(0.045 * side, 0.025, 0.105) * g;
                    add_sphere(p, at, Vec3::new(0.025, 0.015, 0.02) * g, 8, 4);
                }
            });
            // Horns.
            for side in [-1.0f32, 1.0] {
                part(HEAD, d.metal, &|p| {
                    let mut horn = PrimitiveData::default();
                    add_cylinder(&mut horn, Vec3::ZERO, 0.04 * s, 0.0, 0.3 * s, 8, 0.2);
                    let m = Mat4::from_rotation_translation(
                        Quat::from_rotation_z(-side * 0.7),
                        Vec3::new(0.09 * side, 1.76, 0.0) * s,
                    );
                    transform_into(p, &horn, m);
                });
            }
        }
    }
    out
}

/// Appends `src` moved by `m` (normals by its rotation) to `dst`.
fn transform_into(dst: &mut PrimitiveData, src: &PrimitiveData, m: Mat4) {
    let mut moved = src.clone();
    for p in &mut moved.positions {
        *p = m.transform_point3(Vec3::from(*p)).to_array();
    }
    for n in &mut moved.normals {
        *n = m.transform_vector3(Vec3::from(*n)).normalize().to_array();
    }
    dst.append(&moved);
}

fn dress(w: &mut GltfWriter, fig: Figure) -> Dress {
    let size = 128;
    let mut eyes = MaterialDesc::plain("eyes", [0.1, 0.0, 0.0], 0.0, 0.5);
    eyes.emissive = [1.0, 0.1, 0.05];
    eyes.emissive_strength = 6.0;
    let eyes = if fig == Figure::Boss { w.material(&eyes) } else { usize::MAX };
    let mut textured = |set: textures::TextureSet, tint: [f32; 3]| {
        let albedo = w.png_texture(&format!("{} {}_albedo", fig.name(), set.name), &png_bytes(&set.albedo));
        let normal = w.png_texture(&format!("{} {}_normal", fig.name(), set.name), &png_bytes(&set.normal));
        let orm = w.png_texture(&format!("{} {}_orm", fig.name(), set.name), &png_bytes(&set.orm));
        let mut m = MaterialDesc::plain(set.name, tint, 1.0, 1.0);
        m.base_color_texture = Some(albedo);
        m.normal_texture = Some(normal);
        m.orm_texture = Some(orm);
        w.material(&m)
    };
    match fig {
        Figure::Hero => Dress {
            glow: usize::MAX,
            cloth: textured(textures::cloth("cloth", size, Vec3::new(0.25, 0.05, 0.04)), [1.0; 3]),
            metal: textured(textures::metal(size, 0.2), [1.0; 3]),
            wood: textured(textures::wood(size), [1.0; 3]),
            leather: textured(textures::cloth("leather", size, Vec3::new(0.14, 0.08, 0.04)), [1.0; 3]),
            skin: usize::MAX,
        },
        Figure::Soldier => Dress {
            glow: usize::MAX,
            cloth: textured(textures::cloth("cloth", size, Vec3::new(0.05, 0.08, 0.05)), [1.0; 3]),
            metal: textured(textures::metal(size, 0.5), [0.55, 0.55, 0.6]),
            wood: textured(textures::wood(size), [0.8; 3]),
            leather: textured(textures::cloth("leather", size, Vec3::new(0.08, 0.06, 0.05)), [1.0; 3]),
            skin: usize::MAX,
        },
        Figure::Boss => Dress {
            glow: eyes,
            cloth: usize::MAX,
            metal: textured(textures::metal(size, 0.3), [0.35, 0.3, 0.3]),
            wood: usize::MAX,
            leather: textured(textures::cloth("hide", size, Vec3::new(0.1, 0.05, 0.05)), [1.0; 3]),
            skin: textured(textures::scales(size, Vec3::new(0.22, 0.07, 0.06)), [1.0; 3]),
        },
    }
}

/// The figure as GLB bytes: a skinned mesh (one primitive per material), its skeleton, and
/// its clips. Returns the clip names too.
pub fn build(fig: Figure) -> (Vec<u8>, Vec<&'static str>) {
    let (scale, girth) = fig.build();
    let mut w = GltfWriter::new();
    let d = dress(&mut w, fig);

    // Joints: one node each, translated from its parent's head in the rest pose.
    let joint_nodes: Vec<usize> = (0..BONES.len())
        .map(|j| {
            let (name, parent, _) = BONES[j];
            let local = head(j, scale) - parent.map(|p| head(p, scale)).unwrap_or(Vec3::ZERO);
            w.node(json!({ "name": name, "translation": local.to_array() }))
        })
        .collect();
    for (j, node) in joint_nodes.iter().enumerate() {
        let children: Vec<usize> =
            (0..BONES.len()).filter(|k| BONES[*k].1 == Some(j)).map(|k| joint_nodes[k]).collect();
        w.set_children(*node, &children);
    }
    let inverse_bind: Vec<[f32; 16]> =
        (0..BONES.len()).map(|j| Mat4::from_translation(-head(j, scale)).to_cols_array()).collect();
    let skin = w.skin(fig.name(), &joint_nodes, &inverse_bind, joint_nodes[ROOT]);

    // Merge the rigid parts into one primitive per material.
    let mut by_material: Vec<(usize, PrimitiveData)> = Vec::new();
    for (joint, mut p, material) in parts(fig, scale, girth, &d) {
        bind_rigid(&mut p, 0, joint as u16);
        match by_material.iter_mut().find(|(m, _)| *m == material) {
            Some((_, acc)) => acc.append(&p),
            None => by_material.push((material, p)),
        }
    }
    let prims: Vec<(&PrimitiveData, usize)> = by_material.iter().map(|(m, p)| (p, *m)).collect();
    let mesh = w.mesh(fig.name(), &prims);
    let body = w.node(json!({ "name": format!("{} body", fig.name()), "mesh": mesh, "skin": skin }));

    // Clips: every joint's rotation and the hips' translation, 30 keys per second.
    let mut names = Vec::new();
    for clip in fig.clips() {
        let keys = (clip.length * 30.0).round().max(2.0) as usize;
        let times: Vec<f32> = (0..=keys).map(|k| clip.length * k as f32 / keys as f32).collect();
        let poses: Vec<Pose> = times.iter().map(|t| (clip.pose)(*t, clip.length)).collect();
        let mut channels = Vec::new();
        for (j, node) in joint_nodes.iter().enumerate().skip(1) {
            if poses.iter().all(|p| p.rot[j].abs_diff_eq(Quat::IDENTITY, 1e-6)) {
                continue;
            }
            // Neighbouring keys on the same hemisphere, so interpolation takes the short way.
            let mut prev = Quat::IDENTITY;
            let values: Vec<[f32; 4]> = poses
                .iter()
                .map(|p| {
                    let mut q = p.rot[j].normalize();
                    if q.dot(prev) < 0.0 {
                        q = -q;
                    }
                    prev = q;
                    q.to_array()
                })
                .collect();
            channels.push(AnimChannel { node: *node, times: times.clone(), values: AnimValues::Rotation(values) });
        }
        let rest = head(HIPS, scale) - head(ROOT, scale);
        channels.push(AnimChannel {
            node: joint_nodes[HIPS],
            times: times.clone(),
            values: AnimValues::Translation(poses.iter().map(|p| (rest + p.hips * scale).to_array()).collect()),
        });
        w.animation(clip.name, &channels);
        names.push(clip.name);
    }
    // The skinned mesh's node is a root: parent transforms would not move it anyway.
    (w.finish(fig.name(), &[joint_nodes[ROOT], body]), names)
}
