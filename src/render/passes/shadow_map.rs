//! Shadow map pass (raster, `shadows` effect): every mesh once more, from the sun, into the
//! map's depth and, for variance shadow maps, the depth's first two moments. Casters are drawn
//! from both sides (back faces close thin walls). The map's projection is fitted to the view
//! each frame (`shadow_fit.rs`) and reaches the shaders through the frame's uniforms.

use ash::vk;

use super::gbuffer::{draw_scene, vertex_bindings};
use crate::anim::SkinVertex;
use crate::render::features::{Features, ShadowFeature};
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{
    FramePlan, Load, PassDecl, PassRecord, PassSetup, RecordContext, Size, TargetDesc, TargetId,
};
use crate::render::scene_gpu::DrawPush;
use crate::scene::Vertex;
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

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

/// The map's targets, the map's size (`--set shadow_size`), not the screen's.
#[derive(Clone, Copy, Debug)]
pub struct ShadowMap {
    /// D32, not reversed.
    pub depth: TargetId,
    /// VSM depth moments (E[z], E[z^2]), RG32F or RG16F: variance shadow maps only.
    pub moments: Option<TargetId>,
}

impl ShadowMap {
    /// What the lighting pass samples: VSM's (blurred) moments, or the depth map.
    pub fn sampled(&self) -> TargetId {
        self.moments.unwrap_or(self.depth)
    }
}

pub fn add(plan: &mut FramePlan<'_, MainFrame>, features: &Features, shadow: &ShadowFeature) -> ShadowMap {
    let size = Size::Fixed(shadow.size, shadow.size);
    let target = |name, format| TargetDesc::screen(name, format).sized(size).category("shadow_maps");
    let map = ShadowMap {
        depth: plan.target(target("shadow.depth", vk::Format::D32_SFLOAT)),
        moments: shadow.moments().then(|| plan.target(target("shadow.moments", shadow.moments_format()))),
    };
    let mut decl = PassDecl::raster(NAME, &LAYOUT);
    if let Some(m) = map.moments {
        // Far and flat: a texel no caster covers lights everything.
        decl = decl.color(m, Load::Clear([1.0, 1.0, 0.0, 0.0]));
    }
    decl = decl.depth(map.depth, Load::ClearDepth(1.0));
    let (skinned, moments) = (features.skinned, shadow.moments());
    plan.add(decl, move |setup| Ok(Box::new(ShadowMapPass::new(setup, skinned, moments)?)));
    map
}

struct ShadowMapPass {
    /// [static, skinned]; the skinned one only for scenes with skins.
    pipelines: [Option<Pipeline>; 2],
}

impl ShadowMapPass {
    fn new(setup: &PassSetup<'_>, skinned: bool, moments: bool) -> VkResult<Self> {
        let bindings = vertex_bindings();
        // Casters read positions only (and the skin's joints and weights).
        let attr = |location, binding, format, offset: usize| vk::VertexInputAttributeDescription {
            location,
            binding,
            format,
            offset: offset as u32,
        };
        let attributes = [
            attr(0, 0, vk::Format::R32G32B32_SFLOAT, std::mem::offset_of!(Vertex, position)),
            attr(5, 1, vk::Format::R16G16B16A16_UINT, std::mem::offset_of!(SkinVertex, joints)),
            attr(6, 1, vk::Format::R32G32B32A32_SFLOAT, std::mem::offset_of!(SkinVertex, weights)),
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
                layout: setup.layout.expect("the shadow map pass has a layout"),
                render_pass: setup.render_pass,
                color_attachments: setup.color_attachments,
                // Not reversed: the orthographic map's depth is 0 towards the sun.
                depth_test: Some(vk::CompareOp::LESS),
                depth_write: true,
                blend: false,
                cull: vk::CullModeFlags::NONE,
            };
            let kind = if skin { " (skinned)" } else { "" };
            pipelines[skin as usize] = Some(setup.cache.graphics(&desc, &format!("shadow map pipeline{kind}"))?);
        }
        Ok(ShadowMapPass { pipelines })
    }
}

impl PassRecord<MainFrame> for ShadowMapPass {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        let f = ctx.frame;
        draw_scene(&ctx.gpu.raw, ctx.cmd, f.scene, ctx.layout, false, f.shadow_visible, |skinned, _| {
            self.pipelines[skinned as usize].as_ref().map(|p| p.raw)
        });
    }
}
