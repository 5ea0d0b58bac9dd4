//! The shared body of full-screen compute passes: one pipeline, a per-pass set (set 1)
//! rebuilt when targets change, and a dispatch covering every pixel.

use std::sync::Arc;

use ash::vk;

use super::PipelineLayoutDesc;
use crate::render::shared_constants::SCREEN_GROUP_SIZE;
use crate::vk::descriptors::{write_set, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{Pipeline, PipelineCache, PipelineLayout};
use crate::vk::resources::Sampler;
use crate::vk::{Gpu, VkResult};

pub struct ScreenCompute {
    gpu: Arc<Gpu>,
    desc: &'static PipelineLayoutDesc,
    set_layout: DescriptorSetLayout,
    layout: PipelineLayout,
    pipeline: Pipeline,
    /// Point sampler for reading targets with texelFetch.
    pub sampler: Sampler,
    pass_set: Option<(DescriptorPool, vk::DescriptorSet)>,
    extent: vk::Extent2D,
    /// Workgroup edge in pixels (the shader's local size).
    group: u32,
}

impl ScreenCompute {
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        desc: &'static PipelineLayoutDesc,
    ) -> VkResult<Self> {
        Self::specialized(gpu, cache, frame_layout, desc, &[])
    }

    /// With specialization constants `(constant_id, value)` for the shader.
    pub fn specialized(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        desc: &'static PipelineLayoutDesc,
        constants: &[(u32, u32)],
    ) -> VkResult<Self> {
        Self::specialized_shader(gpu, cache, frame_layout, desc, 0, constants)
    }

    /// With the layout's `shader`-th shader (variants sharing one layout).
    pub fn specialized_shader(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        desc: &'static PipelineLayoutDesc,
        shader: usize,
        constants: &[(u32, u32)],
    ) -> VkResult<Self> {
        let (mut own, layout) = desc.create(gpu, frame_layout)?;
        let set_layout = own.remove(0);
        let pipeline =
            cache.compute_specialized(&layout, desc.shaders[shader], &format!("{} pipeline", desc.name), constants)?;
        let sampler = Sampler::nearest_clamp(gpu, &format!("{} sampler", desc.name))?;
        Ok(ScreenCompute {
            gpu: gpu.clone(),
            desc,
            set_layout,
            layout,
            pipeline,
            sampler,
            pass_set: None,
            extent: vk::Extent2D::default(),
            group: SCREEN_GROUP_SIZE,
        })
    }

    /// For shaders whose workgroup is `group` x `group` pixels (the lighting pass's tiles).
    pub fn with_group(mut self, group: u32) -> Self {
        self.group = group;
        self
    }

    /// Points set 1 at new targets. A fresh pool each time: the old set may still be in use
    /// by a frame in flight, so it is released with its pool after that frame.
    pub fn bind(&mut self, descriptors: &[(u32, Descriptor)], extent: vk::Extent2D) -> VkResult<()> {
        let (pool, mut sets) =
            DescriptorPool::for_sets(&self.gpu, &self.set_layout, 1, &format!("{} set 1", self.desc.name))?;
        let set = sets.remove(0);
        write_set(&self.gpu, &self.set_layout, set, descriptors);
        self.pass_set = Some((pool, set));
        self.extent = extent;
        Ok(())
    }

    pub fn dispatch(&self, cmd: vk::CommandBuffer, frame_set: vk::DescriptorSet) {
        let Some((_, set)) = &self.pass_set else {
            return;
        };
        let d = &self.gpu.raw;
        let groups = |n: u32| n.div_ceil(self.group);
        // SAFETY: recording outside a render pass; the sets point at live targets.
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout.raw,
                0,
                &[frame_set, *set],
                &[],
            );
            d.cmd_dispatch(cmd, groups(self.extent.width), groups(self.extent.height), 1);
        }
    }
}
