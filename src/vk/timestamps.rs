//! GPU timestamps around every pass. Each frame slot has its own query pool; results are read
//! when the slot comes round again, after its fence, so reading never stalls the GPU.

use std::sync::Arc;

use ash::vk;

use super::device::{Garbage, Gpu};
use super::error::{VkResult, VkResultExt};

const MAX_PASSES: u32 = 32;

pub struct GpuTimer {
    gpu: Arc<Gpu>,
    pool: Option<vk::QueryPool>,
    names: Vec<&'static str>,
    /// True once a frame with queries was submitted and not read yet.
    pending: bool,
}

impl GpuTimer {
    pub fn new(gpu: &Arc<Gpu>, name: &str) -> VkResult<GpuTimer> {
        let pool = if gpu.timestamp_period_ns.is_some() {
            let info =
                vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(MAX_PASSES * 2);
            // SAFETY: valid device and create info.
            let p = unsafe { gpu.raw.create_query_pool(&info, None) }.vk("creating a timestamp query pool")?;
            gpu.set_name(p, name);
            Some(p)
        } else {
            None
        };
        Ok(GpuTimer { gpu: gpu.clone(), pool, names: Vec::new(), pending: false })
    }

    /// Resets the pool at the start of a frame's command buffer.
    pub fn begin_frame(&mut self, cmd: vk::CommandBuffer) {
        self.names.clear();
        self.pending = false;
        if let Some(pool) = self.pool {
            // SAFETY: outside a render pass; the previous results were read in `collect`.
            unsafe { self.gpu.raw.cmd_reset_query_pool(cmd, pool, 0, MAX_PASSES * 2) };
        }
    }

    /// Starts timing a pass; returns the index to give to `end`.
    pub fn begin(&mut self, cmd: vk::CommandBuffer, name: &'static str) -> Option<u32> {
        let pool = self.pool?;
        let i = self.names.len() as u32;
        if i >= MAX_PASSES {
            return None;
        }
        self.names.push(name);
        // BOTTOM_OF_PIPE, not TOP_OF_PIPE: the start is written once everything recorded
        // before has finished, so a pass's interval never includes the tail of earlier work
        // it overlaps (on NVIDIA a TOP_OF_PIPE stamp of a frame's first pass is written while
        // the previous frame still runs). Per-pass times then add up to the frame.
        // SAFETY: the query was reset at frame start.
        unsafe { self.gpu.raw.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, pool, 2 * i) };
        Some(i)
    }

    pub fn end(&mut self, cmd: vk::CommandBuffer, index: Option<u32>) {
        if let (Some(pool), Some(i)) = (self.pool, index) {
            // SAFETY: as in begin.
            unsafe { self.gpu.raw.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, pool, 2 * i + 1) };
        }
    }

    pub fn mark_submitted(&mut self) {
        self.pending = !self.names.is_empty();
    }

    /// The previous frame's pass times in milliseconds; call after the slot's fence.
    pub fn collect(&mut self) -> Vec<(&'static str, f64)> {
        let (Some(pool), Some(period)) = (self.pool, self.gpu.timestamp_period_ns) else {
            return Vec::new();
        };
        if !self.pending {
            return Vec::new();
        }
        self.pending = false;
        let mut ticks = vec![0u64; self.names.len() * 2];
        // SAFETY: the frame that wrote these queries has completed (its fence was waited for).
        let ok = unsafe { self.gpu.raw.get_query_pool_results(pool, 0, &mut ticks, vk::QueryResultFlags::TYPE_64) };
        if ok.is_err() {
            return Vec::new();
        }
        self.names
            .iter()
            .enumerate()
            .map(|(i, n)| (*n, ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * period * 1e-6))
            .collect()
    }
}

impl Drop for GpuTimer {
    fn drop(&mut self) {
        if let Some(p) = self.pool {
            self.gpu.retire(Garbage::QueryPool(p));
        }
    }
}
