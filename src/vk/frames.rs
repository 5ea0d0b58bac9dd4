//! Frames in flight: each slot has its command buffer, fence, acquire semaphore and timer.
//! `begin` waits for the slot's previous use, which is also when that frame's garbage and
//! timestamps are collected.

use std::sync::Arc;

use ash::vk;

use super::device::Gpu;
use super::error::{VkResult, VkResultExt};
use super::timestamps::GpuTimer;

pub const FRAMES_IN_FLIGHT: usize = 2;

pub struct FrameSlot {
    pub index: usize,
    pool: vk::CommandPool,
    pub cmd: vk::CommandBuffer,
    fence: vk::Fence,
    /// Signalled by vkAcquireNextImageKHR for this frame.
    pub image_available: vk::Semaphore,
    pub timer: GpuTimer,
    serial: u64,
}

pub struct Frames {
    gpu: Arc<Gpu>,
    slots: Vec<FrameSlot>,
    current: usize,
    /// Frames submitted so far.
    pub frame_number: u64,
}

impl Frames {
    pub fn new(gpu: &Arc<Gpu>) -> VkResult<Frames> {
        let d = &gpu.raw;
        let mut slots = Vec::new();
        for index in 0..FRAMES_IN_FLIGHT {
            // SAFETY: plain object creation; destroyed in Drop after the device is idle.
            unsafe {
                let (pool, cmd) = gpu.command_pool_with_buffer(&format!("frame {index} commands"))?;
                let fence = d
                    .create_fence(&vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED), None)
                    .vk("creating a frame fence")?;
                gpu.set_name(fence, &format!("frame {index} fence"));
                let image_available =
                    d.create_semaphore(&vk::SemaphoreCreateInfo::default(), None).vk("creating a semaphore")?;
                gpu.set_name(image_available, &format!("frame {index} image available"));
                let timer = GpuTimer::new(gpu, &format!("frame {index} timestamps"))?;
                slots.push(FrameSlot { index, pool, cmd, fence, image_available, timer, serial: 0 });
            }
        }
        Ok(Frames { gpu: gpu.clone(), slots, current: 0, frame_number: 0 })
    }

    /// Waits until the current slot is free, then starts recording into it. Returns the slot
    /// and the GPU times of the frame that last used it.
    pub fn begin(&mut self) -> VkResult<(&mut FrameSlot, Vec<(&'static str, f64)>)> {
        let gpu = &self.gpu;
        let slot = &mut self.slots[self.current];
        // SAFETY: the fence and pool belong to this slot; after the wait the GPU is done with them.
        unsafe {
            gpu.raw.wait_for_fences(&[slot.fence], true, u64::MAX).vk("waiting for a frame fence")?;
        }
        gpu.completed(slot.serial);
        let times = slot.timer.collect();
        unsafe {
            gpu.raw
                .reset_command_pool(slot.pool, vk::CommandPoolResetFlags::empty())
                .vk("resetting a frame command pool")?;
            gpu.raw
                .begin_command_buffer(
                    slot.cmd,
                    &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .vk("beginning a frame command buffer")?;
        }
        slot.timer.begin_frame(slot.cmd);
        Ok((slot, times))
    }

    pub fn current(&mut self) -> &mut FrameSlot {
        &mut self.slots[self.current]
    }

    /// Ends and submits the current slot's commands, then moves to the next slot.
    pub fn submit(
        &mut self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags)],
        signal: &[vk::Semaphore],
    ) -> VkResult<()> {
        let gpu = &self.gpu;
        let slot = &mut self.slots[self.current];
        let wait_sems: Vec<_> = wait.iter().map(|w| w.0).collect();
        let wait_stages: Vec<_> = wait.iter().map(|w| w.1).collect();
        let cmds = [slot.cmd];
        let submit = [vk::SubmitInfo::default()
            .wait_semaphores(&wait_sems)
            .wait_dst_stage_mask(&wait_stages)
            .command_buffers(&cmds)
            .signal_semaphores(signal)];
        // SAFETY: the command buffer is recording and was begun by `begin`; the fence is
        // signalled (waited in `begin`) and reset only now, right before the submit.
        unsafe {
            gpu.raw.end_command_buffer(slot.cmd).vk("ending a frame command buffer")?;
            gpu.raw.reset_fences(&[slot.fence]).vk("resetting a frame fence")?;
            gpu.raw.queue_submit(gpu.queue, &submit, slot.fence).vk("submitting a frame")?;
        }
        slot.serial = gpu.submitted();
        slot.timer.mark_submitted();
        self.current = (self.current + 1) % self.slots.len();
        self.frame_number += 1;
        Ok(())
    }

    /// Waits for every slot, then returns the last timings of each (oldest first).
    pub fn finish(&mut self) -> VkResult<Vec<Vec<(&'static str, f64)>>> {
        self.gpu.wait_idle()?;
        let n = self.slots.len();
        let mut out = Vec::new();
        for k in 0..n {
            let slot = &mut self.slots[(self.current + k) % n];
            let t = slot.timer.collect();
            if !t.is_empty() {
                out.push(t);
            }
        }
        Ok(out)
    }
}

impl Drop for Frames {
    fn drop(&mut self) {
        let d = &self.gpu.raw;
        // SAFETY: wait for all frames, then destroy what only this struct owns.
        unsafe {
            let _ = d.device_wait_idle();
            for s in &self.slots {
                d.destroy_semaphore(s.image_available, None);
                d.destroy_fence(s.fence, None);
                d.destroy_command_pool(s.pool, None);
            }
        }
    }
}
