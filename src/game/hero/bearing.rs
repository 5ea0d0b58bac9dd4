//! Directions on the ground: a yaw's facing and a direction's yaw, turning the short way at a
//! bounded rate, and the camera-relative stick as a world direction.

use glam::{Vec2, Vec3};

pub fn facing(yaw: f32) -> Vec3 {
    Vec3::new(yaw.sin(), 0.0, yaw.cos())
}

pub fn yaw_of(dir: Vec3) -> f32 {
    dir.x.atan2(dir.z)
}

/// Turns `from` towards `to` by at most `max` radians, the short way round.
pub fn turn_towards(from: f32, to: f32, max: f32) -> f32 {
    let mut d = (to - from) % std::f32::consts::TAU;
    if d > std::f32::consts::PI {
        d -= std::f32::consts::TAU;
    } else if d < -std::f32::consts::PI {
        d += std::f32::consts::TAU;
    }
    let r = from + d.clamp(-max, max);
    if r.is_finite() {
        r % std::f32::consts::TAU
    } else {
        0.0
    }
}

/// The camera's forward and right on the ground for its yaw: it looks along -(sin, 0, cos),
/// and right is 90 degrees clockwise from that.
pub fn camera_basis(camera_yaw: f32) -> (Vec3, Vec3) {
    let forward = -Vec3::new(camera_yaw.sin(), 0.0, camera_yaw.cos());
    let right = Vec3::new(camera_yaw.cos(), 0.0, -camera_yaw.sin());
    (forward, right)
}

/// The camera-relative stick as a world direction (XZ) and its strength in [0, 1].
pub fn world_direction(stick: Vec2, camera_yaw: f32) -> (Vec3, f32) {
    let (forward, right) = camera_basis(camera_yaw);
    let v = right * stick.x + forward * stick.y;
    let len = v.length();
    if len < 0.15 {
        (Vec3::ZERO, 0.0)
    } else {
        (v / len, len.min(1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_takes_the_short_way_and_is_rate_limited() {
        let y = turn_towards(3.0, -3.0, 0.1);
        assert!(y > 3.0, "from 3 to -3 rad goes through pi: {y}");
        assert!((turn_towards(0.0, 1.0, 0.25) - 0.25).abs() < 1e-6);
        assert_eq!(turn_towards(0.0, f32::NAN, 0.1), 0.0);
    }

    #[test]
    fn stick_forward_moves_away_from_the_camera() {
        // A camera at yaw 0 sits on +Z of the hero and looks towards -Z.
        let (d, s) = world_direction(Vec2::new(0.0, 1.0), 0.0);
        assert!((d - Vec3::NEG_Z).length() < 1e-6 && s == 1.0);
        let (d, _) = world_direction(Vec2::new(1.0, 0.0), 0.0);
        assert!((d - Vec3::X).length() < 1e-6);
        assert_eq!(world_direction(Vec2::new(0.05, 0.05), 1.0).1, 0.0, "dead zone");
    }
}
