//! Overlay pass (raster, only when the game asks for it: `RendererOptions::overlay`): the HUD,
//! menus, banners and fades, drawn after post-processing straight onto the output image as
//! screen-space quads from the frame's quad list, textured from the UI atlas (glyphs and
//! sprites, `ui/atlas.rs`) and blended with premultiplied alpha.

use std::sync::Arc;

use ash::vk;

use super::gbuffer::set_viewport;
use super::tonemap::is_srgb;
use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::vk::barrier::Access;
use crate::vk::descriptors::{write_set, BindingDesc, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineCache, PipelineLayout};
use crate::vk::render_pass::{Framebuffer, RenderPass, RenderPassDesc};
use crate::vk::resources::{Image, Sampler};
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "overlay";

const BINDINGS: &[BindingDesc] =
    &[BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "atlas")];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/overlay.vert", "post/overlay.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((
        vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw()),
        16,
    )),
};

const ACCESSES: &[(ResourceId, Access)] = &[(ResourceId::Output, Access::ColorAttachmentWrite)];

pub struct OverlayPass {
    gpu: Arc<Gpu>,
    render_pass: RenderPass,
    _set_layouts: Vec<DescriptorSetLayout>,
    layout: PipelineLayout,
    pipeline: Pipeline,
    _atlas: Image,
    _sampler: Sampler,
    _pool: DescriptorPool,
    set: vk::DescriptorSet,
    framebuffers: Vec<Framebuffer>,
    srgb: bool,
}

impl OverlayPass {
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        output: vk::Format,
        atlas: &crate::ui::Atlas,
    ) -> VkResult<Self> {
        let render_pass = RenderPass::new(
            gpu,
            RenderPassDesc { colors: vec![output], depth: None, load: vk::AttachmentLoadOp::LOAD },
            "overlay render pass",
        )?;
        let (set_layouts, layout) = LAYOUT.create(gpu, frame_layout)?;
        let pipeline = cache.graphics(
            &GraphicsDesc {
                vertex: LAYOUT.shaders[0],
                fragment: LAYOUT.shaders[1],
                vertex_bindings: &[],
                vertex_attributes: &[],
                layout: &layout,
                render_pass: render_pass.raw,
                color_attachments: 1,
                depth_test: None,
                depth_write: false,
                blend: true,
                cull: vk::CullModeFlags::NONE,
            },
            "overlay pipeline",
        )?;
        let (w, h) = (crate::ui::atlas::WIDTH, crate::ui::atlas::HEIGHT);
        let image = Image::texture(gpu, vk::Format::R8G8B8A8_UNORM, w, h, &atlas.rgba8, "overlay atlas")?;
        let sampler = Sampler::linear_clamp(gpu, "overlay atlas sampler")?;
        let (pool, mut sets) = DescriptorPool::for_sets(gpu, &set_layouts[0], 1, "overlay set 1")?;
        let set = sets.remove(0);
        write_set(gpu, &set_layouts[0], set, &[(0, Descriptor::SampledImage(image.view, sampler.raw))]);
        Ok(OverlayPass {
            gpu: gpu.clone(),
            render_pass,
            _set_layouts: set_layouts,
            layout,
            pipeline,
            _atlas: image,
            _sampler: sampler,
            _pool: pool,
            set,
            framebuffers: Vec::new(),
            srgb: is_srgb(output),
        })
    }
}

impl Pass for OverlayPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &[(ResourceId, Access)] {
        ACCESSES
    }

    fn bind_targets(&mut self, targets: &Targets, outputs: &[vk::ImageView]) -> VkResult<()> {
        self.framebuffers = outputs
            .iter()
            .enumerate()
            .map(|(i, v)| {
                Framebuffer::new(
                    &self.gpu,
                    &self.render_pass,
                    &[*v],
                    targets.extent,
                    &format!("overlay framebuffer {i}"),
                )
            })
            .collect::<VkResult<_>>()?;
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        let Some(fb) = self.framebuffers.get(ctx.output_index) else { return };
        if ctx.overlay_quads == 0 {
            return;
        }
        let d = &ctx.gpu.raw;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(fb.raw)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: fb.extent });
        let mut push = [0u8; 16];
        push[0..4].copy_from_slice(&(fb.extent.width as f32).to_le_bytes());
        push[4..8].copy_from_slice(&(fb.extent.height as f32).to_le_bytes());
        push[8..12].copy_from_slice(&u32::from(self.srgb).to_le_bytes());
        // SAFETY: recording outside a render pass; every bound object is alive for the frame.
        unsafe {
            d.cmd_begin_render_pass(ctx.cmd, &begin, vk::SubpassContents::INLINE);
            set_viewport(d, ctx.cmd, fb.extent);
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            d.cmd_bind_descriptor_sets(
                ctx.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout.raw,
                0,
                &[ctx.frame_set, self.set],
                &[],
            );
            d.cmd_push_constants(ctx.cmd, self.layout.raw, LAYOUT.push_constants.expect("declared").0, 0, &push);
            d.cmd_draw(ctx.cmd, 6, ctx.overlay_quads, 0, 0);
            d.cmd_end_render_pass(ctx.cmd);
        }
    }
}
