//! VSM moments blur (compute, `shadows` effect with `shadow_filter=vsm` and a radius above
//! 0): a separable Gaussian, as two passes so each shows in the timings, horizontal into
//! `shadow.blur`, then vertical. Taps are texel fetches (shadow_blur.glsl says why); a tap
//! holding NaN or Inf is dropped, never spread.
//!
//! With the shadow cache off, the moments are blurred whole and in place. On, the cache's
//! moments are blurred whole into `shadow.cache.blurred` on the frames that redraw it
//! (`shadow_cache_blur`), and each frame only the rectangles the moving casters can change
//! (render/shadow_cache.rs) are blurred into `shadow.blurred`: each texel is computed by the
//! same shader from the same texels as a whole blur would, so the result is the same.

use ash::vk;

use crate::render::features::ShadowFeature;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{FramePlan, PassDecl, PassRecord, RecordContext, TargetId};
use crate::render::shadow_cache::TexelRect;
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::{Pipeline, PipelineLayoutDesc};
use crate::vk::VkError;

pub const NAME_H: &str = "shadow_blur_h";
pub const NAME_V: &str = "shadow_blur_v";
/// Both directions over the cache's moments, on the frames that redraw the cache.
pub const NAME_CACHE: &str = "shadow_cache_blur";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;

/// The shaders' workgroup edge (local_size in shadow_blur.glsl).
const GROUP: u32 = 8;

/// Set 1 of shadow/blur*.comp.
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, CS, "src"),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_IMAGE, CS, "dst"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: "shadow_blur",
    // RG32F and RG16F destinations.
    shaders: &["shadow/blur.comp", "shadow/blur16.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    // The texels written: origin and extent (`Region` in shadow_blur.glsl).
    push_constants: Some((CS, 16)),
};

/// What a blur pass writes each frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlurRegion {
    /// The whole map, every frame (cache off).
    Full,
    /// The whole map on the frames that redraw the cache, else nothing.
    Cache,
    /// The frame's rectangles (`ShadowFrame::blur_h`, `blur_v`).
    FrameH,
    FrameV,
}

/// Declares a blur pass of one step per `(src, dst, vertical)`; `keep` are destinations
/// written only in part, whose other texels stay.
pub fn add(
    plan: &mut FramePlan<'_, MainFrame>,
    name: &'static str,
    shadow: &ShadowFeature,
    steps: &[(TargetId, TargetId, bool)],
    region: BlurRegion,
    keep: &[TargetId],
) {
    let mut decl = PassDecl::compute(name, &LAYOUT);
    for (i, (src, dst, _)) in steps.iter().enumerate() {
        if i > 0 {
            decl = decl.next_step();
        }
        decl = decl.sample("src", *src).storage("dst", *dst);
        for k in keep.iter().filter(|k| *k == dst) {
            decl = decl.keep(*k);
        }
    }
    let (radius, shader) = (shadow.blur_radius, usize::from(shadow.moment_bits == 16));
    let (size, vertical): (u32, Vec<bool>) = (shadow.size, steps.iter().map(|s| s.2).collect());
    plan.add(decl, move |setup| {
        if !setup.gpu.storage_extended_formats {
            return Err(VkError::Unsupported(format!(
                "{} cannot write two-channel storage images (shaderStorageImageExtendedFormats), which the \
                 VSM blur needs; use --set shadow_filter=pcf2 or --set shadow_blur=0",
                setup.gpu.info.name
            )));
        }
        let layout = setup.layout.expect("a compute pass has a layout");
        let mut pipelines: [Option<Pipeline>; 2] = Default::default();
        for v in [false, true] {
            if vertical.contains(&v) {
                let label = format!("{} pipeline ({})", LAYOUT.name, if v { "vertical" } else { "horizontal" });
                let constants = [(0, radius), (1, v as u32)];
                pipelines[v as usize] =
                    Some(setup.cache.compute_specialized(layout, LAYOUT.shaders[shader], &label, &constants)?);
            }
        }
        Ok(Box::new(BlurPass { pipelines, vertical, region, size }))
    });
}

struct BlurPass {
    /// [horizontal, vertical], those the steps use.
    pipelines: [Option<Pipeline>; 2],
    /// Per step: its direction.
    vertical: Vec<bool>,
    region: BlurRegion,
    size: u32,
}

impl PassRecord<MainFrame> for BlurPass {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        let plan = ctx.frame.shadow_cache;
        let full = TexelRect::full(self.size);
        let rect = match self.region {
            BlurRegion::Full => Some(full),
            BlurRegion::Cache => plan.filter(|p| p.redraw).map(|_| full),
            BlurRegion::FrameH => plan.and_then(|p| p.blur_h),
            BlurRegion::FrameV => plan.and_then(|p| p.blur_v),
        };
        let Some(r) = rect else { return };
        let vertical = self.vertical.get(ctx.step).copied().unwrap_or(false);
        let Some(pipeline) = &self.pipelines[vertical as usize] else { return };
        let push = [r.x0, r.y0, r.width(), r.height()];
        // SAFETY: u32s without padding.
        let bytes = unsafe { std::slice::from_raw_parts(push.as_ptr().cast::<u8>(), std::mem::size_of_val(&push)) };
        let d = &ctx.gpu.raw;
        // SAFETY: recording outside a render pass; the graph bound the sets for this layout.
        unsafe {
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            d.cmd_push_constants(ctx.cmd, ctx.layout, CS, 0, bytes);
            d.cmd_dispatch(ctx.cmd, r.width().div_ceil(GROUP), r.height().div_ceil(GROUP), 1);
        }
    }
}
