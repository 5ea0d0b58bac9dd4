//! The shared body of full-screen raster passes (tonemap, FXAA): one pipeline drawing a
//! full-screen triangle with its push constants; the graph begins the render pass and binds
//! the pass's inputs.

use ash::vk;

use crate::render::graph::{Frame, PassRecord, PassSetup, RecordContext};
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub struct FullscreenDraw {
    pipeline: Pipeline,
    /// 32-bit words pushed to the fragment shader.
    push: Vec<u8>,
}

impl FullscreenDraw {
    /// `desc`'s first shader is the vertex stage, its second the fragment stage.
    pub fn new(setup: &PassSetup<'_>, desc: &'static PipelineLayoutDesc, push: &[u32]) -> VkResult<Self> {
        let pipeline = setup.cache.graphics(
            &GraphicsDesc {
                vertex: desc.shaders[0],
                fragment: desc.shaders[1],
                vertex_bindings: &[],
                vertex_attributes: &[],
                layout: setup.layout.expect("a full-screen pass has a layout"),
                render_pass: setup.render_pass,
                color_attachments: setup.color_attachments,
                depth_test: None,
                depth_write: false,
                blend: false,
                cull: vk::CullModeFlags::NONE,
            },
            &format!("{} pipeline", desc.name),
        )?;
        Ok(FullscreenDraw { pipeline, push: push.iter().flat_map(|w| w.to_le_bytes()).collect() })
    }
}

impl<F: Frame> PassRecord<F> for FullscreenDraw {
    fn record(&mut self, ctx: &RecordContext<'_, '_, F>) {
        let d = &ctx.gpu.raw;
        // SAFETY: recording inside the pass's render pass; its sets are bound.
        unsafe {
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_push_constants(ctx.cmd, ctx.layout, vk::ShaderStageFlags::FRAGMENT, 0, &self.push);
            d.cmd_draw(ctx.cmd, 3, 1, 0, 0);
        }
    }
}
