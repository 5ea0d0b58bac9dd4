//! Shadow map pass (raster, `shadows` effect): every mesh once more, from the sun, into the
//! map's depth and, for variance shadow maps, the depth's first two moments. Casters are drawn
//! from both sides (back faces close thin walls). The map's projection is fitted to the view
//! each frame (`shadow_fit.rs`) and reaches the shaders through the frame's uniforms.

use std::sync::Arc;

use ash::vk;

use super::gbuffer::{draw_scene, set_viewport, vertex_bindings};
use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, TargetConfig, Targets};
use crate::render::scene_gpu::DrawPush;
use crate::scene::anim::SkinVertex;
use crate::scene::Vertex;
use crate::vk::barrier::Access;
use crate::vk::descriptors::DescriptorSetLayout;
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineCache, PipelineLayout};
use crate::vk::render_pass::{Framebuffer, RenderPass, RenderPassDesc};
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "shadow_map";

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    // [static, skinned] vertex stages; depth-only and moments fragment stages.
    shaders: &["shadow/caster.vert", "shadow/caster_skinned.vert", "shadow/depth.frag", "shadow/moments.frag"],
    sets: &[FRAME_BINDINGS],
    // The G-buffer's per-draw constants, pushed by the same draw loop.
    push_constants: Some((
        vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw()),
        std::mem::size_of::<DrawPush>() as u32,
    )),
};

const ACCESSES_DEPTH: &[(ResourceId, Access)] = &[(ResourceId::ShadowDepth, Access::DepthAttachmentWrite)];
const ACCESSES_MOMENTS: &[(ResourceId, Access)] = &[
    (ResourceId::ShadowMoments, Access::ColorAttachmentWrite),
    (ResourceId::ShadowDepth, Access::DepthAttachmentWrite),
];

pub struct ShadowMapPass {
    gpu: Arc<Gpu>,
    render_pass: RenderPass,
    layout: PipelineLayout,
    /// [static, skinned]; the skinned one only for scenes with skins.
    pipelines: [Option<Pipeline>; 2],
    framebuffer: Option<Framebuffer>,
    /// Variance shadow maps: a moments target besides depth.
    moments: bool,
}

impl ShadowMapPass {
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        config: &TargetConfig,
        skinned: bool,
        moments: bool,
    ) -> VkResult<Self> {
        let out = vk::Format::UNDEFINED;
        let render_pass = RenderPass::new(
            gpu,
            RenderPassDesc {
                colors: if moments { vec![config.format(ResourceId::ShadowMoments, out)] } else { Vec::new() },
                depth: Some(ResourceId::ShadowDepth.format(out)),
                load: vk::AttachmentLoadOp::CLEAR,
            },
            "shadow map render pass",
        )?;
        let (_, layout) = LAYOUT.create(gpu, frame_layout)?;
        let bindings = vertex_bindings();
        // Casters read positions only (and the skin's joints and weights).
        let attributes = [
            vk::VertexInputAttributeDescription {
                location: 0,
                binding: 0,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: std::mem::offset_of!(Vertex, position) as u32,
            },
            vk::VertexInputAttributeDescription {
                location: 5,
                binding: 1,
                format: vk::Format::R16G16B16A16_UINT,
                offset: std::mem::offset_of!(SkinVertex, joints) as u32,
            },
            vk::VertexInputAttributeDescription {
                location: 6,
                binding: 1,
                format: vk::Format::R32G32B32A32_SFLOAT,
                offset: std::mem::offset_of!(SkinVertex, weights) as u32,
            },
        ];
        let mut pipelines: [Option<Pipeline>; 2] = Default::default();
        for skin in [false, true] {
            if skin && !skinned {
                continue;
            }
            let desc = GraphicsDesc {
                vertex: LAYOUT.shaders[skin as usize],
                fragment: LAYOUT.shaders[if moments { 3 } else { 2 }],
                vertex_bindings: &bindings[..if skin { 2 } else { 1 }],
                vertex_attributes: &attributes[..if skin { 3 } else { 1 }],
                layout: &layout,
                render_pass: render_pass.raw,
                color_attachments: moments as u32,
                // Not reversed: the orthographic map's depth is 0 towards the sun.
                depth_test: Some(vk::CompareOp::LESS),
                depth_write: true,
                blend: false,
                cull: vk::CullModeFlags::NONE,
            };
            let kind = if skin { " (skinned)" } else { "" };
            pipelines[skin as usize] = Some(cache.graphics(&desc, &format!("shadow map pipeline{kind}"))?);
        }
        Ok(ShadowMapPass { gpu: gpu.clone(), render_pass, layout, pipelines, framebuffer: None, moments })
    }
}

impl Pass for ShadowMapPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &[(ResourceId, Access)] {
        if self.moments {
            ACCESSES_MOMENTS
        } else {
            ACCESSES_DEPTH
        }
    }

    fn discards(&self, _id: ResourceId) -> bool {
        true // cleared
    }

    fn bind_targets(&mut self, targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        let mut views = Vec::new();
        if self.moments {
            views.push(targets.view(ResourceId::ShadowMoments));
        }
        views.push(targets.view(ResourceId::ShadowDepth));
        let extent = targets.extent_of(ResourceId::ShadowDepth);
        self.framebuffer =
            Some(Framebuffer::new(&self.gpu, &self.render_pass, &views, extent, "shadow map framebuffer")?);
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        let Some(fb) = &self.framebuffer else { return };
        let d = &ctx.gpu.raw;
        let mut clear = Vec::new();
        if self.moments {
            // Far and flat: a texel no caster covers lights everything.
            clear.push(vk::ClearValue { color: vk::ClearColorValue { float32: [1.0, 1.0, 0.0, 0.0] } });
        }
        clear.push(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(fb.raw)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: fb.extent })
            .clear_values(&clear);
        // SAFETY: recording outside a render pass; every bound object is alive for the frame.
        unsafe {
            d.cmd_begin_render_pass(ctx.cmd, &begin, vk::SubpassContents::INLINE);
            set_viewport(d, ctx.cmd, fb.extent);
            d.cmd_bind_descriptor_sets(
                ctx.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout.raw,
                0,
                &[ctx.frame_set],
                &[],
            );
        }
        draw_scene(d, ctx.cmd, ctx.scene, &self.layout, false, ctx.shadow_visible, |skinned, _| {
            self.pipelines[skinned as usize].as_ref().map(|p| p.raw)
        });
        // SAFETY: inside the render pass begun above.
        unsafe { d.cmd_end_render_pass(ctx.cmd) };
    }
}
