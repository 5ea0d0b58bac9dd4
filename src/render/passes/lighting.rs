//! Lighting pass (compute), tiled deferred: one workgroup per tile culls the scene's point
//! lights (set 0 binding 4) against the tile and shades its pixels with the BRDF over the
//! survivors, the sun and ambient, into the HDR target; `culling=none` shades every light at
//! every pixel (the reference). Statistics go to set 0 binding 5.

use ash::vk;

use super::compute::ComputeDispatch;
use super::gbuffer::Gbuffer;
use super::shadow_map::ShadowMap;
use crate::render::environment::EnvironmentViews;
use crate::render::features::Features;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{Bind, ExternalImage, Filter, FramePlan, PassDecl, TargetDesc, TargetId};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;
use crate::vk::VkError;

pub const NAME: &str = "lighting";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const SAMPLED: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

/// Set 1 of lighting.comp.
const BINDINGS: &[BindingDesc] = &[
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
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["deferred/lighting.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

/// Declares the HDR target (linear radiance, RGBA16F) and the pass that lights the G-buffer
/// into it; returns the HDR target.
pub fn add(
    plan: &mut FramePlan<'_, MainFrame>,
    features: &Features,
    g: &Gbuffer,
    shadow: Option<&ShadowMap>,
    env: &EnvironmentViews,
) -> TargetId {
    let hdr = plan.target(TargetDesc::screen("hdr", vk::Format::R16G16B16A16_SFLOAT));
    let external = |view| ExternalImage { view, sampler: env.sampler };
    // VSM's moments are filtered; depth maps are compared texel by texel.
    let shadow_map = match shadow {
        Some(m) if m.moments.is_some() => Bind::Sampled(m.sampled(), Filter::Linear),
        Some(m) => Bind::Sampled(m.depth, Filter::Nearest),
        None => Bind::Sampled(g.depth, Filter::Nearest),
    };
    let decl = PassDecl::compute(NAME, &LAYOUT)
        .sample("g_depth", g.depth)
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
    let tile = features.tile;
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
        Ok(Box::new(ComputeDispatch::new(setup, &LAYOUT, 0, &[(0, tile), (1, tile)])?.with_group(tile)))
    });
    hdr
}
