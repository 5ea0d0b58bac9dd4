//! Per-frame data shared with GLSL (`shaders_glsl/include/frame.glsl`) and the debug views.

use ash::vk;
use glam::{Mat4, Vec3};

use super::shared_constants as sc;
use crate::vk::descriptors::BindingDesc;

/// std140 layout of `FrameUniforms` in frame.glsl; only vec4/mat4 members, so `repr(C)`
/// matches std140. The test `shader_layouts` checks each offset against the SPIR-V.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameUniforms {
    pub view_proj: [f32; 16],
    pub inv_view_proj: [f32; 16],
    pub camera_pos: [f32; 4],
    pub sun_dir: [f32; 4],
    pub sun_color: [f32; 4],
    pub viewport: [u32; 4],
    pub params: [f32; 4],
    /// World to view space (the camera looks down -Z).
    pub view: [f32; 16],
    /// x: point lights in the light buffer; y: culling mode (CULLING_*); z: 1 when world
    /// positions are stored in the G-buffer (position=stored); w: 1 to skip the light loops
    /// (shading=off, to time culling alone).
    pub lights: [u32; 4],
    /// World to the sun's shadow-map clip space (xy in [-1, 1], depth in [0, 1]).
    pub shadow_view_proj: [f32; 16],
    /// x: VSM minimum variance; y: light-bleeding reduction; z: normal offset (m); w: depth
    /// bias for the hard and PCF tests (normalised depth).
    pub shadow_params: [f32; 4],
    /// x: SHADOW_FILTER_*; y: map edge in texels.
    pub shadow_mode: [u32; 4],
    /// x: bloom intensity; y: bright-pass threshold; z: its knee; w: bloom levels.
    pub post: [f32; 4],
    /// x: IBL_* mode; y: levels of the sky cube; z: levels of the prefiltered cube; w: 1 for
    /// Lambert diffuse (`diffuse=lambert`), 0 for Burley.
    pub env: [u32; 4],
}

impl FrameUniforms {
    pub fn as_bytes(&self) -> &[u8] {
        // SAFETY: repr(C), only f32/u32 fields, no padding (every field is 16-byte sized).
        unsafe { std::slice::from_raw_parts((self as *const Self).cast::<u8>(), std::mem::size_of::<Self>()) }
    }

    /// (GLSL member name, Rust offset) for the layout test.
    pub fn member_offsets() -> Vec<(&'static str, u32)> {
        use std::mem::offset_of;
        vec![
            ("view_proj", offset_of!(FrameUniforms, view_proj) as u32),
            ("inv_view_proj", offset_of!(FrameUniforms, inv_view_proj) as u32),
            ("camera_pos", offset_of!(FrameUniforms, camera_pos) as u32),
            ("sun_dir", offset_of!(FrameUniforms, sun_dir) as u32),
            ("sun_color", offset_of!(FrameUniforms, sun_color) as u32),
            ("viewport", offset_of!(FrameUniforms, viewport) as u32),
            ("params", offset_of!(FrameUniforms, params) as u32),
            ("view", offset_of!(FrameUniforms, view) as u32),
            ("lights", offset_of!(FrameUniforms, lights) as u32),
            ("shadow_view_proj", offset_of!(FrameUniforms, shadow_view_proj) as u32),
            ("shadow_params", offset_of!(FrameUniforms, shadow_params) as u32),
            ("shadow_mode", offset_of!(FrameUniforms, shadow_mode) as u32),
            ("post", offset_of!(FrameUniforms, post) as u32),
            ("env", offset_of!(FrameUniforms, env) as u32),
        ]
    }
}

/// Set 0, the same for every pipeline: the frame's uniforms, the joint palette of the skinned
/// draws, and the morph targets with their weights (gbuffer_vertex.glsl; minimal buffers when
/// the scene has none).
pub const FRAME_BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(
        0,
        vk::DescriptorType::UNIFORM_BUFFER,
        vk::ShaderStageFlags::from_raw(
            vk::ShaderStageFlags::VERTEX.as_raw()
                | vk::ShaderStageFlags::FRAGMENT.as_raw()
                | vk::ShaderStageFlags::COMPUTE.as_raw(),
        ),
        "frame",
    ),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::VERTEX, "palette"),
    // Morph targets' displacements (the scene's, static) and this frame's target weights.
    BindingDesc::new(2, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::VERTEX, "morph"),
    BindingDesc::new(3, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::VERTEX, "morph_weights"),
    // The point and spot lights, and the light-culling statistics the lighting pass counts.
    BindingDesc::new(4, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::COMPUTE, "lights"),
    BindingDesc::new(5, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::COMPUTE, "light_stats"),
    // Each light's bounding sphere in view space, written per frame: what culling reads.
    BindingDesc::new(6, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::COMPUTE, "light_spheres"),
    // This frame's live particles, sorted far to near (particles effect; a placeholder otherwise).
    BindingDesc::new(7, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::VERTEX, "particles"),
    // This frame's overlay quads (the game's HUD and menus; a placeholder otherwise).
    BindingDesc::new(8, vk::DescriptorType::STORAGE_BUFFER, vk::ShaderStageFlags::VERTEX, "overlay"),
];

/// What the frame shows: the lit image or one G-buffer channel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum View {
    #[default]
    Lit,
    Albedo,
    Normal,
    Depth,
    Roughness,
    Metallic,
    Emission,
    /// Lights per culling tile as a heat map over the lit image.
    Lights,
    /// The lit result without post-processing (clamped to [0, 1], no exposure or curve).
    LitNoPost,
    /// World position reconstructed from depth, repeating every 4 m.
    Position,
    /// The sun's visibility through the shadow map (white lit, black shadowed).
    Shadow,
    /// The shadow map itself, stretched over the screen.
    ShadowMap,
    /// What bloom adds to the image, alone.
    Bloom,
}

impl View {
    pub const ALL: &'static [View] = &[
        View::Lit,
        View::Albedo,
        View::Normal,
        View::Depth,
        View::Roughness,
        View::Metallic,
        View::Emission,
        View::Lights,
        View::LitNoPost,
        View::Position,
        View::Shadow,
        View::ShadowMap,
        View::Bloom,
    ];

    pub fn name(self) -> &'static str {
        match self {
            View::Lit => "lit",
            View::Albedo => "albedo",
            View::Normal => "normal",
            View::Depth => "depth",
            View::Roughness => "roughness",
            View::Metallic => "metallic",
            View::Emission => "emission",
            View::Lights => "lights",
            View::LitNoPost => "lit_no_post",
            View::Position => "position",
            View::Shadow => "shadow",
            View::ShadowMap => "shadow_map",
            View::Bloom => "bloom",
        }
    }

    pub fn parse(s: &str) -> anyhow::Result<View> {
        View::ALL.iter().copied().find(|v| v.name() == s).ok_or_else(|| {
            let names: Vec<_> = View::ALL.iter().map(|v| v.name()).collect();
            anyhow::anyhow!("unknown --view '{s}'; expected one of: {}", names.join(", "))
        })
    }

    pub fn shader_value(self) -> u32 {
        match self {
            View::Lit => sc::VIEW_LIT,
            View::Albedo => sc::VIEW_ALBEDO,
            View::Normal => sc::VIEW_NORMAL,
            View::Depth => sc::VIEW_DEPTH,
            View::Roughness => sc::VIEW_ROUGHNESS,
            View::Metallic => sc::VIEW_METALLIC,
            View::Emission => sc::VIEW_EMISSION,
            View::Lights => sc::VIEW_LIGHT_HEATMAP,
            View::LitNoPost => sc::VIEW_LIT_NO_POST,
            View::Position => sc::VIEW_POSITION,
            View::Shadow => sc::VIEW_SHADOW,
            View::ShadowMap => sc::VIEW_SHADOW_MAP,
            View::Bloom => sc::VIEW_BLOOM,
        }
    }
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
