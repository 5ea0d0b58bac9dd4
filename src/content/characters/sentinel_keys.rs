//! The sentinel's key poses: what a key is (`Key`, and how it is reached: `Ease`), the guard,
//! and the sweep, the cleave, the thrust, a flinch, the stagger and its death, each from the
//! guard and (but the death) back to it, timed on the attack windows the game's attack tables
//! use. The clips made from them are in `sentinel`.

use glam::Vec3;

/// How a key is reached from the one before: eased in and out, or as the first or second
/// half of one eased move through it (no stop at the key: a strike's middle).
#[derive(Clone, Copy)]
pub(super) enum Ease {
    Smooth,
    Into,
    OutOf,
}

/// A key pose of the sentinel at `t` seconds of its clip.
#[derive(Clone, Copy)]
pub(super) struct Key {
    pub(super) t: f32,
    pub(super) ease: Ease,
    /// The hips' offset, and the turns (x, y, z about the joint's axes, applied y, x, z) of
    /// the hips, spine, chest and head.
    pub(super) hips: Vec3,
    pub(super) pelvis: Vec3,
    pub(super) spine: Vec3,
    pub(super) chest: Vec3,
    pub(super) head: Vec3,
    /// Thigh and shin pitch (left, right; negative swings a thigh forward, positive bends a
    /// knee), and how far the thighs spread apart.
    pub(super) thigh: [f32; 2],
    pub(super) shin: [f32; 2],
    pub(super) spread: f32,
    /// The right fist in the chest's frame, where the blade points and its edge faces, and
    /// where the right elbow points.
    pub(super) hilt: Vec3,
    pub(super) blade: Vec3,
    pub(super) edge: Vec3,
    pub(super) elbow: Vec3,
    /// The left hand off the grip (0..1).
    pub(super) release: f32,
}

/// The guard: left foot forward, the hips turned a little to the sword's side, the greatsword
/// before the belly, its point up and forward over a man's head.
pub(super) const GUARD: Key = Key {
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

/// The sweep (1.0 s): the sword drawn back to the right side (to 0.45), a horizontal strike
/// across the front to the left (0.45-0.65), the follow-through and back to guard.
pub(super) const SWEEP: &[Key] = &[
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
pub(super) const CLEAVE: &[Key] = &[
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
pub(super) const THRUST: &[Key] = &[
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
pub(super) const FLINCH: &[Key] = &[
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
pub(super) const STAGGER: &[Key] = &[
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
/// Face down on the ground, the sword out to the side, the left hand off it.
const LYING: Key = Key {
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
};
pub(super) const DEATH: &[Key] = &[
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
    LYING,
    // Settled: the body a little lower and turned a little further.
    Key {
        t: 2.5,
        hips: Vec3::new(0.0, -0.81, 0.4),
        pelvis: Vec3::new(1.5, 0.0, 0.1),
        head: Vec3::new(-0.2, 0.55, 0.0),
        ..LYING
    },
];
