//! Overlay pass (raster, only when the game asks for it: `Settings::overlay`): the HUD, menus,
//! banners and fades, drawn after post-processing straight onto the output image as
//! screen-space quads from the frame's quad list (set 0 `overlay`), textured from the
//! UI atlas (glyphs and sprites) and blended with premultiplied alpha.

use ash::vk;

use super::is_srgb;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{ExternalImage, FramePlan, Load, PassDecl, PassRecord, PassSetup, RecordContext, TargetId};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub const NAME: &str = "overlay";

const BINDINGS: &[BindingDesc] =
    &[BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "atlas")];

const VS_FS: vk::ShaderStageFlags =
    vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw());

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/overlay.vert", "post/overlay.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((VS_FS, 16)),
};

/// Declares the pass over the output; `atlas` is the UI atlas's texture.
pub fn add(plan: &mut FramePlan<'_, MainFrame>, output: TargetId, atlas: ExternalImage) {
    let decl = PassDecl::raster(NAME, &LAYOUT).color(output, Load::Keep).external("atlas", atlas);
    let srgb = is_srgb(plan.desc(output).format);
    plan.add(decl, move |setup| Ok(Box::new(OverlayPass::new(setup, srgb)?)));
}

struct OverlayPass {
    pipeline: Pipeline,
    srgb: bool,
}

impl OverlayPass {
    fn new(setup: &PassSetup<'_>, srgb: bool) -> VkResult<Self> {
        let pipeline = setup.cache.graphics(
            &GraphicsDesc {
                vertex: LAYOUT.shaders[0],
                fragment: LAYOUT.shaders[1],
                vertex_bindings: &[],
                vertex_attributes: &[],
                layout: setup.layout.expect("the overlay pass has a layout"),
                render_pass: setup.render_pass,
                color_attachments: setup.color_attachments,
                depth_test: None,
                depth_write: false,
                blend: true,
                cull: vk::CullModeFlags::NONE,
            },
            "overlay pipeline",
        )?;
        Ok(OverlayPass { pipeline, srgb })
    }
}

impl PassRecord<MainFrame> for OverlayPass {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        let quads = ctx.frame.overlay_quads;
        if quads == 0 {
            return;
        }
        let d = &ctx.gpu.raw;
        let mut push = [0u8; 16];
        push[0..4].copy_from_slice(&(ctx.extent.width as f32).to_le_bytes());
        push[4..8].copy_from_slice(&(ctx.extent.height as f32).to_le_bytes());
        push[8..12].copy_from_slice(&u32::from(self.srgb).to_le_bytes());
        // SAFETY: recording inside the pass's render pass; its sets are bound.
        unsafe {
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_push_constants(ctx.cmd, ctx.layout, VS_FS, 0, &push);
            d.cmd_draw(ctx.cmd, 6, quads, 0, 0);
        }
    }
}
