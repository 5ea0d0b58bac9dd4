//! The recent frames' timeline behind the frame profiler (the window's F1) and `--stats-json`'s
//! `profile`: for each named series (a pass's GPU time, a CPU phase), one sample per frame over
//! the last `WINDOW`, with their median and worst. `Timings` (stats.rs) keeps every sample
//! since the last reset for `passes[].gpu_ms`; this keeps only the recent ones, so what the
//! overlay shows follows a change of setting within a blink.

use std::collections::{BTreeMap, VecDeque};
use std::time::{Duration, Instant};

use serde::Serialize;

use super::stats::{median, LightStats};

/// How far back the timeline reaches: long enough for a median of tens of frames, short
/// enough that a setting compared in place shows its cost at once.
pub const WINDOW: Duration = Duration::from_secs(2);

/// Samples one series keeps at most (2 s at 300 frames a second): an uncapped window would
/// grow with the frame rate.
pub const MAX_SAMPLES: usize = 600;

/// A series' figures over the window, in milliseconds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub median_ms: f64,
    pub worst_ms: f64,
    /// Frames the figures are over.
    pub frames: usize,
}

/// Each series' samples, oldest first, with when each was taken.
#[derive(Clone, Debug, Default)]
pub struct Timeline {
    series: BTreeMap<&'static str, VecDeque<(Instant, f64)>>,
}

impl Timeline {
    /// Adds `name`'s sample for a frame, taken at `now`.
    pub fn record(&mut self, name: &'static str, ms: f64, now: Instant) {
        let s = self.series.entry(name).or_default();
        if s.len() >= MAX_SAMPLES {
            s.pop_front();
        }
        s.push_back((now, ms));
    }

    /// Forgets samples older than `WINDOW` before `now`, and the series left with none (a
    /// pass that no longer runs after a change of setting).
    pub fn prune(&mut self, now: Instant) {
        let Some(since) = now.checked_sub(WINDOW) else { return };
        for s in self.series.values_mut() {
            while s.front().is_some_and(|(t, _)| *t < since) {
                s.pop_front();
            }
        }
        self.series.retain(|_, s| !s.is_empty());
    }

    /// The series' samples in the window, oldest first.
    pub fn samples(&self, name: &str) -> Vec<f64> {
        self.series.get(name).map(|s| s.iter().map(|(_, ms)| *ms).collect()).unwrap_or_default()
    }

    /// Median and worst of `name` over the window; None without a finite sample. The median
    /// is `stats::median`, the one `passes[].gpu_ms` is, so the two agree over the same frames.
    pub fn summary(&self, name: &str) -> Option<Summary> {
        let samples = self.samples(name);
        let finite: Vec<f64> = samples.into_iter().filter(|v| v.is_finite()).collect();
        let median_ms = median(&finite)?;
        let worst_ms = finite.iter().copied().fold(f64::MIN, f64::max);
        Some(Summary { median_ms, worst_ms, frames: finite.len() })
    }

    /// The series with samples in the window, by name.
    pub fn names(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.series.keys().copied()
    }
}

/// What the profiler shows of one frame, taken cheaply (`Renderer::stats` also describes the
/// frame graph, too slow to call every frame).
#[derive(Clone, Debug, Default)]
pub struct Snapshot {
    /// The passes in frame order, each with its GPU figures (None before its first timestamp,
    /// or on a queue without timestamps).
    pub passes: Vec<(&'static str, Option<Summary>)>,
    /// The renderer's CPU phases (`wait`, `record`, `submit`).
    pub cpu: Vec<(&'static str, Summary)>,
    pub gpu_memory_bytes: BTreeMap<String, u64>,
    pub lights: LightStats,
    pub draws: u64,
    pub draws_drawn: u64,
    pub shadow_casters_drawn: u64,
    pub triangles: u64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_and_worst_are_over_the_window_only() {
        let t0 = Instant::now();
        let mut t = Timeline::default();
        let at = |ms: u64| t0 + Duration::from_millis(ms);
        // Ten frames 100 ms apart, then three more 3 s later: only the last three are recent.
        for i in 0..10u64 {
            t.record("lighting", 50.0 + i as f64, at(i * 100));
        }
        t.prune(at(900));
        assert_eq!(t.summary("lighting"), Some(Summary { median_ms: 54.5, worst_ms: 59.0, frames: 10 }));
        for (i, ms) in [3.0, 1.0, 2.0].into_iter().enumerate() {
            t.record("lighting", ms, at(4000 + i as u64 * 10));
        }
        t.prune(at(4020));
        assert_eq!(t.summary("lighting"), Some(Summary { median_ms: 2.0, worst_ms: 3.0, frames: 3 }));
        // A pass that stopped running leaves the timeline once its samples are old.
        t.record("bloom", 1.0, at(4020));
        t.prune(at(7000));
        assert_eq!(t.names().count(), 0);
        assert_eq!(t.summary("bloom"), None);
    }

    #[test]
    fn a_series_keeps_at_most_max_samples_and_ignores_non_finite_ones() {
        let now = Instant::now();
        let mut t = Timeline::default();
        for i in 0..MAX_SAMPLES + 10 {
            t.record("gbuffer", i as f64, now);
        }
        t.record("gbuffer", f64::NAN, now);
        let s = t.summary("gbuffer").unwrap();
        assert_eq!(s.frames, MAX_SAMPLES - 1, "the NaN took a slot and is not counted");
        assert_eq!(s.worst_ms, (MAX_SAMPLES + 9) as f64);
    }
}
