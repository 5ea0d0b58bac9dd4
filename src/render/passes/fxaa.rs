//! FXAA pass (`fxaa` effect; raster, full-screen triangle): fast approximate anti-aliasing in
//! the manner of FXAA 3.11's quality path, on luma of the tonemapped image (the LDR target)
//! into the output. Presets trade edge-search length for time (`--set fxaa=low|medium|high`).

use ash::vk;

use super::fullscreen::FullscreenDraw;
use super::is_srgb;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{FramePlan, Load, PassDecl, TargetId};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;

pub const NAME: &str = "fxaa";

const BINDINGS: &[BindingDesc] =
    &[BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "ldr_in")];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/fullscreen.vert", "post/fxaa.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((vk::ShaderStageFlags::FRAGMENT, 8)),
};

/// Declares the pass from the LDR image into the output; `preset` 0 (low), 1 (medium) or 2
/// (high).
pub fn add(plan: &mut FramePlan<'_, MainFrame>, ldr: TargetId, output: TargetId, preset: u32) {
    let decl = PassDecl::raster(NAME, &LAYOUT).color(output, Load::Overwrite).sample_linear("ldr_in", ldr);
    // 1 when the output is sRGB: FXAA works in gamma space and must hand back linear values.
    let push = [u32::from(is_srgb(plan.desc(output).format)), preset];
    plan.add(decl, move |setup| Ok(Box::new(FullscreenDraw::new(setup, &LAYOUT, &push)?)));
}
