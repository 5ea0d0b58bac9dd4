//! Lighting pass (compute), tiled deferred, in one of two forms with the same culling test
//! and shading (deferred_shade.glsl). Fused (`light_pass=fused`): one workgroup per tile culls
//! the scene's point lights (the light_data pass's image) in shared memory and shades its pixels with the
//! BRDF over the survivors, the sun and ambient, into the HDR target; `culling=none` shades
//! every light at every pixel (the reference). Split (`light_pass=split`): the light_cull pass
//! wrote each tile's list into an image, and one invocation per pixel shades over its tile's
//! list, without shared memory or barriers. Statistics go to set 0 binding 5.

use ash::vk;

use super::compute::ComputeDispatch;
use super::gbuffer::Gbuffer;
use super::light_cull;
use super::shadow_map::ShadowMap;
use crate::render::environment::EnvironmentViews;
use crate::render::features::{Features, LightLists, KEY_FROM_FRAME};
use crate::render::frame_data::{MainFrame, View, FRAME_BINDINGS};
use crate::render::graph::{Bind, ExternalImage, Filter, FramePlan, PassDecl, TargetDesc, TargetId};
use crate::render::graph::{PassRecord, PassSetup, RecordContext};
use crate::render::shared_constants::VIEW_LIT;
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;
use crate::vk::{VkError, VkResult};

pub const NAME: &str = "lighting";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const SAMPLED: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

/// Set 1 of lighting.comp.
const BINDINGS: &[BindingDesc] = &SHADING_BINDINGS;

/// Set 1 of lighting_listed.comp: lighting.comp's, and the tiles' lists.
const LISTED_BINDINGS: &[BindingDesc] =
    &with_binding(SHADING_BINDINGS, BindingDesc::new(13, SAMPLED, CS, "tile_lists"));

/// `bindings` and one more.
const fn with_binding(bindings: [BindingDesc; 13], more: BindingDesc) -> [BindingDesc; 14] {
    let mut all = [more; 14];
    let mut i = 0;
    while i < bindings.len() {
        all[i] = bindings[i];
        i += 1;
    }
    all
}

const SHADING_BINDINGS: [BindingDesc; 13] = [
    BindingDesc::new(0, SAMPLED, CS, "g_depth"),
    BindingDesc::new(1, SAMPLED, CS, "g_albedo"),
    BindingDesc::new(2, SAMPLED, CS, "g_normal"),
    BindingDesc::new(3, SAMPLED, CS, "g_material"),
    BindingDesc::new(4, vk::DescriptorType::STORAGE_IMAGE, CS, "hdr_out"),
    BindingDesc::new(5, SAMPLED, CS, "g_emission"),
    // The stored world position (position=stored); the depth target otherwise, never read.
    BindingDesc::new(6, SAMPLED, CS, "g_position"),
    // The sun's shadow map (shadows effect); the depth target otherwise, never read.
    BindingDesc::new(7, SAMPLED, CS, "shadow_map"),
    // Image-based lighting (ibl effect; 1x1 placeholders otherwise, never read): the sky cube
    // (plain mips), the GGX-prefiltered cube, the irradiance cube, the split-sum BRDF table.
    BindingDesc::new(8, SAMPLED, CS, "sky_cube"),
    BindingDesc::new(9, SAMPLED, CS, "prefiltered_cube"),
    BindingDesc::new(10, SAMPLED, CS, "irradiance_cube"),
    BindingDesc::new(11, SAMPLED, CS, "brdf_lut"),
    // The lights, three RGBA32F texels each (the light_data pass).
    BindingDesc::new(12, SAMPLED, CS, "light_data"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["deferred/lighting.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

pub static LISTED_LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: "lighting (listed)",
    shaders: &["deferred/lighting_listed.comp"],
    sets: &[FRAME_BINDINGS, LISTED_BINDINGS],
    push_constants: None,
};

/// lighting_listed.comp's workgroup edge in pixels.
const LISTED_GROUP: u32 = 8;

/// Declares the HDR target (linear radiance, RGBA16F) and the pass that lights the G-buffer
/// into it; `tile_lists` is the light_cull pass's image for the split form. Returns the HDR
/// target.
pub fn add(
    plan: &mut FramePlan<'_, MainFrame>,
    features: &Features,
    g: &Gbuffer,
    shadow: Option<&ShadowMap>,
    env: &EnvironmentViews,
    light_data: Option<TargetId>,
    tile_lists: Option<(LightLists, TargetId)>,
) -> TargetId {
    let hdr = plan.target(TargetDesc::screen("hdr", vk::Format::R16G16B16A16_SFLOAT));
    let external = |view| ExternalImage { view, sampler: env.sampler };
    // VSM's moments are filtered; depth maps are compared texel by texel.
    let shadow_map = match shadow {
        Some(m) if m.moments.is_some() => Bind::Sampled(m.sampled(), Filter::Linear),
        Some(m) => Bind::Sampled(m.depth, Filter::Nearest),
        None => Bind::Sampled(g.depth, Filter::Nearest),
    };
    let layout = if tile_lists.is_some() { &LISTED_LAYOUT } else { &LAYOUT };
    let mut decl = PassDecl::compute(NAME, layout)
        .sample("g_depth", g.depth)
        // Without lights (never read) the depth target.
        .sample("light_data", light_data.unwrap_or(g.depth))
        .sample("g_albedo", g.albedo)
        .sample("g_normal", g.normal)
        .sample("g_material", g.material)
        .sample("g_emission", g.emission)
        .sample("g_position", g.position.unwrap_or(g.depth))
        .bind("shadow_map", shadow_map)
        // Every pixel is written (here or by the sky pass).
        .storage("hdr_out", hdr)
        .external("sky_cube", external(env.sky))
        .external("prefiltered_cube", external(env.prefiltered))
        .external("irradiance_cube", external(env.irradiance))
        .external("brdf_lut", external(env.brdf_lut));
    if let Some((lists, image)) = tile_lists {
        decl = decl.sample("tile_lists", image);
        let features = *features;
        plan.add(decl, move |setup| {
            let lists = light_cull::constants(&lists);
            Ok(Box::new(LightingDispatch::new(setup, &LISTED_LAYOUT, &features, &lists, LISTED_GROUP)?))
        });
        return hdr;
    }
    let (tile, features) = (features.tile, *features);
    plan.add(decl, move |setup| {
        let limits = &setup.gpu.limits;
        if limits.max_compute_work_group_invocations < tile * tile {
            return Err(VkError::Unsupported(format!(
                "the lighting pass needs {} invocations per workgroup; this device allows {}",
                tile * tile,
                limits.max_compute_work_group_invocations
            )));
        }
        if limits.max_compute_work_group_size[0] < tile || limits.max_compute_work_group_size[1] < tile {
            return Err(VkError::Unsupported(format!("workgroups of {tile}x{tile} are too large for this device")));
        }
        Ok(Box::new(LightingDispatch::new(setup, &LAYOUT, &features, &[(0, tile), (1, tile)], tile)?))
    });
    hdr
}

/// The lighting pass's two pipelines of one form, specialised on the renderer's shading key
/// (Features::shading_constants): one for the lit image, one for the debug views, which leaves
/// the view to the frame's uniforms. Without the split a CPU driver runs every view's code at
/// every pixel (shading_key.glsl).
struct LightingDispatch {
    lit: ComputeDispatch,
    views: ComputeDispatch,
}

impl LightingDispatch {
    fn new(
        setup: &PassSetup<'_>,
        layout: &'static PipelineLayoutDesc,
        features: &Features,
        form: &[(u32, u32)],
        group: u32,
    ) -> VkResult<Self> {
        let make = |view| {
            let constants: Vec<(u32, u32)> = form.iter().copied().chain(features.shading_constants(view)).collect();
            Ok::<_, VkError>(ComputeDispatch::new(setup, layout, 0, &constants)?.with_group(group))
        };
        Ok(LightingDispatch { lit: make(VIEW_LIT)?, views: make(KEY_FROM_FRAME)? })
    }
}

impl PassRecord<MainFrame> for LightingDispatch {
    fn record(&mut self, ctx: &RecordContext<'_, '_, MainFrame>) {
        // The views the lighting pass shades as lit (LitNoPost and Bloom differ in post only).
        match ctx.frame.view {
            View::Lit | View::LitNoPost | View::Bloom => self.lit.record(ctx),
            _ => self.views.record(ctx),
        }
    }
}
