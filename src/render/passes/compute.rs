//! The shared body of compute passes over an image: one pipeline (or one per step), and per
//! step a dispatch covering what the step writes (the graph has bound the sets and placed
//! the barriers).

use ash::vk;

use crate::render::graph::{Frame, PassRecord, PassSetup, RecordContext};
use crate::render::shared_constants::SCREEN_GROUP_SIZE;
use crate::vk::pipeline::{Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub struct ComputeDispatch {
    /// One pipeline for every step, or one per step (specialised to the step: on a CPU
    /// driver a branch on a push constant runs both sides).
    pipelines: Vec<Pipeline>,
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
        Ok(ComputeDispatch { pipelines: vec![pipeline], group: SCREEN_GROUP_SIZE, push: Vec::new() })
    }

    /// One pipeline per step: the layout's `shader`-th shader with step i's specialization
    /// constants `steps[i]`.
    pub fn per_step(
        setup: &PassSetup<'_>,
        desc: &'static PipelineLayoutDesc,
        shader: usize,
        steps: &[Vec<(u32, u32)>],
    ) -> VkResult<Self> {
        let layout = setup.layout.expect("a compute pass has a layout");
        let pipelines = steps
            .iter()
            .enumerate()
            .map(|(i, constants)| {
                let name = format!("{} pipeline (step {i})", desc.name);
                setup.cache.compute_specialized(layout, desc.shaders[shader], &name, constants)
            })
            .collect::<VkResult<_>>()?;
        Ok(ComputeDispatch { pipelines, group: SCREEN_GROUP_SIZE, push: Vec::new() })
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
        let pipeline = match self.pipelines.as_slice() {
            [one] => one,
            per_step => match per_step.get(ctx.step) {
                Some(p) => p,
                None => return,
            },
        };
        // SAFETY: recording outside a render pass; the graph bound the sets for this layout.
        unsafe {
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            if let Some(push) = self.push.get(ctx.step) {
                d.cmd_push_constants(ctx.cmd, ctx.layout, vk::ShaderStageFlags::COMPUTE, 0, push);
            }
            d.cmd_dispatch(ctx.cmd, groups(ctx.extent.width), groups(ctx.extent.height), 1);
        }
    }
}
