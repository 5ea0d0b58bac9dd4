//! The renderer: ties the frame's data (uniforms, lights, poses, particles, the overlay's
//! quads, written into the frame slot's buffers) to the frame graph that `frame::plan` lays
//! out for the scene's features, and records, submits and times each frame.

pub mod culling;
pub mod environment;
pub mod features;
pub mod frame;
pub mod frame_data;
pub mod frame_slots;
pub mod graph;
pub mod lights;
pub mod particles;
pub mod passes;
pub mod posing;
pub mod profile;
mod reload;
pub mod render_scale;
pub mod scene_gpu;
pub mod shader_test;
pub mod shadow_cache;
pub mod shadow_fit;
pub mod shared_constants;
pub mod static_batches;
pub mod stats;
pub mod uniforms;

use std::sync::Arc;
use std::time::Instant;

use ash::vk;

use crate::frame_input::{FrameInput, OverlayImage};
use crate::scene::{Scene, Sun};
use crate::settings::Settings;
use crate::vk::barrier::Access;
use crate::vk::frames::{Frames, FRAMES_IN_FLIGHT};
use crate::vk::pipeline::PipelineCache;
use crate::vk::resources::{Buffer, BufferDesc, Image, Sampler};
use crate::vk::swapchain::{Acquired, Swapchain};
use crate::vk::{Gpu, VkError, VkResult};
use features::Features;
use frame::FrameTargets;
use frame_data::{Camera, FrameData, MainFrame, View};
use frame_slots::{FrameSlots, SlotSizes};
use graph::{ExternalImage, Graph};
pub use passes::OutputKind;
use posing::Posing;
use scene_gpu::SceneGpu;
use stats::{median, Stats, Timings, ValidationStats};

pub struct RendererOptions {
    pub width: u32,
    pub height: u32,
    pub output: OutputKind,
    pub view: View,
    pub settings: Settings,
    /// The overlay's texture: the game's HUD and menus are drawn (the overlay pass, its quad
    /// buffers) only when it is given.
    pub overlay: Option<OverlayImage>,
}

/// What happened to a windowed frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameOutcome {
    Presented,
    /// The swapchain is out of date or suboptimal: recreate it, then render again.
    RecreateSwapchain,
}

/// The particle effects (particles effect only): the system, as it started (the headless
/// clock restarts it), and when the last windowed frame was simulated.
struct Particles {
    system: particles::ParticleSystem,
    start: particles::ParticleSystem,
    last_step: Option<Instant>,
}

/// The overlay's texture, and the quads the next frames draw.
struct Overlay {
    _texture: Image,
    _sampler: Sampler,
    quads: Vec<crate::ui::Quad>,
}

impl Overlay {
    /// The atlas as the overlay pass binds it.
    fn image(&self) -> ExternalImage {
        ExternalImage { view: self._texture.view, sampler: self._sampler.raw }
    }
}

/// The lights the scene has (or `--set lights` made), in world space.
struct Lights {
    count: u32,
    /// Bounding spheres, written to the slot in view space each frame.
    spheres: Vec<glam::Vec4>,
    stats: stats::LightStats,
}

pub struct Renderer {
    gpu: Arc<Gpu>,
    cache: PipelineCache,
    frames: Frames,
    slots: FrameSlots,
    graph: Graph<MainFrame>,
    targets: FrameTargets,
    features: Features,
    scene: SceneGpu,
    _morph_placeholder: Option<Buffer>,
    /// The sky cube and IBL maps (or their placeholders) the passes bind.
    environment: environment::Environment,
    posing: Posing,
    lights: Lights,
    particles: Option<Particles>,
    overlay: Option<Overlay>,
    /// Which draws the camera's frustum and the sun's map hold this frame (culling).
    draw_visible: Vec<bool>,
    shadow_visible: Vec<bool>,
    /// Which static batches the passes draw this frame (static_batches.rs).
    batch_use: static_batches::BatchUse,
    /// The G-buffer's draw calls in the last frame (after culling and batching), and the
    /// batches intact.
    draw_calls: u64,
    batch_intact: u64,
    /// The static casters' cache (`shadow_cache=on`): what the shadow passes redraw.
    shadow_cache: Option<shadow_cache::ShadowCache>,
    scene_name: String,
    sun: Sun,
    /// Bounds (min, max) of every draw, padded for animation: what the sun's map must hold.
    scene_bounds: (glam::Vec3, glam::Vec3),
    effects: Vec<String>,
    /// The swapchain views the graph is bound to (empty offscreen), for rebuilding it.
    outputs: Vec<vk::ImageView>,
    pub view: View,
    pub settings: Settings,
    timings: Timings,
    /// `render_scale=auto`'s controller (compute post only).
    scale_control: Option<render_scale::Controller>,
    /// The frame the headless clock counts from (`restart_clock`).
    clock_base: u64,
    started: Instant,
    /// When the last windowed frame began: `render_scale=auto` on a CPU driver holds the time
    /// between frames (the game's work shares the cores with the driver's).
    last_window_frame: Option<Instant>,
    /// How long the last windowed frame waited to acquire its image (not counted as work).
    last_acquire_wait: std::time::Duration,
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
        let settings = options.settings;
        let cache = PipelineCache::load(gpu)?;
        let frames = Frames::new(gpu)?;
        let scene_gpu = SceneGpu::upload(gpu, scene, settings.static_batching)?;
        let skinned = scene_gpu.skin_vertices.is_some();
        let gpu_lights = lights::scene_lights(scene, settings.lights);
        let features = Features::resolve(&scene.effects, &settings, options.output, skinned, options.overlay.is_some())
            .with_light_pass(&settings, &gpu.info.device_type, gpu.limits.max_image_dimension2_d, gpu_lights.len());
        let shadow_cache = features.shadows.filter(|s| s.cache).map(|s| {
            shadow_cache::ShadowCache::new(scene, &scene_gpu.draws, s.size, s.blurred().then_some(s.blur_radius))
        });
        // Without morph targets, set 0's `morph` gets a placeholder the shaders never read.
        let placeholder = match &scene_gpu.morph_deltas {
            Some(_) => None,
            None => Some(Buffer::new(
                gpu,
                BufferDesc::gpu_only(32, vk::BufferUsageFlags::STORAGE_BUFFER).category("geometry"),
                "no morph targets (placeholder)",
            )?),
        };
        let deltas = scene_gpu.morph_deltas.as_ref().or(placeholder.as_ref()).map(|b| (b.raw, b.desc.size.max(4)));
        let sizes = SlotSizes {
            joints: crate::anim::joint_count(scene),
            morph_weights: scene_gpu.morph_weight_count,
            lights: gpu_lights.len(),
            particles: features.particles.then_some(particles::MAX_PARTICLES),
            overlay_quads: features.overlay.then_some(crate::ui::canvas::MAX_QUADS),
        };
        let element_sizes = (
            std::mem::size_of::<lights::GpuLight>(),
            std::mem::size_of::<particles::GpuParticle>(),
            std::mem::size_of::<crate::ui::Quad>(),
        );
        let mut slots = FrameSlots::new(gpu, sizes, deltas.unwrap_or_default(), element_sizes)?;
        if !gpu_lights.is_empty() {
            for s in &mut slots.slots {
                s.lights.write_bytes(lights::as_bytes(&gpu_lights))?;
            }
        }
        let environment = environment::Environment::new(
            gpu,
            &cache,
            scene.sun.direction,
            settings.sky_size,
            features.sky,
            features.ibl,
        )?;
        // The overlay's texture only when the game asks for the overlay.
        let overlay = match &options.overlay {
            Some(image) => {
                let (w, h) = (image.width, image.height);
                if image.rgba8.len() as u64 != w as u64 * h as u64 * 4 {
                    return Err(VkError::Unsupported(format!("an overlay image of {w}x{h} needs {} bytes", w * h * 4)));
                }
                let texture = Image::texture(gpu, vk::Format::R8G8B8A8_UNORM, w, h, &image.rgba8, "overlay atlas")?;
                let sampler = Sampler::linear_clamp(gpu, "overlay atlas sampler")?;
                Some(Overlay { _texture: texture, _sampler: sampler, quads: Vec::new() })
            }
            None => None,
        };
        let atlas = overlay.as_ref().map(Overlay::image);
        let (plan, targets) = frame::plan(&features, &environment.views, atlas);
        let extent = vk::Extent2D { width: options.width, height: options.height };
        let external = !features.offscreen();
        let mut graph = Graph::build(gpu, &cache, Some(&slots.layout), plan, extent, external)?;
        if !external {
            graph.bind(&[])?;
        }
        let particles = features.particles.then(|| {
            let system = particles::ParticleSystem::from_scene(scene);
            Particles { start: system.clone(), system, last_step: None }
        });
        let r = Renderer {
            gpu: gpu.clone(),
            cache,
            frames,
            slots,
            graph,
            targets,
            features,
            posing: Posing::new(scene, &scene_gpu),
            scene: scene_gpu,
            _morph_placeholder: placeholder,
            environment,
            lights: Lights {
                count: gpu_lights.len() as u32,
                spheres: gpu_lights.iter().map(|l| glam::Vec4::from_array(l.position_radius)).collect(),
                stats: stats::LightStats::default(),
            },
            particles,
            overlay,
            draw_visible: Vec::new(),
            shadow_visible: Vec::new(),
            batch_use: Default::default(),
            draw_calls: 0,
            batch_intact: 0,
            shadow_cache,
            scene_name: scene.name.clone(),
            sun: scene.sun,
            scene_bounds: culling::scene_bounds(scene),
            effects: scene.effects.iter().map(|e| e.name().to_string()).collect(),
            outputs: Vec::new(),
            view: options.view,
            settings,
            timings: Timings::default(),
            scale_control: None,
            clock_base: 0,
            started: Instant::now(),
            last_window_frame: None,
            last_acquire_wait: std::time::Duration::ZERO,
        };
        r.save_pipeline_cache();
        let mut r = r;
        r.scale_control = r.new_scale_control();
        Ok(r)
    }

    /// The controller for `render_scale=auto`, or a note on a scale raster post cannot do.
    fn new_scale_control(&self) -> Option<render_scale::Controller> {
        use crate::settings::RenderScaleSetting;
        match (self.settings.render_scale.for_output(self.features.offscreen()), self.features.post_compute) {
            (RenderScaleSetting::Fixed(s), false) if s < 1.0 => {
                log::warn!("render_scale={s} needs post=compute (its upscale); rendering at the output's size");
                None
            }
            // Asked for (not the window's default, which raster post quietly keeps at 1).
            (RenderScaleSetting::Auto, false) if self.settings.render_scale == RenderScaleSetting::Auto => {
                log::warn!("render_scale=auto needs post=compute (its upscale); rendering at the output's size");
                None
            }
            (RenderScaleSetting::Auto | RenderScaleSetting::ByOutput, true) => Some(render_scale::Controller::new(
                f64::from(self.settings.frame_target_ms),
                self.features.render_scale.0,
            )),
            _ => None,
        }
    }

    /// The size the scene passes render at (the output's times the render scale).
    pub fn render_size(&self) -> vk::Extent2D {
        self.graph.targets.render
    }

    /// `render_scale=auto`: gives the controller the frame just finished (its passes' GPU
    /// times, or on a CPU driver the time between windowed frames, `interval`, when longer)
    /// and, when it picks a new scale, makes the scaled targets again (as a resize does; the
    /// old ones go once the frames in flight finish).
    fn adjust_render_scale(&mut self, finished: &[(&'static str, f64)], interval: Option<f64>) -> VkResult<()> {
        let Some(control) = &mut self.scale_control else { return Ok(()) };
        if finished.is_empty() {
            return Ok(());
        }
        let gpu_ms: f64 = finished.iter().map(|(_, ms)| ms).sum();
        let frame_ms = render_scale::held_frame_ms(gpu_ms, interval, self.gpu.info.device_type == "cpu");
        if let Some(scale) = control.observe(self.started.elapsed().as_secs_f64(), frame_ms) {
            log::info!("render_scale=auto: {scale} (frame {frame_ms:.1} ms, GPU {gpu_ms:.1})");
            self.features.render_scale = render_scale::RenderScale(scale);
            self.graph.set_render_scale(scale, &self.outputs)?;
        }
        Ok(())
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.graph.targets.extent
    }

    pub fn output(&self) -> OutputKind {
        self.features.output
    }

    /// New target size; `outputs` are the new swapchain views (ignored offscreen).
    pub fn resize(&mut self, width: u32, height: u32, outputs: &[vk::ImageView]) -> VkResult<()> {
        let outputs = if self.features.offscreen() { &[] } else { outputs };
        self.outputs = outputs.to_vec();
        // The shadow cache needs no word: its images keep their size and contents through a
        // resize, a new aspect changes the map's fit (which redraws it), and images made again
        // show in their identity (`prepare`).
        self.graph.resize(vk::Extent2D { width, height }, outputs)
    }

    /// Binds swapchain views without resizing (after the first swapchain is made).
    pub fn bind_outputs(&mut self, outputs: &[vk::ImageView]) -> VkResult<()> {
        self.outputs = outputs.to_vec();
        self.graph.bind(outputs)
    }

    /// Takes what the game says the next frames show: figures placed and posed, draws moved
    /// or hidden, sparks, the overlay's quads (at most `ui::canvas::MAX_QUADS`; ignored
    /// without the overlay).
    pub fn apply(&mut self, input: FrameInput) {
        for (rig, placement) in input.rig_placements {
            self.posing.set_rig_placement(rig, placement);
        }
        if let Some(poses) = input.poses {
            self.posing.set_poses(poses);
        }
        for (draw, transform) in input.draw_transforms {
            self.posing.set_draw_transform(&mut self.scene, draw, transform);
        }
        if let Some(p) = &mut self.particles {
            for (at, count) in input.sparks {
                p.system.spawn_sparks(at, count);
            }
        }
        if let (Some(o), Some(mut quads)) = (&mut self.overlay, input.overlay) {
            quads.truncate(crate::ui::canvas::MAX_QUADS);
            o.quads = quads;
        }
    }

    /// Whether the overlay is drawn (the renderer was given its texture).
    pub fn has_overlay(&self) -> bool {
        self.overlay.is_some()
    }

    /// Starts the headless clock again: animation time from zero and the particles as they
    /// were created, so that what the next frames show does not depend on how many frames were
    /// drawn before (the bench warms the GPU up for a varying number of frames).
    pub fn restart_clock(&mut self) {
        self.clock_base = self.frames.frame_number;
        if let Some(p) = &mut self.particles {
            p.system = p.start.clone();
        }
    }

    /// Writes slot `slot`'s uniforms, poses, particles and overlay quads for a frame seen by
    /// `camera`, culls the draws, and returns what the passes record with.
    fn prepare(&mut self, slot: usize, camera: &Camera) -> VkResult<(u32, u32)> {
        let _span = crate::profiling::span!("render.prepare");
        self.collect_light_stats(slot)?;
        let e = self.extent();
        let render = self.render_size();
        let inputs = uniforms::UniformInputs {
            settings: &self.settings,
            features: &self.features,
            view: self.view,
            sun: self.sun,
            scene_bounds: self.scene_bounds,
            size: [e.width, e.height],
            render_size: [render.width, render.height],
            light_count: self.lights.count,
            sky_levels: self.environment.views.sky_levels,
            time: self.started.elapsed().as_secs_f32(),
        };
        let (u, view_proj, shadow_view_proj) = uniforms::frame_uniforms(camera, &inputs);
        let offscreen = self.features.offscreen();
        let s = &mut self.slots.slots[slot];
        s.uniforms.write_bytes(u.as_bytes())?;
        if !self.lights.spheres.is_empty() {
            let view = camera.view();
            let spheres: Vec<glam::Vec4> =
                self.lights.spheres.iter().map(|l| view.transform_point3(l.truncate()).extend(l.w)).collect();
            s.light_spheres.write_bytes(floats_as_bytes(&spheres))?;
        }
        // Animation at `--set anim_time`, or the frame's time: 1/60 s per frame offscreen, so
        // headless renders repeat exactly; wall-clock time in a window.
        let t = self.settings.anim_time.unwrap_or(match offscreen {
            true => (self.frames.frame_number - self.clock_base) as f32 / 60.0,
            false => self.started.elapsed().as_secs_f32(),
        });
        let posed = self.posing.pose(&mut self.scene, self.settings.anim.as_deref(), t);
        if !posed.palette.is_empty() {
            s.palette.write_bytes(floats_as_bytes(&posed.palette))?;
        }
        if !self.posing.morph_weights.is_empty() {
            s.morph_weights.write_bytes(floats_as_bytes(&self.posing.morph_weights))?;
        }
        s.light_stats_pending = true;
        let particles = match &mut self.particles {
            Some(p) => {
                // 1/60 s per frame headless, so renders repeat; wall-clock time in a window.
                let dt = match offscreen {
                    true => 1.0 / 60.0,
                    false => {
                        let now = Instant::now();
                        let dt = p.last_step.map_or(1.0 / 60.0, |t| (now - t).as_secs_f32());
                        p.last_step = Some(now);
                        dt
                    }
                };
                p.system.step(dt, camera.position, view_proj);
                let list = p.system.gpu_particles(camera.view());
                if !list.is_empty() {
                    s.particles.write_bytes(particles::as_bytes(&list))?;
                }
                list.len() as u32
            }
            None => 0,
        };
        let quads = match &self.overlay {
            Some(o) if !o.quads.is_empty() => {
                s.overlay.write_bytes(floats_as_bytes(&o.quads))?;
                o.quads.len() as u32
            }
            _ => 0,
        };
        let shadows = self.features.shadows.is_some();
        (self.draw_visible, self.shadow_visible) = culling::cull(
            &self.scene.draws,
            self.settings.draw_culling,
            view_proj,
            shadows.then_some(shadow_view_proj),
            &self.posing.hidden,
        );
        if let Some(cache) = &mut self.shadow_cache {
            // The cache's image: made again (a new graph), the cache is drawn again.
            let t = &self.graph.targets;
            let image =
                t.find("shadow.cache.depth").and_then(|id| t.image(id)).map_or(0, |i| vk::Handle::as_raw(i.raw));
            let weights = &self.posing.morph_weights;
            cache.update(&self.scene.draws, &self.shadow_visible, shadow_view_proj, &posed.palette, weights, image);
        }
        let batches = &self.scene.batches;
        let intact = batches.intact(&self.scene.draws, &self.posing.hidden);
        self.batch_intact = intact.iter().filter(|i| **i).count() as u64;
        self.batch_use = static_batches::BatchUse {
            gbuffer: batches.usable(&intact, &self.draw_visible, None, true),
            shadow: batches.usable(&intact, &self.shadow_visible, None, false),
            // The cache takes no batch holding a moving caster, the moving pass none holding
            // a cached one.
            shadow_static: match &self.shadow_cache {
                Some(c) => batches.usable(&intact, &c.plan.static_draws, Some(&c.plan.dynamic_draws), false),
                None => Vec::new(),
            },
            shadow_moving: match &self.shadow_cache {
                Some(c) => batches.usable(&intact, &c.plan.dynamic_draws, Some(&c.plan.static_draws), false),
                None => Vec::new(),
            },
        };
        self.draw_calls =
            batches.recorded(&self.scene.draws, &self.draw_visible, &self.batch_use.gbuffer).count() as u64;
        Ok((particles, quads))
    }

    /// Records the frame's passes for `camera` into the slot begun, `output_index` being the
    /// swapchain image (0 offscreen).
    fn record(&mut self, slot: usize, cmd: vk::CommandBuffer, camera: &Camera, output_index: usize) -> VkResult<()> {
        let _span = crate::profiling::span!("render.record");
        let (particles, overlay_quads) = self.prepare(slot, camera)?;
        let data = FrameData {
            scene: &self.scene,
            particles,
            overlay_quads,
            visible: &self.draw_visible,
            shadow_visible: &self.shadow_visible,
            batches: &self.batch_use,
            view: self.view,
            lights: (self.slots.slots[slot].lights.raw, self.lights.count),
            shadow_cache: self.shadow_cache.as_ref().map(|c| &c.plan),
        };
        let set = self.slots.slots[slot].set;
        self.graph.record(cmd, &data, Some(set), output_index, Some(&mut self.frames.current().timer));
        Ok(())
    }

    /// Renders one frame into the offscreen target and copies it to the read-back buffer.
    pub fn render_offscreen(&mut self, camera: &Camera) -> VkResult<()> {
        let _frame = crate::profiling::span!("render.offscreen");
        let mut phase = crate::profiling::span!("render.wait_slot");
        let t0 = Instant::now();
        let (slot, times) = self.frames.begin()?;
        let (slot, cmd) = (slot.index, slot.cmd);
        self.adjust_render_scale(&times, None)?;
        self.timings.record_gpu(times);
        crate::profiling::phase!(phase, "render.commands");
        let recording = Instant::now();
        self.record(slot, cmd, camera, 0)?;
        if let Some(readback) = self.targets.readback {
            self.graph.finish(cmd, readback, Access::HostRead);
        }
        crate::profiling::phase!(phase, "render.submit");
        let submitting = Instant::now();
        self.frames.submit(&[], &[])?;
        crate::profiling::frame_mark();
        self.timings.record_frame_cpu(t0, recording, submitting);
        Ok(())
    }

    /// Renders one frame into the next swapchain image and presents it.
    pub fn render_to_swapchain(&mut self, swapchain: &Swapchain, camera: &Camera) -> VkResult<FrameOutcome> {
        let _frame = crate::profiling::span!("render.swapchain");
        let mut phase = crate::profiling::span!("render.wait_slot");
        let t0 = Instant::now();
        let (slot, times) = self.frames.begin()?;
        let (slot, cmd, acquire_sem) = (slot.index, slot.cmd, slot.image_available);
        // The time since the last frame less what it spent waiting for a swapchain image (the
        // display's refresh, with FIFO presentation): the work a frame takes.
        let interval = self
            .last_window_frame
            .replace(t0)
            .map(|last| (t0 - last).saturating_sub(self.last_acquire_wait).as_secs_f64() * 1000.0);
        self.adjust_render_scale(&times, interval)?;
        self.timings.record_gpu(times);
        crate::profiling::phase!(phase, "render.acquire");
        let acquiring = Instant::now();
        let acquired = swapchain.acquire(acquire_sem)?;
        self.last_acquire_wait = acquiring.elapsed();
        let (image_index, suboptimal) = match acquired {
            Acquired::Image(i, suboptimal) => (i, suboptimal),
            // Nothing was submitted; the slot's recording is discarded by the next begin.
            Acquired::OutOfDate => return Ok(FrameOutcome::RecreateSwapchain),
        };
        let i = image_index as usize;
        crate::profiling::phase!(phase, "render.commands");
        let recording = Instant::now();
        self.graph.set_external_output(swapchain.images[i], swapchain.views[i]);
        self.record(slot, cmd, camera, i)?;
        self.graph.finish(cmd, self.targets.output, Access::Present);
        crate::profiling::phase!(phase, "render.submit");
        let submitting = Instant::now();
        self.frames.submit(
            &[(acquire_sem, vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)],
            &[swapchain.render_finished[i]],
        )?;
        crate::profiling::phase!(phase, "render.present");
        let recreate = swapchain.present(image_index)? || suboptimal;
        crate::profiling::frame_mark();
        self.timings.record_frame_cpu(t0, recording, submitting);
        Ok(if recreate { FrameOutcome::RecreateSwapchain } else { FrameOutcome::Presented })
    }

    /// Reads (and zeroes) a slot's light statistics once its frame is done.
    fn collect_light_stats(&mut self, slot: usize) -> VkResult<()> {
        let s = &mut self.slots.slots[slot];
        if !s.light_stats_pending {
            return Ok(());
        }
        let words: Vec<u32> = match s.light_stats.mapped() {
            Some(bytes) => bytes.chunks_exact(4).map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect(),
            None => return Ok(()),
        };
        self.lights.stats = stats::LightStats::from_words(&words, self.lights.count, self.settings.culling);
        s.light_stats.write_bytes(&vec![0u8; words.len() * 4])?;
        s.light_stats_pending = false;
        Ok(())
    }

    /// Waits for the GPU and returns the last offscreen frame as RGBA8 (sRGB-encoded) pixels.
    pub fn read_output(&mut self) -> VkResult<image::RgbaImage> {
        self.finish_frames()?;
        let e = self.extent();
        let buffer = (self.targets.readback)
            .and_then(|r| self.graph.targets.buffer(r))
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
            self.timings.record_gpu(t);
        }
        // The latest frame's statistics: its slot is the one used last.
        let last = (self.frames.frame_number as usize + FRAMES_IN_FLIGHT - 1) % FRAMES_IN_FLIGHT;
        self.collect_light_stats(last)
    }

    /// Copies a target's current contents to the CPU by name ("depth", "gbuffer.normal",
    /// "hdr", ...: depth as f32, colour as bytes), for tests and debugging. Waits for the GPU.
    pub fn read_target(&mut self, name: &str) -> VkResult<Vec<u8>> {
        self.finish_frames()?;
        let id = (self.graph.targets.find(name))
            .ok_or_else(|| VkError::Unsupported(format!("this frame has no target named {name}")))?;
        self.graph.copy_to_host(id, 0, None)
    }

    /// Forgets the timings so far (the bench drops its warm-up frames' timings this way).
    pub fn reset_timings(&mut self) {
        self.timings = Timings::default();
    }

    /// Every GPU time recorded per pass since the last reset, in ms, one sample per frame.
    pub fn timing_samples(&self) -> std::collections::BTreeMap<&'static str, Vec<f64>> {
        self.timings.gpu.clone()
    }

    /// CPU time of each frame since the last reset, in ms.
    pub fn cpu_samples(&self) -> Vec<f64> {
        self.timings.cpu.clone()
    }

    pub fn stats(&self) -> Stats {
        let passes = self.timings.passes(&self.graph.pass_names());
        let gpu_frame_ms = passes.iter().map(|p| p.gpu_ms).sum::<Option<f64>>();
        let e = self.extent();
        let count = |v: &[bool]| v.iter().filter(|v| **v).count() as u64;
        Stats {
            schema_version: stats::SCHEMA_VERSION,
            device: self.gpu.info.clone(),
            scene: self.scene_name.clone(),
            size: [e.width, e.height],
            render_scale: self.graph.render_scale(),
            render_size: [self.render_size().width, self.render_size().height],
            frames: self.frames.frame_number,
            view: self.view,
            effects: self.effects.clone(),
            passes,
            gpu_frame_ms,
            cpu_frame_ms: median(&self.timings.cpu),
            validation: ValidationStats { enabled: self.gpu.instance.validation_enabled, errors: 0, warnings: 0 },
            gpu_memory_bytes: self.gpu.memory_by_category(),
            gpu_memory_reserved_bytes: self.gpu.memory_reserved(),
            targets: self.graph.targets.allocated().map(str::to_string).collect(),
            draws: self.scene.draws.len() as u64,
            triangles: self.scene.triangle_count,
            skinned_draws: self.scene.draws.iter().filter(|d| d.skinned.is_some()).count() as u64,
            morph_draws: self.scene.morph_draws.len() as u64,
            lights: self.lights.stats.clone(),
            particles: self.particles.as_ref().map(|p| p.system.stats.clone()).unwrap_or_default(),
            draws_drawn: count(&self.draw_visible),
            shadow_casters_drawn: count(&self.shadow_visible),
            draw_calls: self.draw_calls,
            static_batches: stats::StaticBatchStats {
                batches: self.scene.batches.batches.len() as u64,
                batched_draws: self.scene.batches.batch_of.iter().filter(|b| b.is_some()).count() as u64,
                caster_batches: self.scene.batches.batches.iter().filter(|b| b.casters_only).count() as u64,
                intact: self.batch_intact,
                drawn: count(&self.batch_use.gbuffer),
                shadow_drawn: match &self.shadow_cache {
                    None => count(&self.batch_use.shadow),
                    Some(c) => {
                        count(&self.batch_use.shadow_moving)
                            + if c.plan.redraw { count(&self.batch_use.shadow_static) } else { 0 }
                    }
                },
            },
            shadow_cache: self.shadow_cache.as_ref().map(|c| c.stats.clone()),
            joints: self.posing.joint_count() as u64,
            scene_load_ms: None,
            renderer_setup_ms: None,
            frame_graph: self.graph.describe(),
            profile: self.timings.profile(&self.graph.pass_names()),
        }
    }

    /// The frame profiler's figures (the last seconds' timings, memory, lights, draws), cheap
    /// enough for every frame, unlike `stats`.
    pub fn profile_snapshot(&self) -> profile::Snapshot {
        let gpu = &self.timings.recent_gpu;
        let cpu = &self.timings.recent_cpu;
        let count = |v: &[bool]| v.iter().filter(|v| **v).count() as u64;
        profile::Snapshot {
            passes: self.graph.pass_names().into_iter().map(|n| (n, gpu.summary(n))).collect(),
            cpu: ["wait", "record", "submit"].into_iter().filter_map(|n| Some((n, cpu.summary(n)?))).collect(),
            gpu_memory_bytes: self.gpu.memory_by_category(),
            lights: self.lights.stats.clone(),
            draws: self.scene.draws.len() as u64,
            draws_drawn: count(&self.draw_visible),
            shadow_casters_drawn: count(&self.shadow_visible),
            triangles: self.scene.triangle_count,
        }
    }

    /// Adds `quads` over those the last `apply` gave (the dev overlay over the game's HUD),
    /// as many as fit `ui::canvas::MAX_QUADS`; ignored without the overlay.
    pub fn append_overlay(&mut self, quads: &[crate::ui::Quad]) {
        if let Some(o) = &mut self.overlay {
            let room = crate::ui::canvas::MAX_QUADS.saturating_sub(o.quads.len());
            o.quads.extend_from_slice(&quads[..quads.len().min(room)]);
        }
    }
}

/// Marks the types whose slices are uploaded as they lie in memory: made of f32s only, with
/// no padding (`f32`, glam's `Vec4` and `Mat4`, `repr(C)` `ui::Quad`).
trait Floats: Copy {}
impl Floats for f32 {}
impl Floats for glam::Vec4 {}
impl Floats for glam::Mat4 {}
impl Floats for crate::ui::Quad {}

fn floats_as_bytes<T: Floats>(v: &[T]) -> &[u8] {
    // SAFETY: `Floats` types are plain f32s without padding; any byte pattern is valid to read.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast::<u8>(), std::mem::size_of_val(v)) }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let _ = self.gpu.wait_idle();
        self.save_pipeline_cache();
    }
}
