//! Rendering a setting and timing it: the warm-up, the measured frames' GPU and CPU times,
//! the last image of each viewpoint, and the memory the setting's targets and maps take.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;

use crate::app::offscreen_renderer;
use crate::render::frame_data::{Camera, View};
use crate::scene::Scene;
use crate::settings::Settings;
use crate::vk::Gpu;

/// Warm-up before each viewpoint's measured frames: at least this many frames...
pub(super) const WARM_UP: u32 = 2;
/// ...and at least this long, so that a fast GPU has raised its clocks and filled its caches
/// (with a fixed two frames, H100 medians of short runs landed on the slow first frames).
pub(super) const WARM_UP_SECONDS: f64 = 0.5;
/// ...but never more frames than this (a slow rasteriser has warmed up long before).
pub(super) const WARM_UP_MAX: u32 = 240;

/// What one run of a setting over the scene's viewpoints gives.
pub(super) struct Measured {
    /// The last frame of each viewpoint.
    pub images: Vec<image::RgbaImage>,
    /// GPU ms per pass, every measured frame of every viewpoint.
    pub passes: BTreeMap<String, Vec<f64>>,
    /// GPU ms per frame (the passes summed).
    pub frames: Vec<f64>,
    pub cpu: Vec<f64>,
    /// GPU memory of targets and maps (render_targets, shadow_maps, bloom, environment).
    pub memory: u64,
}

/// The `q` quantile of `v` (nearest rank; NaN when empty).
pub(super) fn percentile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let i = ((s.len() - 1) as f64 * q).round() as usize;
    s[i]
}

/// The viewpoints as cameras (the scene's own camera when there are none).
pub(super) fn cameras(scene: &Scene, views: &[([f32; 3], [f32; 3])]) -> Vec<Camera> {
    if views.is_empty() {
        return vec![Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees)];
    }
    views.iter().map(|(e, t)| Camera::looking_at((*e).into(), (*t).into(), scene.camera.fov_y_degrees)).collect()
}

/// Renders `settings` from each camera: a warm-up (with `warm_up`; a render for its images
/// alone needs none, as the clock restarts before the measured frames), then `frames`
/// measured frames, their timings and the last image kept.
pub(super) fn measure(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    settings: &Settings,
    cams: &[Camera],
    size: (u32, u32),
    frames: u32,
    warm_up: bool,
) -> Result<Measured> {
    let mut scene = scene.clone();
    settings.apply_to_scene(&mut scene);
    let mut r = offscreen_renderer(gpu, &scene, size, View::Lit, settings)?;
    let mut m =
        Measured { images: Vec::new(), passes: BTreeMap::new(), frames: Vec::new(), cpu: Vec::new(), memory: 0 };
    for cam in cams {
        let warm = Instant::now();
        let mut warmed = 0;
        let more =
            |warmed: u32| warmed < WARM_UP || (warm.elapsed().as_secs_f64() < WARM_UP_SECONDS && warmed < WARM_UP_MAX);
        while warm_up && more(warmed) {
            r.render_offscreen(cam)?;
            warmed += 1;
        }
        r.finish_frames()?;
        // The measured frames show the same moment whatever the warm-up took.
        r.restart_clock();
        r.reset_timings();
        for _ in 0..frames {
            r.render_offscreen(cam)?;
        }
        m.images.push(r.read_output()?);
        let samples = r.timing_samples();
        let n = samples.values().map(Vec::len).min().unwrap_or(0);
        for i in 0..n {
            m.frames.push(samples.values().map(|v| v[i]).sum());
        }
        for (name, v) in samples {
            m.passes.entry(name.to_string()).or_default().extend(v);
        }
        m.cpu.extend(r.cpu_samples());
    }
    let stats = r.stats();
    m.memory = ["render_targets", "shadow_maps", "bloom", "environment"]
        .iter()
        .map(|c| stats.gpu_memory_bytes.get(*c).copied().unwrap_or(0))
        .sum();
    Ok(m)
}
