//! What the game hands the renderer each frame, as plain data: the camera, where each figure
//! stands and how it is posed, draws moved or hidden (gates, picked-up potions), sparks, and
//! the overlay's quads. The game fills this (`game/present.rs`) without knowing the renderer;
//! the app passes it on (`Renderer::apply`).

use glam::{Mat4, Vec3};

use crate::anim::Pose;
use crate::ui::Quad;

/// The overlay's texture (the UI atlas's glyphs and sprites), RGBA8, row by row: handed to
/// the renderer once, when it is created for a game.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct OverlayImage {
    pub width: u32,
    pub height: u32,
    pub rgba8: Vec<u8>,
}

impl OverlayImage {
    /// The UI atlas as the overlay pass samples it.
    pub fn of(atlas: &crate::ui::Atlas) -> OverlayImage {
        OverlayImage { width: crate::ui::atlas::WIDTH, height: crate::ui::atlas::HEIGHT, rgba8: atlas.rgba8.clone() }
    }
}

#[derive(Clone, Debug, Default)]
pub struct FrameInput {
    /// (rig, placement): a figure's model space into the scene's.
    pub rig_placements: Vec<(usize, Mat4)>,
    /// One pose per rig, in scene order, in place of clip playback.
    pub poses: Option<Vec<Pose>>,
    /// (scene draw, model matrix) for draws no rig moves (a gate rising); None hides the draw
    /// (a potion picked up). Later entries for a draw win.
    pub draw_transforms: Vec<(usize, Option<Mat4>)>,
    /// Bursts of sparks: where, how many.
    pub sparks: Vec<(Vec3, u32)>,
    /// The overlay's quads (HUD, menus), when the game draws one this frame.
    pub overlay: Option<Vec<Quad>>,
}

/// A perspective camera with reversed, infinite Z (near plane at depth 1, infinity at 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    /// Radians around +Y; 0 looks down -Z.
    pub yaw: f32,
    /// Radians up from the horizon, clamped short of straight up/down.
    pub pitch: f32,
    pub fov_y: f32,
    pub near: f32,
}

impl Camera {
    pub fn looking_at(position: Vec3, target: Vec3, fov_y_degrees: f32) -> Camera {
        let d = (target - position).normalize_or(Vec3::NEG_Z);
        Camera {
            position,
            yaw: (-d.x).atan2(-d.z),
            pitch: d.y.clamp(-1.0, 1.0).asin(),
            fov_y: fov_y_degrees.to_radians(),
            // 5 cm, or less for a camera framing something small up close (glTF models come
            // in any unit), so the near plane never cuts what it looks at.
            near: ((target - position).length() * 0.01).clamp(1e-5, 0.05),
        }
    }

    pub fn forward(&self) -> Vec3 {
        Vec3::new(-self.yaw.sin() * self.pitch.cos(), self.pitch.sin(), -self.yaw.cos() * self.pitch.cos())
    }

    pub fn right(&self) -> Vec3 {
        self.forward().cross(Vec3::Y).normalize_or(Vec3::X)
    }

    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_to_mat4(self.position, self.forward(), Vec3::Y)
    }

    /// Vulkan clip space: Y points down, depth in [0, 1]; reversed so precision is spent far away.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::vulkan::perspective_infinite_reverse(self.fov_y, aspect.max(1e-6), self.near)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    #[test]
    fn reversed_z_maps_near_to_one_and_far_towards_zero() {
        let c = Camera::looking_at(Vec3::ZERO, Vec3::NEG_Z, 60.0);
        let vp = c.projection(1.5) * c.view();
        let near = vp * Vec4::new(0.0, 0.0, -c.near, 1.0);
        assert!((near.z / near.w - 1.0).abs() < 1e-5);
        let far = vp * Vec4::new(0.0, 0.0, -1e6, 1.0);
        assert!(far.z / far.w > 0.0 && far.z / far.w < 1e-6);
        // Y down in Vulkan clip space: a point above the axis has negative y.
        let up = vp * Vec4::new(0.0, 1.0, -5.0, 1.0);
        assert!(up.y < 0.0);
    }

    #[test]
    fn looking_at_points_the_camera_at_the_target() {
        let c = Camera::looking_at(Vec3::new(1.0, 2.0, 3.0), Vec3::new(-2.0, 0.0, -1.0), 60.0);
        let want = (Vec3::new(-2.0, 0.0, -1.0) - Vec3::new(1.0, 2.0, 3.0)).normalize();
        assert!((c.forward() - want).length() < 1e-5);
    }
}
