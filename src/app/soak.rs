//! `yamidama soak`: the game in a window for a long time, the way a player leaves it running,
//! while memory is watched. A replay plays on a loop (back to the title at its end, Start
//! again); between loops the driver goes through the title's settings (a new quality preset
//! rebuilds the renderer, a new resolution resizes the window, an action is rebound); during
//! play it pauses into the pause menu's settings (vsync, a volume), resizes the window and
//! minimises it. Every few seconds it samples the process's resident memory (RSS), the GPU
//! memory the allocator holds, and the validation messages so far; the samples go to
//! `soak.tsv` as they come (a soak cut short still has them), and at the end `soak.png`
//! plots them and `soak.md` sums them up. Keys go through the game's own key handling and
//! menus (`DriverAction::Key`), not around them.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};

use super::window::{play, DriverAction, Observation, PlayArgs, WindowDriver, WindowState};
use crate::game::menu::Screen;

/// What the soak does and for how long.
#[derive(Clone, Debug)]
pub struct SoakPlan {
    pub duration: Duration,
    /// Seconds between memory samples.
    pub sample_every: Duration,
    /// Where soak.tsv, soak.png and soak.md go.
    pub out: PathBuf,
}

/// One memory sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub seconds: f64,
    pub rss_bytes: u64,
    /// GPU memory in live allocations, and in the allocator's blocks (used or free).
    pub gpu_allocated_bytes: u64,
    pub gpu_reserved_bytes: u64,
    pub validation_messages: u32,
    pub frames: u64,
    pub swapchain_recreations: u64,
    pub renderers_created: u64,
    pub loops: u64,
}

/// Resident set size of this process, from /proc (None where there is no /proc).
pub fn resident_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Window sizes the soak cycles through during play (small: lavapipe renders every pixel on
/// the CPU), and the first one, which the window opens at.
const PLAY_SIZES: [(u32, u32); 3] = [(640, 360), (800, 450), (512, 288)];
pub const START_SIZE: (u32, u32) = PLAY_SIZES[0];
/// How often, during play, the soak resizes the window, minimises it, and pauses.
/// Each is due when both this much time and this many presented frames have passed since it
/// last happened: on a GPU the times rule, on lavapipe (a frame can take seconds) the frames
/// do, so that the replay still gets most of the frames and ends (a pause visit alone takes
/// some 25 frames).
const RESIZE_EVERY: (Duration, u64) = (Duration::from_secs(20), 60);
const MINIMISE_EVERY: (Duration, u64) = (Duration::from_secs(55), 150);
const PAUSE_EVERY: (Duration, u64) = (Duration::from_secs(35), 200);
/// Time between two driver keys, and frames presented between them: the menu reads the keys
/// pressed during a frame as one set, so two presses of ArrowDown in one frame would move it
/// once (on lavapipe a frame can take seconds).
const KEY_GAP: Duration = Duration::from_millis(200);
const KEY_GAP_FRAMES: u64 = 2;
/// Rows of the settings menu the soak touches (game/menu.rs: quality, resolution, vsync, a
/// volume, the first key binding).
const ROW_QUALITY: usize = 0;
const ROW_RESOLUTION: usize = 1;
const ROW_VSYNC: usize = 3;
const ROW_MUSIC: usize = 5;
const ROW_FIRST_BINDING: usize = 7;

/// What the driver found, shared with `run` (the driver itself goes into the window).
#[derive(Default)]
struct Findings {
    samples: Vec<Sample>,
    outcomes: Vec<String>,
}

struct SoakDriver {
    plan: SoakPlan,
    started: Instant,
    log: std::fs::File,
    findings: Rc<RefCell<Findings>>,
    next_sample: Duration,
    pending: VecDeque<DriverAction>,
    wait_until: Instant,
    /// No action before this many frames have been presented.
    wait_frames: u64,
    /// This visit of a settings screen has had its changes (leave it next).
    settings_done: bool,
    /// The title has had its settings visit this round (Start next).
    title_settings_done: bool,
    /// The pause menu has had its settings visit (Resume next).
    pause_settings_done: bool,
    visits: u64,
    /// When each timed action last happened: (time, frames presented then).
    last_resize: (Instant, u64),
    last_minimise: (Instant, u64),
    last_pause: (Instant, u64),
    resize_index: usize,
    /// Playing (no menu) since the last plan.
    in_play: bool,
    playing_outcome: Option<String>,
    loops: u64,
    last_state: Option<WindowState>,
    failed: Option<String>,
}

impl SoakDriver {
    fn new(plan: SoakPlan, findings: Rc<RefCell<Findings>>) -> Result<SoakDriver> {
        std::fs::create_dir_all(&plan.out).with_context(|| format!("creating {}", plan.out.display()))?;
        let path = plan.out.join("soak.tsv");
        let mut log = std::fs::File::create(&path).with_context(|| format!("creating {}", path.display()))?;
        writeln!(
            log,
            "seconds\trss_bytes\tgpu_allocated_bytes\tgpu_reserved_bytes\tvalidation_messages\tframes\tswapchain_recreations\trenderers_created\tloops"
        )?;
        let now = Instant::now();
        Ok(SoakDriver {
            plan,
            started: now,
            log,
            findings,
            next_sample: Duration::ZERO,
            pending: VecDeque::new(),
            wait_until: now,
            wait_frames: 0,
            settings_done: false,
            title_settings_done: false,
            pause_settings_done: false,
            visits: 0,
            last_resize: (now, 0),
            last_minimise: (now, 0),
            last_pause: (now, 0),
            resize_index: 0,
            in_play: false,
            playing_outcome: None,
            loops: 0,
            last_state: None,
            failed: None,
        })
    }

    fn press(&mut self, key: &'static str) {
        self.pending.push_back(DriverAction::Key(key, true));
        self.pending.push_back(DriverAction::Key(key, false));
    }

    /// Keys that move the menu's selection from `from` to `to`.
    fn select(&mut self, from: usize, to: usize) {
        let (key, n) = if to >= from { ("ArrowDown", to - from) } else { ("ArrowUp", from - to) };
        for _ in 0..n {
            self.press(key);
        }
    }

    /// On the title or the pause menu: Settings (the second row) when this menu has not had its
    /// settings visit yet (`visited`), else the first row (Start, Resume). Returns whether the
    /// visit is now done.
    fn settings_or_first_row(&mut self, selected: usize, visited: bool) -> bool {
        self.select(selected, if visited { 0 } else { 1 });
        self.press("Enter");
        !visited
    }

    /// The next keys or window actions, from what is on screen.
    fn plan_next(&mut self, state: &WindowState, now: Instant) {
        if state.menu.is_some() {
            self.in_play = false;
        }
        match state.menu {
            Some((Screen::Title, selected)) => {
                self.settings_done = false;
                self.title_settings_done = self.settings_or_first_row(selected, self.title_settings_done);
                if !self.title_settings_done {
                    // Start fades to black before play: let it.
                    self.wait_until = now + Duration::from_secs(3);
                }
            }
            Some((Screen::Settings { from_title }, selected)) => {
                if self.settings_done {
                    self.press("Escape");
                    return;
                }
                self.settings_done = true;
                self.visits += 1;
                if from_title {
                    // A new quality preset (a new renderer): one step down, back up on the next
                    // visit (medium and low: the presets above draw 4096-texel shadow maps,
                    // seconds a frame on lavapipe). The resolution one step up and back (the
                    // window resizes twice), and the first action rebound, back on the next.
                    let odd = self.visits % 2 == 1;
                    self.select(selected, ROW_QUALITY);
                    self.press(if odd { "ArrowLeft" } else { "ArrowRight" });
                    self.select(ROW_QUALITY, ROW_RESOLUTION);
                    self.press("ArrowRight");
                    self.press("ArrowLeft");
                    self.select(ROW_RESOLUTION, ROW_FIRST_BINDING);
                    self.press("Enter");
                    self.press(if odd { "KeyI" } else { "KeyW" });
                } else {
                    // Vsync (a new swapchain's present mode) and the music volume, each and back.
                    self.select(selected, ROW_VSYNC);
                    self.press("Enter");
                    self.press("Enter");
                    self.select(ROW_VSYNC, ROW_MUSIC);
                    self.press("ArrowLeft");
                    self.press("ArrowRight");
                }
                self.press("Escape");
            }
            Some((Screen::Rebind { .. }, _)) => self.press("Escape"),
            Some((Screen::Paused, selected)) => {
                self.settings_done = false;
                self.pause_settings_done = self.settings_or_first_row(selected, self.pause_settings_done);
            }
            None if state.outcome.is_none() => {
                let frames = state.frames_presented;
                let due = |last: (Instant, u64), every: (Duration, u64)| {
                    now.saturating_duration_since(last.0) >= every.0 && frames.saturating_sub(last.1) >= every.1
                };
                if !self.in_play {
                    // Back in play from a menu whose resolution is 1280x720 or more: small again.
                    self.in_play = true;
                    self.last_resize = (now, frames);
                    let (w, h) = PLAY_SIZES[self.resize_index];
                    self.pending.push_back(DriverAction::Resize(w, h));
                } else if due(self.last_minimise, MINIMISE_EVERY) {
                    self.last_minimise = (now, frames);
                    self.pending.push_back(DriverAction::ZeroSize);
                    self.pending.push_back(DriverAction::Restore);
                } else if due(self.last_resize, RESIZE_EVERY) {
                    self.last_resize = (now, frames);
                    self.resize_index = (self.resize_index + 1) % PLAY_SIZES.len();
                    let (w, h) = PLAY_SIZES[self.resize_index];
                    self.pending.push_back(DriverAction::Resize(w, h));
                } else if due(self.last_pause, PAUSE_EVERY) {
                    self.last_pause = (now, frames);
                    self.press("Escape");
                }
            }
            // The fight is over: the session fades back to the title by itself.
            None => {}
        }
    }

    fn record(&mut self, seen: &Observation, state: &WindowState) -> Result<()> {
        let stats = seen.stats.as_ref();
        let s = Sample {
            seconds: self.started.elapsed().as_secs_f64(),
            rss_bytes: resident_bytes().unwrap_or(0),
            gpu_allocated_bytes: stats.map_or(0, |s| s.gpu_memory_bytes.values().sum()),
            gpu_reserved_bytes: stats.map_or(0, |s| s.gpu_memory_reserved_bytes),
            validation_messages: seen.validation.errors + seen.validation.warnings,
            frames: state.frames_presented,
            swapchain_recreations: seen.swapchain_recreations,
            renderers_created: state.renderers_created,
            loops: self.loops,
        };
        writeln!(
            self.log,
            "{:.1}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}",
            s.seconds,
            s.rss_bytes,
            s.gpu_allocated_bytes,
            s.gpu_reserved_bytes,
            s.validation_messages,
            s.frames,
            s.swapchain_recreations,
            s.renderers_created,
            s.loops
        )?;
        self.log.flush()?;
        let minute = s.seconds / 60.0;
        let of = self.plan.duration.as_secs_f64() / 60.0;
        let left = (of - minute).max(0.0);
        eprintln!(
            "soak {minute:5.1} of {of:.1} min ({left:.1} left): RSS {:.0} MiB, GPU {:.0} MiB allocated / {:.0} MiB reserved, {} loops, {} frames, {} validation messages",
            s.rss_bytes as f64 / 1048576.0,
            s.gpu_allocated_bytes as f64 / 1048576.0,
            s.gpu_reserved_bytes as f64 / 1048576.0,
            s.loops,
            s.frames,
            s.validation_messages
        );
        self.findings.borrow_mut().samples.push(s);
        Ok(())
    }
}

impl SoakDriver {
    /// `next` at time `now` (tests give their own clock).
    fn step(&mut self, state: &WindowState, now: Instant) -> DriverAction {
        self.last_state = Some(state.clone());
        // One loop ends when the fight does.
        if state.outcome != self.playing_outcome {
            if let Some(o) = &state.outcome {
                self.loops += 1;
                eprintln!("soak: loop {} ended: {o}", self.loops);
                self.findings.borrow_mut().outcomes.push(o.clone());
            }
            self.playing_outcome = state.outcome.clone();
        }
        if self.failed.is_some() || now.saturating_duration_since(self.started) >= self.plan.duration {
            return DriverAction::Exit;
        }
        if now < self.wait_until || state.frames_presented < self.wait_frames {
            return DriverAction::Continue;
        }
        if self.pending.is_empty() {
            self.plan_next(state, now);
        }
        match self.pending.pop_front() {
            Some(action) => {
                self.wait_until = now + if action == DriverAction::ZeroSize { Duration::from_secs(2) } else { KEY_GAP };
                // Nothing is presented while minimised: only keys wait for frames.
                if matches!(action, DriverAction::Key(..)) {
                    self.wait_frames = state.frames_presented + KEY_GAP_FRAMES;
                }
                action
            }
            None => DriverAction::Continue,
        }
    }
}

impl WindowDriver for SoakDriver {
    fn next(&mut self, state: &WindowState) -> DriverAction {
        self.step(state, Instant::now())
    }

    fn wants_observation(&mut self, _state: &WindowState) -> bool {
        self.started.elapsed() >= self.next_sample
    }

    fn observe(&mut self, seen: &Observation) {
        // Between two renderers (a new quality preset) there is no GPU figure: sample on the
        // next tick instead of plotting a drop to zero.
        if seen.stats.is_none() {
            return;
        }
        self.next_sample = self.started.elapsed() + self.plan.sample_every;
        let Some(state) = self.last_state.clone() else { return };
        if let Err(e) = self.record(seen, &state) {
            eprintln!("soak: writing the samples: {e:#}");
            self.failed = Some(format!("writing the samples: {e:#}"));
        }
    }
}

/// What a soak found.
#[derive(Debug)]
pub struct SoakReport {
    pub samples: Vec<Sample>,
    pub outcomes: Vec<String>,
    /// Validation errors and warnings over the whole run, and the first few messages.
    pub validation_total: u32,
    pub validation_messages: Vec<String>,
    pub summary: String,
}

/// Loops whose outcome differs from the first loop's: a replay is deterministic, so every
/// loop must end the same, to the tick and the hit point.
pub fn diverged_loops(outcomes: &[String]) -> usize {
    outcomes.iter().filter(|o| Some(*o) != outcomes.first()).count()
}

/// Median of `values` (0 when empty).
fn median(mut values: Vec<f64>) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// The figures docs/perf.md quotes: medians over the first and the last tenth of the run (the
/// first minute excluded: caches fill while the game starts), and the peaks.
pub fn summarize(samples: &[Sample], outcomes: &[String], validation_total: u32, device: &str) -> String {
    let mib = |b: f64| b / 1048576.0;
    let end = samples.last().map_or(0.0, |s| s.seconds);
    let settled: Vec<&Sample> = samples.iter().filter(|s| s.seconds >= 60.0_f64.min(end / 2.0)).collect();
    let tenth = (settled.len() / 10).max(1);
    let first = &settled[..tenth.min(settled.len())];
    let last = &settled[settled.len().saturating_sub(tenth)..];
    let med = |set: &[&Sample], f: fn(&Sample) -> u64| median(set.iter().map(|s| f(s) as f64).collect());
    let peak = |f: fn(&Sample) -> u64| samples.iter().map(f).max().unwrap_or(0) as f64;
    let diverged = diverged_loops(outcomes);
    let last_sample = samples.last();
    let mut out = String::new();
    out += &format!("# Soak: {:.1} minutes on {device}\n\n", end / 60.0);
    out += &match outcomes.first() {
        None => "- loops: none finished\n".to_string(),
        Some(first) if diverged == 0 => format!("- loops: {}, each `{first}`\n", outcomes.len()),
        Some(first) => format!(
            "- loops: {}, {diverged} of them unlike the first (`{first}`): the replay diverged\n",
            outcomes.len()
        ),
    };
    out += &format!(
        "- frames: {}, swapchains made: {}, renderers made: {}\n",
        last_sample.map_or(0, |s| s.frames),
        last_sample.map_or(0, |s| s.swapchain_recreations),
        last_sample.map_or(0, |s| s.renderers_created)
    );
    out += &format!("- validation messages: {validation_total}\n");
    out += &format!("- samples: {} (one every few seconds)\n\n", samples.len());
    out += "| | first tenth (median) | last tenth (median) | peak |\n|---|---|---|---|\n";
    for (name, f) in [
        ("RSS (MiB)", (|s: &Sample| s.rss_bytes) as fn(&Sample) -> u64),
        ("GPU allocated (MiB)", |s: &Sample| s.gpu_allocated_bytes),
        ("GPU reserved (MiB)", |s: &Sample| s.gpu_reserved_bytes),
    ] {
        out += &format!("| {name} | {:.1} | {:.1} | {:.1} |\n", mib(med(first, f)), mib(med(last, f)), mib(peak(f)));
    }
    out
}

/// Plays the soak, writes soak.tsv, soak.png and soak.md under the plan's folder.
pub fn run(args: PlayArgs, plan: SoakPlan) -> Result<SoakReport> {
    let out = plan.out.clone();
    let findings = Rc::new(RefCell::new(Findings::default()));
    eprintln!(
        "soak: {:.1} minutes of the game in a window, the replay on a loop; a line and a sample in {} every {:.0} s",
        plan.duration.as_secs_f64() / 60.0,
        out.join("soak.tsv").display(),
        plan.sample_every.as_secs_f64()
    );
    let driver = SoakDriver::new(plan, findings.clone())?;
    let report = play(args, Some(Box::new(driver)))?;
    let Findings { samples, outcomes } = std::mem::take(&mut *findings.borrow_mut());
    let stats = report.stats.as_ref();
    let device = stats.map_or("an unknown device".to_string(), |s| s.device.name.clone());
    let validation_total = stats.map_or(0, |s| s.validation.errors + s.validation.warnings);
    eprintln!("soak: done; writing soak.md and soak.png");
    let summary = summarize(&samples, &outcomes, validation_total, &device);
    std::fs::write(out.join("soak.md"), &summary)
        .with_context(|| format!("writing {}", out.join("soak.md").display()))?;
    plot(&out.join("soak.png"), &samples, &device)?;
    Ok(SoakReport { samples, outcomes, validation_total, validation_messages: report.validation_messages, summary })
}

/// RSS and GPU memory (MiB) against minutes.
pub fn plot(path: &Path, samples: &[Sample], device: &str) -> Result<()> {
    let series = |f: fn(&Sample) -> u64| -> Vec<(f64, f64)> {
        samples.iter().map(|s| (s.seconds / 60.0, f(s) as f64 / 1048576.0)).collect()
    };
    super::plot::line_plot(
        path,
        "Soak: memory over time",
        &format!("minutes (on {device})"),
        "MiB",
        &[
            ("RSS", series(|s| s.rss_bytes)),
            ("GPU allocated", series(|s| s.gpu_allocated_bytes)),
            ("GPU reserved", series(|s| s.gpu_reserved_bytes)),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(seconds: f64, rss_mib: u64) -> Sample {
        Sample {
            seconds,
            rss_bytes: rss_mib << 20,
            gpu_allocated_bytes: 10 << 20,
            gpu_reserved_bytes: 20 << 20,
            validation_messages: 0,
            frames: seconds as u64 * 10,
            swapchain_recreations: 3,
            renderers_created: 2,
            loops: 0,
        }
    }

    #[test]
    fn the_summary_compares_the_first_and_last_tenth_after_the_first_minute() {
        // RSS grows by 1 MiB a minute from 100 MiB; samples every 5 s for 20 minutes.
        let samples: Vec<Sample> = (0..=240).map(|i| sample(i as f64 * 5.0, 100 + i / 12)).collect();
        let text = summarize(&samples, &["outcome: victory".into(), "outcome: death".into()], 0, "lavapipe");
        assert_eq!(diverged_loops(&["a".into(), "a".into(), "b".into()]), 1);
        let deaths: Vec<String> = std::iter::repeat_n("outcome: death".to_string(), 3).collect();
        assert!(summarize(&samples, &deaths, 0, "x").contains("- loops: 3, each `outcome: death`"));
        assert!(text.contains("20.0 minutes on lavapipe"), "{text}");
        assert!(text.contains("2, 1 of them unlike the first (`outcome: victory`): the replay diverged"), "{text}");
        // Settled samples run from minute 1 to 20 (229 of them); a tenth is 22, whose medians
        // are at about minutes 1.9 and 19.1.
        assert!(text.contains("| RSS (MiB) | 101.0 | 119.0 | 120.0 |"), "{text}");
    }

    /// The driver's actions for one look at `state`, one a second of a made-up clock, until
    /// its queue is empty (the real screen would have changed by then).
    fn actions(d: &mut SoakDriver, state: &mut WindowState, clock: &mut Instant) -> Vec<DriverAction> {
        let mut out = Vec::new();
        for _ in 0..64 {
            *clock += Duration::from_secs(1);
            state.frames_presented += 1;
            match d.step(state, *clock) {
                DriverAction::Continue => {}
                a => out.push(a),
            }
            if d.pending.is_empty() && !out.is_empty() {
                break;
            }
        }
        out
    }

    fn keys(list: &[&'static str]) -> Vec<DriverAction> {
        list.iter().flat_map(|k| [DriverAction::Key(k, true), DriverAction::Key(k, false)]).collect()
    }

    #[test]
    fn the_driver_goes_through_the_title_settings_then_starts_and_resizes_in_play() {
        let dir = std::env::temp_dir().join(format!("yamidama-soak-test-{}", std::process::id()));
        let plan =
            SoakPlan { duration: Duration::from_secs(3600), sample_every: Duration::from_secs(5), out: dir.clone() };
        let mut d = SoakDriver::new(plan, Rc::default()).unwrap();
        let mut clock = d.started;
        let mut state = WindowState {
            tick: 0,
            frames_presented: 0,
            paused: false,
            size: START_SIZE,
            menu: Some((Screen::Title, 0)),
            outcome: None,
            renderers_created: 1,
        };
        assert_eq!(actions(&mut d, &mut state, &mut clock), keys(&["ArrowDown", "Enter"]));
        state.menu = Some((Screen::Settings { from_title: true }, 0));
        let mut want = keys(&["ArrowLeft", "ArrowDown", "ArrowRight", "ArrowLeft"]);
        want.extend(keys(&["ArrowDown"; 6]));
        want.extend(keys(&["Enter", "KeyI", "Escape"]));
        assert_eq!(actions(&mut d, &mut state, &mut clock), want);
        state.menu = Some((Screen::Title, 1));
        assert_eq!(actions(&mut d, &mut state, &mut clock), keys(&["ArrowUp", "Enter"]));
        // In play: at once a resize to a small window, then the timed actions.
        state.menu = None;
        assert_eq!(actions(&mut d, &mut state, &mut clock), vec![DriverAction::Resize(START_SIZE.0, START_SIZE.1)]);
        let first: Vec<DriverAction> = (0..30)
            .filter_map(|_| {
                clock += Duration::from_secs(1);
                state.frames_presented += 10;
                Some(d.step(&state, clock)).filter(|a| *a != DriverAction::Continue)
            })
            .collect();
        // Every one of them was due (55 s and 200 frames have passed): a minimise and restore, a
        // pause, and the next size.
        let resize = DriverAction::Resize(PLAY_SIZES[1].0, PLAY_SIZES[1].1);
        for want in [DriverAction::ZeroSize, DriverAction::Restore, DriverAction::Key("Escape", true), resize] {
            assert!(first.contains(&want), "{want:?} missing from {first:?}");
        }
        // The fight's end is a loop, counted once however long the outcome stays on screen.
        state.outcome = Some("outcome: victory time=70.0s hp=40".into());
        for _ in 0..5 {
            clock += Duration::from_secs(1);
            state.frames_presented += 1;
            d.step(&state, clock);
        }
        assert_eq!(d.loops, 1);
        assert_eq!(d.findings.borrow().outcomes.len(), 1);
        // Past the soak's duration, it exits.
        assert_eq!(d.step(&state, d.started + Duration::from_secs(3601)), DriverAction::Exit);
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn the_plot_is_written_even_with_odd_samples() {
        let path = std::env::temp_dir().join(format!("yamidama-soak-plot-{}.png", std::process::id()));
        let mut samples: Vec<Sample> = (0..50).map(|i| sample(i as f64 * 5.0, 100 + i)).collect();
        samples[7].seconds = f64::NAN;
        plot(&path, &samples, "lavapipe").unwrap();
        let img = image::open(&path).unwrap();
        assert_eq!((img.width(), img.height()), (900, 560));
        plot(&path, &[], "lavapipe").unwrap();
        let _ = std::fs::remove_file(path);
    }

    #[test]
    fn resident_memory_is_read_from_proc() {
        let rss = resident_bytes().expect("/proc/self/status has VmRSS on Linux");
        assert!(rss > 1 << 20 && rss < 64 << 30, "{rss}");
    }
}
