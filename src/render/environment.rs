//! The environment: the night-sky cube map the forward pass draws (`sky` effect) and, for
//! image-based lighting (`ibl` effect), what the lighting pass reads from it: a prefiltered
//! GGX mip chain, a diffuse irradiance cube and the split-sum BRDF table. All are made once,
//! on the GPU, when the renderer is created (compute, `shaders_glsl/env/`), and only those the
//! scene's effects need; without them the lighting pass gets 1x1 placeholders.

use std::sync::Arc;

use ash::vk;
use glam::Vec3;

use crate::vk::barrier::mip_barrier;
use crate::vk::descriptors::{write_set, BindingDesc, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{PipelineCache, PipelineLayout};
use crate::vk::resources::{Image, ImageDesc, ImageView, Sampler};
use crate::vk::{Gpu, VkResult};

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, CS, "src"),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_IMAGE, CS, "dst"),
];
const FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
/// Edge of the prefiltered cube's top level, and its levels (roughness 0 to 1 in even steps).
pub const PREFILTERED_SIZE: u32 = 128;
pub const PREFILTERED_LEVELS: u32 = 6;
const IRRADIANCE_SIZE: u32 = 32;
const BRDF_LUT_SIZE: u32 = 64;
/// GGX samples per texel of the prefiltered cube and of the BRDF table.
const PREFILTER_SAMPLES: u32 = 128;
const BRDF_LUT_SAMPLES: u32 = 4096;

/// What the shading passes bind: cube views with their levels, and the table.
#[derive(Clone, Copy, Debug)]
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
    Sky = 0,
    Prefiltered = 1,
    Irradiance = 2,
}

pub struct Environment {
    gpu: Arc<Gpu>,
    /// The sky cube (when sky or ibl), the IBL maps (when ibl), placeholders for the rest:
    /// in `EnvMap` order, then the BRDF table.
    images: Vec<Image>,
    _sampler: Sampler,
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
        let sampler = Sampler::new(
            gpu,
            &vk::SamplerCreateInfo::default()
                .mag_filter(vk::Filter::LINEAR)
                .min_filter(vk::Filter::LINEAR)
                .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
                .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
                .max_lod(vk::LOD_CLAMP_NONE),
            "environment sampler",
        )?;
        let cube = |size: u32, levels: u32, category: &'static str, name: &str| {
            let mut desc = ImageDesc::render_target(
                FORMAT,
                size,
                size,
                // TRANSFER_SRC: tests read levels back (`read_level`).
                vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_SRC,
            );
            desc.mip_levels = levels;
            desc.cube = true;
            desc.category = category;
            Image::new(gpu, desc, name)
        };
        let flat = |size: u32, format: vk::Format, category: &'static str, name: &str| {
            let mut desc = ImageDesc::render_target(
                format,
                size,
                size,
                vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::SAMPLED,
            );
            desc.category = category;
            Image::new(gpu, desc, name)
        };
        let mut images = Vec::new();
        let need_sky = sky || ibl;
        let sky_levels = levels_of(sky_size);
        // Placeholders stand in (1x1, never read) for whatever this scene does not make.
        let sky_image = if need_sky {
            cube(sky_size, sky_levels, "environment", "sky cube")?
        } else {
            cube(1, 1, "placeholders", "sky cube (placeholder)")?
        };
        let (prefiltered, irradiance, lut) = if ibl {
            (
                cube(PREFILTERED_SIZE, PREFILTERED_LEVELS, "environment", "prefiltered sky (GGX)")?,
                cube(IRRADIANCE_SIZE, 1, "environment", "irradiance cube")?,
                // RGBA: two-channel storage images need an optional feature.
                flat(BRDF_LUT_SIZE, FORMAT, "environment", "BRDF table (split sum)")?,
            )
        } else {
            (
                cube(1, 1, "placeholders", "prefiltered (placeholder)")?,
                cube(1, 1, "placeholders", "irradiance (placeholder)")?,
                flat(1, FORMAT, "placeholders", "BRDF table (placeholder)")?,
            )
        };
        let mut generator = Generator::new(gpu)?;
        generator.run(cache, &sky_image, &prefiltered, &irradiance, &lut, towards_moon, need_sky, ibl, &sampler)?;
        let views = EnvironmentViews {
            sky: sky_image.view,
            sky_levels: if need_sky { sky_levels } else { 1 },
            prefiltered: prefiltered.view,
            irradiance: irradiance.view,
            brdf_lut: lut.view,
            sampler: sampler.raw,
        };
        images.extend([sky_image, prefiltered, irradiance, lut]);
        Ok(Environment { gpu: gpu.clone(), images, _sampler: sampler, views, has_ibl: ibl })
    }

    /// Edge in texels and levels of one of the cubes.
    pub fn size_of(&self, map: EnvMap) -> (u32, u32) {
        let d = &self.images[map as usize].desc;
        (d.width, d.mip_levels)
    }

    /// Copies one level of a cube to the host (tests): six faces of RGBA16F texels in face
    /// order, each row by row, 8 bytes a texel. Waits for the GPU.
    pub fn read_level(&self, map: EnvMap, level: u32) -> VkResult<Vec<u8>> {
        let image = &self.images[map as usize];
        let size = (image.desc.width >> level).max(1);
        let bytes = size as u64 * size as u64 * 8 * 6;
        let buffer = crate::vk::resources::Buffer::new(
            &self.gpu,
            crate::vk::resources::BufferDesc::readback(bytes),
            "environment read-back",
        )?;
        let gpu = &self.gpu;
        gpu.one_shot("read an environment level", |cmd| {
            let barrier = |old, new, src, dst| [mip_barrier(image.raw, level, 1, old, new, src, dst)];
            let region = [vk::BufferImageCopy {
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    mip_level: level,
                    base_array_layer: 0,
                    layer_count: 6,
                },
                image_extent: vk::Extent3D { width: size, height: size, depth: 1 },
                ..Default::default()
            }];
            let d = &gpu.raw;
            // SAFETY: recording; the image and buffer outlive the submission.
            unsafe {
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::ALL_COMMANDS,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &barrier(
                        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                        vk::AccessFlags::empty(),
                        vk::AccessFlags::TRANSFER_READ,
                    ),
                );
                d.cmd_copy_image_to_buffer(cmd, image.raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, buffer.raw, &region);
                let to_host = [vk::BufferMemoryBarrier::default()
                    .buffer(buffer.raw)
                    .size(vk::WHOLE_SIZE)
                    .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                    .dst_access_mask(vk::AccessFlags::HOST_READ)
                    .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)];
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::PipelineStageFlags::HOST | vk::PipelineStageFlags::ALL_COMMANDS,
                    vk::DependencyFlags::empty(),
                    &[],
                    &to_host,
                    &barrier(
                        vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                        vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                        vk::AccessFlags::empty(),
                        vk::AccessFlags::SHADER_READ,
                    ),
                );
            }
        })?;
        Ok(buffer.mapped().map(|m| m[..bytes as usize].to_vec()).unwrap_or_default())
    }
}

/// The compute steps that fill the environment's images, in one submission.
struct Generator {
    gpu: Arc<Gpu>,
    set_layout: DescriptorSetLayout,
    layout: PipelineLayout,
}

/// One dispatch: shader, source view, destination view and size (layers), parameters.
struct Step {
    shader: &'static str,
    src: vk::ImageView,
    dst: vk::ImageView,
    size: u32,
    layers: u32,
    params: [f32; 8],
}

impl Generator {
    fn new(gpu: &Arc<Gpu>) -> VkResult<Generator> {
        let set_layout = DescriptorSetLayout::new(gpu, BINDINGS, "environment step set")?;
        let ranges = [vk::PushConstantRange { stage_flags: CS, offset: 0, size: 32 }];
        let layout = PipelineLayout::new(gpu, &[&set_layout], &ranges, "environment step layout")?;
        Ok(Generator { gpu: gpu.clone(), set_layout, layout })
    }

    #[allow(clippy::too_many_arguments)]
    fn run(
        &mut self,
        cache: &PipelineCache,
        sky: &Image,
        prefiltered: &Image,
        irradiance: &Image,
        lut: &Image,
        towards_moon: Vec3,
        make_sky: bool,
        make_ibl: bool,
        sampler: &Sampler,
    ) -> VkResult<()> {
        let level_view = |image: &Image, level: u32, name: &str| -> VkResult<ImageView> {
            image.view_of(vk::ImageViewType::TYPE_2D_ARRAY, level, 1, name)
        };
        let mut views: Vec<ImageView> = Vec::new();
        let mut steps: Vec<Step> = Vec::new();
        let sky_size = sky.desc.width;
        let sky_levels = sky.desc.mip_levels;
        let moon = towards_moon.normalize_or(Vec3::Y);
        if make_sky {
            let v = level_view(sky, 0, "sky cube level 0")?;
            steps.push(Step {
                shader: "env/sky_cube.comp",
                src: sky.view,
                dst: v.raw,
                size: sky_size,
                layers: 6,
                params: [moon.x, moon.y, moon.z, 0.0, 0.0, 0.0, 0.0, 0.0],
            });
            views.push(v);
            for level in 1..sky_levels {
                let v = level_view(sky, level, &format!("sky cube level {level}"))?;
                steps.push(Step {
                    shader: "env/downsample.comp",
                    src: sky.view,
                    dst: v.raw,
                    size: (sky_size >> level).max(1),
                    layers: 6,
                    params: [(level - 1) as f32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                });
                views.push(v);
            }
        }
        if make_ibl {
            for level in 0..PREFILTERED_LEVELS {
                let v = level_view(prefiltered, level, &format!("prefiltered level {level}"))?;
                let roughness = level as f32 / (PREFILTERED_LEVELS - 1) as f32;
                steps.push(Step {
                    shader: "env/prefilter.comp",
                    src: sky.view,
                    dst: v.raw,
                    size: (PREFILTERED_SIZE >> level).max(1),
                    layers: 6,
                    params: [
                        roughness,
                        PREFILTER_SAMPLES as f32,
                        sky_size as f32,
                        sky_levels as f32,
                        0.0,
                        0.0,
                        0.0,
                        0.0,
                    ],
                });
                views.push(v);
            }
            let v = level_view(irradiance, 0, "irradiance level 0")?;
            // A sky level of about 16 texels a face.
            let low = sky_levels.saturating_sub(5) as f32;
            steps.push(Step {
                shader: "env/irradiance.comp",
                src: sky.view,
                dst: v.raw,
                size: IRRADIANCE_SIZE,
                layers: 6,
                params: [low, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            });
            views.push(v);
            steps.push(Step {
                shader: "env/brdf_lut.comp",
                src: sky.view,
                dst: lut.view,
                size: BRDF_LUT_SIZE,
                layers: 1,
                params: [BRDF_LUT_SAMPLES as f32, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            });
        }
        let gpu = &self.gpu;
        // Pipelines for the shaders these steps use only.
        let mut pipelines: Vec<(&'static str, crate::vk::pipeline::Pipeline)> = Vec::new();
        for step in &steps {
            if !pipelines.iter().any(|(s, _)| *s == step.shader) {
                let p = cache.compute(&self.layout, step.shader, &format!("{} pipeline", step.shader))?;
                pipelines.push((step.shader, p));
            }
        }
        let count = steps.len().max(1) as u32;
        let (_pool, sets) = DescriptorPool::for_sets(gpu, &self.set_layout, count, "environment step sets")?;
        for (step, set) in steps.iter().zip(&sets) {
            write_set(
                gpu,
                &self.set_layout,
                *set,
                &[(0, Descriptor::SampledImageGeneral(step.src, sampler.raw)), (1, Descriptor::StorageImage(step.dst))],
            );
        }
        let all: Vec<vk::Image> = [sky, prefiltered, irradiance, lut].iter().map(|i| i.raw).collect();
        let d = &gpu.raw;
        let pipelines = &pipelines;
        let layout = self.layout.raw;
        gpu.one_shot("make the environment maps", |cmd| {
            let barrier = |image, old, new, src_access, dst_access| {
                mip_barrier(image, 0, vk::REMAINING_MIP_LEVELS, old, new, src_access, dst_access)
            };
            // Every image in GENERAL while it is made: a step reads one level while the next
            // is written, so the whole chain shares one layout, and each step waits for all
            // writes before it (a memory barrier).
            let to_general: Vec<_> = all
                .iter()
                .map(|i| {
                    barrier(
                        *i,
                        vk::ImageLayout::UNDEFINED,
                        vk::ImageLayout::GENERAL,
                        vk::AccessFlags::empty(),
                        vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE,
                    )
                })
                .collect();
            // SAFETY: recording; every object outlives the submission (one_shot waits).
            unsafe {
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::TOP_OF_PIPE,
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &to_general,
                );
                for (step, set) in steps.iter().zip(&sets) {
                    let Some((_, p)) = pipelines.iter().find(|(s, _)| *s == step.shader) else { continue };
                    d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, p.raw);
                    d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, layout, 0, &[*set], &[]);
                    let bytes: Vec<u8> = step.params.iter().flat_map(|f| f.to_le_bytes()).collect();
                    d.cmd_push_constants(cmd, layout, CS, 0, &bytes);
                    d.cmd_dispatch(cmd, step.size.div_ceil(8), step.size.div_ceil(8), step.layers);
                    let m = [vk::MemoryBarrier::default()
                        .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                        .dst_access_mask(vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE)];
                    d.cmd_pipeline_barrier(
                        cmd,
                        vk::PipelineStageFlags::COMPUTE_SHADER,
                        vk::PipelineStageFlags::COMPUTE_SHADER,
                        vk::DependencyFlags::empty(),
                        &m,
                        &[],
                        &[],
                    );
                }
                let to_read: Vec<_> = all
                    .iter()
                    .map(|i| {
                        barrier(
                            *i,
                            vk::ImageLayout::GENERAL,
                            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                            vk::AccessFlags::SHADER_WRITE,
                            vk::AccessFlags::SHADER_READ,
                        )
                    })
                    .collect();
                d.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::PipelineStageFlags::FRAGMENT_SHADER | vk::PipelineStageFlags::COMPUTE_SHADER,
                    vk::DependencyFlags::empty(),
                    &[],
                    &[],
                    &to_read,
                );
            }
        })?;
        drop(views);
        Ok(())
    }
}
