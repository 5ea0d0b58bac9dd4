//! Light data pass (transfer): copies the frame's lights (set 0 `lights`, 48 bytes each) into
//! the `light.data` image, three RGBA32F texels a light, LIGHTS_PER_ROW lights a row, which
//! the lighting pass reads with texelFetch (light_data.glsl). A CPU driver loads a storage
//! buffer one invocation at a time but fetches texels for a whole group at once; in the
//! fortress at 640x360 on lavapipe the lights' loads from the buffer were over half the light
//! loop's time (docs/perf.md).

use ash::vk;

use crate::render::frame_data::MainFrame;
use crate::render::graph::{FramePlan, PassDecl, RecordContext, Size, TargetDesc, TargetId};
use crate::render::lights::GpuLight;
use crate::render::shared_constants::LIGHTS_PER_ROW;
use crate::vk::barrier::Access;

pub const NAME: &str = "light_data";

/// RGBA32F texels a light takes.
const TEXELS_PER_LIGHT: u32 = (std::mem::size_of::<GpuLight>() / 16) as u32;

/// The image's size for `lights` lights (at least one texel row, for a scene without lights).
pub fn size(lights: u32) -> (u32, u32) {
    let per_row = lights.clamp(1, LIGHTS_PER_ROW);
    (per_row * TEXELS_PER_LIGHT, lights.div_ceil(LIGHTS_PER_ROW).max(1))
}

/// Declares the image and the copy into it; returns the image.
pub fn add(plan: &mut FramePlan<'_, MainFrame>, lights: u32) -> TargetId {
    let (w, h) = size(lights);
    let desc =
        TargetDesc::screen("light.data", vk::Format::R32G32B32A32_SFLOAT).sized(Size::Fixed(w, h)).category("lights");
    let image = plan.target(desc);
    let decl = PassDecl::transfer(NAME).uses(image, Access::TransferDst);
    plan.add(decl, move |_| {
        Ok(Box::new(move |ctx: &RecordContext<'_, '_, MainFrame>| {
            let (buffer, count) = ctx.frame.lights;
            let Some(target) = ctx.targets.raw_image(image) else {
                return;
            };
            let layers = vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            };
            // Full rows, then what is left of the last one (the buffer ends there).
            let (full, rest) = (count / LIGHTS_PER_ROW, count % LIGHTS_PER_ROW);
            let row_bytes = (LIGHTS_PER_ROW * TEXELS_PER_LIGHT * 16) as u64;
            let mut regions = Vec::with_capacity(2);
            if full > 0 {
                regions.push(vk::BufferImageCopy {
                    image_subresource: layers,
                    image_extent: vk::Extent3D { width: LIGHTS_PER_ROW * TEXELS_PER_LIGHT, height: full, depth: 1 },
                    ..Default::default()
                });
            }
            if rest > 0 {
                regions.push(vk::BufferImageCopy {
                    buffer_offset: full as u64 * row_bytes,
                    image_subresource: layers,
                    image_offset: vk::Offset3D { x: 0, y: full as i32, z: 0 },
                    image_extent: vk::Extent3D { width: rest * TEXELS_PER_LIGHT, height: 1, depth: 1 },
                    ..Default::default()
                });
            }
            if regions.is_empty() {
                return;
            }
            // SAFETY: the image is in TRANSFER_DST_OPTIMAL (the graph's barrier); the buffer
            // holds `count` lights, written by the host before the frame was submitted.
            unsafe {
                ctx.gpu.raw.cmd_copy_buffer_to_image(
                    ctx.cmd,
                    buffer,
                    target,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &regions,
                )
            };
        }))
    });
    image
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_image_holds_every_light_in_rows() {
        assert_eq!(TEXELS_PER_LIGHT, 3);
        assert_eq!(size(0), (3, 1));
        assert_eq!(size(66), (198, 1));
        assert_eq!(size(LIGHTS_PER_ROW), (3 * LIGHTS_PER_ROW, 1));
        assert_eq!(size(LIGHTS_PER_ROW + 1), (3 * LIGHTS_PER_ROW, 2));
        assert_eq!(size(65536), (3 * LIGHTS_PER_ROW, 64));
    }
}
