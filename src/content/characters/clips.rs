//! The humanoid clips, as closed-form poses of time: idling, walking and running, the hero's
//! roll, combo and guard behind the shield, hit reactions and deaths, and the boss's leap,
//! swipe and scream; the clip lists of the hero, the soldier and the boss.

use std::f32::consts::{PI, TAU};

use glam::{Quat, Vec3};

use super::arms::reach;
use super::skeleton::*;

/// A clip: name, length in seconds, and the pose at each time.
pub(super) struct ClipDef {
    pub(super) name: &'static str,
    pub(super) length: f32,
    pub(super) pose: fn(f32, f32) -> Pose,
}

pub(super) fn smooth(x: f32) -> f32 {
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

pub(super) fn gait(t: f32, len: f32, stride: f32, lean: f32) -> Pose {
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

pub(super) const HERO_CLIPS: &[ClipDef] = &[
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

pub(super) const SOLDIER_CLIPS: &[ClipDef] = &[
    ClipDef { name: "idle", length: 2.4, pose: idle },
    ClipDef { name: "walk", length: 1.1, pose: walk },
    ClipDef { name: "run", length: 0.7, pose: run },
    ClipDef { name: "attack", length: 0.9, pose: attack1 },
    ClipDef { name: "hit", length: 0.45, pose: hit },
    ClipDef { name: "death", length: 1.5, pose: death },
];

pub(super) const BOSS_CLIPS: &[ClipDef] = &[
    ClipDef { name: "idle", length: 3.0, pose: idle },
    ClipDef { name: "walk", length: 1.6, pose: walk },
    ClipDef { name: "run", length: 1.0, pose: run },
    ClipDef { name: "jump_attack", length: 2.0, pose: jump_attack },
    ClipDef { name: "swipe_attack", length: 1.2, pose: swipe_attack },
    ClipDef { name: "scream", length: 2.0, pose: scream },
    ClipDef { name: "hit", length: 0.6, pose: hit },
    ClipDef { name: "death", length: 2.5, pose: death },
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::content::characters::arms::FIST;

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
}
