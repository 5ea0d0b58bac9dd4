//! FXAA pass (`fxaa` effect; raster, full-screen triangle): fast approximate anti-aliasing in
//! the manner of FXAA 3.11's quality path, on luma of the tonemapped image (the LDR target)
//! into the output. Presets trade edge-search length for time (`--set fxaa=low|medium|high`).

use std::sync::Arc;

use ash::vk;

use super::tonemap::{is_srgb, FullscreenDesc, TonemapPass};
use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::ResourceId;
use crate::vk::barrier::Access;
use crate::vk::descriptors::{BindingDesc, DescriptorSetLayout};
use crate::vk::pipeline::PipelineCache;
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "fxaa";

const BINDINGS: &[BindingDesc] =
    &[BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "ldr_in")];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/fullscreen.vert", "post/fxaa.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((vk::ShaderStageFlags::FRAGMENT, 8)),
};

/// Creates the pass; `preset` 0 (low), 1 (medium) or 2 (high).
pub fn new(
    gpu: &Arc<Gpu>,
    cache: &PipelineCache,
    frame_layout: &DescriptorSetLayout,
    output: vk::Format,
    preset: u32,
) -> VkResult<TonemapPass> {
    let desc = FullscreenDesc {
        name: NAME,
        layout: &LAYOUT,
        accesses: vec![(ResourceId::Ldr, Access::SampledFragment), (ResourceId::Output, Access::ColorAttachmentWrite)],
        input: ResourceId::Ldr,
        second_input: None,
        target: ResourceId::Output,
        linear_filter: true,
    };
    TonemapPass::fullscreen(gpu, cache, frame_layout, output, desc, vec![u32::from(is_srgb(output)), preset])
}
