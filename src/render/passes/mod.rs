//! The passes of a frame, one module each. Each module's `add` declares the pass to a
//! `FramePlan` (its targets, attachments and bindings, `graph::declare`) with what makes its
//! pipelines; `render/frame.rs` calls them in frame order.

pub mod bloom;
pub mod compute;
pub mod environment;
pub mod forward;
pub mod fullscreen;
pub mod fxaa;
pub mod gbuffer;
pub mod light_cull;
pub mod light_data;
pub mod lighting;
pub mod overlay;
pub mod post;
pub mod post_copy;
pub mod readback;
pub mod shadow_blur;
pub mod shadow_map;
pub mod tonemap;

use ash::vk;

pub use crate::vk::pipeline::PipelineLayoutDesc;

/// Every pipeline layout of every pass, for the layout test.
pub fn all_pipeline_layouts() -> Vec<&'static PipelineLayoutDesc> {
    vec![
        &gbuffer::LAYOUT,
        &shadow_map::LAYOUT,
        &shadow_blur::LAYOUT,
        &lighting::LAYOUT,
        &lighting::LISTED_LAYOUT,
        &light_cull::LAYOUT,
        &forward::LAYOUT,
        &bloom::LAYOUT,
        &tonemap::LAYOUT,
        &fxaa::LAYOUT,
        &post::LAYOUT,
        &overlay::LAYOUT,
        &environment::LAYOUT,
    ]
}

/// Where a frame's output goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// A swapchain image of this format.
    Swapchain(vk::Format),
    /// An offscreen RGBA8 sRGB image, copied to a host buffer after each frame.
    Offscreen,
}

impl OutputKind {
    pub fn format(self) -> vk::Format {
        match self {
            OutputKind::Swapchain(f) => f,
            OutputKind::Offscreen => vk::Format::R8G8B8A8_SRGB,
        }
    }
}

/// Whether a target format encodes sRGB on store.
pub fn is_srgb(format: vk::Format) -> bool {
    matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB | vk::Format::A8B8G8R8_SRGB_PACK32)
}
