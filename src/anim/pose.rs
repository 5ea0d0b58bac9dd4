//! Poses: what a clip sets on each node at one moment, and blending two of them. Rotations
//! stay unit length whatever the input (`unit_rotation`), so no NaN reaches a palette.

use std::collections::BTreeMap;

use glam::{Quat, Vec3};

/// What a clip sets on one node; unset parts keep the node's own value.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodePose {
    pub translation: Option<Vec3>,
    pub rotation: Option<Quat>,
    pub scale: Option<Vec3>,
    pub weights: Option<Vec<f32>>,
}

pub type Pose = BTreeMap<usize, NodePose>;

/// Below this squared length a quaternion is taken as zero: `Channel::validate` (`clip.rs`)
/// refuses such rotation keys, and `unit_rotation` maps what still gets that short (a cubic
/// spline passing through zero between valid keys, a code-built clip) to the identity instead
/// of NaN.
pub(super) const MIN_ROTATION_LENGTH_SQUARED: f32 = 1e-12;

/// `q` scaled to unit length; the identity when it is (nearly) zero or not finite, so that no
/// NaN reaches a pose, a skinning palette or a vertex.
pub fn unit_rotation(q: Quat) -> Quat {
    let l2 = q.length_squared();
    if l2.is_finite() && l2 >= MIN_ROTATION_LENGTH_SQUARED {
        q * l2.sqrt().recip()
    } else {
        Quat::IDENTITY
    }
}

/// `a` blended towards `b` by `w` (0 = a, 1 = b); what only one pose sets is taken as is.
pub fn blend(a: &Pose, b: &Pose, w: f32) -> Pose {
    fn mix<T: Clone>(x: &Option<T>, y: &Option<T>, f: impl Fn(&T, &T) -> T) -> Option<T> {
        match (x, y) {
            (Some(x), Some(y)) => Some(f(x, y)),
            (x, None) => x.clone(),
            (None, y) => y.clone(),
        }
    }
    let mut out = Pose::new();
    for node in a.keys().chain(b.keys()) {
        let empty = NodePose::default();
        let (pa, pb) = (a.get(node).unwrap_or(&empty), b.get(node).unwrap_or(&empty));
        out.insert(
            *node,
            NodePose {
                translation: mix(&pa.translation, &pb.translation, |x, y| x.lerp(*y, w)),
                rotation: mix(&pa.rotation, &pb.rotation, |x, y| {
                    unit_rotation(unit_rotation(*x).slerp(unit_rotation(*y), w))
                }),
                scale: mix(&pa.scale, &pb.scale, |x, y| x.lerp(*y, w)),
                weights: mix(&pa.weights, &pb.weights, |x, y| x.iter().zip(y).map(|(p, q)| p + (q - p) * w).collect()),
            },
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_blend_component_by_component() {
        let mut a = Pose::new();
        a.insert(1, NodePose { translation: Some(Vec3::ZERO), scale: Some(Vec3::ONE), ..Default::default() });
        let mut b = Pose::new();
        b.insert(1, NodePose { translation: Some(Vec3::new(2.0, 0.0, 0.0)), ..Default::default() });
        b.insert(2, NodePose { rotation: Some(Quat::IDENTITY), ..Default::default() });
        let m = blend(&a, &b, 0.25);
        assert_eq!(m[&1].translation, Some(Vec3::new(0.5, 0.0, 0.0)));
        assert_eq!(m[&1].scale, Some(Vec3::ONE));
        assert_eq!(m[&2].rotation, Some(Quat::IDENTITY));
    }
}
