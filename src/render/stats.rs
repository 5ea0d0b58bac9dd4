//! The one `--stats-json` schema, documented in docs/stats.md. Later issues add keys; none is
//! renamed or removed.

use std::collections::BTreeMap;

use serde::Serialize;

use super::frame_data::View;
use super::profile::{Summary, Timeline};
use crate::vk::{GpuInfo, ValidationCounts};

/// 2: `frame_graph` added. 3: `profile` added. 4: `render_scale` and `render_size` added.
/// 5: `draw_calls` and `static_batches` added.
pub const SCHEMA_VERSION: u32 = 5;

/// `static_batches` in `--stats-json` (docs/stats.md).
#[derive(Clone, Debug, Default, Serialize)]
pub struct StaticBatchStats {
    /// Batches made at upload, and the draws merged into them.
    pub batches: u64,
    pub batched_draws: u64,
    /// Of `batches`, those merging a figure's skinned parts for the shadow passes only.
    pub caster_batches: u64,
    /// Of the last frame: batches whole (no member moved or hidden), and those the G-buffer
    /// drew in place of their members.
    pub intact: u64,
    pub drawn: u64,
    /// Of the last frame: batches the shadow passes drew in place of their members (the
    /// figures' merged casters among them).
    pub shadow_drawn: u64,
}

#[derive(Clone, Debug, Serialize)]
pub struct PassStat {
    pub name: String,
    /// Median GPU time over the measured frames; null when the queue has no timestamps.
    pub gpu_ms: Option<f64>,
    /// How many frames the median is over.
    pub samples: usize,
}

#[derive(Clone, Debug, Serialize)]
pub struct ValidationStats {
    pub enabled: bool,
    pub errors: u32,
    pub warnings: u32,
}

#[derive(Clone, Debug, Serialize)]
pub struct Stats {
    pub schema_version: u32,
    pub device: GpuInfo,
    pub scene: String,
    /// [width, height] in pixels.
    pub size: [u32; 2],
    /// The render size's fraction of `size` at the last frame (`render_scale`; auto changes
    /// it), and the size the scene was rendered at then.
    pub render_scale: f32,
    pub render_size: [u32; 2],
    pub frames: u64,
    pub view: View,
    /// Effects the scene asked for.
    pub effects: Vec<String>,
    /// Passes that ran, in order, with their median GPU time.
    pub passes: Vec<PassStat>,
    /// Sum of the passes' median GPU times.
    pub gpu_frame_ms: Option<f64>,
    /// Median CPU time per frame (recording, submission and waiting), in milliseconds.
    pub cpu_frame_ms: Option<f64>,
    pub validation: ValidationStats,
    /// GPU memory allocated through the allocator, by category, at the last frame.
    pub gpu_memory_bytes: BTreeMap<String, u64>,
    /// Device memory the allocator has reserved in blocks (allocated or free), in bytes.
    pub gpu_memory_reserved_bytes: u64,
    /// Render targets that exist (only those some pass declared).
    pub targets: Vec<String>,
    pub draws: u64,
    pub triangles: u64,
    /// Draws skinned on the GPU, and the joints in the frame's palette (0 without rigs).
    pub skinned_draws: u64,
    pub joints: u64,
    /// Draws with morph targets (blended in the vertex shader).
    pub morph_draws: u64,
    /// Point lights and how culling went in the last frame.
    pub lights: LightStats,
    /// The particle system's counts (particles effect; zeros otherwise).
    pub particles: super::particles::ParticleStats,
    /// Draws the G-buffer pass drew in the last frame (the rest were outside the view), and
    /// casters the shadow map drew (0 without shadows).
    pub draws_drawn: u64,
    pub shadow_casters_drawn: u64,
    /// The G-buffer's draw calls in the last frame: the drawn draws, with each static batch
    /// drawn counted once for its members.
    pub draw_calls: u64,
    /// The static draws merged into batches (`static_batching=on`).
    pub static_batches: StaticBatchStats,
    /// The static casters' shadow cache (`shadow_cache=on`; null off or without shadows):
    /// how often it was drawn again, and what the last frame drew, copied and blurred.
    pub shadow_cache: Option<super::shadow_cache::ShadowCacheStats>,
    /// Reading and decoding the scene's files (headless renders), in milliseconds.
    pub scene_load_ms: Option<f64>,
    /// Creating the renderer: uploading the scene (textures with their mips, geometry) and
    /// creating the pipelines (from the pipeline cache when warm), in milliseconds.
    pub renderer_setup_ms: Option<f64>,
    /// The planned frame: passes in order with what each reads and writes and the barriers
    /// before it, and the targets that exist (docs/stats.md).
    pub frame_graph: super::graph::describe::FrameDescription,
    /// The last frames' figures as the frame profiler (F1 in the window) shows them:
    /// per pass and per CPU phase, the median and the worst over the last seconds.
    pub profile: ProfileStats,
}

/// `profile` in `--stats-json`: the recent frames (at most `profile::WINDOW` before the last).
#[derive(Clone, Debug, Default, Serialize)]
pub struct ProfileStats {
    /// How far back the figures reach, in seconds.
    pub window_s: f64,
    /// Passes in frame order.
    pub passes: Vec<ProfilePass>,
    /// CPU phases by name (`wait`, `record`, `submit`; the window adds the game's tick phases).
    pub cpu: BTreeMap<String, Summary>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ProfilePass {
    pub name: String,
    /// Null before the pass's first timestamp, or on a queue without timestamps.
    pub median_ms: Option<f64>,
    pub worst_ms: Option<f64>,
    pub frames: usize,
}

/// What the lighting pass counted in a frame (set 0 binding 5).
#[derive(Clone, Debug, Default, Serialize)]
pub struct LightStats {
    /// Point and spot lights drawn.
    pub count: u32,
    /// `tiled` or `none`.
    pub culling: String,
    /// Light evaluations (pixels with geometry x lights each pixel looped over).
    pub light_evaluations: u64,
    /// Over tiles with geometry: the most lights one tile's list held, and the mean.
    pub lights_per_tile_max: u32,
    pub lights_per_tile_mean: f64,
    /// Tiles by lights in their list: bin 0 has 0 lights, bin k has 2^(k-1) to 2^k - 1.
    pub lights_per_tile_histogram: Vec<u32>,
    /// Tiles whose list was full (MAX_LIGHTS_PER_TILE): lights beyond it were dropped.
    pub tile_overflows: u32,
    /// Tiles with geometry (the rest, pure sky, skip culling and shading).
    pub tiles_shaded: u32,
}

impl LightStats {
    pub fn from_words(w: &[u32], count: u32, culling: crate::settings::Culling) -> LightStats {
        use super::shared_constants as sc;
        let at = |i: u32| w.get(i as usize).copied().unwrap_or(0);
        let tiles = at(sc::LIGHT_STAT_TILES);
        LightStats {
            count,
            culling: match culling {
                crate::settings::Culling::Tiled => "tiled".into(),
                crate::settings::Culling::Planes => "planes".into(),
                crate::settings::Culling::None => "none".into(),
            },
            light_evaluations: (at(sc::LIGHT_STAT_EVALS_HIGH) as u64) << 32 | at(sc::LIGHT_STAT_EVALS_LOW) as u64,
            lights_per_tile_max: at(sc::LIGHT_STAT_MAX_PER_TILE),
            lights_per_tile_mean: if tiles > 0 { at(sc::LIGHT_STAT_SUM_PER_TILE) as f64 / tiles as f64 } else { 0.0 },
            lights_per_tile_histogram: (0..sc::LIGHT_STATS_BINS).map(|b| at(sc::LIGHT_STAT_HISTOGRAM + b)).collect(),
            tile_overflows: at(sc::LIGHT_STAT_OVERFLOW_TILES),
            tiles_shaded: tiles,
        }
    }
}

impl Stats {
    pub fn set_validation(&mut self, enabled: bool, counts: ValidationCounts) {
        self.validation = ValidationStats { enabled, errors: counts.errors, warnings: counts.warnings };
    }
}

/// Timing samples kept per pass: medians are over the most recent frames, and a window left
/// open for hours does not grow without bound.
const MAX_TIMING_SAMPLES: usize = 4096;

/// GPU time per pass and CPU time per frame, one sample a frame since the last reset, and
/// the last seconds of both (the frame profiler's timeline).
#[derive(Default)]
pub struct Timings {
    pub gpu: BTreeMap<&'static str, Vec<f64>>,
    pub cpu: Vec<f64>,
    pub recent_gpu: Timeline,
    /// The frame's CPU phases: `wait` (a free frame slot, and the swapchain's image),
    /// `record` (the frame's data written, draws culled, commands recorded), `submit`
    /// (submission, and presentation in a window).
    pub recent_cpu: Timeline,
}

impl Timings {
    /// A frame's GPU times per pass (they arrive a few frames late, when its slot is reused).
    pub fn record_gpu(&mut self, times: Vec<(&'static str, f64)>) {
        let now = std::time::Instant::now();
        for (name, ms) in times {
            self.recent_gpu.record(name, ms, now);
            keep_recent(self.gpu.entry(name).or_default(), ms);
        }
        self.recent_gpu.prune(now);
    }

    pub fn record_cpu(&mut self, ms: f64) {
        keep_recent(&mut self.cpu, ms);
    }

    /// A frame's CPU time, begun at `t0`, recorded from `recording` and submitted from
    /// `submitting` until now: the whole (`cpu_frame_ms`) and its three phases.
    pub fn record_frame_cpu(
        &mut self,
        t0: std::time::Instant,
        recording: std::time::Instant,
        submitting: std::time::Instant,
    ) {
        let now = std::time::Instant::now();
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        self.record_cpu(ms(now - t0));
        self.recent_cpu.record("wait", ms(recording - t0), now);
        self.recent_cpu.record("record", ms(submitting - recording), now);
        self.recent_cpu.record("submit", ms(now - submitting), now);
        self.recent_cpu.prune(now);
    }

    /// The timeline's figures for `--stats-json`, the passes in frame order.
    pub fn profile(&self, names: &[&'static str]) -> ProfileStats {
        let passes = names
            .iter()
            .map(|name| {
                let s = self.recent_gpu.summary(name);
                ProfilePass {
                    name: name.to_string(),
                    median_ms: s.map(|s| s.median_ms),
                    worst_ms: s.map(|s| s.worst_ms),
                    frames: s.map_or(0, |s| s.frames),
                }
            })
            .collect();
        let cpu = self.recent_cpu.names().filter_map(|n| Some((n.to_string(), self.recent_cpu.summary(n)?))).collect();
        ProfileStats { window_s: super::profile::WINDOW.as_secs_f64(), passes, cpu }
    }

    /// Each pass's median, in frame order.
    pub fn passes(&self, names: &[&'static str]) -> Vec<PassStat> {
        names
            .iter()
            .map(|name| {
                let samples = self.gpu.get(name).map(Vec::as_slice).unwrap_or(&[]);
                PassStat { name: name.to_string(), gpu_ms: median(samples), samples: samples.len() }
            })
            .collect()
    }
}

fn keep_recent(samples: &mut Vec<f64>, value: f64) {
    if samples.len() >= MAX_TIMING_SAMPLES {
        samples.drain(..MAX_TIMING_SAMPLES / 2);
    }
    samples.push(value);
}

pub fn median(values: &[f64]) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) })
}

#[cfg(test)]
mod tests {
    #[test]
    fn median_of_odd_even_and_empty() {
        assert_eq!(super::median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(super::median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(super::median(&[]), None);
        assert_eq!(super::median(&[f64::NAN, 1.0]), Some(1.0));
    }

    #[test]
    fn the_profiles_medians_are_the_passes_medians_over_the_same_frames() {
        let mut t = super::Timings::default();
        let frames: [&[(&'static str, f64)]; 5] = [
            &[("gbuffer", 2.0), ("lighting", 5.0)],
            &[("gbuffer", 2.5), ("lighting", 4.0)],
            &[("gbuffer", 1.5), ("lighting", 6.5)],
            &[("gbuffer", 9.0), ("lighting", 4.5)],
            &[("gbuffer", 2.25)],
        ];
        for f in frames {
            t.record_gpu(f.to_vec());
        }
        let names = ["gbuffer", "lighting", "bloom"];
        let passes = t.passes(&names);
        let profile = t.profile(&names);
        for (p, q) in passes.iter().zip(&profile.passes) {
            assert_eq!(p.name, q.name);
            assert_eq!(p.gpu_ms, q.median_ms, "{}", p.name);
            assert_eq!(p.samples, q.frames, "{}", p.name);
        }
        assert_eq!(profile.passes[0].median_ms, Some(2.25));
        assert_eq!(profile.passes[0].worst_ms, Some(9.0));
        assert_eq!(profile.passes[1].median_ms, Some(4.75));
        assert_eq!((profile.passes[2].median_ms, profile.passes[2].frames), (None, 0));
    }
}
