//! Sky pass (compute): fills the pixels no geometry covered. Created only for scenes that
//! list the `sky` effect.

use std::sync::Arc;

use ash::vk;

use super::screen_compute::ScreenCompute;
use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::vk::barrier::Access;
use crate::vk::descriptors::{BindingDesc, Descriptor, DescriptorSetLayout};
use crate::vk::pipeline::PipelineCache;
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "sky";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;

/// Set 1 of sky.comp.
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, CS, "g_depth"),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_IMAGE, CS, "hdr_out"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["deferred/sky.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

const ACCESSES: &[(ResourceId, Access)] =
    &[(ResourceId::Depth, Access::SampledCompute), (ResourceId::Hdr, Access::StorageWriteCompute)];

pub struct SkyPass {
    compute: ScreenCompute,
}

impl SkyPass {
    pub fn new(gpu: &Arc<Gpu>, cache: &PipelineCache, frame_layout: &DescriptorSetLayout) -> VkResult<Self> {
        Ok(SkyPass { compute: ScreenCompute::new(gpu, cache, frame_layout, &LAYOUT)? })
    }
}

impl Pass for SkyPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &'static [(ResourceId, Access)] {
        ACCESSES
    }

    fn bind_targets(&mut self, targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        self.compute.bind(
            &[
                (0, Descriptor::SampledImage(targets.view(ResourceId::Depth), self.compute.sampler.raw)),
                (1, Descriptor::StorageImage(targets.view(ResourceId::Hdr))),
            ],
            targets.extent,
        )
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        self.compute.dispatch(ctx.cmd, ctx.frame_set);
    }
}
