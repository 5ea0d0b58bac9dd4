//! The renderer: a frame is the list of passes `passes::plan` picks for the scene's effects,
//! run through `graph::Graph`, which allocates their targets and places their barriers.

pub mod animation;
pub mod culling;
pub mod environment;
pub mod frame_data;
pub mod graph;
pub mod lights;
pub mod particles;
pub mod passes;
pub mod scene_gpu;
pub mod shader_test;
pub mod shadow_fit;
pub mod shared_constants;
pub mod stats;

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use ash::vk;

use crate::scene::{Effect, Effects, Scene, Sun};
use crate::settings::Settings;
use crate::vk::barrier::Access;
use crate::vk::descriptors::{write_set, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::frames::{Frames, FRAMES_IN_FLIGHT};
use crate::vk::pipeline::PipelineCache;
use crate::vk::resources::{Buffer, BufferDesc};
use crate::vk::swapchain::{Acquired, Swapchain};
use crate::vk::{Gpu, VkError, VkResult};
use frame_data::{Camera, FrameUniforms, View, FRAME_BINDINGS};
use graph::{FrameInputs, Graph, ResourceId};
pub use passes::OutputKind;
use scene_gpu::SceneGpu;
use stats::{median, PassStat, Stats, ValidationStats};

pub struct RendererOptions {
    pub width: u32,
    pub height: u32,
    pub output: OutputKind,
    pub view: View,
    pub settings: Settings,
}

/// What happened to a windowed frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameOutcome {
    Presented,
    /// The swapchain is out of date or suboptimal: recreate it, then render again.
    RecreateSwapchain,
}

pub struct Renderer {
    gpu: Arc<Gpu>,
    cache: PipelineCache,
    frames: Frames,
    graph: Graph,
    /// Set 0's layout; the passes' pipeline layouts were made with it.
    _frame_layout: DescriptorSetLayout,
    _frame_pool: DescriptorPool,
    frame_sets: Vec<vk::DescriptorSet>,
    uniforms: Vec<Buffer>,
    /// Joint palettes, one per frame in flight (a minimal one when nothing is skinned).
    palettes: Vec<Buffer>,
    animator: Option<animation::Animator>,
    /// Poses the game set for the rigs; without them each rig plays a clip (settings).
    poses: Option<Vec<crate::assets::animation::Pose>>,
    /// Scene draw -> GPU draw.
    gpu_draw_of: Vec<Option<usize>>,
    /// GPU draws the game hid (a potion picked up): drawn nowhere, shadows included.
    hidden: Vec<bool>,
    /// Morph target weights of every morphed draw (defaults, then animation), and their
    /// buffer per frame slot; the placeholder displacement buffer when there are none.
    morph_weights: Vec<f32>,
    morph_weight_buffers: Vec<Buffer>,
    /// The lights (per frame slot, so the game may change them without waiting), their count,
    /// and the statistics the lighting pass counts into, read when the slot comes round.
    _light_buffers: Vec<Buffer>,
    light_count: u32,
    /// World-space bounding spheres of the lights, and their view-space copies per frame slot
    /// (culling reads these: 16 bytes a light instead of 48, and no transform per tile).
    light_spheres: Vec<glam::Vec4>,
    sphere_buffers: Vec<Buffer>,
    light_stats_buffers: Vec<Buffer>,
    /// Whether a slot's statistics buffer holds a submitted frame's counts not yet read.
    light_stats_pending: Vec<bool>,
    light_stats: stats::LightStats,
    /// Each scene draw's rig and node, for animated morph weights.
    scene_draws_anim: Vec<Option<crate::scene::anim::DrawAnim>>,
    _morph_placeholder: Option<Buffer>,
    scene: SceneGpu,
    /// The sky cube and IBL maps (or their placeholders) the passes bind.
    environment: environment::Environment,
    /// The particle effects (particles effect only), their buffer per frame slot, and when the
    /// last windowed frame was simulated.
    particle_system: Option<particles::ParticleSystem>,
    /// The particle system as it started, and the frame the headless clock counts from
    /// (`restart_clock`).
    particle_start: Option<particles::ParticleSystem>,
    clock_base: u64,
    /// The overlay's atlas and this frame's quads, and their buffer per frame slot.
    overlay_atlas: Option<crate::ui::Atlas>,
    overlay_quads: Vec<crate::ui::Quad>,
    overlay_buffers: Vec<Buffer>,
    particle_buffers: Vec<Buffer>,
    last_particle_step: Option<Instant>,
    /// This frame's camera and sun projections, and which draws each holds (draw culling).
    view_proj: glam::Mat4,
    shadow_view_proj: glam::Mat4,
    draw_visible: Vec<bool>,
    shadow_visible: Vec<bool>,
    scene_name: String,
    sun: Sun,
    /// Bounds (min, max) of every draw, padded for animation: what the sun's map must hold.
    scene_bounds: (glam::Vec3, glam::Vec3),
    effects: Effects,
    pub view: View,
    pub settings: Settings,
    output: OutputKind,
    gpu_times: BTreeMap<&'static str, Vec<f64>>,
    cpu_times: Vec<f64>,
    started: Instant,
}

impl Renderer {
    pub fn new(gpu: &Arc<Gpu>, scene: &Scene, options: RendererOptions) -> VkResult<Renderer> {
        if options.width == 0 || options.height == 0 {
            return Err(VkError::Unsupported(format!("cannot render {}x{} pixels", options.width, options.height)));
        }
        let depth_ok =
            unsafe { gpu.instance.raw.get_physical_device_format_properties(gpu.physical, vk::Format::D32_SFLOAT) }
                .optimal_tiling_features
                .contains(vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT | vk::FormatFeatureFlags::SAMPLED_IMAGE);
        if !depth_ok {
            return Err(VkError::Unsupported(format!("{} cannot render and sample D32_SFLOAT depth", gpu.info.name)));
        }
        let cache = PipelineCache::load(gpu)?;
        let frames = Frames::new(gpu)?;
        let frame_layout = DescriptorSetLayout::new(gpu, FRAME_BINDINGS, "set 0 (per frame)")?;
        let (frame_pool, frame_sets) =
            DescriptorPool::for_sets(gpu, &frame_layout, FRAMES_IN_FLIGHT as u32, "set 0 (per frame)")?;
        let scene_gpu = SceneGpu::upload(gpu, scene)?;
        // Without morph targets, binding 2 gets a placeholder the shaders never read.
        let placeholder = match &scene_gpu.morph_deltas {
            Some(_) => None,
            None => Some(Buffer::new(
                gpu,
                BufferDesc::gpu_only(32, vk::BufferUsageFlags::STORAGE_BUFFER).category("geometry"),
                "no morph targets (placeholder)",
            )?),
        };
        let deltas = scene_gpu.morph_deltas.as_ref().or(placeholder.as_ref()).map(|b| (b.raw, b.desc.size.max(4)));
        let weights_size = (scene_gpu.morph_weight_count.max(1) * 4) as u64;
        let size = std::mem::size_of::<FrameUniforms>() as u64;
        let gpu_lights = lights::scene_lights(scene, options.settings.lights);
        let lights_size = (std::mem::size_of::<lights::GpuLight>() * gpu_lights.len().max(1)) as u64;
        let spheres_size = (16 * gpu_lights.len().max(1)) as u64;
        let stats_size = ((shared_constants::LIGHT_STAT_HISTOGRAM + shared_constants::LIGHT_STATS_BINS) * 4) as u64;
        let joints = animation::joint_count(scene);
        let palette_size = (joints.max(1) * std::mem::size_of::<glam::Mat4>()) as u64;
        let mut uniforms = Vec::new();
        let mut palettes = Vec::new();
        let mut morph_weight_buffers = Vec::new();
        let mut light_buffers = Vec::new();
        let mut sphere_buffers = Vec::new();
        let mut light_stats_buffers = Vec::new();
        let particle_system =
            scene.effects.contains(&Effect::Particles).then(|| particles::ParticleSystem::from_scene(scene));
        let particles_size = match particle_system {
            Some(_) => (particles::MAX_PARTICLES * std::mem::size_of::<particles::GpuParticle>()) as u64,
            None => 32,
        };
        let mut particle_buffers = Vec::new();
        let overlay_size = if options.settings.overlay {
            (crate::ui::canvas::MAX_QUADS * std::mem::size_of::<crate::ui::Quad>()) as u64
        } else {
            48
        };
        let mut overlay_buffers = Vec::new();
        for (i, set) in frame_sets.iter().enumerate() {
            let b = Buffer::new(
                gpu,
                BufferDesc::upload(size, vk::BufferUsageFlags::UNIFORM_BUFFER).category("uniforms"),
                &format!("frame {i} uniforms"),
            )?;
            let mut p = Buffer::new(
                gpu,
                BufferDesc::upload(palette_size, vk::BufferUsageFlags::STORAGE_BUFFER).category("joints"),
                &format!("frame {i} joint palette"),
            )?;
            p.write_bytes(mat4_bytes(&vec![glam::Mat4::IDENTITY; joints.max(1)]))?;
            let w = Buffer::new(
                gpu,
                BufferDesc::upload(weights_size, vk::BufferUsageFlags::STORAGE_BUFFER).category("morph_weights"),
                &format!("frame {i} morph weights"),
            )?;
            let (deltas_buffer, deltas_size) = deltas.unwrap_or_default();
            let mut l = Buffer::new(
                gpu,
                BufferDesc::upload(lights_size, vk::BufferUsageFlags::STORAGE_BUFFER).category("lights"),
                &format!("frame {i} lights"),
            )?;
            if !gpu_lights.is_empty() {
                l.write_bytes(lights::as_bytes(&gpu_lights))?;
            }
            let spheres = Buffer::new(
                gpu,
                BufferDesc::upload(spheres_size, vk::BufferUsageFlags::STORAGE_BUFFER).category("lights"),
                &format!("frame {i} light spheres (view space)"),
            )?;
            let mut st = Buffer::new(
                gpu,
                BufferDesc::upload(stats_size, vk::BufferUsageFlags::STORAGE_BUFFER).category("lights"),
                &format!("frame {i} light statistics"),
            )?;
            st.write_bytes(&vec![0u8; stats_size as usize])?;
            let (category, name) = match particle_system {
                Some(_) => ("particles", format!("frame {i} particles")),
                None => ("placeholders", format!("frame {i} particles (placeholder)")),
            };
            let pb = Buffer::new(
                gpu,
                BufferDesc::upload(particles_size, vk::BufferUsageFlags::STORAGE_BUFFER).category(category),
                &name,
            )?;
            let (category, name) = match options.settings.overlay {
                true => ("overlay", format!("frame {i} overlay quads")),
                false => ("placeholders", format!("frame {i} overlay quads (placeholder)")),
            };
            let ob = Buffer::new(
                gpu,
                BufferDesc::upload(overlay_size, vk::BufferUsageFlags::STORAGE_BUFFER).category(category),
                &name,
            )?;
            write_set(
                gpu,
                &frame_layout,
                *set,
                &[
                    (0, Descriptor::UniformBuffer(b.raw, size)),
                    (1, Descriptor::StorageBuffer(p.raw, palette_size)),
                    (2, Descriptor::StorageBuffer(deltas_buffer, deltas_size)),
                    (3, Descriptor::StorageBuffer(w.raw, weights_size)),
                    (4, Descriptor::StorageBuffer(l.raw, lights_size)),
                    (5, Descriptor::StorageBuffer(st.raw, stats_size)),
                    (6, Descriptor::StorageBuffer(spheres.raw, spheres_size)),
                    (7, Descriptor::StorageBuffer(pb.raw, particles_size)),
                    (8, Descriptor::StorageBuffer(ob.raw, overlay_size)),
                ],
            );
            overlay_buffers.push(ob);
            particle_buffers.push(pb);
            sphere_buffers.push(spheres);
            light_buffers.push(l);
            light_stats_buffers.push(st);
            uniforms.push(b);
            palettes.push(p);
            morph_weight_buffers.push(w);
        }
        let mut morph_weights = vec![0.0f32; scene_gpu.morph_weight_count];
        for (_, first, defaults) in &scene_gpu.morph_draws {
            morph_weights[*first..*first + defaults.len()].copy_from_slice(defaults);
        }
        let skinned = scene_gpu.skin_vertices.is_some();
        // The overlay's atlas (glyphs, sprites) only when the game asks for the overlay.
        let overlay_atlas = options.settings.overlay.then(crate::ui::Atlas::build);
        let environment = environment::Environment::new(
            gpu,
            &cache,
            scene.sun.direction,
            options.settings.sky_size,
            scene.effects.contains(&Effect::Sky),
            scene.effects.contains(&Effect::Ibl),
        )?;
        let passes = passes::create(
            gpu,
            &cache,
            &frame_layout,
            &scene.effects,
            options.output,
            skinned,
            &options.settings,
            &environment.views,
            overlay_atlas.as_ref(),
        )?;
        let mut gpu_draw_of = vec![None; scene.draws.len()];
        for (i, d) in scene_gpu.draws.iter().enumerate() {
            gpu_draw_of[d.scene_draw] = Some(i);
        }
        let extent = vk::Extent2D { width: options.width, height: options.height };
        let external = matches!(options.output, OutputKind::Swapchain(_));
        let config = graph::TargetConfig::from_settings(&options.settings);
        let graph = Graph::new(gpu, passes, extent, options.output.format(), external, config)?;
        let mut r = Renderer {
            gpu: gpu.clone(),
            cache,
            frames,
            graph,
            _frame_layout: frame_layout,
            _frame_pool: frame_pool,
            frame_sets,
            uniforms,
            palettes,
            animator: animation::Animator::new(scene),
            poses: None,
            gpu_draw_of,
            _light_buffers: light_buffers,
            light_count: gpu_lights.len() as u32,
            light_spheres: gpu_lights.iter().map(|l| glam::Vec4::from_array(l.position_radius)).collect(),
            sphere_buffers,
            light_stats_pending: vec![false; light_stats_buffers.len()],
            light_stats_buffers,
            light_stats: stats::LightStats::default(),
            scene_draws_anim: scene.draws.iter().map(|d| d.anim).collect(),
            morph_weights,
            morph_weight_buffers,
            _morph_placeholder: placeholder,
            scene: scene_gpu,
            environment,
            particle_start: particle_system.clone(),
            clock_base: 0,
            particle_system,
            particle_buffers,
            overlay_atlas,
            overlay_quads: Vec::new(),
            overlay_buffers,
            last_particle_step: None,
            view_proj: glam::Mat4::IDENTITY,
            shadow_view_proj: glam::Mat4::IDENTITY,
            draw_visible: Vec::new(),
            hidden: Vec::new(),
            shadow_visible: Vec::new(),
            scene_name: scene.name.clone(),
            sun: scene.sun,
            scene_bounds: scene_bounds(scene),
            effects: scene.effects.clone(),
            view: options.view,
            settings: options.settings,
            output: options.output,
            gpu_times: BTreeMap::new(),
            cpu_times: Vec::new(),
            started: Instant::now(),
        };
        if !external {
            let view = r.graph.output_view().into_iter().collect::<Vec<_>>();
            r.graph.bind(&view)?;
        }
        r.cache.save();
        Ok(r)
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.graph.targets.extent
    }

    pub fn output(&self) -> OutputKind {
        self.output
    }

    /// New target size; `outputs` are the new swapchain views (ignored offscreen).
    pub fn resize(&mut self, width: u32, height: u32, outputs: &[vk::ImageView]) -> VkResult<()> {
        let extent = vk::Extent2D { width, height };
        if matches!(self.output, OutputKind::Offscreen) {
            self.graph.resize(extent, &[])?;
            let view = self.graph.output_view().into_iter().collect::<Vec<_>>();
            self.graph.bind(&view)
        } else {
            self.graph.resize(extent, outputs)
        }
    }

    /// Binds swapchain views without resizing (after the first swapchain is made).
    pub fn bind_outputs(&mut self, outputs: &[vk::ImageView]) -> VkResult<()> {
        self.graph.bind(outputs)
    }

    fn write_uniforms(&mut self, slot: usize, camera: &Camera) -> VkResult<()> {
        let e = self.extent();
        let vp = camera.projection(e.width as f32 / e.height as f32) * camera.view();
        let sky = self.effects.contains(&Effect::Sky);
        let shadows = self.effects.contains(&Effect::Shadows);
        let shadow = &self.settings.shadow;
        let towards_sun = self.sun.direction.normalize_or(glam::Vec3::Y);
        let fit = shadow_fit::fit(
            camera,
            e.width as f32 / e.height as f32,
            towards_sun,
            shadow.distance,
            shadow.size,
            self.scene_bounds,
        );
        let mut flags = 0;
        if sky {
            flags |= shared_constants::FRAME_FLAG_SKY_PASS;
        }
        if shadows {
            flags |= shared_constants::FRAME_FLAG_SHADOWS;
        }
        if self.effects.contains(&Effect::Bloom) {
            flags |= shared_constants::FRAME_FLAG_BLOOM;
        }
        let bloom = &self.settings.bloom;
        self.view_proj = vp;
        self.shadow_view_proj = fit.view_proj;
        let u = FrameUniforms {
            view_proj: vp.to_cols_array(),
            inv_view_proj: vp.inverse().to_cols_array(),
            camera_pos: camera.position.extend(1.0).to_array(),
            sun_dir: self.sun.direction.normalize_or(glam::Vec3::Y).extend(self.settings.sun_intensity).to_array(),
            sun_color: self.sun.color.extend(self.sun.ambient).to_array(),
            viewport: [e.width, e.height, self.view.shader_value(), flags],
            params: [
                self.settings.exposure,
                self.started.elapsed().as_secs_f32(),
                camera.near,
                match self.settings.tonemap {
                    crate::settings::Tonemap::Aces => shared_constants::TONEMAP_ACES,
                    crate::settings::Tonemap::Neutral => shared_constants::TONEMAP_NEUTRAL,
                } as f32,
            ],
            view: camera.view().to_cols_array(),
            lights: [
                self.light_count,
                match self.settings.culling {
                    crate::settings::Culling::Tiled => shared_constants::CULLING_TILED,
                    crate::settings::Culling::Planes => shared_constants::CULLING_PLANES,
                    crate::settings::Culling::None => shared_constants::CULLING_NONE,
                },
                (self.settings.position == crate::settings::PositionMode::Stored) as u32,
                (!self.settings.shading) as u32,
            ],
            shadow_view_proj: fit.view_proj.to_cols_array(),
            shadow_params: [
                shadow.min_variance,
                shadow.bleed_reduction,
                // About one and a half texels along the normal, and a texel's depth: the unit
                // of the depth tests' slope-scaled bias (lighting.comp).
                1.5 * fit.texel_m,
                fit.texel_m / fit.depth_range_m.max(1e-6),
            ],
            // z: the moments' precision, which the VSM bound allows for (shadow.glsl).
            shadow_mode: [shadow.filter.shader_value(), shadow.size, shadow.moment_bits, 0],
            post: [bloom.intensity, bloom.threshold, bloom.knee, bloom.levels as f32],
            env: [
                match (self.environment.has_ibl, self.settings.ibl) {
                    (false, _) => shared_constants::IBL_NONE,
                    (true, crate::settings::IblMode::Prefiltered) => shared_constants::IBL_PREFILTERED,
                    (true, crate::settings::IblMode::Mip) => shared_constants::IBL_MIP,
                },
                self.environment.views.sky_levels,
                environment::PREFILTERED_LEVELS,
                (self.settings.diffuse == crate::settings::Diffuse::Lambert) as u32,
            ],
        };
        self.uniforms[slot].write_bytes(u.as_bytes())?;
        if !self.light_spheres.is_empty() {
            let view = camera.view();
            let spheres: Vec<[f32; 4]> =
                self.light_spheres.iter().map(|s| view.transform_point3(s.truncate()).extend(s.w).to_array()).collect();
            // SAFETY: [f32; 4] has no padding.
            let bytes = unsafe {
                std::slice::from_raw_parts(spheres.as_ptr().cast::<u8>(), std::mem::size_of_val(&spheres[..]))
            };
            self.sphere_buffers[slot].write_bytes(bytes)?;
        }
        Ok(())
    }

    /// Which draws the camera and the sun's map hold this frame (after animation moved them).
    fn cull(&mut self) {
        let n = self.scene.draws.len();
        if !self.settings.draw_culling {
            self.draw_visible = vec![true; n];
            self.shadow_visible = vec![true; n];
        } else {
            self.draw_visible = culling::visible_draws(&self.scene.draws, &culling::clip_planes(self.view_proj, false));
            self.shadow_visible = if self.effects.contains(&Effect::Shadows) {
                culling::visible_draws(&self.scene.draws, &culling::clip_planes(self.shadow_view_proj, true))
            } else {
                Vec::new()
            };
        }
        for (i, h) in self.hidden.iter().enumerate() {
            if *h {
                for list in [&mut self.draw_visible, &mut self.shadow_visible] {
                    if let Some(v) = list.get_mut(i) {
                        *v = false;
                    }
                }
            }
        }
    }

    /// Steps the particles (1/60 s per frame headless, so renders repeat; wall-clock time in a
    /// window), writes this slot's sorted particles and returns how many there are.
    fn simulate_particles(&mut self, slot: usize, camera: &Camera) -> VkResult<u32> {
        let Some(ps) = &mut self.particle_system else { return Ok(0) };
        let dt = match self.output {
            OutputKind::Offscreen => 1.0 / 60.0,
            OutputKind::Swapchain(_) => {
                let now = Instant::now();
                let dt = self.last_particle_step.map_or(1.0 / 60.0, |t| (now - t).as_secs_f32());
                self.last_particle_step = Some(now);
                dt
            }
        };
        let e = self.graph.targets.extent;
        let view_proj = camera.projection(e.width as f32 / e.height as f32) * camera.view();
        ps.step(dt, camera.position, view_proj);
        let list = ps.gpu_particles(camera.view());
        if !list.is_empty() {
            self.particle_buffers[slot].write_bytes(particles::as_bytes(&list))?;
        }
        Ok(list.len() as u32)
    }

    /// The quads the overlay pass draws from the next frame on (the game's HUD and menus;
    /// ignored without `settings.overlay`). At most `ui::canvas::MAX_QUADS` are kept.
    pub fn set_overlay(&mut self, mut quads: Vec<crate::ui::Quad>) {
        quads.truncate(crate::ui::canvas::MAX_QUADS);
        self.overlay_quads = quads;
    }

    /// The overlay's atlas, for laying text out against its glyphs (None without overlay).
    pub fn overlay_atlas(&self) -> Option<&crate::ui::Atlas> {
        self.overlay_atlas.as_ref()
    }

    /// Writes this slot's overlay quads; returns how many there are.
    fn write_overlay(&mut self, slot: usize) -> VkResult<u32> {
        if self.overlay_atlas.is_none() || self.overlay_quads.is_empty() {
            return Ok(0);
        }
        let q = &self.overlay_quads;
        // SAFETY: Quad is repr(C) plain f32s without padding.
        let bytes = unsafe { std::slice::from_raw_parts(q.as_ptr().cast::<u8>(), std::mem::size_of_val(&q[..])) };
        self.overlay_buffers[slot].write_bytes(bytes)?;
        Ok(q.len() as u32)
    }

    /// Starts the headless clock again: animation time from zero and the particles as they
    /// were created, so that what the next frames show does not depend on how many frames were
    /// drawn before (the bench warms the GPU up for a varying number of frames).
    pub fn restart_clock(&mut self) {
        self.clock_base = self.frames.frame_number;
        if let Some(p) = &self.particle_start {
            self.particle_system = Some(p.clone());
        }
    }

    /// A burst of sparks at a world position (scenes with the particles effect; the game calls
    /// this when a blade meets a shield).
    pub fn spawn_sparks(&mut self, position: glam::Vec3, count: u32) {
        if let Some(ps) = &mut self.particle_system {
            ps.spawn_sparks(position, count);
        }
    }

    /// Moves rig `rig` (a figure) to `placement` (its model's space into the scene's) for the
    /// frames that follow; the game places its hero and enemies through this.
    pub fn set_rig_placement(&mut self, rig: usize, placement: glam::Mat4) {
        if let Some(a) = &mut self.animator {
            a.set_placement(rig, placement);
        }
    }

    /// Sets the model matrix of a scene draw that no rig moves (a gate rising), or hides it
    /// (`None`: a potion picked up). Culling follows the new transform.
    pub fn set_draw_transform(&mut self, scene_draw: usize, transform: Option<glam::Mat4>) {
        let Some(g) = self.gpu_draw_of.get(scene_draw).copied().flatten() else { return };
        if self.hidden.len() < self.scene.draws.len() {
            self.hidden.resize(self.scene.draws.len(), false);
        }
        match transform {
            Some(m) if m.is_finite() => {
                self.scene.draws[g].push.model = m.to_cols_array();
                self.hidden[g] = false;
            }
            Some(_) => {}
            None => self.hidden[g] = true,
        }
    }

    /// Sets the rigs' poses (one per rig, in scene order) for the frames that follow, in
    /// place of clip playback; the game drives its figures through this.
    pub fn set_poses(&mut self, poses: Vec<crate::assets::animation::Pose>) {
        self.poses = Some(poses);
    }

    /// Poses the rigs for this frame: the game's poses, or each rig's clip (`--set anim`)
    /// at `--set anim_time`, or at the frame's time (1/60 s per frame offscreen, so headless
    /// renders repeat exactly; wall-clock time in a window).
    fn animate(&mut self, slot: usize) -> VkResult<()> {
        let Some(animator) = &self.animator else {
            if !self.morph_weights.is_empty() {
                let bytes = f32_bytes(&self.morph_weights);
                self.morph_weight_buffers[slot].write_bytes(bytes)?;
            }
            return Ok(());
        };
        let t = self.settings.anim_time.unwrap_or(match self.output {
            OutputKind::Offscreen => (self.frames.frame_number - self.clock_base) as f32 / 60.0,
            OutputKind::Swapchain(_) => self.started.elapsed().as_secs_f32(),
        });
        let poses = match &self.poses {
            Some(p) => p.clone(),
            None => animator.clip_poses(self.settings.anim.as_deref(), t),
        };
        let posed = animator.evaluate(&poses);
        for (d, m) in posed.models {
            if let Some(g) = self.gpu_draw_of.get(d).copied().flatten() {
                self.scene.draws[g].push.model = m.to_cols_array();
            }
        }
        if !posed.palette.is_empty() {
            self.palettes[slot].write_bytes(mat4_bytes(&posed.palette))?;
        }
        // Animated morph weights (a `weights` channel on the draw's node); others keep theirs.
        for (g, first, defaults) in &self.scene.morph_draws {
            let Some(a) = self.scene_draws_anim.get(self.scene.draws[*g].scene_draw).copied().flatten() else {
                continue;
            };
            let animated = poses.get(a.rig).and_then(|p| p.get(&a.node)).and_then(|p| p.weights.as_ref());
            let w = animated.map(Vec::as_slice).unwrap_or(defaults);
            for (k, slot_w) in self.morph_weights[*first..*first + defaults.len()].iter_mut().enumerate() {
                *slot_w = w.get(k).copied().filter(|x| x.is_finite()).unwrap_or(0.0);
            }
        }
        if !self.morph_weights.is_empty() {
            self.morph_weight_buffers[slot].write_bytes(f32_bytes(&self.morph_weights))?;
        }
        Ok(())
    }

    /// Reads (and zeroes) a slot's light statistics once its frame is done.
    fn collect_light_stats(&mut self, slot: usize) -> VkResult<()> {
        if !self.light_stats_pending[slot] {
            return Ok(());
        }
        let words: Vec<u32> = match self.light_stats_buffers[slot].mapped() {
            Some(bytes) => bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect(),
            None => return Ok(()),
        };
        self.light_stats = stats::LightStats::from_words(&words, self.light_count, self.settings.culling);
        let len = words.len() * 4;
        self.light_stats_buffers[slot].write_bytes(&vec![0u8; len])?;
        self.light_stats_pending[slot] = false;
        Ok(())
    }

    fn record_times(&mut self, times: Vec<(&'static str, f64)>) {
        for (name, ms) in times {
            keep_recent(self.gpu_times.entry(name).or_default(), ms);
        }
    }

    /// Renders one frame into the offscreen target and copies it to the read-back buffer.
    pub fn render_offscreen(&mut self, camera: &Camera) -> VkResult<()> {
        let t0 = Instant::now();
        let (slot, times) = self.frames.begin()?;
        let (slot_index, cmd) = (slot.index, slot.cmd);
        self.record_times(times);
        self.collect_light_stats(slot_index)?;
        self.write_uniforms(slot_index, camera)?;
        self.animate(slot_index)?;
        self.light_stats_pending[slot_index] = true;
        let particles = self.simulate_particles(slot_index, camera)?;
        self.cull();
        let overlay_quads = self.write_overlay(slot_index)?;
        let inputs = FrameInputs {
            cmd,
            frame_set: self.frame_sets[slot_index],
            output_index: 0,
            scene: &self.scene,
            particles,
            overlay_quads,
            visible: &self.draw_visible,
            shadow_visible: &self.shadow_visible,
        };
        self.graph.record(&inputs, &mut self.frames.current().timer);
        self.graph.finish(cmd, ResourceId::Readback, Access::HostRead);
        self.frames.submit(&[], &[])?;
        keep_recent(&mut self.cpu_times, t0.elapsed().as_secs_f64() * 1e3);
        Ok(())
    }

    /// Renders one frame into the next swapchain image and presents it.
    pub fn render_to_swapchain(&mut self, swapchain: &Swapchain, camera: &Camera) -> VkResult<FrameOutcome> {
        let t0 = Instant::now();
        let (slot, times) = self.frames.begin()?;
        let (slot_index, cmd, acquire_sem) = (slot.index, slot.cmd, slot.image_available);
        self.record_times(times);
        let (image_index, suboptimal) = match swapchain.acquire(acquire_sem)? {
            Acquired::Image(i, suboptimal) => (i, suboptimal),
            // Nothing was submitted; the slot's recording is discarded by the next begin.
            Acquired::OutOfDate => return Ok(FrameOutcome::RecreateSwapchain),
        };
        self.collect_light_stats(slot_index)?;
        self.write_uniforms(slot_index, camera)?;
        self.animate(slot_index)?;
        self.light_stats_pending[slot_index] = true;
        let i = image_index as usize;
        self.graph.set_external_output(swapchain.images[i], swapchain.views[i]);
        let particles = self.simulate_particles(slot_index, camera)?;
        self.cull();
        let overlay_quads = self.write_overlay(slot_index)?;
        let inputs = FrameInputs {
            cmd,
            frame_set: self.frame_sets[slot_index],
            output_index: i,
            scene: &self.scene,
            particles,
            overlay_quads,
            visible: &self.draw_visible,
            shadow_visible: &self.shadow_visible,
        };
        self.graph.record(&inputs, &mut self.frames.current().timer);
        self.graph.finish(cmd, ResourceId::Output, Access::Present);
        self.frames.submit(
            &[(acquire_sem, vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)],
            &[swapchain.render_finished[i]],
        )?;
        let recreate = swapchain.present(image_index)? || suboptimal;
        keep_recent(&mut self.cpu_times, t0.elapsed().as_secs_f64() * 1e3);
        Ok(if recreate { FrameOutcome::RecreateSwapchain } else { FrameOutcome::Presented })
    }

    /// Waits for the GPU and returns the last offscreen frame as RGBA8 (sRGB-encoded) pixels.
    pub fn read_output(&mut self) -> VkResult<image::RgbaImage> {
        self.finish_frames()?;
        let e = self.extent();
        let buffer = self
            .graph
            .targets
            .readback
            .as_ref()
            .ok_or_else(|| VkError::Unsupported("this renderer draws to a window; it has no read-back".into()))?;
        let bytes =
            buffer.mapped().ok_or_else(|| VkError::Unsupported("read-back buffer is not host-visible".into()))?;
        let n = (e.width * e.height * 4) as usize;
        image::RgbaImage::from_raw(e.width, e.height, bytes[..n].to_vec())
            .ok_or_else(|| VkError::Unsupported("read-back buffer too small".into()))
    }

    /// Waits for every frame in flight and collects their timings.
    pub fn finish_frames(&mut self) -> VkResult<()> {
        for t in self.frames.finish()? {
            self.record_times(t);
        }
        // The latest frame's statistics: its slot is the one used last.
        let last = (self.frames.frame_number as usize + FRAMES_IN_FLIGHT - 1) % FRAMES_IN_FLIGHT;
        self.collect_light_stats(last)?;
        Ok(())
    }

    /// Copies a target's current contents to the CPU (depth as f32, colour as bytes), for
    /// tests and debugging. Waits for the GPU.
    pub fn read_target(&mut self, id: ResourceId) -> VkResult<Vec<u8>> {
        self.finish_frames()?;
        self.graph.copy_to_host(id)
    }

    /// Forgets the timings so far (the bench drops its warm-up frames' timings this way).
    pub fn reset_timings(&mut self) {
        self.gpu_times.clear();
        self.cpu_times.clear();
    }

    /// Every GPU time recorded per pass since the last reset, in ms, one sample per frame.
    pub fn timing_samples(&self) -> BTreeMap<&'static str, Vec<f64>> {
        self.gpu_times.clone()
    }

    /// CPU time of each frame since the last reset, in ms.
    pub fn cpu_samples(&self) -> Vec<f64> {
        self.cpu_times.clone()
    }

    pub fn stats(&self) -> Stats {
        let passes: Vec<PassStat> = self
            .graph
            .pass_names()
            .into_iter()
            .map(|name| {
                let samples = self.gpu_times.get(name).map(Vec::as_slice).unwrap_or(&[]);
                PassStat { name: name.to_string(), gpu_ms: median(samples), samples: samples.len() }
            })
            .collect();
        let gpu_frame_ms = passes.iter().map(|p| p.gpu_ms).sum::<Option<f64>>();
        let e = self.extent();
        Stats {
            schema_version: stats::SCHEMA_VERSION,
            device: self.gpu.info.clone(),
            scene: self.scene_name.clone(),
            size: [e.width, e.height],
            frames: self.frames.frame_number,
            view: self.view,
            effects: self.effects.iter().map(|e| e.name().to_string()).collect(),
            passes,
            gpu_frame_ms,
            cpu_frame_ms: median(&self.cpu_times),
            validation: ValidationStats { enabled: self.gpu.instance.validation_enabled, errors: 0, warnings: 0 },
            gpu_memory_bytes: self.gpu.memory_by_category(),
            gpu_memory_reserved_bytes: self.gpu.memory_reserved(),
            targets: self.graph.targets.allocated().map(|t| t.name().to_string()).collect(),
            draws: self.scene.draws.len() as u64,
            triangles: self.scene.triangle_count,
            skinned_draws: self.scene.draws.iter().filter(|d| d.skinned.is_some()).count() as u64,
            morph_draws: self.scene.morph_draws.len() as u64,
            lights: self.light_stats.clone(),
            particles: self.particle_system.as_ref().map(|p| p.stats.clone()).unwrap_or_default(),
            draws_drawn: self.draw_visible.iter().filter(|v| **v).count() as u64,
            shadow_casters_drawn: self.shadow_visible.iter().filter(|v| **v).count() as u64,
            joints: self.animator.as_ref().map_or(0, |a| a.joint_count() as u64),
            scene_load_ms: None,
            renderer_setup_ms: None,
        }
    }
}

/// World-space bounds of every draw (mesh vertices through the draw's transform), with 2 m
/// of room for animated figures, which move away from their rest pose.
fn scene_bounds(scene: &Scene) -> (glam::Vec3, glam::Vec3) {
    let mut lo = glam::Vec3::splat(f32::INFINITY);
    let mut hi = glam::Vec3::splat(f32::NEG_INFINITY);
    for d in &scene.draws {
        let Some(bounds) = scene.meshes.get(d.mesh).and_then(|m| m.bounds()) else { continue };
        let (wlo, whi) = culling::world_bounds(d.transform, bounds);
        if wlo.is_finite() && whi.is_finite() {
            let pad = if d.anim.is_some() { 2.0 } else { 0.0 };
            lo = lo.min(wlo - pad);
            hi = hi.max(whi + pad);
        }
    }
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (glam::Vec3::ZERO, glam::Vec3::ZERO)
    }
}

fn f32_bytes(v: &[f32]) -> &[u8] {
    // SAFETY: plain f32s.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), std::mem::size_of_val(v)) }
}

fn mat4_bytes(m: &[glam::Mat4]) -> &[u8] {
    // SAFETY: Mat4 is 16 f32s (repr(C) in glam), no padding.
    unsafe { std::slice::from_raw_parts(m.as_ptr().cast::<u8>(), std::mem::size_of_val(m)) }
}

/// Timing samples kept per pass: medians are over the most recent frames, and a window left
/// open for hours does not grow without bound.
const MAX_TIMING_SAMPLES: usize = 4096;

fn keep_recent(samples: &mut Vec<f64>, value: f64) {
    if samples.len() >= MAX_TIMING_SAMPLES {
        samples.drain(..MAX_TIMING_SAMPLES / 2);
    }
    samples.push(value);
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let _ = self.gpu.wait_idle();
        self.cache.save();
    }
}
