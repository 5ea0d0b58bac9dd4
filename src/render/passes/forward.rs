//! Forward pass (raster, `sky` or `particles` effect): after the deferred lighting, into the
//! lit HDR image, depth-tested against the G-buffer's depth: the original engine's hybrid
//! renderer. It draws the night-sky cube map where no geometry is (never lit), then the
//! translucent particles (flames, embers, sparks, dust), sorted far to near and blended
//! (premultiplied alpha), without depth writes.

use std::sync::Arc;

use ash::vk;

use super::gbuffer::set_viewport;
use super::PipelineLayoutDesc;
use crate::render::environment::EnvironmentViews;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::vk::barrier::Access;
use crate::vk::descriptors::{write_set, BindingDesc, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineCache, PipelineLayout};
use crate::vk::render_pass::{Framebuffer, RenderPass, RenderPassDesc};
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "forward";

const BINDINGS: &[BindingDesc] =
    &[BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "sky_cube")];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/fullscreen.vert", "forward/sky.frag", "forward/particles.vert", "forward/particles.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

const ACCESSES: &[(ResourceId, Access)] =
    &[(ResourceId::Depth, Access::DepthAttachmentWrite), (ResourceId::Hdr, Access::ColorAttachmentWrite)];

pub struct ForwardPass {
    gpu: Arc<Gpu>,
    render_pass: RenderPass,
    _set_layouts: Vec<DescriptorSetLayout>,
    layout: PipelineLayout,
    sky: Option<Pipeline>,
    particles: Option<Pipeline>,
    _pool: DescriptorPool,
    set: vk::DescriptorSet,
    framebuffer: Option<Framebuffer>,
}

impl ForwardPass {
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        env: &EnvironmentViews,
        sky: bool,
        particles: bool,
    ) -> VkResult<Self> {
        let out = vk::Format::UNDEFINED;
        let render_pass = RenderPass::new(
            gpu,
            RenderPassDesc {
                colors: vec![ResourceId::Hdr.format(out)],
                depth: Some(ResourceId::Depth.format(out)),
                load: vk::AttachmentLoadOp::LOAD,
            },
            "forward render pass",
        )?;
        let (set_layouts, layout) = LAYOUT.create(gpu, frame_layout)?;
        let pipeline = |vertex: usize, blend: bool, name: &str| {
            cache.graphics(
                &GraphicsDesc {
                    vertex: LAYOUT.shaders[vertex],
                    fragment: LAYOUT.shaders[vertex + 1],
                    vertex_bindings: &[],
                    vertex_attributes: &[],
                    layout: &layout,
                    render_pass: render_pass.raw,
                    color_attachments: 1,
                    // The sky's far-plane triangle passes only where nothing was drawn (depth
                    // still 0); particles pass in front of the surface (reversed Z).
                    depth_test: Some(vk::CompareOp::GREATER_OR_EQUAL),
                    depth_write: false,
                    blend,
                    cull: vk::CullModeFlags::NONE,
                },
                name,
            )
        };
        let sky = if sky { Some(pipeline(0, false, "forward sky pipeline")?) } else { None };
        let particles = if particles { Some(pipeline(2, true, "forward particles pipeline")?) } else { None };
        let (pool, mut sets) = DescriptorPool::for_sets(gpu, &set_layouts[0], 1, "forward set 1")?;
        let set = sets.remove(0);
        write_set(gpu, &set_layouts[0], set, &[(0, Descriptor::SampledImage(env.sky, env.sampler))]);
        Ok(ForwardPass {
            gpu: gpu.clone(),
            render_pass,
            _set_layouts: set_layouts,
            layout,
            sky,
            particles,
            _pool: pool,
            set,
            framebuffer: None,
        })
    }
}

impl Pass for ForwardPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &[(ResourceId, Access)] {
        ACCESSES
    }

    fn bind_targets(&mut self, targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        let views = [targets.view(ResourceId::Hdr), targets.view(ResourceId::Depth)];
        self.framebuffer =
            Some(Framebuffer::new(&self.gpu, &self.render_pass, &views, targets.extent, "forward framebuffer")?);
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        let Some(fb) = &self.framebuffer else { return };
        let d = &ctx.gpu.raw;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(fb.raw)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: fb.extent });
        // SAFETY: recording outside a render pass; every bound object is alive for the frame.
        unsafe {
            d.cmd_begin_render_pass(ctx.cmd, &begin, vk::SubpassContents::INLINE);
            set_viewport(d, ctx.cmd, fb.extent);
            d.cmd_bind_descriptor_sets(
                ctx.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout.raw,
                0,
                &[ctx.frame_set, self.set],
                &[],
            );
            if let Some(sky) = &self.sky {
                d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, sky.raw);
                d.cmd_draw(ctx.cmd, 3, 1, 0, 0);
            }
            if let (Some(p), true) = (&self.particles, ctx.particles > 0) {
                d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, p.raw);
                d.cmd_draw(ctx.cmd, 6, ctx.particles, 0, 0);
            }
            d.cmd_end_render_pass(ctx.cmd);
        }
    }
}
