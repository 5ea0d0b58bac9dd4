//! G-buffer pass (raster): draws every mesh once, writing depth and surface attributes.

use ash::vk;

use crate::anim::SkinVertex;
use crate::render::features::Features;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{FramePlan, Load, PassDecl, PassRecord, PassSetup, RecordContext, TargetDesc, TargetId};
use crate::render::scene_gpu::{DrawPush, MATERIAL_BINDINGS};
use crate::scene::Vertex;
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub const NAME: &str = "gbuffer";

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
    // Set 1 (per pass) is empty: the G-buffer pass reads no targets. Set 2 is the draw's
    // material (`SceneGpu` makes the sets).
    sets: &[FRAME_BINDINGS, &[], MATERIAL_BINDINGS],
    push_constants: Some((
        vk::ShaderStageFlags::from_raw(vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw()),
        std::mem::size_of::<DrawPush>() as u32,
    )),
};

/// The G-buffer's targets, for the passes that read them.
#[derive(Clone, Copy, Debug)]
pub struct Gbuffer {
    /// D32_SFLOAT, reversed Z.
    pub depth: TargetId,
    pub albedo: TargetId,
    pub normal: TargetId,
    pub material: TargetId,
    /// Emitted radiance (RGBA16F): emissive materials, and unlit ones' colour.
    pub emission: TargetId,
    /// World position (RGBA32F), only with `position=stored`: the original engine's layout,
    /// kept so the bench can compare it with reconstruction from depth.
    pub position: Option<TargetId>,
}

/// Declares the G-buffer's targets and the pass that clears and fills them.
pub fn add(plan: &mut FramePlan<'_, MainFrame>, features: &Features) -> Gbuffer {
    let g = Gbuffer {
        depth: plan.target(TargetDesc::screen("depth", vk::Format::D32_SFLOAT)),
        albedo: plan.target(TargetDesc::screen("gbuffer.albedo", vk::Format::R8G8B8A8_SRGB)),
        normal: plan.target(TargetDesc::screen("gbuffer.normal", vk::Format::R16G16_SFLOAT)),
        material: plan.target(TargetDesc::screen("gbuffer.material", vk::Format::R8G8B8A8_UNORM)),
        emission: plan.target(TargetDesc::screen("gbuffer.emission", vk::Format::R16G16B16A16_SFLOAT)),
        position: features
            .stored_position
            .then(|| plan.target(TargetDesc::screen("gbuffer.position", vk::Format::R32G32B32A32_SFLOAT))),
    };
    let clear = Load::Clear([0.0; 4]);
    // Colour attachments in the fragment shader's output order (the position last).
    let mut decl = PassDecl::raster(NAME, &LAYOUT)
        .color(g.albedo, clear)
        .color(g.normal, clear)
        .color(g.material, clear)
        .color(g.emission, clear);
    if let Some(p) = g.position {
        decl = decl.color(p, clear);
    }
    // Reversed Z: clear to the far plane, 0.
    decl = decl.depth(g.depth, Load::ClearDepth(0.0));
    let (skinned, stored) = (features.skinned, features.stored_position);
    plan.add(decl, move |setup| Ok(Box::new(GbufferPass::new(setup, skinned, stored)?)));
    g
}

struct GbufferPass {
    /// Indexed by [skinned][double-sided]: back faces culled unless double-sided. The skinned
    /// pair exists only for scenes with skinned meshes.
    pipelines: [[Option<Pipeline>; 2]; 2],
}

impl GbufferPass {
    fn new(setup: &PassSetup<'_>, skinned: bool, store_position: bool) -> VkResult<Self> {
        let layout = setup.layout.expect("the G-buffer pass has a layout");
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
            layout,
            render_pass: setup.render_pass,
            color_attachments: setup.color_attachments,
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
            let cache = setup.cache;
            pipelines[skin as usize][0] =
                Some(cache.graphics(&desc(vk::CullModeFlags::BACK, skin), &format!("gbuffer pipeline{kind}"))?);
            pipelines[skin as usize][1] =
                Some(cache.graphics(
                    &desc(vk::CullModeFlags::NONE, skin),
                    &format!("gbuffer pipeline{kind} (double-sided)"),
                )?);
        }
        Ok(GbufferPass { pipelines })
    }
}

impl PassRecord<MainFrame> for GbufferPass {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        let f = ctx.frame;
        draw_scene(
            &ctx.gpu.raw,
            ctx.cmd,
            f.scene,
            ctx.layout,
            true,
            f.visible,
            &f.batches.gbuffer,
            |skinned, double_sided| self.pipelines[skinned as usize][double_sided as usize].as_ref().map(|p| p.raw),
        );
    }
}

/// Draws the meshes of the scene with the pipeline `pipeline(skinned, double_sided)` picks
/// (draws it gives none for are skipped): of the draws `visible` keeps, with the static
/// batches `batches` allows (`StaticBatches::usable`; empty: none) standing in for their
/// members: vertex streams, the draw's push constants and, with `materials`, its material
/// set (set 2). Shared by the G-buffer and shadow-map passes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_scene(
    d: &ash::Device,
    cmd: vk::CommandBuffer,
    scene: &crate::render::scene_gpu::SceneGpu,
    layout: vk::PipelineLayout,
    materials: bool,
    visible: &[bool],
    batches: &[bool],
    pipeline: impl Fn(bool, bool) -> Option<vk::Pipeline>,
) {
    let push_stages = LAYOUT.push_constants.map(|p| p.0).unwrap_or_default();
    // SAFETY: recording inside a render pass; every bound object is alive for the frame.
    unsafe {
        d.cmd_bind_vertex_buffers(cmd, 0, &[scene.vertices.raw], &[0]);
        d.cmd_bind_index_buffer(cmd, scene.indices.raw, 0, vk::IndexType::UINT32);
        let mut bound: Option<(bool, bool)> = None;
        let mut bound_material = None;
        let mut order: Vec<_> = scene.batches.recorded(&scene.draws, visible, batches).collect();
        if materials && !scene.batches.batches.is_empty() {
            // With batches (`static_batching=off` keeps the scene's order, the reference),
            // grouped by pipeline and material (stable: the scene's order within a group):
            // lavapipe pays for each change of textures (at 64x36, the fortress's batched
            // G-buffer pass took 6.3 ms in the scene's order and 4.0 grouped: docs/perf.md).
            order.sort_by_key(|d| (d.skinned.is_some(), d.double_sided, vk::Handle::as_raw(d.material_set)));
        }
        for draw in order {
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
            // Bound only when it changes (no effect measured on lavapipe's per-draw cost,
            // about 40 us a draw in the fortress: docs/perf.md; batching cuts the draws).
            if materials && bound_material != Some(draw.material_set) {
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 2, &[draw.material_set], &[]);
                bound_material = Some(draw.material_set);
            }
            d.cmd_push_constants(cmd, layout, push_stages, 0, draw.push.as_bytes());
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
