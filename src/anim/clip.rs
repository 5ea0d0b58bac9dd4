//! Animation clips as glTF defines them: channels that drive a node's translation, rotation,
//! scale or morph weights through step, linear or cubic-spline keyframes. Sampling a clip at a
//! time gives a `Pose` (`pose.rs`).

use glam::{Quat, Vec3};

use super::pose::{unit_rotation, Pose, MIN_ROTATION_LENGTH_SQUARED};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    Translation,
    Rotation,
    Scale,
    /// Morph target weights, this many per keyframe.
    Weights(usize),
}

impl Path {
    fn width(self) -> usize {
        match self {
            Path::Translation | Path::Scale => 3,
            Path::Rotation => 4,
            Path::Weights(n) => n,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    Linear,
    /// Hermite spline; each keyframe stores (in-tangent, value, out-tangent).
    CubicSpline,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    pub node: usize,
    pub path: Path,
    pub interpolation: Interpolation,
    /// Keyframe times in seconds, strictly increasing.
    pub times: Vec<f32>,
    /// Flattened keyframe values: `width` floats per key, or 3 × `width` for cubic splines.
    pub values: Vec<f32>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Clip {
    pub name: String,
    /// The last keyframe time over all channels.
    pub duration: f32,
    pub channels: Vec<Channel>,
}

impl Channel {
    /// Checks the invariants `sample` relies on; the message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let w = self.path.width();
        let per_key = if self.interpolation == Interpolation::CubicSpline { 3 * w } else { w };
        if self.times.is_empty() {
            return Err("a channel has no keyframes".into());
        }
        if self.values.len() != self.times.len() * per_key {
            return Err(format!("{} values for {} keyframes of {per_key}", self.values.len(), self.times.len()));
        }
        if self.times.iter().chain(&self.values).any(|x| !x.is_finite()) {
            return Err("keyframes hold NaN or infinity".into());
        }
        if self.path == Path::Rotation {
            // A rotation key must be a unit quaternion; one of zero length has no direction
            // to normalise to (glam's normalize would give NaN). Tangents may be anything.
            let value_at = if per_key == w { 0 } else { w };
            for k in 0..self.times.len() {
                let q = Quat::from_slice(&self.values[k * per_key + value_at..][..w]);
                if q.length_squared() < MIN_ROTATION_LENGTH_SQUARED {
                    return Err(format!("rotation keyframe {k} is a zero-length quaternion {q}"));
                }
            }
        }
        if self.times.windows(2).any(|t| t[1] <= t[0]) {
            return Err("keyframe times are not strictly increasing".into());
        }
        Ok(())
    }

    /// The channel's value at time `t` (clamped to its first and last keyframes). Rotations
    /// come out unit length whatever the keys (see `unit_rotation`).
    pub fn sample(&self, t: f32) -> Vec<f32> {
        let out = self.sample_raw(t);
        if self.path == Path::Rotation {
            return unit_rotation(Quat::from_slice(&out)).to_array().to_vec();
        }
        out
    }

    fn sample_raw(&self, t: f32) -> Vec<f32> {
        let w = self.path.width();
        let cubic = self.interpolation == Interpolation::CubicSpline;
        let stride = if cubic { 3 * w } else { w };
        // For cubic splines the value sits between its in- and out-tangent.
        let value = |k: usize| &self.values[k * stride + if cubic { w } else { 0 }..][..w];
        let last = self.times.len() - 1;
        if t <= self.times[0] || last == 0 {
            return value(0).to_vec();
        }
        if t >= self.times[last] {
            return value(last).to_vec();
        }
        // times[k] <= t < times[k + 1]
        let k = self.times.partition_point(|x| *x <= t) - 1;
        let dt = self.times[k + 1] - self.times[k];
        let s = (t - self.times[k]) / dt;
        let out = match self.interpolation {
            Interpolation::Step => value(k).to_vec(),
            Interpolation::Linear if self.path == Path::Rotation => {
                let (a, b) = (Quat::from_slice(value(k)), Quat::from_slice(value(k + 1)));
                return unit_rotation(a).slerp(unit_rotation(b), s).to_array().to_vec();
            }
            Interpolation::Linear => value(k).iter().zip(value(k + 1)).map(|(a, b)| a + (b - a) * s).collect(),
            Interpolation::CubicSpline => {
                let out_tangent = &self.values[k * stride + 2 * w..][..w];
                let in_tangent = &self.values[(k + 1) * stride..][..w];
                let (s2, s3) = (s * s, s * s * s);
                let (h00, h10, h01, h11) =
                    (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
                (0..w)
                    .map(|i| {
                        h00 * value(k)[i] + h10 * dt * out_tangent[i] + h01 * value(k + 1)[i] + h11 * dt * in_tangent[i]
                    })
                    .collect()
            }
        };
        out
    }
}

impl Clip {
    /// The pose at time `t` seconds (clamped; wrap `t` by `duration` to loop).
    pub fn sample(&self, t: f32) -> Pose {
        let mut pose = Pose::new();
        for c in &self.channels {
            let v = c.sample(t);
            let p = pose.entry(c.node).or_default();
            match c.path {
                Path::Translation => p.translation = Some(Vec3::from_slice(&v)),
                Path::Rotation => p.rotation = Some(Quat::from_slice(&v)),
                Path::Scale => p.scale = Some(Vec3::from_slice(&v)),
                Path::Weights(_) => p.weights = Some(v),
            }
        }
        pose
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anim::pose::{blend, NodePose};

    fn channel(path: Path, interpolation: Interpolation, times: &[f32], values: &[f32]) -> Channel {
        Channel { node: 0, path, interpolation, times: times.to_vec(), values: values.to_vec() }
    }

    #[test]
    fn step_and_linear_interpolate_and_clamp() {
        let c = channel(Path::Translation, Interpolation::Linear, &[0.0, 2.0], &[0.0, 0.0, 0.0, 2.0, 4.0, -2.0]);
        c.validate().unwrap();
        assert_eq!(c.sample(1.0), vec![1.0, 2.0, -1.0]);
        assert_eq!(c.sample(-5.0), vec![0.0, 0.0, 0.0]);
        assert_eq!(c.sample(9.0), vec![2.0, 4.0, -2.0]);
        let s = Channel { interpolation: Interpolation::Step, ..c };
        assert_eq!(s.sample(1.999), vec![0.0, 0.0, 0.0]);
        assert_eq!(s.sample(2.0), vec![2.0, 4.0, -2.0]);
    }

    #[test]
    fn rotations_slerp_and_stay_unit() {
        let q0 = Quat::IDENTITY;
        let q1 = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
        let v: Vec<f32> = q0.to_array().into_iter().chain(q1.to_array()).collect();
        let c = channel(Path::Rotation, Interpolation::Linear, &[0.0, 1.0], &v);
        let mid = Quat::from_slice(&c.sample(0.5));
        assert!((mid.length() - 1.0).abs() < 1e-6);
        assert!(mid.angle_between(Quat::from_rotation_y(std::f32::consts::FRAC_PI_4)) < 1e-4);
    }

    #[test]
    fn zero_length_rotations_are_refused_and_never_sampled_as_nan() {
        let zero = [0.0f32; 4];
        let q1 = Quat::from_rotation_x(1.0).to_array();
        for interpolation in [Interpolation::Linear, Interpolation::Step] {
            let v: Vec<f32> = q1.into_iter().chain(zero).collect();
            let c = channel(Path::Rotation, interpolation, &[0.0, 1.0], &v);
            let e = c.validate().unwrap_err();
            assert!(e.contains("rotation keyframe 1 is a zero-length quaternion"), "{e}");
            // Sampled anyway (a clip built in code skips validate): unit, never NaN.
            for t in [-1.0, 0.0, 0.5, 0.999, 1.0, 2.0] {
                let q = Quat::from_slice(&c.sample(t));
                assert!(q.is_finite() && (q.length() - 1.0).abs() < 1e-5, "{interpolation:?} at {t}: {q}");
            }
        }
        // A cubic spline between two valid keys whose tangents take it through zero halfway:
        // q(0.5) = (q0 + q1) / 2 + (m0 - m1) / 8 = 0 for q1 = -q0 and m0 = m1.
        let q0 = Quat::IDENTITY.to_array();
        let q1 = (-Quat::IDENTITY).to_array();
        let v: Vec<f32> = [zero, q0, zero, zero, q1, zero].concat();
        let c = channel(Path::Rotation, Interpolation::CubicSpline, &[0.0, 1.0], &v);
        c.validate().unwrap();
        let mid = Quat::from_slice(&c.sample(0.5));
        assert!(mid.is_finite() && (mid.length() - 1.0).abs() < 1e-5, "{mid}");
        // Blending towards a zero rotation (a pose built in code) stays unit as well.
        let mut a = Pose::new();
        a.insert(0, NodePose { rotation: Some(Quat::from_rotation_y(0.3)), ..Default::default() });
        let mut b = Pose::new();
        b.insert(0, NodePose { rotation: Some(Quat::from_xyzw(0.0, 0.0, 0.0, 0.0)), ..Default::default() });
        let r = blend(&a, &b, 0.5)[&0].rotation.unwrap();
        assert!(r.is_finite() && (r.length() - 1.0).abs() < 1e-5, "{r}");
    }

    #[test]
    fn cubic_spline_matches_the_hermite_formula() {
        // One float (a weight), keys at t=0 (value 0, out-tangent 1) and t=2 (in-tangent -1, value 1).
        let c = channel(Path::Weights(1), Interpolation::CubicSpline, &[0.0, 2.0], &[9.0, 0.0, 1.0, -1.0, 1.0, 9.0]);
        c.validate().unwrap();
        let (s, dt) = (0.25f64, 2.0f64);
        let (s2, s3) = (s * s, s * s * s);
        // value1 = 1, out-tangent0 = 1, in-tangent1 = -1
        let want = (-2.0 * s3 + 3.0 * s2) + (s3 - 2.0 * s2 + s) * dt - (s3 - s2) * dt;
        assert!((c.sample(0.5)[0] as f64 - want).abs() < 1e-6, "{} vs {want}", c.sample(0.5)[0]);
        assert_eq!(c.sample(0.0), vec![0.0]);
        assert_eq!(c.sample(2.0), vec![1.0]);
    }

    #[test]
    fn bad_channels_are_refused() {
        assert!(channel(Path::Scale, Interpolation::Linear, &[0.0, 1.0], &[1.0; 5]).validate().is_err());
        assert!(channel(Path::Scale, Interpolation::Linear, &[1.0, 1.0], &[1.0; 6]).validate().is_err());
        assert!(channel(Path::Scale, Interpolation::Linear, &[0.0, f32::NAN], &[1.0; 6]).validate().is_err());
        assert!(channel(Path::Scale, Interpolation::Linear, &[], &[]).validate().is_err());
    }
}
