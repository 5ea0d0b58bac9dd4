//! Per-frame data shared with GLSL (`shaders_glsl/include/frame.glsl`) and the debug views.

use ash::vk;

use super::shared_constants as sc;
pub use crate::frame_input::Camera;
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
    // The point and spot lights (the light_data pass copies them into an image: a CPU driver
    // loads a storage buffer one invocation at a time), and the light-culling statistics.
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

/// The renderer's frame, as the graph's passes see it.
pub struct MainFrame;

impl crate::render::graph::Frame for MainFrame {
    type Data<'a> = FrameData<'a>;
}

/// What changes from frame to frame besides the uniforms: the scene's draws and what culling
/// kept of them, and how many particles and overlay quads this frame's buffers hold.
pub struct FrameData<'a> {
    pub scene: &'a super::scene_gpu::SceneGpu,
    /// Live particles in this frame's particle buffer (set 0 `particles`).
    pub particles: u32,
    /// Quads in this frame's overlay buffer (set 0 `overlay`).
    pub overlay_quads: u32,
    /// Per scene draw: inside the camera's frustum, and inside the sun's map (culling.rs).
    pub visible: &'a [bool],
    pub shadow_visible: &'a [bool],
    /// The static batches the G-buffer and shadow passes draw in place of their members.
    pub batches: &'a super::static_batches::BatchUse,
    /// What the frame shows (the lighting pass picks its pipeline by it).
    pub view: View,
    /// This frame's light buffer (set 0 `lights`) and its lights, which the light_data pass
    /// copies into an image.
    pub lights: (vk::Buffer, u32),
    /// With `shadow_cache=on`: what the shadow passes draw, copy and blur this frame.
    pub shadow_cache: Option<&'a super::shadow_cache::ShadowFrame>,
}
