//! Bloom pass (compute, `bloom` effect): a bright pass and a chain of half-size levels down
//! (13-tap, Karis's average on the first level), then back up (3x3 tent, each level adding
//! its down level), as one pass of `2 levels - 1` dependent steps whose barriers the graph
//! places. The tonemap pass adds the top of the up chain to the image (`--set bloom=...`).

use std::sync::Arc;

use ash::vk;

use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets, MAX_BLOOM_LEVELS};
use crate::render::shared_constants::{BLOOM_STEP_DOWN, BLOOM_STEP_PREFILTER, BLOOM_STEP_UP};
use crate::vk::barrier::Access;
use crate::vk::descriptors::{write_set, BindingDesc, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{Pipeline, PipelineCache, PipelineLayout};
use crate::vk::resources::Sampler;
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "bloom";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const SAMPLED: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

/// Set 1 of post/bloom.comp.
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, SAMPLED, CS, "src"),
    BindingDesc::new(1, SAMPLED, CS, "add"),
    BindingDesc::new(2, vk::DescriptorType::STORAGE_IMAGE, CS, "dst"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/bloom.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((CS, 4)),
};

/// One dispatch: its mode, what it reads (and adds), what it writes.
#[derive(Clone, Copy, Debug)]
struct Step {
    mode: u32,
    src: ResourceId,
    add: Option<ResourceId>,
    dst: ResourceId,
}

/// The image the tonemap pass adds: the top of the up chain (or the one down level).
pub fn result(levels: u32) -> ResourceId {
    if levels <= 1 {
        ResourceId::BloomDown(0)
    } else {
        ResourceId::BloomUp(0)
    }
}

fn plan_steps(levels: u32) -> Vec<Step> {
    let n = levels.clamp(1, MAX_BLOOM_LEVELS as u32) as u8;
    let mut steps =
        vec![Step { mode: BLOOM_STEP_PREFILTER, src: ResourceId::Hdr, add: None, dst: ResourceId::BloomDown(0) }];
    for i in 1..n {
        steps.push(Step {
            mode: BLOOM_STEP_DOWN,
            src: ResourceId::BloomDown(i - 1),
            add: None,
            dst: ResourceId::BloomDown(i),
        });
    }
    for i in (0..n.saturating_sub(1)).rev() {
        let below = if i + 2 == n { ResourceId::BloomDown(i + 1) } else { ResourceId::BloomUp(i + 1) };
        steps.push(Step {
            mode: BLOOM_STEP_UP,
            src: below,
            add: Some(ResourceId::BloomDown(i)),
            dst: ResourceId::BloomUp(i),
        });
    }
    steps
}

pub struct BloomPass {
    gpu: Arc<Gpu>,
    set_layout: DescriptorSetLayout,
    layout: PipelineLayout,
    pipeline: Pipeline,
    linear: Sampler,
    nearest: Sampler,
    steps: Vec<Step>,
    step_accesses: Vec<Vec<(ResourceId, Access)>>,
    all_accesses: Vec<(ResourceId, Access)>,
    /// One set per step, and each step's destination size.
    sets: Option<(DescriptorPool, Vec<vk::DescriptorSet>)>,
    extents: Vec<vk::Extent2D>,
}

impl BloomPass {
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        levels: u32,
    ) -> VkResult<Self> {
        let (mut own, layout) = LAYOUT.create(gpu, frame_layout)?;
        let set_layout = own.remove(0);
        let pipeline = cache.compute(&layout, LAYOUT.shaders[0], "bloom pipeline")?;
        let steps = plan_steps(levels);
        let step_accesses: Vec<Vec<(ResourceId, Access)>> = steps
            .iter()
            .map(|s| {
                let mut a = vec![(s.src, Access::SampledCompute)];
                a.extend(s.add.map(|id| (id, Access::SampledCompute)));
                a.push((s.dst, Access::StorageWriteCompute));
                a
            })
            .collect();
        let all_accesses = step_accesses.iter().flatten().copied().collect();
        Ok(BloomPass {
            gpu: gpu.clone(),
            set_layout,
            layout,
            pipeline,
            linear: Sampler::linear_clamp(gpu, "bloom sampler (linear)")?,
            nearest: Sampler::nearest_clamp(gpu, "bloom sampler (nearest)")?,
            steps,
            step_accesses,
            all_accesses,
            sets: None,
            extents: Vec::new(),
        })
    }
}

impl Pass for BloomPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &[(ResourceId, Access)] {
        &self.all_accesses
    }

    fn steps(&self) -> usize {
        self.steps.len()
    }

    fn step_accesses(&self, step: usize) -> &[(ResourceId, Access)] {
        &self.step_accesses[step]
    }

    fn discards(&self, id: ResourceId) -> bool {
        // Every level is written whole by its step (the graph discards on writes only).
        matches!(id, ResourceId::BloomDown(_) | ResourceId::BloomUp(_))
    }

    fn bind_targets(&mut self, targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        let (pool, sets) =
            DescriptorPool::for_sets(&self.gpu, &self.set_layout, self.steps.len() as u32, "bloom set 1")?;
        self.extents.clear();
        for (step, set) in self.steps.iter().zip(&sets) {
            write_set(
                &self.gpu,
                &self.set_layout,
                *set,
                &[
                    (0, Descriptor::SampledImage(targets.view(step.src), self.linear.raw)),
                    // Down steps read no second input: the source stands in, never read.
                    (1, Descriptor::SampledImage(targets.view(step.add.unwrap_or(step.src)), self.nearest.raw)),
                    (2, Descriptor::StorageImage(targets.view(step.dst))),
                ],
            );
            self.extents.push(targets.extent_of(step.dst));
        }
        self.sets = Some((pool, sets));
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        for step in 0..self.steps.len() {
            self.record_step(ctx, step);
        }
    }

    fn record_step(&mut self, ctx: &RecordContext<'_>, step: usize) {
        let Some((_, sets)) = &self.sets else { return };
        let d = &ctx.gpu.raw;
        let e = self.extents[step];
        // SAFETY: recording outside a render pass; the sets point at live targets.
        unsafe {
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(
                ctx.cmd,
                vk::PipelineBindPoint::COMPUTE,
                self.layout.raw,
                0,
                &[ctx.frame_set, sets[step]],
                &[],
            );
            d.cmd_push_constants(ctx.cmd, self.layout.raw, CS, 0, &self.steps[step].mode.to_le_bytes());
            d.cmd_dispatch(ctx.cmd, e.width.div_ceil(8), e.height.div_ceil(8), 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_goes_down_then_up_reading_only_what_was_written() {
        let steps = plan_steps(4);
        assert_eq!(steps.len(), 7);
        let mut written = vec![ResourceId::Hdr];
        for s in &steps {
            assert!(written.contains(&s.src), "{s:?} reads before a write");
            if let Some(a) = s.add {
                assert!(written.contains(&a), "{s:?}");
            }
            written.push(s.dst);
        }
        assert_eq!(steps.last().map(|s| s.dst), Some(result(4)));
        assert_eq!(plan_steps(1).len(), 1);
        assert_eq!(result(1), ResourceId::BloomDown(0));
    }
}
