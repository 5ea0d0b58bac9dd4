//! The humanoid skeleton all four figures share (16 joints, the rest pose of a 1.8 m figure),
//! and a pose: each joint's turn from the rest pose, and the hips' offset.

use glam::{Quat, Vec3};

/// The joints: (name, parent, head position in the rest pose for a 1.8 m figure).
pub(super) const BONES: [(&str, Option<usize>, [f32; 3]); 16] = [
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

pub(super) const ROOT: usize = 0;
pub(super) const HIPS: usize = 1;
pub(super) const SPINE: usize = 2;
pub(super) const CHEST: usize = 3;
pub(super) const HEAD: usize = 4;
pub(super) const UPPER_ARM_L: usize = 5;
pub(super) const FOREARM_L: usize = 6;
pub(super) const HAND_L: usize = 7;
pub(super) const UPPER_ARM_R: usize = 8;
pub(super) const FOREARM_R: usize = 9;
pub(super) const HAND_R: usize = 10;
pub(super) const THIGH_L: usize = 11;
pub(super) const SHIN_L: usize = 12;
pub(super) const THIGH_R: usize = 13;
pub(super) const SHIN_R: usize = 14;

/// A pose: each joint's rotation relative to the rest pose, and the hips' offset.
#[derive(Clone)]
pub(super) struct Pose {
    pub(super) rot: [Quat; 16],
    pub(super) hips: Vec3,
}

impl Pose {
    pub(super) fn rest() -> Pose {
        Pose { rot: [Quat::IDENTITY; 16], hips: Vec3::ZERO }
    }
    /// Rotates a joint about X (positive swings a hanging limb backwards, a raised one down).
    pub(super) fn x(&mut self, j: usize, a: f32) -> &mut Self {
        self.rot[j] *= Quat::from_rotation_x(a);
        self
    }
    pub(super) fn y(&mut self, j: usize, a: f32) -> &mut Self {
        self.rot[j] *= Quat::from_rotation_y(a);
        self
    }
    pub(super) fn z(&mut self, j: usize, a: f32) -> &mut Self {
        self.rot[j] *= Quat::from_rotation_z(a);
        self
    }
}

pub(super) fn head(j: usize, scale: f32) -> Vec3 {
    Vec3::from(BONES[j].2) * scale
}

/// Each joint's position and turn in the rest skeleton's model space (1.8 m figure), for the
/// tests.
#[cfg(test)]
pub(super) fn world(p: &Pose) -> [(Vec3, Quat); 16] {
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
