//! Read-back pass (transfer, headless frames only): copies the output image into a
//! host-visible buffer, tightly packed RGBA8.

use ash::vk;

use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::vk::barrier::Access;
use crate::vk::VkResult;

pub const NAME: &str = "readback";

const ACCESSES: &[(ResourceId, Access)] =
    &[(ResourceId::Output, Access::TransferSrc), (ResourceId::Readback, Access::TransferDst)];

pub struct ReadbackPass;

impl Pass for ReadbackPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &'static [(ResourceId, Access)] {
        ACCESSES
    }

    fn discards(&self, id: ResourceId) -> bool {
        id == ResourceId::Readback
    }

    fn bind_targets(&mut self, _targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        let Some(buffer) = &ctx.targets.readback else {
            return;
        };
        let image = ctx.targets.image(ResourceId::Output);
        let region = [vk::BufferImageCopy {
            buffer_offset: 0,
            buffer_row_length: 0,
            buffer_image_height: 0,
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_offset: vk::Offset3D::default(),
            image_extent: vk::Extent3D { width: ctx.targets.extent.width, height: ctx.targets.extent.height, depth: 1 },
        }];
        // SAFETY: the image is in TRANSFER_SRC_OPTIMAL (the graph's barrier) and the buffer holds it.
        unsafe {
            ctx.gpu.raw.cmd_copy_image_to_buffer(
                ctx.cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw,
                &region,
            )
        };
    }
}
