//! Forward pass (raster, `sky` or `particles` effect): after the deferred lighting, into the
//! lit HDR image, depth-tested against the G-buffer's depth: the original engine's hybrid
//! renderer. It draws the night-sky cube map where no geometry is (never lit), then the
//! translucent particles (flames, embers, sparks, dust), sorted far to near and blended
//! (premultiplied alpha), without depth writes.

use ash::vk;

use crate::render::environment::EnvironmentViews;
use crate::render::features::Features;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{ExternalImage, FramePlan, Load, PassDecl, PassRecord, PassSetup, RecordContext, TargetId};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::{GraphicsDesc, Pipeline, PipelineLayoutDesc};
use crate::vk::VkResult;

pub const NAME: &str = "forward";

const BINDINGS: &[BindingDesc] =
    &[BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, vk::ShaderStageFlags::FRAGMENT, "sky_cube")];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/fullscreen.vert", "forward/sky.frag", "forward/particles.vert", "forward/particles.frag"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

/// Declares the pass over the lit HDR image, depth-tested against the G-buffer's depth.
pub fn add(
    plan: &mut FramePlan<'_, MainFrame>,
    features: &Features,
    hdr: TargetId,
    depth: TargetId,
    env: &EnvironmentViews,
) {
    let decl = PassDecl::raster(NAME, &LAYOUT)
        .color(hdr, Load::Keep)
        .depth(depth, Load::Keep)
        .external("sky_cube", ExternalImage { view: env.sky, sampler: env.sampler });
    let (sky, particles) = (features.sky, features.particles);
    plan.add(decl, move |setup| Ok(Box::new(ForwardPass::new(setup, sky, particles)?)));
}

struct ForwardPass {
    sky: Option<Pipeline>,
    particles: Option<Pipeline>,
}

impl ForwardPass {
    fn new(setup: &PassSetup<'_>, sky: bool, particles: bool) -> VkResult<Self> {
        let pipeline = |vertex: usize, blend: bool, name: &str| {
            setup.cache.graphics(
                &GraphicsDesc {
                    vertex: LAYOUT.shaders[vertex],
                    fragment: LAYOUT.shaders[vertex + 1],
                    vertex_bindings: &[],
                    vertex_attributes: &[],
                    layout: setup.layout.expect("the forward pass has a layout"),
                    render_pass: setup.render_pass,
                    color_attachments: setup.color_attachments,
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
        Ok(ForwardPass { sky, particles })
    }
}

impl PassRecord<MainFrame> for ForwardPass {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        let d = &ctx.gpu.raw;
        // SAFETY: recording inside the pass's render pass; its sets are bound.
        unsafe {
            if let Some(sky) = &self.sky {
                d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, sky.raw);
                d.cmd_draw(ctx.cmd, 3, 1, 0, 0);
            }
            if let (Some(p), true) = (&self.particles, ctx.frame.particles > 0) {
                d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, p.raw);
                d.cmd_draw(ctx.cmd, 6, ctx.frame.particles, 0, 0);
            }
        }
    }
}
