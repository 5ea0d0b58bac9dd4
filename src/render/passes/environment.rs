//! The environment's one-off frame (compute, `sky` or `ibl` effect): the night-sky cube and
//! its mips, then for image-based lighting the GGX-prefiltered cube, the diffuse irradiance
//! cube and the split-sum BRDF table (`shaders_glsl/env/`). One pass of dependent steps, each
//! reading the sky cube (in GENERAL, while a level of a chain is written) and writing one
//! level; the graph places the barriers between them. `render/environment.rs` owns the result.

use ash::vk;
use glam::Vec3;

use crate::render::graph::{Bind, Filter, FramePlan, PassDecl, TargetId};
use crate::vk::barrier::Access;
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;

pub const NAME: &str = "environment";
/// The pass that hands the maps to the frames that sample them.
pub const READY: &str = "environment.ready";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, CS, "src"),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_IMAGE, CS, "dst"),
];

/// The steps' shaders, in `Shader` order. Set 0 is the step's own: a one-off frame has no
/// per-frame set.
pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &[
        "env/sky_cube.comp",
        "env/downsample.comp",
        "env/prefilter.comp",
        "env/irradiance.comp",
        "env/brdf_lut.comp",
    ],
    sets: &[BINDINGS],
    push_constants: Some((CS, 32)),
};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shader {
    Sky = 0,
    Downsample = 1,
    Prefilter = 2,
    Irradiance = 3,
    BrdfLut = 4,
}

/// Edge of the prefiltered cube's top level, and its levels (roughness 0 to 1 in even steps).
pub const PREFILTERED_SIZE: u32 = 128;
pub const PREFILTERED_LEVELS: u32 = 6;
pub const IRRADIANCE_SIZE: u32 = 32;
pub const BRDF_LUT_SIZE: u32 = 64;
/// GGX samples per texel of the prefiltered cube and of the BRDF table.
const PREFILTER_SAMPLES: u32 = 128;
const BRDF_LUT_SAMPLES: u32 = 4096;

/// The maps' targets (placeholders of one texel for those the scene does not make).
#[derive(Clone, Copy, Debug)]
pub struct EnvTargets {
    pub sky: TargetId,
    pub prefiltered: TargetId,
    pub irradiance: TargetId,
    pub brdf_lut: TargetId,
}

/// One dispatch: its shader, the level it writes, its size and layers, its parameters.
struct Step {
    shader: Shader,
    dst: TargetId,
    level: Option<u32>,
    size: u32,
    layers: u32,
    params: [f32; 8],
}

/// Declares the steps that fill the maps, then a pass that moves them all to shader reads.
/// `sky_levels`: the sky cube's levels; `make_sky`, `make_ibl`: what the scene needs.
pub fn add(
    plan: &mut FramePlan<'_, ()>,
    t: &EnvTargets,
    (sky_size, sky_levels): (u32, u32),
    towards_moon: Vec3,
    make_sky: bool,
    make_ibl: bool,
) {
    let moon = towards_moon.normalize_or(Vec3::Y);
    let mut steps = Vec::new();
    let params = |p: &[f32]| {
        let mut a = [0.0; 8];
        a[..p.len()].copy_from_slice(p);
        a
    };
    if make_sky {
        let p = params(&[moon.x, moon.y, moon.z]);
        steps.push(Step { shader: Shader::Sky, dst: t.sky, level: Some(0), size: sky_size, layers: 6, params: p });
        for level in 1..sky_levels {
            steps.push(Step {
                shader: Shader::Downsample,
                dst: t.sky,
                level: Some(level),
                size: (sky_size >> level).max(1),
                layers: 6,
                params: params(&[(level - 1) as f32]),
            });
        }
    }
    if make_ibl {
        for level in 0..PREFILTERED_LEVELS {
            let roughness = level as f32 / (PREFILTERED_LEVELS - 1) as f32;
            steps.push(Step {
                shader: Shader::Prefilter,
                dst: t.prefiltered,
                level: Some(level),
                size: (PREFILTERED_SIZE >> level).max(1),
                layers: 6,
                params: params(&[roughness, PREFILTER_SAMPLES as f32, sky_size as f32, sky_levels as f32]),
            });
        }
        // A sky level of about 16 texels a face.
        let low = sky_levels.saturating_sub(5) as f32;
        steps.push(Step {
            shader: Shader::Irradiance,
            dst: t.irradiance,
            level: Some(0),
            size: IRRADIANCE_SIZE,
            layers: 6,
            params: params(&[low]),
        });
        steps.push(Step {
            shader: Shader::BrdfLut,
            dst: t.brdf_lut,
            level: None,
            size: BRDF_LUT_SIZE,
            layers: 1,
            params: params(&[BRDF_LUT_SAMPLES as f32]),
        });
    }
    if !steps.is_empty() {
        let mut decl = PassDecl::compute(NAME, &LAYOUT).without_frame_set();
        for (i, s) in steps.iter().enumerate() {
            if i > 0 {
                decl = decl.next_step();
            }
            decl = decl
                .bind("src", Bind::SampledGeneral(t.sky, Filter::Trilinear))
                .bind("dst", Bind::Storage(s.dst, s.level));
        }
        plan.add(decl, move |setup| {
            let layout = setup.layout.expect("the environment pass has a layout");
            // Pipelines for the shaders these steps use only.
            let mut pipelines = Vec::new();
            for shader in [Shader::Sky, Shader::Downsample, Shader::Prefilter, Shader::Irradiance, Shader::BrdfLut] {
                let name = LAYOUT.shaders[shader as usize];
                let used = steps.iter().any(|s| s.shader == shader);
                pipelines.push(if used {
                    Some(setup.cache.compute(layout, name, &format!("{name} pipeline"))?)
                } else {
                    None
                });
            }
            Ok(Box::new(move |ctx: &crate::render::graph::RecordContext<'_, '_, ()>| {
                let step = &steps[ctx.step];
                let Some(p) = &pipelines[step.shader as usize] else { return };
                let d = &ctx.gpu.raw;
                let bytes: Vec<u8> = step.params.iter().flat_map(|f| f.to_le_bytes()).collect();
                // SAFETY: recording outside a render pass; the graph bound the step's set.
                unsafe {
                    d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::COMPUTE, p.raw);
                    d.cmd_push_constants(ctx.cmd, ctx.layout, CS, 0, &bytes);
                    d.cmd_dispatch(ctx.cmd, step.size.div_ceil(8), step.size.div_ceil(8), step.layers);
                }
            }))
        });
    }
    let mut ready = PassDecl::transfer(READY);
    for target in [t.sky, t.prefiltered, t.irradiance, t.brdf_lut] {
        ready = ready.uses(target, Access::SampledAnyShader);
    }
    plan.add(ready, |_| Ok(Box::new(|_: &crate::render::graph::RecordContext<'_, '_, ()>| {})));
}
