//! VSM moments blur (compute, `shadows` effect with `shadow_filter=vsm` and a radius above
//! 0): a separable Gaussian, as two passes so each shows in the timings, horizontal from the
//! moments into `ShadowBlur`, then vertical back into the moments. Taps use the linear-
//! sampling trick (shadow_blur.glsl); a tap holding NaN or Inf is dropped, never spread.

use std::sync::Arc;

use ash::vk;

use super::screen_compute::ScreenCompute;
use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::vk::barrier::Access;
use crate::vk::descriptors::{BindingDesc, Descriptor, DescriptorSetLayout};
use crate::vk::pipeline::PipelineCache;
use crate::vk::resources::Sampler;
use crate::vk::{Gpu, VkError, VkResult};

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

const ACCESSES_H: &[(ResourceId, Access)] =
    &[(ResourceId::ShadowMoments, Access::SampledCompute), (ResourceId::ShadowBlur, Access::StorageWriteCompute)];
const ACCESSES_V: &[(ResourceId, Access)] =
    &[(ResourceId::ShadowBlur, Access::SampledCompute), (ResourceId::ShadowMoments, Access::StorageWriteCompute)];

pub struct ShadowBlurPass {
    compute: ScreenCompute,
    linear: Sampler,
    vertical: bool,
}

impl ShadowBlurPass {
    /// One direction of the blur over `radius` texels each side; `moment_bits` 32 or 16.
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        radius: u32,
        moment_bits: u32,
        vertical: bool,
    ) -> VkResult<Self> {
        if !gpu.storage_extended_formats {
            return Err(VkError::Unsupported(format!(
                "{} cannot write two-channel storage images (shaderStorageImageExtendedFormats), which the VSM \
                 blur needs; use --set shadow_filter=pcf2 or --set shadow_blur=0",
                gpu.info.name
            )));
        }
        let desc_index = if moment_bits == 16 { 1 } else { 0 };
        let compute = ScreenCompute::specialized_shader(
            gpu,
            cache,
            frame_layout,
            &LAYOUT,
            desc_index,
            &[(0, radius), (1, vertical as u32)],
        )?;
        let linear = Sampler::linear_clamp(gpu, "shadow blur sampler (linear)")?;
        Ok(ShadowBlurPass { compute, linear, vertical })
    }
}

impl Pass for ShadowBlurPass {
    fn name(&self) -> &'static str {
        if self.vertical {
            NAME_V
        } else {
            NAME_H
        }
    }

    fn accesses(&self) -> &[(ResourceId, Access)] {
        if self.vertical {
            ACCESSES_V
        } else {
            ACCESSES_H
        }
    }

    fn discards(&self, id: ResourceId) -> bool {
        // Every texel of the destination is written.
        id == if self.vertical { ResourceId::ShadowMoments } else { ResourceId::ShadowBlur }
    }

    fn bind_targets(&mut self, targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        let (src, dst) = if self.vertical {
            (ResourceId::ShadowBlur, ResourceId::ShadowMoments)
        } else {
            (ResourceId::ShadowMoments, ResourceId::ShadowBlur)
        };
        self.compute.bind(
            &[
                (0, Descriptor::SampledImage(targets.view(src), self.linear.raw)),
                (1, Descriptor::StorageImage(targets.view(dst))),
            ],
            targets.extent_of(dst),
        )
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        self.compute.dispatch(ctx.cmd, ctx.frame_set);
    }
}
