//! `render_scale=auto`: a controller that holds the frame time at a target
//! (`frame_target_ms`) by changing the render scale in sixteenths within [0.5, 1]. It reads
//! the frame times the renderer gives it (the timestamps' GPU frame; on a CPU driver the
//! time between windowed frames when longer), changes at most once per `MIN_INTERVAL_S`,
//! and moves up only with headroom to spare (hysteresis), so a frame time near the target
//! does not flip the scale back and forth.

use std::collections::VecDeque;

use crate::settings::MIN_RENDER_SCALE;

/// The render size's fraction of the output's, in (0, 1]; never NaN, so it can be `Eq`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderScale(pub f32);

impl Eq for RenderScale {}

/// The controller's steps: 1/16 of the output's size.
pub const STEPS: u32 = 16;
/// The least time between two changes, in seconds.
pub const MIN_INTERVAL_S: f64 = 0.5;
/// Frame times after a change that still belong to the old scale (frames in flight) or pay
/// the new targets' first use: not counted.
const SKIP_AFTER_CHANGE: usize = 3;
/// Frame times needed (after those skipped) before a decision.
const MIN_SAMPLES: usize = 5;
/// The most frame times a decision reads (the latest).
const WINDOW: usize = 30;
/// Moving up needs the predicted frame time one step up under this fraction of the target.
const HEADROOM: f64 = 0.85;
/// The most steps one change goes down.
const MAX_STEPS_DOWN: u32 = 4;

pub struct Controller {
    target_ms: f64,
    /// The scale in sixteenths.
    steps: u32,
    /// Frame times since the last change, the latest last.
    samples: VecDeque<f64>,
    /// Frames seen since the last change (skipped ones included).
    seen: usize,
    /// When the scale last changed (seconds, the caller's clock).
    last_change: Option<f64>,
}

impl Controller {
    /// Starts at `scale` (rounded to a step) aiming at `target_ms`.
    pub fn new(target_ms: f64, scale: f32) -> Controller {
        let steps = ((scale * STEPS as f32).round() as u32).clamp(Self::min_steps(), STEPS);
        Controller { target_ms, steps, samples: VecDeque::new(), seen: 0, last_change: None }
    }

    fn min_steps() -> u32 {
        (MIN_RENDER_SCALE * STEPS as f32).ceil() as u32
    }

    pub fn scale(&self) -> f32 {
        self.steps as f32 / STEPS as f32
    }

    /// Takes one finished frame's GPU time (ms) at `now` (seconds); returns the new scale when
    /// it changes.
    pub fn observe(&mut self, now: f64, frame_ms: f64) -> Option<f32> {
        if !frame_ms.is_finite() || frame_ms <= 0.0 {
            return None;
        }
        self.seen += 1;
        if self.seen <= SKIP_AFTER_CHANGE {
            return None;
        }
        self.samples.push_back(frame_ms);
        if self.samples.len() > WINDOW {
            self.samples.pop_front();
        }
        let waited = self.last_change.is_none_or(|t| now - t >= MIN_INTERVAL_S);
        if self.samples.len() < MIN_SAMPLES || !waited {
            return None;
        }
        let t = median(&self.samples);
        let n = self.steps as f64;
        // The scene's cost goes with its area, the scale squared: what the model predicts is
        // an upper bound of the gain (shadows and the post pass do not shrink), so going down
        // may take a second change, and going up never overshoots what it predicts.
        let next = if t > self.target_ms {
            let wanted = n * (self.target_ms / t).sqrt();
            let down = ((n - wanted).ceil() as u32).clamp(1, MAX_STEPS_DOWN);
            self.steps.saturating_sub(down).max(Self::min_steps())
        } else if self.steps < STEPS && t * ((n + 1.0) / n).powi(2) < self.target_ms * HEADROOM {
            self.steps + 1
        } else {
            self.steps
        };
        if next == self.steps {
            return None;
        }
        self.steps = next;
        self.samples.clear();
        self.seen = 0;
        self.last_change = Some(now);
        Some(self.scale())
    }
}

/// The frame time the controller holds: the GPU's (`gpu_ms`), or on a CPU driver the time
/// between windowed frames less their wait for a swapchain image (`interval`) when longer. There the game's own work and the
/// driver's share the cores, so a smaller scale also shortens what the timestamps do not
/// see; on a GPU a frame bound by the CPU (or by vsync) gains nothing from a smaller scale.
/// A pause longer than a second (a menu, a dragged window) says nothing of the frame.
pub fn held_frame_ms(gpu_ms: f64, interval: Option<f64>, cpu_driver: bool) -> f64 {
    match interval.filter(|ms| cpu_driver && ms.is_finite() && *ms < 1000.0) {
        Some(ms) => gpu_ms.max(ms),
        None => gpu_ms,
    }
}

fn median(v: &VecDeque<f64>) -> f64 {
    let mut s: Vec<f64> = v.iter().copied().collect();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cpu_driver_holds_the_time_between_frames_a_gpu_its_own() {
        // lavapipe: the game's 3.5 ms outside the timestamps count.
        assert_eq!(held_frame_ms(33.4, Some(36.9), true), 36.9);
        assert_eq!(held_frame_ms(33.4, Some(20.0), true), 33.4);
        // A GPU held at vsync (16.7 ms between frames) or by the CPU: its own time.
        assert_eq!(held_frame_ms(5.0, Some(16.7), false), 5.0);
        // Offscreen, a pause, or a broken clock: the GPU's.
        assert_eq!(held_frame_ms(30.0, None, true), 30.0);
        assert_eq!(held_frame_ms(30.0, Some(2500.0), true), 30.0);
        assert_eq!(held_frame_ms(30.0, Some(f64::NAN), true), 30.0);
    }

    /// Runs `seconds` of frames at 60 per second whose GPU time at scale s is
    /// `fixed + scaled * s^2` (times a deterministic wobble of `noise`), delivered two frames
    /// late as the timestamps are; returns the scale after each change, with its time.
    fn simulate(c: &mut Controller, seconds: f64, fixed: f64, scaled: f64, noise: f64) -> Vec<(f64, f32)> {
        let mut changes = Vec::new();
        let mut in_flight = VecDeque::new();
        let mut seed = 1u32;
        for frame in 0..(seconds * 60.0) as u32 {
            let now = frame as f64 / 60.0;
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let wobble = 1.0 + noise * ((seed >> 8) as f64 / (1u32 << 24) as f64 - 0.5) * 2.0;
            let s = c.scale() as f64;
            in_flight.push_back((fixed + scaled * s * s) * wobble);
            if in_flight.len() > 2 {
                let t = in_flight.pop_front().unwrap_or_default();
                if let Some(new) = c.observe(now, t) {
                    changes.push((now, new));
                }
            }
        }
        changes
    }

    #[test]
    fn an_expensive_scene_comes_down_to_the_target_and_stays() {
        // 60 ms at full size, 10 of them fixed: the target is met near scale 0.6.
        let mut c = Controller::new(33.3, 1.0);
        let changes = simulate(&mut c, 30.0, 10.0, 50.0, 0.05);
        assert!(!changes.is_empty());
        let s = c.scale() as f64;
        let t = 10.0 + 50.0 * s * s;
        assert!(t <= 33.3 * 1.05, "ends at {s} ({t} ms)");
        // One step up would cross the headroom: the scale is the largest that fits.
        let up = s + 1.0 / 16.0;
        assert!(10.0 + 50.0 * up * up > 33.3 * HEADROOM, "{s} could go up");
        // Settled within ten seconds and never moved again.
        assert!(changes.iter().all(|(t, _)| *t < 10.0), "{changes:?}");
    }

    #[test]
    fn changes_are_half_a_second_apart_and_never_flip_back_and_forth() {
        let mut c = Controller::new(16.0, 1.0);
        let changes = simulate(&mut c, 60.0, 2.0, 20.0, 0.15);
        for w in changes.windows(2) {
            assert!(w[1].0 - w[0].0 >= MIN_INTERVAL_S - 1e-9, "{changes:?}");
        }
        // Monotone: a controller that went down never comes back up on the same load.
        for w in changes.windows(2) {
            assert!(w[1].1 <= w[0].1, "{changes:?}");
        }
    }

    #[test]
    fn the_scale_stays_within_half_and_one() {
        // Far over budget even at half size: clamps at 0.5.
        let mut c = Controller::new(5.0, 1.0);
        simulate(&mut c, 20.0, 50.0, 100.0, 0.0);
        assert_eq!(c.scale(), 0.5);
        // Far under budget from half size: climbs to 1, and no further.
        let mut c = Controller::new(33.3, 0.5);
        let changes = simulate(&mut c, 20.0, 1.0, 2.0, 0.0);
        assert_eq!(c.scale(), 1.0);
        assert_eq!(changes.len(), 8, "{changes:?}");
        assert_eq!(Controller::new(33.3, 0.1).scale(), 0.5);
    }

    #[test]
    fn a_cheap_scene_stays_at_full_size_and_bad_times_are_ignored() {
        let mut c = Controller::new(33.3, 1.0);
        assert!(simulate(&mut c, 10.0, 1.0, 5.0, 0.2).is_empty());
        for t in [f64::NAN, f64::INFINITY, -1.0, 0.0] {
            assert_eq!(c.observe(100.0, t), None);
        }
        assert_eq!(c.scale(), 1.0);
    }
}
