//! VSM moments blur (compute, `shadows` effect with `shadow_filter=vsm` and a radius above
//! 0): a separable Gaussian, as two passes so each shows in the timings, horizontal from the
//! moments into `shadow.blur`, then vertical back into the moments. Taps use the linear-
//! sampling trick (shadow_blur.glsl); a tap holding NaN or Inf is dropped, never spread.

use ash::vk;

use super::compute::ComputeDispatch;
use crate::render::features::ShadowFeature;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{FramePlan, PassDecl, TargetId};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;
use crate::vk::VkError;

pub const NAME_H: &str = "shadow_blur_h";
pub const NAME_V: &str = "shadow_blur_v";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;

/// Set 1 of shadow/blur*.comp.
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, CS, "src"),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_IMAGE, CS, "dst"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: "shadow_blur",
    // RG32F and RG16F destinations.
    shaders: &["shadow/blur.comp", "shadow/blur16.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

/// Declares both directions over the moments, with the intermediate target between them.
pub fn add(plan: &mut FramePlan<'_, MainFrame>, shadow: &ShadowFeature, moments: TargetId) {
    let blur = plan.target(plan.desc(moments).clone().named("shadow.blur"));
    let (radius, shader) = (shadow.blur_radius, usize::from(shadow.moment_bits == 16));
    for (name, src, dst, vertical) in [(NAME_H, moments, blur, false), (NAME_V, blur, moments, true)] {
        let decl = PassDecl::compute(name, &LAYOUT).sample_linear("src", src).storage("dst", dst);
        plan.add(decl, move |setup| {
            if !setup.gpu.storage_extended_formats {
                return Err(VkError::Unsupported(format!(
                    "{} cannot write two-channel storage images (shaderStorageImageExtendedFormats), which the \
                     VSM blur needs; use --set shadow_filter=pcf2 or --set shadow_blur=0",
                    setup.gpu.info.name
                )));
            }
            Ok(Box::new(ComputeDispatch::new(setup, &LAYOUT, shader, &[(0, radius), (1, vertical as u32)])?))
        });
    }
}
