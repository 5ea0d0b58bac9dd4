//! The one place barriers come from. Every use of an image or buffer is an `Access`; a
//! `ResourceState` remembers the last write and the reads since, and `BarrierBatch::transition`
//! adds exactly the barrier needed to go from there to the next access (RAW, WAR, WAW and
//! layout changes), batched into a single `vkCmdPipelineBarrier` per pass.

use ash::vk;

/// How a pass uses a resource.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Access {
    ColorAttachmentWrite,
    DepthAttachmentWrite,
    /// Sampled (or texelFetch'ed) in a fragment shader.
    SampledFragment,
    SampledCompute,
    /// Sampled in a compute shader while another level of the same image is written
    /// (environment maps: the chain shares the GENERAL layout).
    SampledGeneralCompute,
    /// Sampled later by fragment and compute shaders alike (a one-off frame's results).
    SampledAnyShader,
    StorageWriteCompute,
    TransferSrc,
    TransferDst,
    /// Read by the CPU after the frame's fence (readback buffers).
    HostRead,
    Present,
}

struct AccessInfo {
    stage: vk::PipelineStageFlags,
    access: vk::AccessFlags,
    layout: vk::ImageLayout,
    write: bool,
}

impl Access {
    /// Whether the access writes (only writes may discard a target's old contents).
    pub fn is_write(self) -> bool {
        self.info().write
    }

    fn info(self) -> AccessInfo {
        use vk::AccessFlags as A;
        use vk::ImageLayout as L;
        use vk::PipelineStageFlags as S;
        let (stage, access, layout, write) = match self {
            Access::ColorAttachmentWrite => (
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_WRITE | A::COLOR_ATTACHMENT_READ,
                L::COLOR_ATTACHMENT_OPTIMAL,
                true,
            ),
            Access::DepthAttachmentWrite => (
                S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
                A::DEPTH_STENCIL_ATTACHMENT_WRITE | A::DEPTH_STENCIL_ATTACHMENT_READ,
                L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
                true,
            ),
            Access::SampledFragment => (S::FRAGMENT_SHADER, A::SHADER_READ, L::SHADER_READ_ONLY_OPTIMAL, false),
            Access::SampledCompute => (S::COMPUTE_SHADER, A::SHADER_READ, L::SHADER_READ_ONLY_OPTIMAL, false),
            Access::SampledGeneralCompute => (S::COMPUTE_SHADER, A::SHADER_READ, L::GENERAL, false),
            Access::SampledAnyShader => {
                (S::FRAGMENT_SHADER | S::COMPUTE_SHADER, A::SHADER_READ, L::SHADER_READ_ONLY_OPTIMAL, false)
            }
            Access::StorageWriteCompute => (S::COMPUTE_SHADER, A::SHADER_WRITE, L::GENERAL, true),
            Access::TransferSrc => (S::TRANSFER, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL, false),
            Access::TransferDst => (S::TRANSFER, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL, true),
            Access::HostRead => (S::HOST, A::HOST_READ, L::GENERAL, false),
            Access::Present => (S::BOTTOM_OF_PIPE, A::empty(), L::PRESENT_SRC_KHR, false),
        };
        AccessInfo { stage, access, layout, write }
    }

    /// The image usage flags this access needs (targets are created with the union).
    pub fn image_usage(self) -> vk::ImageUsageFlags {
        use vk::ImageUsageFlags as U;
        match self {
            Access::ColorAttachmentWrite => U::COLOR_ATTACHMENT,
            Access::DepthAttachmentWrite => U::DEPTH_STENCIL_ATTACHMENT,
            Access::SampledFragment
            | Access::SampledCompute
            | Access::SampledGeneralCompute
            | Access::SampledAnyShader => U::SAMPLED,
            Access::StorageWriteCompute => U::STORAGE,
            Access::TransferSrc => U::TRANSFER_SRC,
            Access::TransferDst => U::TRANSFER_DST,
            Access::HostRead | Access::Present => U::empty(),
        }
    }
}

/// Access bits that write; only these need making available (reads go in dst masks only).
const WRITE_BITS: vk::AccessFlags = vk::AccessFlags::from_raw(
    vk::AccessFlags::COLOR_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags::SHADER_WRITE.as_raw()
        | vk::AccessFlags::TRANSFER_WRITE.as_raw()
        | vk::AccessFlags::HOST_WRITE.as_raw()
        | vk::AccessFlags::MEMORY_WRITE.as_raw(),
);

/// What the GPU last did to a resource.
#[derive(Clone, Copy, Debug)]
pub struct ResourceState {
    layout: vk::ImageLayout,
    /// Stage and access of the last write (a layout transition counts as a write at the
    /// barrier's destination stage).
    write_stage: vk::PipelineStageFlags,
    write_access: vk::AccessFlags,
    /// Stages that have read since the last write; a later write must wait for them.
    read_stages: vk::PipelineStageFlags,
    /// Stages the last write has been made visible to.
    visible_stages: vk::PipelineStageFlags,
}

impl ResourceState {
    /// A resource whose contents are undefined and which nothing has touched.
    pub fn undefined() -> Self {
        ResourceState {
            layout: vk::ImageLayout::UNDEFINED,
            write_stage: vk::PipelineStageFlags::empty(),
            write_access: vk::AccessFlags::empty(),
            read_stages: vk::PipelineStageFlags::empty(),
            visible_stages: vk::PipelineStageFlags::empty(),
        }
    }

    /// A swapchain image just acquired: its contents are undefined and the acquire semaphore is
    /// waited at COLOR_ATTACHMENT_OUTPUT, so the first barrier must start at that stage.
    pub fn acquired() -> Self {
        ResourceState { write_stage: vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT, ..Self::undefined() }
    }

    pub fn layout(&self) -> vk::ImageLayout {
        self.layout
    }
}

/// One image barrier over mip levels `base..base + count` of every layer (colour aspect), for
/// work that walks a mip chain outside the frame graph (texture uploads, environment maps).
pub fn mip_barrier(
    image: vk::Image,
    base: u32,
    count: u32,
    old: vk::ImageLayout,
    new: vk::ImageLayout,
    src: vk::AccessFlags,
    dst: vk::AccessFlags,
) -> vk::ImageMemoryBarrier<'static> {
    vk::ImageMemoryBarrier::default()
        .src_access_mask(src)
        .dst_access_mask(dst)
        .old_layout(old)
        .new_layout(new)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(vk::ImageSubresourceRange {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            base_mip_level: base,
            level_count: count,
            base_array_layer: 0,
            layer_count: vk::REMAINING_ARRAY_LAYERS,
        })
}

/// Barriers gathered for one pass, recorded with one command.
#[derive(Default)]
pub struct BarrierBatch {
    src: vk::PipelineStageFlags,
    dst: vk::PipelineStageFlags,
    images: Vec<vk::ImageMemoryBarrier<'static>>,
    buffers: Vec<vk::BufferMemoryBarrier<'static>>,
}

/// The resource a transition applies to.
#[derive(Clone, Copy)]
pub enum Target {
    Image(vk::Image, vk::ImageAspectFlags),
    Buffer(vk::Buffer),
}

impl BarrierBatch {
    /// Moves `state` to `next`, adding a barrier when one is needed. `discard` says the old
    /// contents are not needed (a layout transition may then start from UNDEFINED).
    pub fn transition(&mut self, target: Target, state: &mut ResourceState, next: Access, discard: bool) {
        let n = next.info();
        let is_image = matches!(target, Target::Image(..));
        let layout_change = is_image && state.layout != n.layout;

        let (src_stage, src_access) = if n.write || layout_change {
            // Write (or transition) after anything: wait for the last write and every read since.
            (state.write_stage | state.read_stages, state.write_access)
        } else if !state.write_stage.is_empty() && !state.visible_stages.contains(n.stage) {
            // Read after write not yet made visible to this stage.
            (state.write_stage, state.write_access)
        } else {
            // Read after read, or after a write already visible here: no barrier.
            state.read_stages |= n.stage;
            return;
        };

        let old_layout = if discard { vk::ImageLayout::UNDEFINED } else { state.layout };
        let src_stage = if src_stage.is_empty() { vk::PipelineStageFlags::TOP_OF_PIPE } else { src_stage };
        let dst_stage = if n.stage.is_empty() { vk::PipelineStageFlags::BOTTOM_OF_PIPE } else { n.stage };
        self.src |= src_stage;
        self.dst |= dst_stage;
        // A second use of an image in one batch (a level read while another is written)
        // joins the first use's barrier: barriers in one command are not ordered with each
        // other, so a second barrier would not wait for the first one's layout transition.
        let merged = match target {
            Target::Image(image, _) => self.images.iter_mut().find(|b| b.image == image && b.new_layout == n.layout),
            Target::Buffer(_) => None,
        };
        if let Some(b) = merged {
            b.src_access_mask |= src_access;
            b.dst_access_mask |= n.access;
        } else {
            self.push(target, src_access, n.access, old_layout, n.layout);
        }
        Self::update(state, &n, dst_stage, layout_change);
    }

    fn push(
        &mut self,
        target: Target,
        src_access: vk::AccessFlags,
        dst_access: vk::AccessFlags,
        old_layout: vk::ImageLayout,
        new_layout: vk::ImageLayout,
    ) {
        match target {
            Target::Image(image, aspect) => self.images.push(
                vk::ImageMemoryBarrier::default()
                    .src_access_mask(src_access)
                    .dst_access_mask(dst_access)
                    .old_layout(old_layout)
                    .new_layout(new_layout)
                    .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .image(image)
                    .subresource_range(full_range(aspect)),
            ),
            Target::Buffer(buffer) => self.buffers.push(
                vk::BufferMemoryBarrier::default()
                    .src_access_mask(src_access)
                    .dst_access_mask(dst_access)
                    .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .buffer(buffer)
                    .offset(0)
                    .size(vk::WHOLE_SIZE),
            ),
        }
    }

    /// The resource's state after the access.
    fn update(state: &mut ResourceState, n: &AccessInfo, dst_stage: vk::PipelineStageFlags, layout_change: bool) {
        if n.write {
            *state = ResourceState {
                layout: n.layout,
                write_stage: dst_stage,
                write_access: n.access & WRITE_BITS,
                read_stages: vk::PipelineStageFlags::empty(),
                visible_stages: vk::PipelineStageFlags::empty(),
            };
        } else if layout_change {
            // The transition itself is the last write; it happened before dst_stage.
            *state = ResourceState {
                layout: n.layout,
                write_stage: dst_stage,
                write_access: vk::AccessFlags::empty(),
                read_stages: dst_stage,
                visible_stages: dst_stage,
            };
        } else {
            state.read_stages |= dst_stage;
            state.visible_stages |= dst_stage;
        }
    }

    /// (old layout, new layout) of each image barrier, and the batch's stages: what a frame
    /// description shows.
    pub fn summary(
        &self,
    ) -> (Vec<(vk::ImageLayout, vk::ImageLayout)>, usize, vk::PipelineStageFlags, vk::PipelineStageFlags) {
        let layouts = self.images.iter().map(|b| (b.old_layout, b.new_layout)).collect();
        (layouts, self.buffers.len(), self.src, self.dst)
    }

    pub fn is_empty(&self) -> bool {
        self.images.is_empty() && self.buffers.is_empty()
    }

    pub fn record(self, device: &ash::Device, cmd: vk::CommandBuffer) {
        if self.is_empty() {
            return;
        }
        pipeline_barrier(device, cmd, self.src, self.dst, &[], &self.buffers, &self.images);
    }
}

/// Every mip level and layer of an image.
pub fn full_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: vk::REMAINING_MIP_LEVELS,
        base_array_layer: 0,
        layer_count: vk::REMAINING_ARRAY_LAYERS,
    }
}

/// The one `vkCmdPipelineBarrier` call: the frame graph's batches, and work that walks a mip
/// chain or copies outside any graph (texture uploads, buffer uploads) with hand-made barriers.
pub fn pipeline_barrier(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    src: vk::PipelineStageFlags,
    dst: vk::PipelineStageFlags,
    memory: &[vk::MemoryBarrier<'_>],
    buffers: &[vk::BufferMemoryBarrier<'_>],
    images: &[vk::ImageMemoryBarrier<'_>],
) {
    // SAFETY: cmd is recording, outside a render pass; the barriers name live resources.
    unsafe { device.cmd_pipeline_barrier(cmd, src, dst, vk::DependencyFlags::empty(), memory, buffers, images) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use ash::vk::Handle;

    fn image() -> Target {
        Target::Image(vk::Image::from_raw(1), vk::ImageAspectFlags::COLOR)
    }

    #[test]
    fn write_then_read_needs_one_barrier_and_read_after_read_none() {
        let mut s = ResourceState::undefined();
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::ColorAttachmentWrite, true);
        assert_eq!(b.images.len(), 1);
        assert_eq!(b.images[0].old_layout, vk::ImageLayout::UNDEFINED);
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::SampledCompute, false);
        assert_eq!(b.images.len(), 1);
        assert_eq!(b.images[0].src_access_mask, vk::AccessFlags::COLOR_ATTACHMENT_WRITE);
        assert_eq!(b.src, vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT);
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::SampledCompute, false);
        assert!(b.is_empty(), "a second read at the same stage needs nothing");
    }

    #[test]
    fn read_in_a_new_stage_after_a_transition_waits_for_it() {
        let mut s = ResourceState::undefined();
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::StorageWriteCompute, true);
        b.transition(image(), &mut s, Access::SampledCompute, false);
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::SampledFragment, false);
        assert_eq!(b.images.len(), 1);
        assert_eq!(b.src, vk::PipelineStageFlags::COMPUTE_SHADER);
    }

    #[test]
    fn two_uses_of_one_image_in_a_batch_share_one_barrier() {
        let mut s = ResourceState::undefined();
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::SampledGeneralCompute, false);
        b.transition(image(), &mut s, Access::StorageWriteCompute, false);
        assert_eq!(b.images.len(), 1, "the write must not be a second, unordered barrier");
        assert_eq!(b.images[0].old_layout, vk::ImageLayout::UNDEFINED);
        assert_eq!(b.images[0].new_layout, vk::ImageLayout::GENERAL);
        assert!(b.images[0].dst_access_mask.contains(vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE));
    }

    #[test]
    fn write_after_reads_waits_for_every_reader() {
        let mut s = ResourceState::undefined();
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::ColorAttachmentWrite, true);
        b.transition(image(), &mut s, Access::SampledCompute, false);
        b.transition(image(), &mut s, Access::SampledFragment, false);
        let mut b = BarrierBatch::default();
        b.transition(image(), &mut s, Access::ColorAttachmentWrite, true);
        assert!(b.src.contains(vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::FRAGMENT_SHADER));
    }
}
