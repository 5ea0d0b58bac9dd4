//! Arms solved onto what the hands hold: two-bone IK from the shoulder to a wrist, and both
//! fists put on the sentinel's greatsword (whose measures are here too).

use std::f32::consts::PI;

use glam::{Mat3, Quat, Vec3};

use super::skeleton::*;

/// Arm bones of the rest skeleton (1.8 m figure): shoulder to elbow, elbow to wrist.
const UPPER_ARM: f32 = 0.28;
const FOREARM: f32 = 0.25;
/// The fist's centre from its hand joint (the wrist), in the hand's frame; a sword's grip
/// runs through it along the hand's +Z.
pub(super) const FIST: Vec3 = Vec3::new(0.0, -0.05, 0.0);
/// How far towards the pommel from the right fist the left fist holds the grip.
pub(super) const LEFT_GRIP: f32 = 0.13;
/// The greatsword along its grip's axis from the right fist (rest-skeleton metres): the
/// pommel, the grip's middle and half length, where the blade starts and ends, the point.
pub(super) const POMMEL: f32 = -0.235;
pub(super) const GRIP_MID: f32 = -0.06;
pub(super) const GRIP_HALF: f32 = 0.15;
pub(super) const BLADE_START: f32 = 0.13;
pub(super) const BLADE_END: f32 = 0.93;
pub(super) const POINT: f32 = 1.04;

/// Two-bone IK in the chest's frame (rest-skeleton coordinates): the upper arm's rotation
/// (relative to the chest) and the forearm's (relative to the upper arm) that put the wrist
/// at `wrist`, the elbow bending out towards `pole`. Rest bones hang along -Y and the elbow
/// bends about the forearm's X, as `p.x(FOREARM_*, negative)` bends it in the other clips.
pub(super) fn reach(shoulder: Vec3, wrist: Vec3, pole: Vec3) -> (Quat, Quat) {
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
pub(super) fn sword_turn(blade: Vec3, edge: Vec3) -> Quat {
    let z = blade.normalize();
    let y = -(edge - z * edge.dot(z)).normalize();
    Quat::from_mat3(&Mat3::from_cols(y.cross(z), y, z))
}

/// Puts both fists on the greatsword: the right one's centre at `hilt` (in the chest's
/// frame), the left one LEFT_GRIP further down the grip; `release` (0..1) takes the left hand
/// off the grip and flings the arm out. `pole` is where the right elbow points (the left's
/// is mirrored).
pub(super) fn hold(p: &mut Pose, hilt: Vec3, sword: Quat, pole: Vec3, release: f32) {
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
