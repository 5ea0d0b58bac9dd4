//! Shadow map pass (raster, `shadows` effect): every mesh once more, from the sun, into the
//! map's depth and, for variance shadow maps, the depth's first two moments. Casters are drawn
//! from both sides (back faces close thin walls). The map's projection is fitted to the view
//! each frame (`shadow_fit.rs`) and reaches the shaders through the frame's uniforms.
//!
//! With `shadow_cache=on` (render/shadow_cache.rs) the static casters are drawn into cache
//! targets (`shadow_cache`) only when they or the projection change, and the frame's map is
//! persistent: `shadow_restore` copies back from the cache the texels last frame's moving
//! casters covered, then `shadow_map` draws this frame's moving casters within their bounds.
//! Off, `shadow_map` clears the map and draws every caster (the reference).

use ash::vk;

use super::gbuffer::{draw_scene, vertex_bindings};
use super::shadow_blur::{self, BlurRegion};
use crate::anim::SkinVertex;
use crate::render::features::{Features, ShadowFeature};
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{
    FramePlan, Load, PassDecl, PassRecord, PassSetup, RecordContext, Size, TargetDesc, TargetId,
};
use crate::render::scene_gpu::DrawPush;
use crate::render::shadow_cache::TexelRect;
use crate::scene::Vertex;
use crate::vk::barrier::Access;
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub const NAME: &str = "shadow_map";
/// The static casters into the cache (cache on; draws only on frames that redraw it).
pub const NAME_CACHE: &str = "shadow_cache";
/// Copies from the cache into the frame's map (cache on).
pub const NAME_RESTORE: &str = "shadow_restore";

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

/// "Far and flat": a texel no caster covers lights everything.
const CLEAR_MOMENTS: [f32; 4] = [1.0, 1.0, 0.0, 0.0];

/// The map's targets, the map's size (`--set shadow_size`), not the screen's.
#[derive(Clone, Copy, Debug)]
pub struct ShadowMap {
    /// D32, not reversed.
    pub depth: TargetId,
    /// VSM depth moments (E[z], E[z^2]), RG32F or RG16F: variance shadow maps only.
    pub moments: Option<TargetId>,
    /// The blurred moments when they are not blurred in place (cache on).
    blurred: Option<TargetId>,
}

impl ShadowMap {
    /// What the lighting pass samples: VSM's (blurred) moments, or the depth map.
    pub fn sampled(&self) -> TargetId {
        self.blurred.or(self.moments).unwrap_or(self.depth)
    }
}

/// Declares the map's targets and passes (the blur's too, for a blurred VSM).
pub fn add(plan: &mut FramePlan<'_, MainFrame>, features: &Features, shadow: &ShadowFeature) -> ShadowMap {
    let size = Size::Fixed(shadow.size, shadow.size);
    let target = |name, format| TargetDesc::screen(name, format).sized(size).category("shadow_maps");
    let moments_format = shadow.moments_format();
    let mut map = ShadowMap {
        depth: plan.target(target("shadow.depth", vk::Format::D32_SFLOAT)),
        moments: shadow.moments().then(|| plan.target(target("shadow.moments", moments_format))),
        blurred: None,
    };
    let (skinned, moments) = (features.skinned, shadow.moments());
    if !shadow.cache {
        let mut decl = PassDecl::raster(NAME, &LAYOUT);
        if let Some(m) = map.moments {
            decl = decl.color(m, Load::Clear(CLEAR_MOMENTS));
        }
        decl = decl.depth(map.depth, Load::ClearDepth(1.0));
        plan.add(decl, move |setup| Ok(Box::new(ShadowMapPass::new(setup, skinned, moments, Casters::All)?)));
        if let (true, Some(m)) = (shadow.blurred(), map.moments) {
            let blur = plan.target(target("shadow.blur", moments_format));
            // In place: the moments into the intermediate and back.
            let steps = [(m, blur, false)];
            shadow_blur::add(plan, shadow_blur::NAME_H, shadow, &steps, BlurRegion::Full, &[]);
            shadow_blur::add(plan, shadow_blur::NAME_V, shadow, &[(blur, m, true)], BlurRegion::Full, &[]);
        }
        return map;
    }
    // The cache: the static casters alone (their blur too), redrawn on change only.
    let cache_depth = plan.target(target("shadow.cache.depth", vk::Format::D32_SFLOAT));
    let cache_moments = moments.then(|| plan.target(target("shadow.cache.moments", moments_format)));
    let mut decl = PassDecl::raster(NAME_CACHE, &LAYOUT);
    if let Some(m) = cache_moments {
        decl = decl.color(m, Load::Keep);
    }
    decl = decl.depth(cache_depth, Load::Keep);
    plan.add(decl, move |setup| Ok(Box::new(ShadowMapPass::new(setup, skinned, moments, Casters::Static)?)));
    let blur = match (shadow.blurred(), cache_moments, map.moments) {
        (true, Some(cm), Some(m)) => {
            let blur = plan.target(target("shadow.blur", moments_format));
            let cache_blurred = plan.target(target("shadow.cache.blurred", moments_format));
            let blurred = plan.target(target("shadow.blurred", moments_format));
            let steps = [(cm, blur, false), (blur, cache_blurred, true)];
            shadow_blur::add(plan, shadow_blur::NAME_CACHE, shadow, &steps, BlurRegion::Cache, &[]);
            map.blurred = Some(blurred);
            Some((m, blur, cache_blurred, blurred))
        }
        _ => None,
    };
    // The frame's map: last frame's moving casters wiped (copied back from the cache) ...
    let mut copies = vec![(cache_depth, map.depth, Restore::Map)];
    if let (Some(cm), Some(m)) = (cache_moments, map.moments) {
        copies.push((cm, m, Restore::Map));
    }
    if let Some((_, _, cache_blurred, blurred)) = blur {
        copies.push((cache_blurred, blurred, Restore::Blurred));
    }
    let mut decl = PassDecl::transfer(NAME_RESTORE);
    for (src, dst, _) in &copies {
        decl = decl.uses(*src, Access::TransferSrc).uses(*dst, Access::TransferDst).keep(*dst);
    }
    plan.add(decl, move |_| Ok(Box::new(RestorePass { copies })));
    // ... and this frame's drawn over what the cache holds.
    let mut decl = PassDecl::raster(NAME, &LAYOUT);
    if let Some(m) = map.moments {
        decl = decl.color(m, Load::Keep);
    }
    decl = decl.depth(map.depth, Load::Keep);
    plan.add(decl, move |setup| Ok(Box::new(ShadowMapPass::new(setup, skinned, moments, Casters::Moving)?)));
    if let Some((m, blur, _, blurred)) = blur {
        shadow_blur::add(plan, shadow_blur::NAME_H, shadow, &[(m, blur, false)], BlurRegion::FrameH, &[]);
        let keep = [blurred];
        shadow_blur::add(plan, shadow_blur::NAME_V, shadow, &[(blur, blurred, true)], BlurRegion::FrameV, &keep);
    }
    map
}

/// Which casters a shadow map pass draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Casters {
    /// Every caster culling kept, over a cleared map (cache off).
    All,
    /// The static ones into the cache, cleared first, on frames that redraw it.
    Static,
    /// The moving ones over the frame's map, within their bounds.
    Moving,
}

struct ShadowMapPass {
    /// [static, skinned]; the skinned one only for scenes with skins.
    pipelines: [Option<Pipeline>; 2],
    casters: Casters,
    moments: bool,
}

impl ShadowMapPass {
    fn new(setup: &PassSetup<'_>, skinned: bool, moments: bool, casters: Casters) -> VkResult<Self> {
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
            // The cache holds no skinned caster: they always move.
            if skin && (!skinned || casters == Casters::Static) {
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
            let which = if casters == Casters::Static { "shadow cache" } else { "shadow map" };
            pipelines[skin as usize] = Some(setup.cache.graphics(&desc, &format!("{which} pipeline{kind}"))?);
        }
        Ok(ShadowMapPass { pipelines, casters, moments })
    }

    fn draw(&self, ctx: &RecordContext<'_, '_, MainFrame>, which: &[bool], batches: &[bool]) {
        draw_scene(&ctx.gpu.raw, ctx.cmd, ctx.frame.scene, ctx.layout, false, which, batches, |skinned, _| {
            self.pipelines[skinned as usize].as_ref().map(|p| p.raw)
        });
    }
}

impl PassRecord<MainFrame> for ShadowMapPass {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        let f = ctx.frame;
        let (plan, d) = (f.shadow_cache, &ctx.gpu.raw);
        match (self.casters, plan) {
            (Casters::All, _) => self.draw(ctx, f.shadow_visible, &f.batches.shadow),
            (Casters::Static, Some(p)) if p.redraw => {
                // As the reference's render pass clears its map; the attachments are kept on
                // the frames that do not redraw.
                let mut clears = Vec::new();
                if self.moments {
                    clears.push(vk::ClearAttachment {
                        aspect_mask: vk::ImageAspectFlags::COLOR,
                        color_attachment: 0,
                        clear_value: vk::ClearValue { color: vk::ClearColorValue { float32: CLEAR_MOMENTS } },
                    });
                }
                clears.push(vk::ClearAttachment {
                    aspect_mask: vk::ImageAspectFlags::DEPTH,
                    color_attachment: 0,
                    clear_value: vk::ClearValue {
                        depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 },
                    },
                });
                let rect = [vk::ClearRect {
                    rect: vk::Rect2D { offset: vk::Offset2D::default(), extent: ctx.extent },
                    base_array_layer: 0,
                    layer_count: 1,
                }];
                // SAFETY: inside the render pass the graph began over these attachments.
                unsafe { d.cmd_clear_attachments(ctx.cmd, &clears, &rect) };
                self.draw(ctx, &p.static_draws, &f.batches.shadow_static);
            }
            (Casters::Moving, Some(p)) => {
                let Some(r) = p.scissor else { return };
                // The scissor, not the viewport: the casters rasterise exactly as over the whole map.
                let scissor = [rect2d(r)];
                // SAFETY: inside the render pass; the graph sets the scissor again per pass.
                unsafe { d.cmd_set_scissor(ctx.cmd, 0, &scissor) };
                self.draw(ctx, &p.dynamic_draws, &f.batches.shadow_moving);
            }
            _ => {}
        }
    }
}

fn rect2d(r: TexelRect) -> vk::Rect2D {
    vk::Rect2D {
        offset: vk::Offset2D { x: r.x0 as i32, y: r.y0 as i32 },
        extent: vk::Extent2D { width: r.width(), height: r.height() },
    }
}

/// Which of the frame's rectangles a copy from the cache covers.
#[derive(Clone, Copy, Debug)]
enum Restore {
    /// The depth and moments the moving casters were drawn into.
    Map,
    /// The blurred moments the moving casters' blur wrote.
    Blurred,
}

/// Copies the cache's texels back over the frame's maps (cache on).
struct RestorePass {
    copies: Vec<(TargetId, TargetId, Restore)>,
}

impl PassRecord<MainFrame> for RestorePass {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        let Some(plan) = ctx.frame.shadow_cache else { return };
        for (src, dst, which) in &self.copies {
            let rect = match which {
                Restore::Map => plan.restore,
                Restore::Blurred => plan.restore_blurred,
            };
            let (Some(r), Some(s), Some(d)) = (rect, ctx.targets.image(*src), ctx.targets.image(*dst)) else {
                continue;
            };
            let layers = vk::ImageSubresourceLayers {
                aspect_mask: s.desc.aspect(),
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            };
            let offset = vk::Offset3D { x: r.x0 as i32, y: r.y0 as i32, z: 0 };
            let region = [vk::ImageCopy {
                src_subresource: layers,
                src_offset: offset,
                dst_subresource: layers,
                dst_offset: offset,
                extent: vk::Extent3D { width: r.width(), height: r.height(), depth: 1 },
            }];
            // SAFETY: recording outside a render pass; the graph moved both images to the
            // transfer layouts.
            unsafe {
                ctx.gpu.raw.cmd_copy_image(
                    ctx.cmd,
                    s.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    d.raw,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &region,
                )
            };
        }
    }
}
