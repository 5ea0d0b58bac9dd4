//! Tonemap pass (raster, full-screen triangle): HDR target to the output image (or, with the
//! `fxaa` effect, to the LDR target FXAA reads), with exposure, the tonemapping curve and the
//! sRGB encoding. The struct is the shared body of full-screen raster passes (FXAA uses it too).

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

const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "hdr_in"),
    // The top of bloom's up chain (bloom effect); the HDR target otherwise, never read.
    BindingDesc::new(1, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "bloom_in"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/fullscreen.vert", "post/tonemap.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: Some((vk::ShaderStageFlags::FRAGMENT, 4)),
};

/// What a full-screen pass reads and writes.
pub struct FullscreenDesc {
    pub name: &'static str,
    pub layout: &'static PipelineLayoutDesc,
    pub accesses: Vec<(ResourceId, Access)>,
    /// Sampled at binding 0 of set 1.
    pub input: ResourceId,
    /// Sampled with bilinear filtering at binding 1 (the tonemap pass's bloom, or a
    /// placeholder when the layout has the binding but the frame no bloom).
    pub second_input: Option<ResourceId>,
    /// `Output` (one framebuffer per output image) or an intermediate target.
    pub target: ResourceId,
    pub linear_filter: bool,
}

pub struct TonemapPass {
    desc: FullscreenDesc,
    gpu: Arc<Gpu>,
    render_pass: RenderPass,
    set_layout: DescriptorSetLayout,
    layout: PipelineLayout,
    pipeline: Pipeline,
    /// The input's point sampler (none when it is filtered: `linear` then).
    sampler: Option<Sampler>,
    linear: Sampler,
    /// Push constants: for tonemapping, 1 when the target is UNORM and the shader must apply
    /// the sRGB curve itself; for FXAA, 1 when the target is sRGB (it works in gamma space and
    /// must hand back linear values), then its quality preset.
    push: Vec<u32>,
    pass_set: Option<(DescriptorPool, vk::DescriptorSet)>,
    /// One per output image (every swapchain image, or the one offscreen target).
    framebuffers: Vec<Framebuffer>,
}

/// Whether a target format encodes sRGB on store.
pub(super) fn is_srgb(format: vk::Format) -> bool {
    matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB | vk::Format::A8B8G8R8_SRGB_PACK32)
}

impl TonemapPass {
    /// `to_ldr`: write the LDR target (sRGB-encoded UNORM) for FXAA instead of the output.
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        output: vk::Format,
        to_ldr: bool,
        bloom: Option<ResourceId>,
    ) -> VkResult<Self> {
        let target = if to_ldr { ResourceId::Ldr } else { ResourceId::Output };
        let format = target.format(output);
        let mut accesses = vec![(ResourceId::Hdr, Access::SampledFragment)];
        accesses.extend(bloom.map(|b| (b, Access::SampledFragment)));
        accesses.push((target, Access::ColorAttachmentWrite));
        let desc = FullscreenDesc {
            name: NAME,
            layout: &LAYOUT,
            accesses,
            input: ResourceId::Hdr,
            second_input: Some(bloom.unwrap_or(ResourceId::Hdr)),
            target,
            linear_filter: false,
        };
        Self::fullscreen(gpu, cache, frame_layout, format, desc, vec![u32::from(!is_srgb(format))])
    }

    /// A full-screen raster pass drawing `desc.layout`'s shaders into a `format` target.
    pub fn fullscreen(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        format: vk::Format,
        desc: FullscreenDesc,
        push: Vec<u32>,
    ) -> VkResult<Self> {
        let name = desc.name;
        let render_pass = RenderPass::new(
            gpu,
            RenderPassDesc { colors: vec![format], depth: None, load: vk::AttachmentLoadOp::DONT_CARE },
            &format!("{name} render pass"),
        )?;
        let (mut own, layout) = desc.layout.create(gpu, frame_layout)?;
        let set_layout = own.remove(0);
        let pipeline = cache.graphics(
            &GraphicsDesc {
                vertex: desc.layout.shaders[0],
                fragment: desc.layout.shaders[1],
                vertex_bindings: &[],
                vertex_attributes: &[],
                layout: &layout,
                render_pass: render_pass.raw,
                color_attachments: 1,
                depth_test: None,
                depth_write: false,
                blend: false,
                cull: vk::CullModeFlags::NONE,
            },
            &format!("{name} pipeline"),
        )?;
        let linear = Sampler::linear_clamp(gpu, &format!("{name} sampler (linear)"))?;
        let sampler =
            if desc.linear_filter { None } else { Some(Sampler::nearest_clamp(gpu, &format!("{name} sampler"))?) };
        Ok(TonemapPass {
            desc,
            gpu: gpu.clone(),
            render_pass,
            set_layout,
            layout,
            pipeline,
            sampler,
            linear,
            push,
            pass_set: None,
            framebuffers: Vec::new(),
        })
    }
}

impl Pass for TonemapPass {
    fn name(&self) -> &'static str {
        self.desc.name
    }

    fn accesses(&self) -> &[(ResourceId, Access)] {
        &self.desc.accesses
    }

    fn discards(&self, id: ResourceId) -> bool {
        id == self.desc.target
    }

    fn bind_targets(&mut self, targets: &Targets, outputs: &[vk::ImageView]) -> VkResult<()> {
        let name = self.desc.name;
        let (pool, mut sets) = DescriptorPool::for_sets(&self.gpu, &self.set_layout, 1, &format!("{name} set 1"))?;
        let set = sets.remove(0);
        let sampler = self.sampler.as_ref().unwrap_or(&self.linear).raw;
        let mut descriptors = vec![(0, Descriptor::SampledImage(targets.view(self.desc.input), sampler))];
        if let Some(second) = self.desc.second_input {
            descriptors.push((1, Descriptor::SampledImage(targets.view(second), self.linear.raw)));
        }
        write_set(&self.gpu, &self.set_layout, set, &descriptors);
        self.pass_set = Some((pool, set));
        // The output's views come from the caller (swapchain images may not exist as targets);
        // an intermediate target is the pass's own.
        let intermediate: Vec<vk::ImageView> =
            if self.desc.target == ResourceId::Output { Vec::new() } else { vec![targets.view(self.desc.target)] };
        let views: &[vk::ImageView] = if self.desc.target == ResourceId::Output { outputs } else { &intermediate };
        self.framebuffers = views
            .iter()
            .enumerate()
            .map(|(i, v)| {
                Framebuffer::new(
                    &self.gpu,
                    &self.render_pass,
                    &[*v],
                    targets.extent,
                    &format!("{name} framebuffer {i}"),
                )
            })
            .collect::<VkResult<_>>()?;
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        let index = if self.desc.target == ResourceId::Output { ctx.output_index } else { 0 };
        let (Some((_, set)), Some(fb)) = (&self.pass_set, self.framebuffers.get(index)) else {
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
                &self.push.iter().flat_map(|w| w.to_le_bytes()).collect::<Vec<u8>>(),
            );
            d.cmd_draw(ctx.cmd, 3, 1, 0, 0);
            d.cmd_end_render_pass(ctx.cmd);
        }
    }
}
