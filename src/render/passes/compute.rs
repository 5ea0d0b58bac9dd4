//! The shared body of compute passes over an image: one pipeline, and per step a dispatch
//! covering what the step writes (the graph has bound the sets and placed the barriers).

use ash::vk;

use crate::render::graph::{Frame, PassRecord, PassSetup, RecordContext};
use crate::render::shared_constants::SCREEN_GROUP_SIZE;
use crate::vk::pipeline::{Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub struct ComputeDispatch {
    pipeline: Pipeline,
    /// Workgroup edge in pixels (the shader's local size).
    group: u32,
    /// Push constants per step (none when empty).
    push: Vec<Vec<u8>>,
}

impl ComputeDispatch {
    /// The layout's `shader`-th shader with specialization constants `(constant_id, value)`.
    pub fn new(
        setup: &PassSetup<'_>,
        desc: &'static PipelineLayoutDesc,
        shader: usize,
        constants: &[(u32, u32)],
    ) -> VkResult<Self> {
        let layout = setup.layout.expect("a compute pass has a layout");
        let pipeline = setup.cache.compute_specialized(
            layout,
            desc.shaders[shader],
            &format!("{} pipeline", desc.name),
            constants,
        )?;
        Ok(ComputeDispatch { pipeline, group: SCREEN_GROUP_SIZE, push: Vec::new() })
    }

    /// For shaders whose workgroup is `group` x `group` pixels (the lighting pass's tiles).
    pub fn with_group(mut self, group: u32) -> Self {
        self.group = group;
        self
    }

    /// Push constants for each step, in step order.
    pub fn with_push(mut self, push: Vec<Vec<u8>>) -> Self {
        self.push = push;
        self
    }
}

impl<F: Frame> PassRecord<F> for ComputeDispatch {
    fn record(&mut self, ctx: &RecordContext<'_, '_, F>) {
        let d = &ctx.gpu.raw;
        let groups = |n: u32| n.div_ceil(self.group);
        // SAFETY: recording outside a render pass; the graph bound the sets for this layout.
        unsafe {
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            if let Some(push) = self.push.get(ctx.step) {
                d.cmd_push_constants(ctx.cmd, ctx.layout, vk::ShaderStageFlags::COMPUTE, 0, push);
            }
            d.cmd_dispatch(ctx.cmd, groups(ctx.extent.width), groups(ctx.extent.height), 1);
        }
    }
}
