//! Classic `VkRenderPass`es with one subpass. Attachments stay in their attachment layout from
//! start to end: every layout transition is done by the frame's barriers (`barrier.rs`), so the
//! render pass holds no hidden synchronisation.

use std::sync::Arc;

use ash::vk;

use super::device::{Garbage, Gpu};
use super::error::{VkResult, VkResultExt};

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct RenderPassDesc {
    /// Each colour attachment's format and load op: CLEAR, LOAD, or DONT_CARE when the pass
    /// overwrites every pixel.
    pub colors: Vec<(vk::Format, vk::AttachmentLoadOp)>,
    pub depth: Option<(vk::Format, vk::AttachmentLoadOp)>,
}

pub struct RenderPass {
    gpu: Arc<Gpu>,
    pub raw: vk::RenderPass,
    pub desc: RenderPassDesc,
}

impl RenderPass {
    pub fn new(gpu: &Arc<Gpu>, desc: RenderPassDesc, name: &str) -> VkResult<RenderPass> {
        let mut attachments = Vec::new();
        let mut color_refs = Vec::new();
        for (i, (f, load)) in desc.colors.iter().enumerate() {
            attachments.push(
                vk::AttachmentDescription::default()
                    .format(*f)
                    .samples(vk::SampleCountFlags::TYPE_1)
                    .load_op(*load)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                    .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                    .initial_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .final_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
            );
            color_refs.push(vk::AttachmentReference {
                attachment: i as u32,
                layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            });
        }
        let depth_ref = desc.depth.map(|(f, load)| {
            attachments.push(
                vk::AttachmentDescription::default()
                    .format(f)
                    .samples(vk::SampleCountFlags::TYPE_1)
                    .load_op(load)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                    .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                    .initial_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
                    .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
            );
            vk::AttachmentReference {
                attachment: attachments.len() as u32 - 1,
                layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
            }
        });
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_refs);
        if let Some(d) = depth_ref.as_ref() {
            subpass = subpass.depth_stencil_attachment(d);
        }
        let subpasses = [subpass];
        let info = vk::RenderPassCreateInfo::default().attachments(&attachments).subpasses(&subpasses);
        // SAFETY: valid device and create info.
        let raw = unsafe { gpu.raw.create_render_pass(&info, None) }.vk("creating a render pass")?;
        gpu.set_name(raw, name);
        Ok(RenderPass { gpu: gpu.clone(), raw, desc })
    }
}

impl Drop for RenderPass {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::RenderPass(self.raw));
    }
}

pub struct Framebuffer {
    gpu: Arc<Gpu>,
    pub raw: vk::Framebuffer,
    pub extent: vk::Extent2D,
}

impl Framebuffer {
    pub fn new(
        gpu: &Arc<Gpu>,
        pass: &RenderPass,
        views: &[vk::ImageView],
        extent: vk::Extent2D,
        name: &str,
    ) -> VkResult<Self> {
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(pass.raw)
            .attachments(views)
            .width(extent.width)
            .height(extent.height)
            .layers(1);
        // SAFETY: views match the render pass's attachments.
        let raw = unsafe { gpu.raw.create_framebuffer(&info, None) }.vk("creating a framebuffer")?;
        gpu.set_name(raw, name);
        Ok(Framebuffer { gpu: gpu.clone(), raw, extent })
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::Framebuffer(self.raw));
    }
}
