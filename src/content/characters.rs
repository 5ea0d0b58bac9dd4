//! The game's figures, skinned and animated, made in code: the hero (sword and shield, with
//! wood and metal parts of their own materials), the soldier, the boss (large, horned, with
//! jump, swipe and scream clips), and the sentinel (a knight in plate with a greatsword held
//! in both hands, the mini-boss). One humanoid skeleton of 16 joints serves all four; body
//! parts are rigid pieces bound to one joint each, and clips are sampled at 30 keys per
//! second from closed-form poses (LINEAR rotation and translation channels). The sentinel's
//! clips are key poses of the body and the sword, its arms solved onto the grip (two-bone
//! IK), so both fists stay on the sword.
//!
//! Model space: +Y up, the figure faces +Z (glTF's convention for an asset's front), its left
//! hand is at +X. Feet stand on y = 0.

use std::f32::consts::{PI, TAU};

use glam::{Mat3, Mat4, Quat, Vec3};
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

/// The hero's guard while the shield is up: crouched and leaning in, the left foot forward
/// and the body turned a little to lead with the shield, which the left forearm holds across
/// the chest, its face to the front and its rim at the eyes; the sword is drawn back at the
/// right side, its point up and forward, ready. It breathes (the chest, the shield with it,
/// and the hips), and the loop joins.
fn block(t: f32, len: f32) -> Pose {
    let s = (t / len * TAU).sin();
    let mut p = Pose::rest();
    // The front knee bent over its foot, the back leg stretched onto the ball of its foot.
    p.x(THIGH_L, -0.5).x(SHIN_L, 0.5).x(THIGH_R, 0.54).x(SHIN_R, 0.04);
    p.y(SPINE, -0.2).x(SPINE, 0.14 + 0.015 * s).x(CHEST, 0.08 + 0.03 * s);
    // The head comes up and round to look over the rim.
    p.y(HEAD, 0.18).x(HEAD, -0.2 - 0.03 * s);
    // The sword arm drawn back, elbow bent; the shield arm solved onto the shield's place.
    p.x(UPPER_ARM_R, 0.7).z(UPPER_ARM_R, -0.3).x(FOREARM_R, -2.0).x(HAND_R, 0.2).y(HAND_R, -0.3);
    raise_shield(&mut p, Vec3::new(-0.06, 1.53 + 0.008 * s, 0.3), Vec3::new(1.0, -0.3, 0.3), Vec3::new(0.2, 0.25, 1.0));
    p.hips = Vec3::new(0.0, -0.05 + 0.004 * s, 0.0);
    p
}

/// Puts the hero's left wrist at `wrist` (in the chest's frame, rest-skeleton coordinates),
/// the elbow bent out towards `pole`, and turns the forearm about its length so the shield
/// on its outer side (the forearm's +X) faces `face` as nearly as it can.
fn raise_shield(p: &mut Pose, wrist: Vec3, pole: Vec3, face: Vec3) {
    let (up, fore) = reach(Vec3::from(BONES[UPPER_ARM_L].2), wrist, pole);
    let arm = up * fore;
    let along = arm * Vec3::NEG_Y;
    let (out, want) = (arm * Vec3::X, (face - along * face.dot(along)).normalize());
    let twist = Quat::from_axis_angle(along, out.cross(want).dot(along).atan2(out.dot(want)));
    p.rot[UPPER_ARM_L] = up;
    p.rot[FOREARM_L] = (up.inverse() * twist * arm).normalize();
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
    ClipDef { name: "block", length: 1.0, pose: block },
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

// The sentinel: key poses of the body and of the greatsword (in the chest's frame), eased
// between; the arms are solved so both fists hold the grip.

/// Arm bones of the rest skeleton (1.8 m figure): shoulder to elbow, elbow to wrist.
const UPPER_ARM: f32 = 0.28;
const FOREARM: f32 = 0.25;
/// The fist's centre from its hand joint (the wrist), in the hand's frame; a sword's grip
/// runs through it along the hand's +Z.
const FIST: Vec3 = Vec3::new(0.0, -0.05, 0.0);
/// How far towards the pommel from the right fist the left fist holds the grip.
const LEFT_GRIP: f32 = 0.13;
/// The greatsword along its grip's axis from the right fist (rest-skeleton metres): the
/// pommel, the grip's middle and half length, where the blade starts and ends, the point.
const POMMEL: f32 = -0.235;
const GRIP_MID: f32 = -0.06;
const GRIP_HALF: f32 = 0.15;
const BLADE_START: f32 = 0.13;
const BLADE_END: f32 = 0.93;
const POINT: f32 = 1.04;

/// Two-bone IK in the chest's frame (rest-skeleton coordinates): the upper arm's rotation
/// (relative to the chest) and the forearm's (relative to the upper arm) that put the wrist
/// at `wrist`, the elbow bending out towards `pole`. Rest bones hang along -Y and the elbow
/// bends about the forearm's X, as `p.x(FOREARM_*, negative)` bends it in the other clips.
fn reach(shoulder: Vec3, wrist: Vec3, pole: Vec3) -> (Quat, Quat) {
    let (l1, l2) = (UPPER_ARM, FOREARM);
    let to = wrist - shoulder;
    let u = to / to.length().max(1e-6);
    let d = to.length().clamp(l1 - l2 + 1e-3, (l1 + l2) * 0.9999);
    let v = (pole - u * pole.dot(u)).normalize();
    let a = ((l1 * l1 + d * d - l2 * l2) / (2.0 * l1 * d)).clamp(-1.0, 1.0).acos();
    let d1 = u * a.cos() + v * a.sin();
    // Perpendicular to the upper arm, towards the wrist: where the forearm bends.
    let w = u * a.sin() - v * a.cos();
    let upper = Quat::from_mat3(&Mat3::from_cols((-d1).cross(w), -d1, w));
    let bend = PI - ((l1 * l1 + l2 * l2 - d * d) / (2.0 * l1 * l2)).clamp(-1.0, 1.0).acos();
    (upper, Quat::from_rotation_x(-bend))
}

/// The sword's turn in the chest's frame: its blade along `blade`, its (true) edge facing
/// `edge` (made perpendicular), the fist's back, towards the wrist, facing the other way.
fn sword_turn(blade: Vec3, edge: Vec3) -> Quat {
    let z = blade.normalize();
    let y = -(edge - z * edge.dot(z)).normalize();
    Quat::from_mat3(&Mat3::from_cols(y.cross(z), y, z))
}

/// Puts both fists on the greatsword: the right one's centre at `hilt` (in the chest's
/// frame), the left one LEFT_GRIP further down the grip; `release` (0..1) takes the left hand
/// off the grip and flings the arm out. `pole` is where the right elbow points (the left's
/// is mirrored).
fn hold(p: &mut Pose, hilt: Vec3, sword: Quat, pole: Vec3, release: f32) {
    let right = hilt - sword * FIST;
    let left = hilt - sword * (Vec3::Z * LEFT_GRIP) - sword * FIST;
    for (up, fore, hand, wrist, side) in
        [(UPPER_ARM_R, FOREARM_R, HAND_R, right, -1.0f32), (UPPER_ARM_L, FOREARM_L, HAND_L, left, 1.0)]
    {
        let (q_up, q_fore) = reach(Vec3::from(BONES[up].2), wrist, Vec3::new(-side * pole.x, pole.y, pole.z));
        p.rot[up] = q_up;
        p.rot[fore] = q_fore;
        p.rot[hand] = (q_up * q_fore).inverse() * sword;
    }
    if release > 0.0 {
        let free =
            [Quat::from_rotation_z(1.0) * Quat::from_rotation_x(-0.4), Quat::from_rotation_x(-0.6), Quat::IDENTITY];
        for (j, f) in [UPPER_ARM_L, FOREARM_L, HAND_L].into_iter().zip(free) {
            p.rot[j] = p.rot[j].slerp(f, release);
        }
    }
}

/// How a key is reached from the one before: eased in and out, or as the first or second
/// half of one eased move through it (no stop at the key: a strike's middle).
#[derive(Clone, Copy)]
enum Ease {
    Smooth,
    Into,
    OutOf,
}

/// A key pose of the sentinel at `t` seconds of its clip.
#[derive(Clone, Copy)]
struct Key {
    t: f32,
    ease: Ease,
    /// The hips' offset, and the turns (x, y, z about the joint's axes, applied y, x, z) of
    /// the hips, spine, chest and head.
    hips: Vec3,
    pelvis: Vec3,
    spine: Vec3,
    chest: Vec3,
    head: Vec3,
    /// Thigh and shin pitch (left, right; negative swings a thigh forward, positive bends a
    /// knee), and how far the thighs spread apart.
    thigh: [f32; 2],
    shin: [f32; 2],
    spread: f32,
    /// The right fist in the chest's frame, where the blade points and its edge faces, and
    /// where the right elbow points.
    hilt: Vec3,
    blade: Vec3,
    edge: Vec3,
    elbow: Vec3,
    /// The left hand off the grip (0..1).
    release: f32,
}

/// The guard: left foot forward, the hips turned a little to the sword's side, the greatsword
/// before the belly, its point up and forward over a man's head.
const GUARD: Key = Key {
    t: 0.0,
    ease: Ease::Smooth,
    hips: Vec3::new(0.0, -0.035, 0.0),
    pelvis: Vec3::new(0.0, -0.2, 0.0),
    spine: Vec3::new(0.04, 0.06, 0.0),
    chest: Vec3::new(0.0, 0.08, 0.0),
    head: Vec3::new(0.0, 0.06, 0.0),
    thigh: [-0.22, 0.18],
    shin: [0.28, 0.3],
    spread: 0.07,
    hilt: Vec3::new(-0.03, 1.1, 0.3),
    blade: Vec3::new(0.12, 0.6, 0.79),
    edge: Vec3::new(0.0, -0.79, 0.6),
    elbow: Vec3::new(1.0, -0.3, -0.6),
    release: 0.0,
};

impl Key {
    fn lerp(&self, b: &Key, f: f32) -> Key {
        let l = |x: f32, y: f32| x + (y - x) * f;
        Key {
            t: l(self.t, b.t),
            ease: b.ease,
            hips: self.hips.lerp(b.hips, f),
            pelvis: self.pelvis.lerp(b.pelvis, f),
            spine: self.spine.lerp(b.spine, f),
            chest: self.chest.lerp(b.chest, f),
            head: self.head.lerp(b.head, f),
            thigh: [l(self.thigh[0], b.thigh[0]), l(self.thigh[1], b.thigh[1])],
            shin: [l(self.shin[0], b.shin[0]), l(self.shin[1], b.shin[1])],
            spread: l(self.spread, b.spread),
            hilt: self.hilt.lerp(b.hilt, f),
            blade: self.blade,
            edge: self.edge,
            elbow: self.elbow.lerp(b.elbow, f),
            release: l(self.release, b.release),
        }
    }

    fn sword(&self) -> Quat {
        sword_turn(self.blade, self.edge)
    }

    /// The body's pose (the arms left at rest).
    fn body(&self) -> Pose {
        let mut p = Pose::rest();
        for (j, r) in [(HIPS, self.pelvis), (SPINE, self.spine), (CHEST, self.chest), (HEAD, self.head)] {
            p.y(j, r.y).x(j, r.x).z(j, r.z);
        }
        p.z(THIGH_L, self.spread).x(THIGH_L, self.thigh[0]).x(SHIN_L, self.shin[0]);
        p.z(THIGH_R, -self.spread).x(THIGH_R, self.thigh[1]).x(SHIN_R, self.shin[1]);
        p.hips = self.hips;
        p
    }

    fn pose(&self, sword: Quat) -> Pose {
        let mut p = self.body();
        hold(&mut p, self.hilt, sword, self.elbow, self.release);
        p
    }
}

/// The pose at `t` between the keys (the first at 0, the last at the clip's end).
fn play(keys: &[Key], t: f32) -> Pose {
    let i = keys.iter().rposition(|k| k.t <= t).unwrap_or(0).min(keys.len() - 2);
    let (a, b) = (&keys[i], &keys[i + 1]);
    let u = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
    let f = match b.ease {
        Ease::Smooth => smooth(u),
        Ease::Into => 2.0 * smooth(0.5 * u),
        Ease::OutOf => 2.0 * smooth(0.5 + 0.5 * u) - 1.0,
    };
    a.lerp(b, f).pose(a.sword().slerp(b.sword(), f))
}

fn sentinel_idle(t: f32, len: f32) -> Pose {
    let s = (t / len * TAU).sin();
    let mut k = GUARD;
    k.hips.y += 0.006 * s;
    k.chest.x += 0.02 * s;
    k.head.x -= 0.015 * s;
    k.hilt.y += 0.008 * s;
    k.pose(k.sword())
}

/// Walking and running: the legs and the body's sway of `gait`, the sword held in guard
/// (walking) or slanted across the chest, point up (running).
fn sentinel_gait(t: f32, len: f32, stride: f32, lean: f32, carry: &Key) -> Pose {
    let mut p = gait(t, len, stride, lean);
    let bob = (t / len * TAU * 2.0).sin();
    hold(&mut p, carry.hilt + Vec3::Y * 0.01 * bob, carry.sword(), carry.elbow, 0.0);
    p
}

fn sentinel_walk(t: f32, len: f32) -> Pose {
    sentinel_gait(t, len, 0.4, 0.06, &GUARD)
}

fn sentinel_run(t: f32, len: f32) -> Pose {
    let carry = Key {
        hilt: Vec3::new(0.02, 1.2, 0.3),
        blade: Vec3::new(0.45, 0.85, 0.15),
        edge: Vec3::new(0.0, 0.0, 1.0),
        ..GUARD
    };
    sentinel_gait(t, len, 0.7, 0.22, &carry)
}

/// The sweep (1.0 s): the sword drawn back to the right side (to 0.45), a horizontal strike
/// across the front to the left (0.45-0.65), the follow-through and back to guard.
const SWEEP: &[Key] = &[
    GUARD,
    Key {
        t: 0.45,
        hips: Vec3::new(0.0, -0.05, -0.04),
        pelvis: Vec3::new(0.0, -0.4, 0.0),
        spine: Vec3::new(0.05, -0.2, 0.0),
        chest: Vec3::new(0.0, -0.3, 0.0),
        head: Vec3::new(0.0, 0.55, 0.0),
        thigh: [-0.3, 0.25],
        shin: [0.35, 0.3],
        spread: 0.1,
        hilt: Vec3::new(-0.1, 1.2, 0.22),
        blade: Vec3::new(-0.95, 0.25, 0.2),
        edge: Vec3::new(0.2, 0.0, 0.95),
        ..GUARD
    },
    Key {
        t: 0.55,
        ease: Ease::Into,
        hips: Vec3::new(0.0, -0.07, 0.05),
        pelvis: Vec3::new(0.0, 0.0, 0.0),
        spine: Vec3::new(0.1, 0.0, 0.0),
        chest: Vec3::new(0.0, 0.05, 0.0),
        head: Vec3::new(0.0, 0.0, 0.0),
        thigh: [-0.38, 0.3],
        shin: [0.42, 0.25],
        spread: 0.1,
        hilt: Vec3::new(0.0, 1.18, 0.4),
        blade: Vec3::new(0.0, 0.02, 1.0),
        edge: Vec3::new(1.0, 0.0, 0.0),
        ..GUARD
    },
    Key {
        t: 0.65,
        ease: Ease::OutOf,
        hips: Vec3::new(0.0, -0.09, 0.1),
        pelvis: Vec3::new(0.0, 0.35, 0.0),
        spine: Vec3::new(0.15, 0.2, 0.0),
        chest: Vec3::new(0.0, 0.3, 0.0),
        head: Vec3::new(0.0, -0.5, 0.0),
        thigh: [-0.45, 0.35],
        shin: [0.5, 0.2],
        spread: 0.1,
        hilt: Vec3::new(0.0, 1.17, 0.3),
        blade: Vec3::new(0.78, -0.1, 0.62),
        edge: Vec3::new(0.62, 0.0, -0.78),
        ..GUARD
    },
    Key {
        t: 0.8,
        hips: Vec3::new(0.0, -0.08, 0.09),
        pelvis: Vec3::new(0.0, 0.3, 0.0),
        spine: Vec3::new(0.13, 0.15, 0.0),
        chest: Vec3::new(0.0, 0.25, 0.0),
        head: Vec3::new(0.0, -0.45, 0.0),
        thigh: [-0.42, 0.33],
        shin: [0.48, 0.22],
        spread: 0.1,
        hilt: Vec3::new(0.0, 1.16, 0.3),
        blade: Vec3::new(0.78, -0.3, 0.55),
        edge: Vec3::new(0.55, 0.0, -0.78),
        ..GUARD
    },
    Key { t: 1.0, ..GUARD },
];

/// The cleave (1.4 s): the sword raised slowly overhead (to 0.75, the telegraph), struck down
/// in front (0.75-0.95), its point in the ground, then back to guard.
const CLEAVE: &[Key] = &[
    GUARD,
    Key {
        t: 0.55,
        hips: Vec3::new(0.0, -0.02, -0.05),
        pelvis: Vec3::new(0.0, -0.1, 0.0),
        spine: Vec3::new(-0.1, 0.0, 0.0),
        chest: Vec3::new(-0.08, 0.0, 0.0),
        head: Vec3::new(0.12, 0.05, 0.0),
        thigh: [-0.3, 0.28],
        shin: [0.25, 0.3],
        hilt: Vec3::new(-0.02, 1.84, 0.08),
        blade: Vec3::new(0.0, 0.88, -0.47),
        edge: Vec3::new(0.0, 0.47, 0.88),
        elbow: Vec3::new(1.0, 0.0, 0.6),
        ..GUARD
    },
    Key {
        t: 0.75,
        hips: Vec3::new(0.0, -0.02, -0.07),
        pelvis: Vec3::new(0.0, -0.1, 0.0),
        spine: Vec3::new(-0.14, 0.0, 0.0),
        chest: Vec3::new(-0.1, 0.0, 0.0),
        head: Vec3::new(0.16, 0.05, 0.0),
        thigh: [-0.32, 0.3],
        shin: [0.25, 0.32],
        hilt: Vec3::new(-0.02, 1.87, 0.05),
        blade: Vec3::new(0.0, 0.8, -0.6),
        edge: Vec3::new(0.0, 0.6, 0.8),
        elbow: Vec3::new(1.0, 0.0, 0.6),
        ..GUARD
    },
    Key {
        t: 0.85,
        ease: Ease::Into,
        hips: Vec3::new(0.0, -0.08, 0.04),
        pelvis: Vec3::new(0.0, -0.05, 0.0),
        spine: Vec3::new(0.15, 0.0, 0.0),
        chest: Vec3::new(0.05, 0.0, 0.0),
        head: Vec3::new(-0.05, 0.0, 0.0),
        thigh: [-0.5, 0.32],
        shin: [0.55, 0.38],
        hilt: Vec3::new(-0.02, 1.6, 0.4),
        blade: Vec3::new(0.0, 0.55, 0.83),
        edge: Vec3::new(0.0, -0.83, 0.55),
        elbow: Vec3::new(1.0, -0.2, 0.0),
        ..GUARD
    },
    Key {
        t: 0.95,
        ease: Ease::OutOf,
        hips: Vec3::new(0.0, -0.16, 0.12),
        pelvis: Vec3::new(0.0, 0.0, 0.0),
        spine: Vec3::new(0.42, 0.0, 0.0),
        chest: Vec3::new(0.15, 0.0, 0.0),
        head: Vec3::new(-0.35, 0.0, 0.0),
        thigh: [-0.75, 0.35],
        shin: [0.95, 0.45],
        hilt: Vec3::new(0.0, 1.15, 0.33),
        blade: Vec3::new(0.0, -0.39, 0.92),
        edge: Vec3::new(0.0, -0.92, -0.39),
        elbow: Vec3::new(1.0, -0.3, -0.4),
        ..GUARD
    },
    Key {
        t: 1.1,
        hips: Vec3::new(0.0, -0.17, 0.12),
        pelvis: Vec3::new(0.0, 0.0, 0.0),
        spine: Vec3::new(0.44, 0.0, 0.0),
        chest: Vec3::new(0.16, 0.0, 0.0),
        head: Vec3::new(-0.35, 0.0, 0.0),
        thigh: [-0.76, 0.36],
        shin: [0.97, 0.46],
        hilt: Vec3::new(0.0, 1.14, 0.33),
        blade: Vec3::new(0.0, -0.4, 0.92),
        edge: Vec3::new(0.0, -0.92, -0.4),
        elbow: Vec3::new(1.0, -0.3, -0.4),
        ..GUARD
    },
    Key { t: 1.4, ..GUARD },
];

/// The thrust (1.3 s): the sword drawn back low at the right hip (to 0.55), a lunge with the
/// point (0.55-0.8), and back to guard.
const THRUST: &[Key] = &[
    GUARD,
    Key {
        t: 0.55,
        hips: Vec3::new(0.0, -0.1, -0.16),
        pelvis: Vec3::new(0.0, -0.2, 0.0),
        spine: Vec3::new(0.1, -0.1, 0.0),
        chest: Vec3::new(0.0, -0.1, 0.0),
        head: Vec3::new(0.0, 0.35, 0.0),
        thigh: [-0.42, 0.35],
        shin: [0.6, 0.5],
        spread: 0.1,
        hilt: Vec3::new(-0.02, 1.1, 0.08),
        blade: Vec3::new(0.39, 0.08, 0.92),
        edge: Vec3::new(0.0, -1.0, 0.0),
        ..GUARD
    },
    Key {
        t: 0.8,
        hips: Vec3::new(0.0, -0.15, 0.3),
        pelvis: Vec3::new(0.0, 0.05, 0.0),
        spine: Vec3::new(0.3, 0.0, 0.0),
        chest: Vec3::new(0.05, 0.05, 0.0),
        head: Vec3::new(-0.25, -0.05, 0.0),
        thigh: [-0.75, 0.5],
        shin: [0.75, 0.15],
        spread: 0.1,
        hilt: Vec3::new(-0.04, 1.3, 0.42),
        blade: Vec3::new(0.02, 0.15, 1.0),
        edge: Vec3::new(0.0, -1.0, 0.0),
        ..GUARD
    },
    Key {
        t: 0.95,
        hips: Vec3::new(0.0, -0.14, 0.27),
        pelvis: Vec3::new(0.0, 0.05, 0.0),
        spine: Vec3::new(0.27, 0.0, 0.0),
        chest: Vec3::new(0.05, 0.05, 0.0),
        head: Vec3::new(-0.22, -0.05, 0.0),
        thigh: [-0.72, 0.48],
        shin: [0.74, 0.17],
        spread: 0.1,
        hilt: Vec3::new(-0.04, 1.27, 0.4),
        blade: Vec3::new(0.02, 0.15, 1.0),
        edge: Vec3::new(0.0, -1.0, 0.0),
        ..GUARD
    },
    Key { t: 1.3, ..GUARD },
];

/// A flinch (0.6 s): the head and chest jerk back, the sword lifts.
const FLINCH: &[Key] = &[
    GUARD,
    Key {
        t: 0.12,
        hips: Vec3::new(0.0, -0.05, -0.06),
        spine: Vec3::new(-0.1, 0.06, 0.0),
        chest: Vec3::new(-0.12, 0.1, 0.04),
        head: Vec3::new(-0.3, 0.1, 0.05),
        hilt: Vec3::new(-0.03, 1.16, 0.26),
        blade: Vec3::new(0.05, 0.6, 0.8),
        edge: Vec3::new(0.0, -0.8, 0.6),
        ..GUARD
    },
    Key { t: 0.6, ..GUARD },
];

/// The stagger (1.2 s, a parry or a broken guard): thrown back a step, head back, the sword
/// flung up and off to the right with the left hand off it; a wobble; the guard again.
const STAGGER_POSE: Key = Key {
    t: 0.2,
    hips: Vec3::new(0.0, -0.1, -0.24),
    pelvis: Vec3::new(-0.15, 0.25, 0.04),
    spine: Vec3::new(-0.3, 0.1, 0.05),
    chest: Vec3::new(-0.22, 0.25, 0.0),
    head: Vec3::new(-0.45, 0.0, 0.12),
    thigh: [-0.4, 0.5],
    shin: [0.3, 0.65],
    spread: 0.1,
    hilt: Vec3::new(-0.12, 1.62, 0.14),
    blade: Vec3::new(-0.35, 0.75, -0.55),
    edge: Vec3::new(0.0, 0.55, 0.75),
    elbow: Vec3::new(1.0, 0.0, 0.3),
    release: 1.0,
    ..GUARD
};
const STAGGER: &[Key] = &[
    GUARD,
    STAGGER_POSE,
    Key {
        t: 0.45,
        hips: Vec3::new(0.0, -0.08, -0.2),
        spine: Vec3::new(-0.2, 0.05, 0.03),
        head: Vec3::new(-0.3, -0.05, 0.08),
        hilt: Vec3::new(-0.12, 1.55, 0.16),
        ..STAGGER_POSE
    },
    Key {
        t: 0.65,
        hips: Vec3::new(0.0, -0.1, -0.24),
        spine: Vec3::new(-0.26, 0.1, 0.05),
        head: Vec3::new(-0.38, 0.05, 0.12),
        ..STAGGER_POSE
    },
    Key {
        t: 0.9,
        hips: Vec3::new(0.0, -0.07, -0.1),
        pelvis: Vec3::new(-0.05, 0.0, 0.0),
        spine: Vec3::new(-0.05, 0.06, 0.0),
        chest: Vec3::new(-0.05, 0.1, 0.0),
        head: Vec3::new(-0.1, 0.05, 0.0),
        thigh: [-0.3, 0.3],
        shin: [0.3, 0.4],
        hilt: Vec3::new(-0.05, 1.25, 0.26),
        blade: Vec3::new(0.0, 0.65, 0.76),
        edge: Vec3::new(0.0, -0.76, 0.65),
        elbow: GUARD.elbow,
        release: 0.0,
        ..STAGGER_POSE
    },
    Key { t: 1.2, ..GUARD },
];

/// The sentinel's death (2.5 s): a jolt, down on one knee leaning on the sword planted point
/// down, the head sinks, then it topples forward and lies face down, the sword out to the side.
const KNEEL: Key = Key {
    t: 1.0,
    hips: Vec3::new(0.0, -0.42, 0.02),
    pelvis: Vec3::new(0.0, -0.1, 0.0),
    spine: Vec3::new(0.25, 0.0, 0.0),
    chest: Vec3::new(0.1, 0.0, 0.0),
    head: Vec3::new(0.35, 0.0, 0.0),
    thigh: [-1.4, 0.05],
    shin: [1.35, 1.55],
    spread: 0.08,
    hilt: Vec3::new(0.0, 1.56, 0.36),
    blade: Vec3::new(0.0, -0.85, 0.53),
    edge: Vec3::new(0.0, 0.0, 1.0),
    ..GUARD
};
const DEATH: &[Key] = &[
    GUARD,
    Key {
        t: 0.35,
        hips: Vec3::new(0.0, -0.08, -0.12),
        spine: Vec3::new(-0.2, 0.05, 0.0),
        chest: Vec3::new(-0.15, 0.1, 0.0),
        head: Vec3::new(-0.4, 0.0, 0.1),
        hilt: Vec3::new(-0.05, 1.3, 0.22),
        blade: Vec3::new(0.0, 0.8, 0.6),
        edge: Vec3::new(0.0, -0.6, 0.8),
        release: 0.4,
        ..GUARD
    },
    KNEEL,
    Key { t: 1.5, head: Vec3::new(0.55, 0.0, 0.1), spine: Vec3::new(0.3, 0.0, 0.0), ..KNEEL },
    Key {
        t: 2.2,
        hips: Vec3::new(0.0, -0.8, 0.4),
        pelvis: Vec3::new(1.45, 0.0, 0.1),
        spine: Vec3::new(0.05, 0.0, 0.0),
        chest: Vec3::new(0.05, 0.0, 0.0),
        head: Vec3::new(-0.2, 0.5, 0.0),
        thigh: [0.0, 0.05],
        shin: [0.05, 0.0],
        spread: 0.12,
        hilt: Vec3::new(-0.62, 1.35, 0.12),
        blade: Vec3::new(-0.25, 0.95, 0.05),
        edge: Vec3::new(-1.0, 0.0, 0.0),
        elbow: Vec3::new(0.0, -0.2, -1.0),
        release: 1.0,
        ..GUARD
    },
    Key {
        t: 2.5,
        hips: Vec3::new(0.0, -0.81, 0.4),
        pelvis: Vec3::new(1.5, 0.0, 0.1),
        spine: Vec3::new(0.05, 0.0, 0.0),
        chest: Vec3::new(0.05, 0.0, 0.0),
        head: Vec3::new(-0.2, 0.55, 0.0),
        thigh: [0.0, 0.05],
        shin: [0.05, 0.0],
        spread: 0.12,
        hilt: Vec3::new(-0.62, 1.35, 0.12),
        blade: Vec3::new(-0.25, 0.95, 0.05),
        edge: Vec3::new(-1.0, 0.0, 0.0),
        elbow: Vec3::new(0.0, -0.2, -1.0),
        release: 1.0,
        ..GUARD
    },
];

fn sweep(t: f32, _: f32) -> Pose {
    play(SWEEP, t)
}
fn cleave(t: f32, _: f32) -> Pose {
    play(CLEAVE, t)
}
fn thrust(t: f32, _: f32) -> Pose {
    play(THRUST, t)
}
fn sentinel_hit(t: f32, _: f32) -> Pose {
    play(FLINCH, t)
}
fn stagger(t: f32, _: f32) -> Pose {
    play(STAGGER, t)
}
fn sentinel_death(t: f32, _: f32) -> Pose {
    play(DEATH, t)
}

/// The sentinel's clips; the attacks' windows (wind-up, strike) are what the game's attack
/// tables time against, and the key poses above are placed on them.
const SENTINEL_CLIPS: &[ClipDef] = &[
    ClipDef { name: "idle", length: 3.0, pose: sentinel_idle },
    ClipDef { name: "walk", length: 1.6, pose: sentinel_walk },
    ClipDef { name: "run", length: 1.0, pose: sentinel_run },
    ClipDef { name: "sweep", length: 1.0, pose: sweep },
    ClipDef { name: "cleave", length: 1.4, pose: cleave },
    ClipDef { name: "thrust", length: 1.3, pose: thrust },
    ClipDef { name: "hit", length: 0.6, pose: sentinel_hit },
    ClipDef { name: "stagger", length: 1.2, pose: stagger },
    ClipDef { name: "death", length: 2.5, pose: sentinel_death },
];

/// Materials a figure is dressed in.
struct Dress {
    cloth: usize,
    metal: usize,
    wood: usize,
    leather: usize,
    skin: usize,
    /// Emissive eyes (the boss) or eye slit (the sentinel).
    glow: usize,
}

/// Which figure, with its size and build.
#[derive(Clone, Copy, PartialEq)]
pub enum Figure {
    Hero,
    Soldier,
    Boss,
    Sentinel,
}

impl Figure {
    pub const ALL: [Figure; 4] = [Figure::Hero, Figure::Soldier, Figure::Boss, Figure::Sentinel];

    pub fn name(self) -> &'static str {
        match self {
            Figure::Hero => "hero",
            Figure::Soldier => "soldier",
            Figure::Boss => "boss",
            Figure::Sentinel => "sentinel",
        }
    }

    /// Uniform scale of the skeleton, and extra girth of the body parts.
    fn build(self) -> (f32, f32) {
        match self {
            Figure::Hero => (1.0, 1.0),
            Figure::Soldier => (1.02, 1.1),
            Figure::Boss => (2.6, 1.5),
            Figure::Sentinel => (1.35, 1.25),
        }
    }

    fn clips(self) -> &'static [ClipDef] {
        match self {
            Figure::Hero => HERO_CLIPS,
            Figure::Soldier => SOLDIER_CLIPS,
            Figure::Boss => BOSS_CLIPS,
            Figure::Sentinel => SENTINEL_CLIPS,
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
        Figure::Sentinel => (d.metal, d.metal),
    };
    // The sentinel's plate is covered at the waist by its tabard.
    let waist = if fig == Figure::Sentinel { d.cloth } else { body };
    part(HIPS, waist, &|p| bx(p, Vec3::new(0.0, 0.98, 0.0), Vec3::new(0.16 * g, 0.09 * g, 0.1 * g)));
    part(SPINE, waist, &|p| bx(p, Vec3::new(0.0, 1.2, 0.0), Vec3::new(0.15 * g, 0.1 * g, 0.09 * g)));
    part(CHEST, armour, &|p| bx(p, Vec3::new(0.0, 1.42, 0.01), Vec3::new(0.2 * g, 0.13 * g, 0.12 * g)));
    if fig != Figure::Sentinel {
        part(HEAD, if fig == Figure::Boss { d.skin } else { armour }, &|p| {
            add_sphere(p, Vec3::new(0.0, 1.68, 0.0) * s, Vec3::new(0.11, 0.13, 0.12) * g, 12, 8);
        });
    }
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
        Figure::Sentinel => sentinel_parts(&mut part, s, g, d),
    }
    out
}

/// Adds a rigid part: (joint, material, what to append to its primitive).
type AddPart<'a> = dyn FnMut(usize, usize, &dyn Fn(&mut PrimitiveData)) + 'a;

/// The sentinel's own pieces: a great helm with a glowing eye slit, a gorget, layered
/// pauldrons, knee cops, a dark tabard over the plate, a belt, and the greatsword.
fn sentinel_parts(part: &mut AddPart, s: f32, g: f32, d: &Dress) {
    let q = Quat::IDENTITY;
    let tile = 0.4 * s;
    // The great helm: a drum with a low dome, a brow band, a flat face plate with the eye slit
    // and a breathing ridge below it (a T-shaped visor). Sized by the scale alone, not girth,
    // so the head stays in proportion.
    let c = Vec3::new(0.0, 1.68, 0.0) * s;
    part(HEAD, d.metal, &|p| {
        add_cylinder(p, Vec3::new(0.0, 1.545, 0.0) * s, 0.112 * s, 0.104 * s, 0.235 * s, 14, tile);
        add_sphere(p, Vec3::new(0.0, 1.78, 0.0) * s, Vec3::new(0.104, 0.032, 0.104) * s, 14, 4);
        add_cylinder(p, Vec3::new(0.0, 1.735, 0.0) * s, 0.117 * s, 0.116 * s, 0.022 * s, 14, tile);
        add_box(p, c + Vec3::new(0.0, -0.02, 0.095) * s, Vec3::new(0.085, 0.1, 0.025) * s, q, tile);
        add_box(p, c + Vec3::new(0.0, -0.045, 0.123) * s, Vec3::new(0.009, 0.05, 0.006) * s, q, tile);
    });
    part(HEAD, d.glow, &|p| {
        add_box(p, c + Vec3::new(0.0, 0.035, 0.121) * s, Vec3::new(0.066, 0.011, 0.004) * s, q, tile);
    });
    // The gorget, between the breastplate and the helm.
    part(CHEST, d.metal, &|p| add_cylinder(p, Vec3::new(0.0, 1.49, 0.0) * s, 0.115 * s, 0.1 * s, 0.075 * s, 14, tile));
    // The tabard: panels over the breastplate and the back plate (the waist is cloth already),
    // and flaps before and behind each thigh, hanging from the belt to above the knee.
    for side in [1.0f32, -1.0] {
        part(CHEST, d.cloth, &|p| {
            let z = 0.01 * s + side * (0.12 * g + 0.006 * s);
            add_box(p, Vec3::new(0.0, 1.42 * s - 0.035 * g, z), Vec3::new(0.11 * g, 0.095 * g, 0.006 * s), q, tile);
        });
    }
    for (thigh, side) in [(THIGH_L, 1.0f32), (THIGH_R, -1.0)] {
        part(thigh, d.cloth, &|p| {
            for face in [1.0f32, -1.0] {
                let at = Vec3::new(0.1 * side * s, 0.795 * s, face * (0.1 * g - 0.008 * s));
                add_box(p, at, Vec3::new(0.1 * s, 0.195 * s, 0.008 * s), q, tile);
            }
        });
        // A knee cop on the shin's top.
        part(thigh + 1, d.metal, &|p| {
            add_sphere(p, head(thigh + 1, s) + Vec3::new(0.0, 0.0, 0.04 * g), Vec3::splat(0.055 * g), 8, 4);
        });
    }
    part(HIPS, d.leather, &|p| {
        add_box(p, Vec3::new(0.0, 1.08 * s, 0.0), Vec3::new(0.163 * g, 0.028 * s, 0.103 * g), q, tile);
    });
    part(HIPS, d.metal, &|p| {
        add_box(p, Vec3::new(0.0, 1.08 * s, 0.103 * g), Vec3::new(0.035, 0.03, 0.008) * s, q, tile);
    });
    // Pauldrons: two lames under each shoulder guard, sloping outwards.
    for (up, side) in [(UPPER_ARM_L, 1.0f32), (UPPER_ARM_R, -1.0)] {
        part(up, d.metal, &|p| {
            for (k, drop) in [0.05f32, 0.095].iter().enumerate() {
                let at = head(up, s) + Vec3::new((0.035 + 0.012 * k as f32) * side * s, -drop * s, 0.0);
                let half = Vec3::new(0.07 - 0.01 * k as f32, 0.022, 0.085 - 0.008 * k as f32) * g;
                add_box(p, at, half, Quat::from_rotation_z(-0.35 * side), tile);
            }
        });
    }
    // The greatsword, in the right fist along its +Z: a long grip with room for both hands,
    // a pommel, a crossguard in the blade's plane, a broad blade and its point.
    let fist = head(HAND_R, s) + FIST * s;
    part(HAND_R, d.leather, &|p| {
        add_box(p, fist + Vec3::Z * GRIP_MID * s, Vec3::new(0.02, 0.02, GRIP_HALF) * s, q, 0.2);
    });
    part(HAND_R, d.metal, &|p| {
        add_sphere(p, fist + Vec3::Z * POMMEL * s, Vec3::new(0.036, 0.036, 0.03) * s, 8, 4);
        add_box(p, fist + Vec3::Z * 0.11 * s, Vec3::new(0.022, 0.17, 0.024) * s, q, 0.2);
        let blade_mid = (BLADE_START + BLADE_END) * 0.5;
        let half = Vec3::new(0.011, 0.045, (BLADE_END - BLADE_START) * 0.5) * s;
        add_box(p, fist + Vec3::Z * blade_mid * s, half, q, 0.2);
        add_point(p, fist + Vec3::Z * BLADE_END * s, half.x, half.y, (POINT - BLADE_END) * s);
    });
}

/// A blade's point: a four-sided pyramid from a `hx` by `hy` rectangle at `base` (facing
/// +Z) to an apex `len` further along +Z, with flat faces.
fn add_point(p: &mut PrimitiveData, base: Vec3, hx: f32, hy: f32, len: f32) {
    let apex = base + Vec3::Z * len;
    let corners = [Vec3::new(hx, hy, 0.0), Vec3::new(-hx, hy, 0.0), Vec3::new(-hx, -hy, 0.0), Vec3::new(hx, -hy, 0.0)];
    for k in 0..4 {
        let (a, b) = (base + corners[k], base + corners[(k + 1) % 4]);
        let n = (b - a).cross(apex - a).normalize();
        let first = p.positions.len() as u32;
        for v in [a, b, apex] {
            p.positions.push(v.to_array());
            p.normals.push(n.to_array());
            p.uvs.push([v.x * 4.0 + v.y * 4.0, v.z * 4.0]);
        }
        p.indices.extend_from_slice(&[first, first + 1, first + 2]);
    }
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
    // The sentinel's eye slit: a dimmer, cold glow.
    let mut visor = MaterialDesc::plain("visor", [0.02, 0.03, 0.05], 0.0, 0.5);
    visor.emissive = [0.3, 0.62, 1.0];
    visor.emissive_strength = 1.8;
    let visor = if fig == Figure::Sentinel { w.material(&visor) } else { usize::MAX };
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
        Figure::Sentinel => Dress {
            glow: visor,
            cloth: textured(textures::cloth("tabard", size, Vec3::new(0.045, 0.03, 0.065)), [1.0; 3]),
            metal: textured(textures::metal(size, 0.15), [0.62, 0.64, 0.72]),
            wood: usize::MAX,
            leather: textured(textures::cloth("leather", size, Vec3::new(0.06, 0.045, 0.035)), [1.0; 3]),
            skin: usize::MAX,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Each joint's position and turn in the rest skeleton's model space (1.8 m figure).
    fn world(p: &Pose) -> [(Vec3, Quat); 16] {
        let mut out = [(Vec3::ZERO, Quat::IDENTITY); 16];
        for j in 0..BONES.len() {
            let rest = Vec3::from(BONES[j].2);
            out[j] = match BONES[j].1 {
                None => (rest, p.rot[j]),
                Some(parent) => {
                    let (at, turn) = out[parent];
                    let mut local = rest - Vec3::from(BONES[parent].2);
                    if j == HIPS {
                        local += p.hips;
                    }
                    (at + turn * local, turn * p.rot[j])
                }
            };
        }
        out
    }

    fn clip(name: &str) -> &'static ClipDef {
        SENTINEL_CLIPS.iter().find(|c| c.name == name).unwrap()
    }

    /// The sword's point, in metres of the sentinel (its scale applied).
    fn point(p: &Pose) -> Vec3 {
        let (at, turn) = world(p)[HAND_R];
        (at + turn * (FIST + Vec3::Z * POINT)) * Figure::Sentinel.build().0
    }

    /// How far the left fist is from its place on the grip, and how far its turn is from the
    /// right fist's (rest-skeleton metres, radians).
    fn grip_error(p: &Pose) -> (f32, f32) {
        let w = world(p);
        let fist = |j: usize| w[j].0 + w[j].1 * FIST;
        let want = fist(HAND_R) + w[HAND_R].1 * (Vec3::NEG_Z * LEFT_GRIP);
        (fist(HAND_L).distance(want), w[HAND_L].1.angle_between(w[HAND_R].1))
    }

    /// The hero's shield (on the left forearm, as `parts` makes it): its centre, and the way
    /// its face looks.
    fn shield(p: &Pose) -> (Vec3, Vec3) {
        let (at, turn) = world(p)[FOREARM_L];
        let mid = (Vec3::from(BONES[HAND_L].2) - Vec3::from(BONES[FOREARM_L].2)) * 0.5;
        (at + turn * (mid + Vec3::X * 0.09), turn * Vec3::X)
    }

    /// The block: the shield up before the chest and the face and looking ahead, the body
    /// crouched and leaning in, the sword drawn back behind the shield with its point up, the
    /// feet on the ground; it breathes, and its loop joins.
    #[test]
    fn the_heros_block_holds_the_shield_up_and_loops() {
        let c = HERO_CLIPS.iter().find(|c| c.name == "block").unwrap();
        assert_eq!(c.length, 1.0);
        let (first, last) = ((c.pose)(0.0, c.length), (c.pose)(c.length, c.length));
        let same = first.rot.iter().zip(&last.rot).all(|(x, y)| x.abs_diff_eq(*y, 1e-4) || x.abs_diff_eq(-*y, 1e-4));
        assert!(same && first.hips.abs_diff_eq(last.hips, 1e-4), "the block's loop does not join");
        let mut breath: f32 = 0.0;
        for k in 0..=30 {
            let t = k as f32 / 30.0 * c.length;
            let p = (c.pose)(t, c.length);
            assert!(p.rot.iter().all(|q| q.is_finite() && q.is_normalized()), "at {t}");
            let w = world(&p);
            let (centre, face) = shield(&p);
            breath = breath.max(centre.distance(shield(&first).0));
            // The head sphere's centre: 1.68 m up in the rest pose.
            let head = w[HEAD].0 + w[HEAD].1 * Vec3::new(0.0, 0.12, 0.0);
            assert!(head.y < 1.66 && head.z > 0.04, "at {t}: not crouched and leaning in, the head at {head}");
            assert!(
                centre.z > head.z + 0.25 && centre.x.abs() < 0.1 && centre.y > w[CHEST].0.y + 0.05,
                "at {t}: the shield at {centre} is not before the chest"
            );
            assert!(centre.y + 0.27 > head.y, "at {t}: the shield's rim at {} is below the face", centre.y + 0.27);
            assert!(face.z > 0.95, "at {t}: the shield faces {face}");
            let fist = w[HAND_R].0 + w[HAND_R].1 * FIST;
            let blade = w[HAND_R].1 * Vec3::Z;
            assert!(fist.z < centre.z - 0.3 && fist.x < -0.2, "at {t}: the sword hand at {fist}");
            assert!(blade.y > 0.5 && blade.z > 0.2, "at {t}: the blade points {blade}");
            for (j, side) in [(SHIN_L, 1.0f32), (SHIN_R, -1.0)] {
                let lowest = [(-0.06f32, -0.07f32), (0.06, -0.07), (-0.06, 0.17), (0.06, 0.17)]
                    .map(|(x, z)| (w[j].0 + w[j].1 * (Vec3::new(0.1 * side + x, 0.0, z) - Vec3::from(BONES[j].2))).y)
                    .into_iter()
                    .fold(f32::INFINITY, f32::min);
                assert!(lowest.abs() < 0.015, "at {t}: a foot's sole is at {lowest} m");
            }
        }
        assert!(breath > 0.004 && breath < 0.03, "the shield moves {breath} m as the hero breathes");
    }

    /// The sentinel's own shapes (the point, the helm, the tabard) wind counter-clockwise seen
    /// from the side their normals face, as glTF's front faces do.
    #[test]
    fn the_sentinels_parts_wind_outwards() {
        let d = Dress { cloth: 0, metal: 1, wood: usize::MAX, leather: 2, skin: usize::MAX, glow: 3 };
        let (scale, girth) = Figure::Sentinel.build();
        for (joint, p, _) in parts(Figure::Sentinel, scale, girth, &d) {
            for t in p.indices.chunks(3) {
                let v = |i: u32| Vec3::from(p.positions[i as usize]);
                let n: Vec3 = t.iter().map(|i| Vec3::from(p.normals[*i as usize])).sum();
                let face = (v(t[1]) - v(t[0])).cross(v(t[2]) - v(t[0]));
                assert!(face.length() > 1e-9 && face.dot(n) > 0.0, "joint {joint}: triangle {t:?}");
            }
        }
    }

    #[test]
    fn the_sentinel_holds_its_sword_in_both_hands() {
        for c in SENTINEL_CLIPS {
            for k in 0..=(c.length * 60.0).round() as usize {
                let t = k as f32 / 60.0;
                let p = (c.pose)(t, c.length);
                assert!(p.rot.iter().all(|q| q.is_finite() && q.is_normalized()), "{} at {t}", c.name);
                // The stagger and the death let go with the left hand.
                let letting_go = (c.name == "stagger" && t > 0.0 && t < 0.9) || (c.name == "death" && t > 0.0);
                if !letting_go {
                    let (e, a) = grip_error(&p);
                    assert!(e < 0.01 && a < 0.01, "{} at {t}: the left fist is {e} m and {a} rad off the grip", c.name);
                }
            }
        }
    }

    #[test]
    fn the_sentinels_loops_join_and_its_attacks_start_and_end_in_guard() {
        let same = |a: &Pose, b: &Pose| {
            a.rot.iter().zip(&b.rot).all(|(x, y)| x.abs_diff_eq(*y, 1e-4) || x.abs_diff_eq(-*y, 1e-4))
        };
        for c in SENTINEL_CLIPS.iter().filter(|c| c.name != "death") {
            let (a, b) = ((c.pose)(0.0, c.length), (c.pose)(c.length, c.length));
            assert!(same(&a, &b) && a.hips.abs_diff_eq(b.hips, 1e-4), "{}: the end is not the start", c.name);
        }
        let guard = sentinel_idle(0.0, 3.0);
        for name in ["sweep", "cleave", "thrust", "hit", "stagger"] {
            let c = clip(name);
            assert!(same(&(c.pose)(0.0, c.length), &guard), "{name} does not start in guard");
        }
    }

    /// The sword's point moves fastest inside each attack's strike, and is far slower in the
    /// wind-up: the game's attack windows are timed on these clips.
    #[test]
    fn the_sentinels_strikes_land_in_their_windows() {
        // (clip, strike start and end, least mean speed of the point in the strike and least
        // ratio to the wind-up's: a thrust's point travels less than a swing's).
        let attacks =
            [("sweep", 0.45, 0.65, 8.0, 3.0), ("cleave", 0.75, 0.95, 8.0, 3.0), ("thrust", 0.55, 0.8, 4.0, 2.5)];
        for (name, wind, strike, least, ratio) in attacks {
            let c = clip(name);
            let dt = 1.0 / 120.0;
            let speeds: Vec<(f32, f32)> = (0..(c.length / dt) as usize)
                .map(|k| {
                    let t = k as f32 * dt;
                    let a = point(&(c.pose)(t, c.length));
                    let b = point(&(c.pose)(t + dt, c.length));
                    (t + dt * 0.5, a.distance(b) / dt)
                })
                .collect();
            let fastest = speeds.iter().fold((0.0, 0.0), |m, s| if s.1 > m.1 { *s } else { m });
            assert!(fastest.0 > wind && fastest.0 < strike, "{name}: fastest at {} s", fastest.0);
            let mean = |a: f32, b: f32| {
                let v: Vec<f32> = speeds.iter().filter(|s| s.0 > a && s.0 < b).map(|s| s.1).collect();
                v.iter().sum::<f32>() / v.len() as f32
            };
            let (windup, blow) = (mean(0.0, wind), mean(wind, strike));
            assert!(
                blow > ratio * windup,
                "{name}: the strike ({blow} m/s) is not much faster than the wind-up ({windup})"
            );
            assert!(blow > least, "{name}: the strike's point moves at {blow} m/s");
        }
        // The cleave: the point high over the head at the end of the raise, in the ground after.
        let c = clip("cleave");
        assert!(point(&(c.pose)(0.75, c.length)).y > 3.0);
        for t in [0.95, 1.0, 1.1] {
            let y = point(&(c.pose)(t, c.length)).y;
            assert!(y < 0.05 && y > -0.25, "the cleave's point at {t} s is at {y} m");
        }
    }
}
