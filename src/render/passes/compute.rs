//! The shared body of compute passes over an image: one pipeline (or one per kind of step), and per
//! step a dispatch covering what the step writes (the graph has bound the sets and placed
//! the barriers).

use ash::vk;

use crate::render::graph::{Frame, PassRecord, PassSetup, RecordContext};
use crate::render::shared_constants::SCREEN_GROUP_SIZE;
use crate::vk::pipeline::{Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub struct ComputeDispatch {
    /// One pipeline for every step, or one per distinct step (specialised to the step: on a
    /// CPU driver a branch on a push constant runs both sides).
    pipelines: Vec<Pipeline>,
    /// Per step, its pipeline (empty: the one pipeline for every step).
    step_pipeline: Vec<usize>,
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
        Ok(ComputeDispatch {
            pipelines: vec![pipeline],
            step_pipeline: Vec::new(),
            group: SCREEN_GROUP_SIZE,
            push: Vec::new(),
        })
    }

    /// A pipeline per step: the layout's `shader`-th shader with step i's specialization
    /// constants `steps[i]`; steps with equal constants share one (bloom's down steps: a
    /// pipeline is an LLVM compile on lavapipe).
    pub fn per_step(
        setup: &PassSetup<'_>,
        desc: &'static PipelineLayoutDesc,
        shader: usize,
        steps: &[Vec<(u32, u32)>],
    ) -> VkResult<Self> {
        let layout = setup.layout.expect("a compute pass has a layout");
        let mut distinct: Vec<&Vec<(u32, u32)>> = Vec::new();
        let step_pipeline = steps
            .iter()
            .map(|c| match distinct.iter().position(|d| *d == c) {
                Some(i) => i,
                None => {
                    distinct.push(c);
                    distinct.len() - 1
                }
            })
            .collect();
        let pipelines = distinct
            .iter()
            .enumerate()
            .map(|(i, constants)| {
                let name = format!("{} pipeline ({i})", desc.name);
                setup.cache.compute_specialized(layout, desc.shaders[shader], &name, constants)
            })
            .collect::<VkResult<_>>()?;
        Ok(ComputeDispatch { pipelines, step_pipeline, group: SCREEN_GROUP_SIZE, push: Vec::new() })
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
        let index = if self.step_pipeline.is_empty() { Some(0) } else { self.step_pipeline.get(ctx.step).copied() };
        let Some(pipeline) = index.and_then(|i| self.pipelines.get(i)) else { return };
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
