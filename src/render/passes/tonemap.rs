//! Tonemap pass (raster, full-screen triangle): HDR target to the output image (or, with the
//! `fxaa` effect, to the LDR target FXAA reads), with exposure, the tonemapping curve, bloom
//! added, and the sRGB encoding.

use ash::vk;

use super::fullscreen::FullscreenDraw;
use super::is_srgb;
use crate::render::features::Features;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{FramePlan, Load, PassDecl, TargetDesc, TargetId};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;

pub const NAME: &str = "tonemap";

const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "hdr_in"),
    // The top of bloom's up chain (bloom effect); the HDR target otherwise, never read.
    BindingDesc::new(1, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "bloom_in"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/fullscreen.vert", "post/tonemap.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((vk::ShaderStageFlags::FRAGMENT, 4)),
};

/// Declares the pass into the output, or with FXAA into the LDR target it declares (the
/// tonemapped image, sRGB-encoded RGBA8 UNORM); returns what it wrote.
pub fn add(
    plan: &mut FramePlan<'_, MainFrame>,
    features: &Features,
    hdr: TargetId,
    bloom: Option<TargetId>,
    output: TargetId,
) -> TargetId {
    let target = match features.fxaa {
        Some(_) => plan.target(TargetDesc::screen("ldr", vk::Format::R8G8B8A8_UNORM)),
        None => output,
    };
    let decl = PassDecl::raster(NAME, &LAYOUT)
        .color(target, Load::Overwrite)
        .sample("hdr_in", hdr)
        .sample_linear("bloom_in", bloom.unwrap_or(hdr));
    // 1 when the target is UNORM and the shader must apply the sRGB curve itself.
    let push = [u32::from(!is_srgb(plan.desc(target).format))];
    plan.add(decl, move |setup| Ok(Box::new(FullscreenDraw::new(setup, &LAYOUT, &push)?)));
    target
}
