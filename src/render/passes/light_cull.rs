//! Light culling pass (compute), the first half of the lighting pass's split form
//! (`light_pass=split`, culling on): one invocation per tile tests every light against the
//! tile's frustum slice and writes the tile's list into its block of the `light.tiles` image;
//! the lighting pass then shades each pixel over its tile's list. Statistics go to set 0
//! binding 5, as the fused form counts them.

use ash::vk;

use super::gbuffer::Gbuffer;
use crate::render::features::LightLists;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{FramePlan, PassDecl, PassRecord, RecordContext, Size, TargetDesc, TargetId};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::{Pipeline, PipelineLayoutDesc};

pub const NAME: &str = "light_cull";

/// Tiles per workgroup side (light_cull.comp's local size).
const GROUP: u32 = 8;

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;

/// Set 1 of light_cull.comp.
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, CS, "g_depth"),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_IMAGE, CS, "tile_lists"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["deferred/light_cull.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

/// The specialization constants light_cull.comp and lighting_listed.comp share: the tile's
/// edge, the list block's width and the lights kept per tile.
pub fn constants(lists: &LightLists) -> [(u32, u32); 3] {
    [(0, lists.tile), (1, lists.width), (2, lists.capacity)]
}

/// Declares the lists' image (R32_UINT, a block per tile of the render size) and the pass
/// that fills it from the G-buffer's depth; returns the image.
pub fn add(plan: &mut FramePlan<'_, MainFrame>, lists: &LightLists, g: &Gbuffer) -> TargetId {
    // LightLists::image_extent's size, following the render size.
    let size = Size::PerTile { tile: lists.tile, block: (lists.width, lists.rows()) };
    let target = plan.target(TargetDesc::screen("light.tiles", vk::Format::R32_UINT).sized(size));
    let decl = PassDecl::compute(NAME, &LAYOUT).sample("g_depth", g.depth).storage("tile_lists", target);
    let lists = *lists;
    plan.add(decl, move |setup| {
        let layout = setup.layout.expect("a compute pass has a layout");
        let pipeline =
            setup.cache.compute_specialized(layout, LAYOUT.shaders[0], "light culling pipeline", &constants(&lists))?;
        Ok(Box::new(CullDispatch { pipeline, lists }))
    });
    target
}

struct CullDispatch {
    pipeline: Pipeline,
    lists: LightLists,
}

impl PassRecord<MainFrame> for CullDispatch {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        // One invocation per tile of the render size.
        let render = ctx.targets.render;
        let (tiles_x, tiles_y) = (render.width.div_ceil(self.lists.tile), render.height.div_ceil(self.lists.tile));
        // SAFETY: recording outside a render pass; the graph bound the sets for this layout.
        unsafe {
            let d = &ctx.gpu.raw;
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            d.cmd_dispatch(ctx.cmd, tiles_x.div_ceil(GROUP), tiles_y.div_ceil(GROUP), 1);
        }
    }
}
