//! Read-back pass (transfer, headless frames only): copies the output image into a
//! host-visible buffer it declares, tightly packed RGBA8.

use ash::vk;

use crate::render::frame_data::MainFrame;
use crate::render::graph::{FramePlan, PassDecl, RecordContext, Size, TargetDesc, TargetId, TargetKind};
use crate::vk::barrier::Access;

pub const NAME: &str = "readback";

/// Declares the read-back buffer and the copy into it; returns the buffer.
pub fn add(plan: &mut FramePlan<'_, MainFrame>, output: TargetId) -> TargetId {
    let mut desc = TargetDesc::screen("readback", plan.desc(output).format).sized(Size::Screen).category("readback");
    desc.kind = TargetKind::Buffer { bytes_per_pixel: 4 };
    let buffer = plan.target(desc);
    let decl = PassDecl::transfer(NAME).uses(output, Access::TransferSrc).uses(buffer, Access::TransferDst);
    plan.add(decl, move |_| {
        Ok(Box::new(move |ctx: &RecordContext<'_, '_, MainFrame>| {
            let (Some(image), Some(buffer)) = (ctx.targets.raw_image(output), ctx.targets.buffer(buffer)) else {
                return;
            };
            let region = [vk::BufferImageCopy {
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: 0,
                    base_array_layer: 0,
                    layer_count: 1,
                },
                image_extent: vk::Extent3D {
                    width: ctx.targets.extent.width,
                    height: ctx.targets.extent.height,
                    depth: 1,
                },
                ..Default::default()
            }];
            // SAFETY: the image is in TRANSFER_SRC_OPTIMAL (the graph's barrier) and the buffer
            // holds it.
            unsafe {
                ctx.gpu.raw.cmd_copy_image_to_buffer(
                    ctx.cmd,
                    image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer.raw,
                    &region,
                )
            };
        }))
    });
    buffer
}
