//! The environment: the night-sky cube map the forward pass draws (`sky` effect) and, for
//! image-based lighting (`ibl` effect), what the lighting pass reads from it: a prefiltered
//! GGX mip chain, a diffuse irradiance cube and the split-sum BRDF table. All are made once,
//! when the renderer is created, by a one-off frame of the same graph the frames use
//! (`passes/environment.rs`), and only those the scene's effects need; without them the
//! lighting pass gets 1x1 placeholders.

use std::sync::Arc;

use ash::vk;
use glam::Vec3;

use super::graph::{Filter, FramePlan, Graph, Size, TargetDesc, TargetId};
pub use super::passes::environment::PREFILTERED_LEVELS;
use super::passes::environment::{self as pass, EnvTargets, BRDF_LUT_SIZE, IRRADIANCE_SIZE, PREFILTERED_SIZE};
use crate::vk::barrier::Access;
use crate::vk::pipeline::PipelineCache;
use crate::vk::{Gpu, VkResult};

const FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;

/// What the shading passes bind: cube views with their levels, and the table.
#[derive(Clone, Copy, Debug, Default)]
pub struct EnvironmentViews {
    pub sky: vk::ImageView,
    pub sky_levels: u32,
    pub prefiltered: vk::ImageView,
    pub irradiance: vk::ImageView,
    pub brdf_lut: vk::ImageView,
    /// Trilinear, clamped.
    pub sampler: vk::Sampler,
}

/// The environment's images, for `read_level`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnvMap {
    Sky,
    Prefiltered,
    Irradiance,
    /// The split-sum table (flat, one level).
    BrdfLut,
}

pub struct Environment {
    /// The one-off frame, kept for its images (and their tracked states, for read-back).
    graph: Graph<()>,
    targets: EnvTargets,
    pub views: EnvironmentViews,
    pub has_ibl: bool,
}

fn levels_of(size: u32) -> u32 {
    32 - size.max(1).leading_zeros()
}

impl Environment {
    /// `sky`: make the sky cube (`sky_size` texels a face); `ibl`: also its IBL maps.
    pub fn new(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        towards_moon: Vec3,
        sky_size: u32,
        sky: bool,
        ibl: bool,
    ) -> VkResult<Environment> {
        let need_sky = sky || ibl;
        let sky_levels = levels_of(sky_size);
        let mut plan = FramePlan::<()>::default();
        // Placeholders stand in (1x1, never read) for whatever this scene does not make.
        // `levels`: a cube's levels, or None for a flat image.
        let mut map = |made: bool, name: &'static str, placeholder: &'static str, size: u32, levels: Option<u32>| {
            let (name, size, category) =
                if made { (name, size, "environment") } else { (placeholder, 1, "placeholders") };
            let desc = TargetDesc::screen(name, FORMAT).sized(Size::Fixed(size, size)).category(category);
            plan.target(match levels {
                Some(l) => desc.cube(if made { l } else { 1 }),
                None => desc,
            })
        };
        let targets = EnvTargets {
            sky: map(need_sky, "sky cube", "sky cube (placeholder)", sky_size, Some(sky_levels)),
            prefiltered: map(
                ibl,
                "prefiltered sky (GGX)",
                "prefiltered (placeholder)",
                PREFILTERED_SIZE,
                Some(PREFILTERED_LEVELS),
            ),
            irradiance: map(ibl, "irradiance cube", "irradiance (placeholder)", IRRADIANCE_SIZE, Some(1)),
            // RGBA: two-channel storage images need an optional feature.
            brdf_lut: map(ibl, "BRDF table (split sum)", "BRDF table (placeholder)", BRDF_LUT_SIZE, None),
        };
        pass::add(&mut plan, &targets, (sky_size, sky_levels), towards_moon, need_sky, ibl);
        let extent = vk::Extent2D { width: 1, height: 1 };
        let mut graph = Graph::build(gpu, cache, None, plan, extent, false)?;
        graph.bind(&[])?;
        gpu.one_shot("make the environment maps", |cmd| graph.record(cmd, &(), None, 0, None))?;
        let views = EnvironmentViews {
            sky: graph.targets.view(targets.sky),
            sky_levels: if need_sky { sky_levels } else { 1 },
            prefiltered: graph.targets.view(targets.prefiltered),
            irradiance: graph.targets.view(targets.irradiance),
            brdf_lut: graph.targets.view(targets.brdf_lut),
            // The graph's (it outlives the frames: the environment keeps its graph).
            sampler: graph.sampler(Filter::Trilinear),
        };
        Ok(Environment { graph, targets, views, has_ibl: ibl })
    }

    fn target(&self, map: EnvMap) -> TargetId {
        match map {
            EnvMap::Sky => self.targets.sky,
            EnvMap::Prefiltered => self.targets.prefiltered,
            EnvMap::Irradiance => self.targets.irradiance,
            EnvMap::BrdfLut => self.targets.brdf_lut,
        }
    }

    /// Edge in texels and levels of one of the cubes.
    pub fn size_of(&self, map: EnvMap) -> (u32, u32) {
        let d = self.graph.targets.desc(self.target(map));
        (d.size.extent(vk::Extent2D::default()).width, d.mips)
    }

    /// Copies one level of a map to the host (tests): for cubes six faces of RGBA16F texels in
    /// face order, each row by row, 8 bytes a texel. Waits for the GPU.
    pub fn read_level(&mut self, map: EnvMap, level: u32) -> VkResult<Vec<u8>> {
        let id = self.target(map);
        self.graph.copy_to_host(id, level, Some(Access::SampledAnyShader))
    }
}
