//! Lighting pass (compute), tiled deferred: one workgroup per tile culls the scene's point
//! lights (set 0 binding 4) against the tile and shades its pixels with the BRDF over the
//! survivors, the sun and ambient, into the HDR target; `culling=none` shades every light at
//! every pixel (the reference). Statistics go to set 0 binding 5.

use std::sync::Arc;

use ash::vk;

use super::screen_compute::ScreenCompute;
use super::PipelineLayoutDesc;
use crate::render::environment::EnvironmentViews;
use crate::render::frame_data::FRAME_BINDINGS;
use crate::render::graph::{Pass, RecordContext, ResourceId, Targets};
use crate::settings::ShadowFilter;
use crate::vk::barrier::Access;
use crate::vk::descriptors::{BindingDesc, Descriptor, DescriptorSetLayout};
use crate::vk::pipeline::PipelineCache;
use crate::vk::resources::Sampler;
use crate::vk::{Gpu, VkResult};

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

pub struct LightingPass {
    compute: ScreenCompute,
    store_position: bool,
    /// The shadow filter, when the scene has shadows.
    shadows: Option<ShadowFilter>,
    accesses: Vec<(ResourceId, Access)>,
    /// Bilinear sampler for the VSM moments.
    linear: Sampler,
    env: EnvironmentViews,
}

impl LightingPass {
    /// `tile`: the culling tile's edge in pixels (8, 16 or 32), the shader's workgroup.
    /// `store_position`: read world positions from their G-buffer target (position=stored)
    /// instead of reconstructing them from depth.
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: &DescriptorSetLayout,
        tile: u32,
        store_position: bool,
        shadows: Option<ShadowFilter>,
        env: &EnvironmentViews,
    ) -> VkResult<Self> {
        let limits = &gpu.limits;
        if limits.max_compute_work_group_invocations < tile * tile {
            return Err(crate::vk::VkError::Unsupported(format!(
                "the lighting pass needs {} invocations per workgroup; this device allows {}",
                tile * tile,
                limits.max_compute_work_group_invocations
            )));
        }
        if limits.max_compute_work_group_size[0] < tile || limits.max_compute_work_group_size[1] < tile {
            return Err(crate::vk::VkError::Unsupported(format!(
                "workgroups of {tile}x{tile} are too large for this device"
            )));
        }
        let compute = ScreenCompute::specialized(gpu, cache, frame_layout, &LAYOUT, &[(0, tile), (1, tile)])?;
        let mut accesses = vec![
            (ResourceId::Depth, Access::SampledCompute),
            (ResourceId::GbufferAlbedo, Access::SampledCompute),
            (ResourceId::GbufferNormal, Access::SampledCompute),
            (ResourceId::GbufferMaterial, Access::SampledCompute),
            (ResourceId::GbufferEmission, Access::SampledCompute),
        ];
        if store_position {
            accesses.push((ResourceId::GbufferPosition, Access::SampledCompute));
        }
        if let Some(filter) = shadows {
            accesses.push((shadow_target(filter), Access::SampledCompute));
        }
        accesses.push((ResourceId::Hdr, Access::StorageWriteCompute));
        let linear = Sampler::linear_clamp(gpu, "lighting sampler (linear)")?;
        Ok(LightingPass { compute: compute.with_group(tile), store_position, shadows, accesses, linear, env: *env })
    }
}

impl Pass for LightingPass {
    fn name(&self) -> &'static str {
        NAME
    }

    fn accesses(&self) -> &[(ResourceId, Access)] {
        &self.accesses
    }

    fn discards(&self, id: ResourceId) -> bool {
        id == ResourceId::Hdr // every pixel is written (here or by the sky pass)
    }

    fn bind_targets(&mut self, targets: &Targets, _outputs: &[vk::ImageView]) -> VkResult<()> {
        let s = self.compute.sampler.raw;
        self.compute.bind(
            &[
                (0, Descriptor::SampledImage(targets.view(ResourceId::Depth), s)),
                (1, Descriptor::SampledImage(targets.view(ResourceId::GbufferAlbedo), s)),
                (2, Descriptor::SampledImage(targets.view(ResourceId::GbufferNormal), s)),
                (3, Descriptor::SampledImage(targets.view(ResourceId::GbufferMaterial), s)),
                (4, Descriptor::StorageImage(targets.view(ResourceId::Hdr))),
                (5, Descriptor::SampledImage(targets.view(ResourceId::GbufferEmission), s)),
                (
                    6,
                    Descriptor::SampledImage(
                        targets.view(if self.store_position { ResourceId::GbufferPosition } else { ResourceId::Depth }),
                        s,
                    ),
                ),
                (
                    7,
                    match self.shadows {
                        Some(filter) => Descriptor::SampledImage(
                            targets.view(shadow_target(filter)),
                            if filter == ShadowFilter::Vsm { self.linear.raw } else { s },
                        ),
                        None => Descriptor::SampledImage(targets.view(ResourceId::Depth), s),
                    },
                ),
                (8, Descriptor::SampledImage(self.env.sky, self.env.sampler)),
                (9, Descriptor::SampledImage(self.env.prefiltered, self.env.sampler)),
                (10, Descriptor::SampledImage(self.env.irradiance, self.env.sampler)),
                (11, Descriptor::SampledImage(self.env.brdf_lut, self.env.sampler)),
            ],
            targets.extent,
        )
    }

    fn record(&mut self, ctx: &RecordContext<'_>) {
        self.compute.dispatch(ctx.cmd, ctx.frame_set);
    }
}

/// What the lighting pass reads for a shadow filter: VSM's blurred moments, or the depth map.
pub fn shadow_target(filter: ShadowFilter) -> ResourceId {
    if filter == ShadowFilter::Vsm {
        ResourceId::ShadowMoments
    } else {
        ResourceId::ShadowDepth
    }
}
