//! Tonemap pass (raster, full-screen triangle): HDR target to the output image, with
//! exposure, the ACES fit and the output's sRGB encoding.

use std::sync::Arc;

use ash::vk;

use super::gbuffer::set_viewport;
use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::vk::barrier::Access;
use crate::vk::descriptors::{write_set, BindingDesc, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineCache, PipelineLayout};
use crate::vk::render_pass::{Framebuffer, RenderPass, RenderPassDesc};
use crate::vk::resources::Sampler;
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "tonemap";

const BINDINGS: &[BindingDesc] =
    &[BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "hdr_in")];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/fullscreen.vert", "post/tonemap.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((vk::ShaderStageFlags::FRAGMENT, 4)),
};

const ACCESSES: &[(ResourceId, Access)] =
    &[(ResourceId::Hdr, Access::SampledFragment), (ResourceId::Output, Access::ColorAttachmentWrite)];

pub struct TonemapPass {
    gpu: Arc<Gpu>,
    render_pass: RenderPass,
    set_layout: DescriptorSetLayout,
    layout: PipelineLayout,
    pipeline: Pipeline,
    sampler: Sampler,
    /// 1 when the output format is UNORM and the shader must apply the sRGB curve itself.
    encode_srgb: u32,
    pass_set: Option<(DescriptorPool, vk::DescriptorSet)>,
    /// One per output image (every swapchain image, or the one offscreen target).
    framebuffers: Vec<Framebuffer>,
}

fn is_srgb(format: vk::Format) -> bool {
    matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB | vk::Format::A8B8G8R8_SRGB_PACK32)
}

impl TonemapPass {
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        output: vk::Format,
    ) -> VkResult<Self> {
        let render_pass = RenderPass::new(
            gpu,
            RenderPassDesc { colors: vec![output], depth: None, load: vk::AttachmentLoadOp::DONT_CARE },
            "tonemap render pass",
        )?;
        let (mut own, layout) = LAYOUT.create(gpu, frame_layout)?;
        let set_layout = own.remove(0);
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
                cull: vk::CullModeFlags::NONE,
            },
            "tonemap pipeline",
        )?;
        let sampler = Sampler::nearest_clamp(gpu, "tonemap sampler")?;
        Ok(TonemapPass {
            gpu: gpu.clone(),
            render_pass,
            set_layout,
            layout,
            pipeline,
            sampler,
            encode_srgb: u32::from(!is_srgb(output)),
            pass_set: None,
            framebuffers: Vec::new(),
        })
    }
}

impl Pass for TonemapPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &'static [(ResourceId, Access)] {
        ACCESSES
    }

    fn discards(&self, id: ResourceId) -> bool {
        id == ResourceId::Output
    }

    fn bind_targets(&mut self, targets: &Targets, outputs: &[vk::ImageView]) -> VkResult<()> {
        let (pool, mut sets) = DescriptorPool::for_sets(&self.gpu, &self.set_layout, 1, "tonemap set 1")?;
        let set = sets.remove(0);
        write_set(
            &self.gpu,
            &self.set_layout,
            set,
            &[(0, Descriptor::SampledImage(targets.view(ResourceId::Hdr), self.sampler.raw))],
        );
        self.pass_set = Some((pool, set));
        self.framebuffers = outputs
            .iter()
            .enumerate()
            .map(|(i, v)| {
                Framebuffer::new(
                    &self.gpu,
                    &self.render_pass,
                    &[*v],
                    targets.extent,
                    &format!("tonemap framebuffer {i}"),
                )
            })
            .collect::<VkResult<_>>()?;
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        let (Some((_, set)), Some(fb)) = (&self.pass_set, self.framebuffers.get(ctx.output_index)) else {
            return;
        };
        let d = &ctx.gpu.raw;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(fb.raw)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: fb.extent });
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
                &[ctx.frame_set, *set],
                &[],
            );
            d.cmd_push_constants(
                ctx.cmd,
                self.layout.raw,
                vk::ShaderStageFlags::FRAGMENT,
                0,
                &self.encode_srgb.to_le_bytes(),
            );
            d.cmd_draw(ctx.cmd, 3, 1, 0, 0);
            d.cmd_end_render_pass(ctx.cmd);
        }
    }
}
