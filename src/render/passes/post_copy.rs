//! Post copy pass (transfer, `post=compute`): moves the compute post pass's storage image
//! (`post.out`, RGBA8 UNORM holding sRGB-encoded values) into the output, which is rarely
//! storage-capable (sRGB formats, swapchain images): `vkCmdCopyImage` when the output's texels
//! are four bytes in RGBA or BGRA order (the post pass already swizzled for BGRA, and the
//! copy moves bytes unchanged, so an _SRGB output receives the encoded values it expects),
//! `vkCmdBlitImage` (which converts) for any other format.

use ash::vk;

use crate::render::frame_data::MainFrame;
use crate::render::graph::{FramePlan, PassDecl, RecordContext, TargetId};
use crate::vk::barrier::Access;

pub const NAME: &str = "post_copy";

/// Whether a copy (bytes as they are) can fill an output of `format` from RGBA8 bytes.
pub use crate::vk::swapchain::takes_rgba8_copy as copies;

/// Whether the post pass must write BGRA for the copy into `format`.
pub fn swizzles(format: vk::Format) -> bool {
    matches!(format, vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB)
}

/// Declares the copy of `src` (the output's size) into `output`.
pub fn add(plan: &mut FramePlan<'_, MainFrame>, src: TargetId, output: TargetId) {
    let copy = copies(plan.desc(output).format);
    let decl = PassDecl::transfer(NAME).uses(src, Access::TransferSrc).uses(output, Access::TransferDst);
    plan.add(decl, move |_| {
        Ok(Box::new(move |ctx: &RecordContext<'_, '_, MainFrame>| {
            let (Some(from), Some(to)) = (ctx.targets.raw_image(src), ctx.targets.raw_image(output)) else {
                return;
            };
            let e = ctx.targets.extent;
            let layers = vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            };
            let (src_layout, dst_layout) =
                (vk::ImageLayout::TRANSFER_SRC_OPTIMAL, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
            // SAFETY: both images are in the layouts named (the graph's barriers) and of the
            // output's size; the formats are size-compatible for the copy (`copies`).
            unsafe {
                if copy {
                    let region = [vk::ImageCopy {
                        src_subresource: layers,
                        dst_subresource: layers,
                        extent: vk::Extent3D { width: e.width, height: e.height, depth: 1 },
                        ..Default::default()
                    }];
                    ctx.gpu.raw.cmd_copy_image(ctx.cmd, from, src_layout, to, dst_layout, &region);
                } else {
                    let corner = vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
                    let region = [vk::ImageBlit {
                        src_subresource: layers,
                        src_offsets: [vk::Offset3D::default(), corner],
                        dst_subresource: layers,
                        dst_offsets: [vk::Offset3D::default(), corner],
                    }];
                    ctx.gpu.raw.cmd_blit_image(ctx.cmd, from, src_layout, to, dst_layout, &region, vk::Filter::NEAREST);
                }
            }
        }))
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_byte_outputs_are_copied_and_only_bgra_ones_swizzled() {
        assert!(copies(vk::Format::B8G8R8A8_SRGB) && swizzles(vk::Format::B8G8R8A8_SRGB));
        assert!(copies(vk::Format::R8G8B8A8_SRGB) && !swizzles(vk::Format::R8G8B8A8_SRGB));
        assert!(!copies(vk::Format::A2B10G10R10_UNORM_PACK32) && !swizzles(vk::Format::A2B10G10R10_UNORM_PACK32));
    }
}
