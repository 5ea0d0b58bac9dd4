//! G-buffer pass (raster): draws every mesh once, writing depth and surface attributes.

use std::sync::Arc;

use ash::vk;

use super::PipelineLayoutDesc;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::render::scene_gpu::DrawPush;
use crate::scene::anim::SkinVertex;
use crate::scene::Vertex;
use crate::vk::barrier::Access;
use crate::vk::descriptors::{BindingDesc, DescriptorSetLayout};
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineCache, PipelineLayout};
use crate::vk::render_pass::{Framebuffer, RenderPass, RenderPassDesc};
use crate::vk::{Gpu, VkResult};

pub const NAME: &str = "gbuffer";

/// Set 2 (per material) of gbuffer.frag. `SceneGpu` makes one set per distinct combination
/// of material textures (with their transforms) from this same table (identically defined
/// layouts are compatible).
const FS: vk::ShaderStageFlags = vk::ShaderStageFlags::FRAGMENT;
const TEXTURE: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

pub const MATERIAL_BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, TEXTURE, FS, "base_color_tex"),
    BindingDesc::new(1, TEXTURE, FS, "metallic_roughness_tex"),
    BindingDesc::new(2, TEXTURE, FS, "emissive_tex"),
    BindingDesc::new(3, TEXTURE, FS, "normal_tex"),
    BindingDesc::new(4, TEXTURE, FS, "occlusion_tex"),
    // The textures' KHR_texture_transform (`MaterialUvTransforms` in scene_gpu.rs).
    BindingDesc::new(5, vk::DescriptorType::UNIFORM_BUFFER, FS, "uv_transforms"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    // The skinned vertex shader shares the layout (it also reads set 0's joint palette).
    // Vertex and fragment variants: [static, skinned] x [reconstructed, stored position].
    shaders: &[
        "deferred/gbuffer.vert",
        "deferred/gbuffer.frag",
        "deferred/gbuffer_skinned.vert",
        "deferred/gbuffer_position.vert",
        "deferred/gbuffer_position.frag",
        "deferred/gbuffer_skinned_position.vert",
    ],
    // Set 1 (per pass) is empty: the G-buffer pass reads no targets.
    sets: &[FRAME_BINDINGS, &[], MATERIAL_BINDINGS],
    push_constants: Some((
        vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw()),
        std::mem::size_of::<DrawPush>() as u32,
    )),
};

/// Colour attachments in shader output order (the position target last, when stored), then
/// depth.
const COLORS: [ResourceId; 5] = [
    ResourceId::GbufferAlbedo,
    ResourceId::GbufferNormal,
    ResourceId::GbufferMaterial,
    ResourceId::GbufferEmission,
    ResourceId::GbufferPosition,
];

const ACCESSES: &[(ResourceId, Access)] = &[
    (ResourceId::GbufferAlbedo, Access::ColorAttachmentWrite),
    (ResourceId::GbufferNormal, Access::ColorAttachmentWrite),
    (ResourceId::GbufferMaterial, Access::ColorAttachmentWrite),
    (ResourceId::GbufferEmission, Access::ColorAttachmentWrite),
    (ResourceId::Depth, Access::DepthAttachmentWrite),
];

const ACCESSES_STORED_POSITION: &[(ResourceId, Access)] = &[
    (ResourceId::GbufferAlbedo, Access::ColorAttachmentWrite),
    (ResourceId::GbufferNormal, Access::ColorAttachmentWrite),
    (ResourceId::GbufferMaterial, Access::ColorAttachmentWrite),
    (ResourceId::GbufferEmission, Access::ColorAttachmentWrite),
    (ResourceId::GbufferPosition, Access::ColorAttachmentWrite),
    (ResourceId::Depth, Access::DepthAttachmentWrite),
];

pub struct GbufferPass {
    gpu: Arc<Gpu>,
    render_pass: RenderPass,
    /// Sets 1 and 2's layouts, kept while the pipeline layout made with them lives.
    _set_layouts: Vec<DescriptorSetLayout>,
    layout: PipelineLayout,
    /// Indexed by [skinned][double-sided]: back faces culled unless double-sided. The skinned
    /// pair exists only for scenes with skinned meshes.
    pipelines: [[Option<Pipeline>; 2]; 2],
    framebuffer: Option<Framebuffer>,
    /// position=stored: a fifth colour target holds the world position.
    store_position: bool,
}

impl GbufferPass {
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        skinned: bool,
        store_position: bool,
    ) -> VkResult<Self> {
        let out = vk::Format::UNDEFINED; // G-buffer formats do not depend on the output
        let colors = &COLORS[..if store_position { 5 } else { 4 }];
        let render_pass = RenderPass::new(
            gpu,
            RenderPassDesc {
                colors: colors.iter().map(|c| c.format(out)).collect(),
                depth: Some(ResourceId::Depth.format(out)),
                load: vk::AttachmentLoadOp::CLEAR,
            },
            "gbuffer render pass",
        )?;
        let (set_layouts, layout) = LAYOUT.create(gpu, frame_layout)?;
        let bindings = vertex_bindings();
        // Locations as in gbuffer_vertex.glsl: position, normal, uv, colour, tangent; then
        // joints and weights from the skin buffer.
        let attr = |location, format, offset: usize| vk::VertexInputAttributeDescription {
            location,
            binding: if location >= 5 { 1 } else { 0 },
            format,
            offset: offset as u32,
        };
        let attributes = [
            attr(0, vk::Format::R32G32B32_SFLOAT, std::mem::offset_of!(Vertex, position)),
            attr(1, vk::Format::R32G32B32_SFLOAT, std::mem::offset_of!(Vertex, normal)),
            // Both UV sets as one vec4 (uv1 follows uv in Vertex).
            attr(2, vk::Format::R32G32B32A32_SFLOAT, std::mem::offset_of!(Vertex, uv)),
            attr(3, vk::Format::R32G32B32A32_SFLOAT, std::mem::offset_of!(Vertex, color)),
            attr(4, vk::Format::R32G32B32A32_SFLOAT, std::mem::offset_of!(Vertex, tangent)),
            attr(5, vk::Format::R16G16B16A16_UINT, std::mem::offset_of!(SkinVertex, joints)),
            attr(6, vk::Format::R32G32B32A32_SFLOAT, std::mem::offset_of!(SkinVertex, weights)),
        ];
        let desc = |cull, skinned: bool| GraphicsDesc {
            vertex: LAYOUT.shaders[match (skinned, store_position) {
                (false, false) => 0,
                (true, false) => 2,
                (false, true) => 3,
                (true, true) => 5,
            }],
            fragment: LAYOUT.shaders[if store_position { 4 } else { 1 }],
            vertex_bindings: &bindings[..if skinned { 2 } else { 1 }],
            vertex_attributes: &attributes[..if skinned { 7 } else { 5 }],
            layout: &layout,
            render_pass: render_pass.raw,
            color_attachments: colors.len() as u32,
            // Reversed Z: nearer is larger.
            depth_test: Some(vk::CompareOp::GREATER),
            depth_write: true,
            blend: false,
            cull,
        };
        let mut pipelines: [[Option<Pipeline>; 2]; 2] = Default::default();
        for skin in [false, true] {
            if skin && !skinned {
                continue;
            }
            let kind = if skin { " (skinned)" } else { "" };
            pipelines[skin as usize][0] =
                Some(cache.graphics(&desc(vk::CullModeFlags::BACK, skin), &format!("gbuffer pipeline{kind}"))?);
            pipelines[skin as usize][1] =
                Some(cache.graphics(
                    &desc(vk::CullModeFlags::NONE, skin),
                    &format!("gbuffer pipeline{kind} (double-sided)"),
                )?);
        }
        Ok(GbufferPass {
            gpu: gpu.clone(),
            render_pass,
            _set_layouts: set_layouts,
            layout,
            pipelines,
            framebuffer: None,
            store_position,
        })
    }
}

impl Pass for GbufferPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &'static [(ResourceId, Access)] {
        if self.store_position {
            ACCESSES_STORED_POSITION
        } else {
            ACCESSES
        }
    }

    fn discards(&self, _id: ResourceId) -> bool {
        true // every target is cleared
    }

    fn bind_targets(&mut self, targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        let colors = &COLORS[..if self.store_position { 5 } else { 4 }];
        let mut views: Vec<_> = colors.iter().map(|c| targets.view(*c)).collect();
        views.push(targets.view(ResourceId::Depth));
        self.framebuffer =
            Some(Framebuffer::new(&self.gpu, &self.render_pass, &views, targets.extent, "gbuffer framebuffer")?);
        Ok(())
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        let Some(fb) = &self.framebuffer else { return };
        let d = &ctx.gpu.raw;
        let extent = fb.extent;
        let mut clear = vec![vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } }; 4];
        if self.store_position {
            clear.push(vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } });
        }
        // Reversed Z: clear to the far plane, 0.
        clear.push(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } });
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.render_pass.raw)
            .framebuffer(fb.raw)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .clear_values(&clear);
        let scene = ctx.scene;
        // SAFETY: recording outside a render pass; every bound object is alive for the frame.
        unsafe {
            d.cmd_begin_render_pass(ctx.cmd, &begin, vk::SubpassContents::INLINE);
            set_viewport(d, ctx.cmd, extent);
            d.cmd_bind_descriptor_sets(
                ctx.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.layout.raw,
                0,
                &[ctx.frame_set],
                &[],
            );
            draw_scene(d, ctx.cmd, scene, &self.layout, true, ctx.visible, |skinned, double_sided| {
                self.pipelines[skinned as usize][double_sided as usize].as_ref().map(|p| p.raw)
            });
            d.cmd_end_render_pass(ctx.cmd);
        }
    }
}

/// Draws every mesh of the scene with the pipeline `pipeline(skinned, double_sided)` picks
/// (draws it gives none for are skipped), of the draws `visible` keeps: vertex streams, the
/// draw's push constants and, with `materials`, its material set (set 2). Shared by the
/// G-buffer and shadow-map passes.
pub(crate) fn draw_scene(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    scene: &crate::render::scene_gpu::SceneGpu,
    layout: &PipelineLayout,
    materials: bool,
    visible: &[bool],
    pipeline: impl Fn(bool, bool) -> Option<vk::Pipeline>,
) {
    let push_stages = LAYOUT.push_constants.map(|p| p.0).unwrap_or_default();
    // SAFETY: recording inside a render pass; every bound object is alive for the frame.
    unsafe {
        d.cmd_bind_vertex_buffers(cmd, 0, &[scene.vertices.raw], &[0]);
        d.cmd_bind_index_buffer(cmd, scene.indices.raw, 0, vk::IndexType::UINT32);
        let mut bound: Option<(bool, bool)> = None;
        for (i, draw) in scene.draws.iter().enumerate() {
            // Culled draws are skipped; a missing flag draws (never lose geometry).
            if !visible.get(i).copied().unwrap_or(true) {
                continue;
            }
            let key = (draw.skinned.is_some(), draw.double_sided);
            if bound != Some(key) {
                let Some(p) = pipeline(key.0, key.1) else { continue };
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, p);
                if bound.map(|b| b.0) != Some(key.0) && !key.0 {
                    d.cmd_bind_vertex_buffers(cmd, 0, &[scene.vertices.raw], &[0]);
                }
                bound = Some(key);
            }
            // Skinned meshes bind their own ranges of both vertex streams.
            let vertex_offset = match (draw.skinned, &scene.skin_vertices) {
                (Some((vertex_bytes, skin_bytes)), Some(skin)) => {
                    d.cmd_bind_vertex_buffers(cmd, 0, &[scene.vertices.raw, skin.raw], &[vertex_bytes, skin_bytes]);
                    0
                }
                _ => draw.vertex_offset,
            };
            if materials {
                d.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    layout.raw,
                    2,
                    &[draw.material_set],
                    &[],
                );
            }
            d.cmd_push_constants(cmd, layout.raw, push_stages, 0, draw.push.as_bytes());
            d.cmd_draw_indexed(cmd, draw.index_count, 1, draw.first_index, vertex_offset, 0);
        }
    }
}

/// The two vertex streams (vertices, then skin joints and weights) of the raster passes that
/// draw the scene.
pub(crate) fn vertex_bindings() -> [vk::VertexInputBindingDescription; 2] {
    [
        vk::VertexInputBindingDescription {
            binding: 0,
            stride: std::mem::size_of::<Vertex>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        },
        vk::VertexInputBindingDescription {
            binding: 1,
            stride: std::mem::size_of::<SkinVertex>() as u32,
            input_rate: vk::VertexInputRate::VERTEX,
        },
    ]
}

/// Full-target viewport and scissor (both dynamic in every raster pipeline).
pub(crate) fn set_viewport(d: &ash::Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    let viewport = [vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    }];
    let scissor = [vk::Rect2D { offset: vk::Offset2D::default(), extent }];
    // SAFETY: cmd is recording.
    unsafe {
        d.cmd_set_viewport(cmd, 0, &viewport);
        d.cmd_set_scissor(cmd, 0, &scissor);
    }
}
