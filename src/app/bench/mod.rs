//! `yamidama bench`: what every quality knob costs in time and how far it is from the reference.
//!
//! For each scene of the bench (the fortress; the courtyard's figures for shadows; the built-in
//! demo with `--quick`), each knob and each of its settings, the renderer draws a fixed set of
//! viewpoints, `frames` frames each after a warm-up, and records:
//! - time: per-pass GPU medians and the frame's median with its 10th-90th percentile spread
//!   (timestamps), and the CPU frame time;
//! - error: the last frame of each viewpoint against the reference, the most accurate setting of
//!   every knob rendered at `SUPERSAMPLE` times the size in each direction and box-filtered down
//!   (so aliasing counts as error): FLIP (NVIDIA's perceptual metric, the `nv-flip` crate), PSNR,
//!   and the worst 32x32 tile's mean FLIP;
//! - memory: the GPU memory of the targets and maps the setting needs.
//!
//! Knobs that change what is drawn (the light count) are compared with a reference of the same
//! content. Results: `DIR/bench.json`, `DIR/bench.md` and plots.
//!
//! `plan.rs` says what is measured and in which steps, `eta.rs` estimates the time they have
//! left, `measure.rs` renders and times them, `compare.rs` measures the error, `report.rs`
//! holds the rows and writes the tables, `plots.rs` draws them; this file runs them in that
//! order.

mod compare;
mod eta;
mod measure;
mod plan;
mod plots;
mod report;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, Result};

use super::{create_context, DeviceOptions};
use crate::scene::{Effect, Scene};
use compare::{compare, downsample};
use eta::Eta;
use measure::{cameras, measure, percentile, Measured, WARM_UP, WARM_UP_SECONDS};
pub use plan::Step;
use plan::{
    knob_variants, light_pairs, reference_pairs, scenes, settings_for, step_of, tasks, BenchScene, Shape, Task, Variant,
};
use report::today;
pub use report::{pareto, Report, Row};

/// The reference is rendered this many times larger in each direction, then averaged down.
pub const SUPERSAMPLE: u32 = 4;
/// `--quick`: its supersampling, and its size and measured frames when none are given. The
/// size bounds what the run costs on any driver: the largest image it renders is the
/// reference's 320x180, with 256 brute-force lights at most (`tests/bench.rs` checks the plan).
/// About half a minute on lavapipe with 2 cores (docs/bench/README.md).
pub const QUICK_SUPERSAMPLE: u32 = 2;
pub const QUICK_SIZE: (u32, u32) = (160, 90);
pub const QUICK_FRAMES: u32 = 3;

#[derive(Clone, Debug)]
pub struct BenchArgs {
    /// One scene file instead of the bench's scenes.
    pub scene: Option<String>,
    pub width: u32,
    pub height: u32,
    /// Measured frames per viewpoint (after a warm-up: `measure::WARM_UP_SECONDS`).
    pub frames: u32,
    /// Few settings, the demo scene, small shadow maps, 2x2 supersampling: the test suite's run.
    pub quick: bool,
    pub out: PathBuf,
    pub device: DeviceOptions,
    /// Knobs applied to every run (validation=off, say).
    pub base: Vec<String>,
    /// Only these knobs (empty: every knob of each scene).
    pub knobs: Vec<String>,
}

/// A scene of the run with its steps, and the pairs every step of it starts from.
struct ScenePlan {
    scene: BenchScene,
    base: Vec<String>,
    tasks: Vec<Task>,
}

fn supersample(quick: bool) -> u32 {
    if quick {
        QUICK_SUPERSAMPLE
    } else {
        SUPERSAMPLE
    }
}

fn scene_plans(args: &BenchArgs) -> Vec<ScenePlan> {
    let mut run_base = args.base.clone();
    if args.quick {
        // Small maps: the VSM blur is the costliest pass on a CPU rasteriser.
        run_base.insert(0, "shadow_size=512".into());
    }
    scenes(args.scene.as_deref(), args.quick)
        .into_iter()
        .map(|scene| {
            let variants: Vec<Variant> = scene
                .knobs
                .iter()
                .filter(|k| args.knobs.is_empty() || args.knobs.iter().any(|x| x == *k))
                .flat_map(|k| knob_variants(k, args.quick))
                .collect();
            let base = run_base.iter().chain(&scene.base).cloned().collect();
            ScenePlan { tasks: tasks(&variants), base, scene }
        })
        // A scene none of the chosen knobs is measured on is not even loaded.
        .filter(|p| !p.tasks.is_empty())
        .collect()
}

/// What a run of `args` will render, step by step (references included), in order.
pub fn plan(args: &BenchArgs) -> Vec<Step> {
    let shape = Shape {
        size: (args.width, args.height),
        ss: supersample(args.quick),
        frames: args.frames.max(1),
        warm_up: WARM_UP,
        warm_up_seconds: WARM_UP_SECONDS,
    };
    let plans = scene_plans(args);
    plans.iter().flat_map(|p| p.tasks.iter().map(|t| step_of(t, &p.scene, &p.base, &shape))).collect()
}

/// Runs the bench and writes its results under `args.out`.
pub fn run(args: &BenchArgs) -> Result<Report> {
    let ctx = create_context(&args.device, Vec::new(), false)?;
    let gpu = ctx.gpu.clone();
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let frames = args.frames.max(1);
    let size = (args.width, args.height);
    let ss = supersample(args.quick);
    let plans = scene_plans(args);
    let steps = plan(args);
    eprintln!(
        "bench: {} steps on {} scene(s), {}x{}, {frames} measured frame(s) a viewpoint, references {ss}x{ss} supersampled, on {}",
        steps.len(),
        plans.len(),
        size.0,
        size.1,
        gpu.info.name
    );
    let mut progress = Progress::new(steps);
    let mut rows = Vec::new();
    for sp in &plans {
        let bs = &sp.scene;
        let mut scene = Scene::load(bs.file.as_deref()).with_context(|| format!("loading {}", bs.name))?;
        if let Some(list) = bs.effects {
            scene.effects = list.split(',').filter_map(Effect::parse).collect();
        }
        let cams = cameras(&scene, &bs.views);
        let mut references: BTreeMap<String, Vec<image::RgbaImage>> = BTreeMap::new();
        for task in &sp.tasks {
            progress.begin();
            match task {
                Task::Reference { lights, timed } => {
                    let pairs = reference_pairs(&scene, lights, args.quick);
                    let settings = settings_for(&sp.base, &pairs, &scene)?;
                    // Rendered `ss` times larger each way, then box-filtered down to size.
                    let supersampled = |warm_up: bool| -> Result<(Measured, Vec<image::RgbaImage>)> {
                        let big = (size.0 * ss, size.1 * ss);
                        let m = measure(&gpu, &scene, &settings, &cams, big, frames, warm_up)?;
                        let images = m.images.iter().map(|i| downsample(i, ss)).collect();
                        Ok((m, images))
                    };
                    let (m, images) = supersampled(*timed)?;
                    if *timed {
                        // The reference itself, rendered again: its error must be exactly zero (the
                        // renderer is deterministic), and its time is what accuracy costs at most.
                        let (_, again) = supersampled(false)?;
                        let setting = format!("{ss}x{ss} supersampled");
                        rows.push(row_of(&bs.name, "reference", &setting, &m, &images, &again));
                        progress.result(rows.last());
                    }
                    references.insert(lights.join(","), images);
                }
                Task::Setting(v) => {
                    let key = light_pairs(&v.pairs).join(",");
                    let refs = references.get(&key).context("bug: a setting planned before its reference")?;
                    let settings = settings_for(&sp.base, &v.pairs, &scene)?;
                    let m = measure(&gpu, &scene, &settings, &cams, size, frames, true)?;
                    rows.push(row_of(&bs.name, v.knob, &v.setting, &m, refs, &m.images));
                    progress.result(rows.last());
                }
            }
            progress.end();
        }
    }
    eprintln!("bench: measured in {}", duration(progress.started.elapsed().as_secs_f64()));
    let report = Report {
        device: gpu.info.name.clone(),
        driver: gpu.info.driver.clone(),
        date: today(),
        size: [size.0, size.1],
        frames,
        supersample: ss,
        quick: args.quick,
        validation_errors: 0,
        validation_warnings: 0,
        rows,
    };
    drop(gpu);
    let counters = ctx.counters.clone();
    drop(ctx);
    let counts = counters.counts();
    let report = Report { validation_errors: counts.errors, validation_warnings: counts.warnings, ..report };
    write_outputs(&args.out, &report)?;
    Ok(report)
}

/// A row from a setting's measurements and its images against the reference's.
fn row_of(
    scene: &str,
    knob: &str,
    setting: &str,
    m: &Measured,
    refs: &[image::RgbaImage],
    images: &[image::RgbaImage],
) -> Row {
    let (mut flip, mut psnr, mut worst) = (0.0, 0.0, 0.0f64);
    for (r, t) in refs.iter().zip(images) {
        let (f, p, w) = compare(r, t);
        flip += f;
        psnr += p;
        worst = worst.max(w);
    }
    let n = refs.len().max(1) as f64;
    Row {
        scene: scene.to_string(),
        knob: knob.to_string(),
        setting: setting.to_string(),
        passes: m.passes.iter().map(|(k, s)| (k.clone(), percentile(s, 0.5))).collect(),
        gpu_frame_ms: percentile(&m.frames, 0.5),
        gpu_frame_p10_ms: percentile(&m.frames, 0.1),
        gpu_frame_p90_ms: percentile(&m.frames, 0.9),
        cpu_frame_ms: percentile(&m.cpu, 0.5),
        flip: flip / n,
        psnr_db: psnr / n,
        worst_tile_flip: worst,
        memory_bytes: m.memory,
        passes_p10: m.passes.iter().map(|(k, s)| (k.clone(), percentile(s, 0.1))).collect(),
    }
}

/// Lines on stderr, as the run takes minutes to hours: before each step, what it renders and
/// the time left, each step's least warm-up time plus what the finished steps' times say the
/// rest of it costs (`eta.rs`).
struct Progress {
    steps: Vec<Step>,
    /// The step being run, and when it began.
    next: usize,
    step_started: Instant,
    started: Instant,
    eta: Eta,
}

fn parts(step: &Step) -> eta::Parts {
    [step.renders as f64, step.frames_drawn(), step.work()]
}

impl Progress {
    fn new(steps: Vec<Step>) -> Progress {
        let now = Instant::now();
        Progress { steps, next: 0, step_started: now, started: now, eta: Eta::default() }
    }

    fn begin(&mut self) {
        self.step_started = Instant::now();
        // The steps are the plan's, one for each task run: none missing but for a bug.
        let Some(step) = self.steps.get(self.next) else { return };
        let left = &self.steps[self.next..];
        let eta = match self.eta.predict(left.iter().map(parts)) {
            Some(t) => format!("about {} left", duration(t + left.iter().map(|s| s.warm_up_seconds).sum::<f64>())),
            None => "estimating the time left".to_string(),
        };
        let n = self.steps.len();
        let width = n.to_string().len();
        eprintln!(
            "[{:>width$}/{n}] {}: {} {}, {} view(s) at {}x{} ({} elapsed, {eta})",
            self.next + 1,
            short(&step.scene),
            step.knob,
            step.setting,
            step.views,
            step.size.0,
            step.size.1,
            duration(self.started.elapsed().as_secs_f64()),
        );
    }

    /// The step is done: its time goes into the estimate.
    fn end(&mut self) {
        let Some(step) = self.steps.get(self.next) else { return };
        self.eta.record(parts(step), self.step_started.elapsed().as_secs_f64() - step.warm_up_seconds);
        self.next += 1;
    }

    /// A finished row's figures.
    fn result(&self, row: Option<&Row>) {
        let Some(row) = row else { return };
        eprintln!("    {:.3} ms GPU a frame, FLIP {:.4}, PSNR {:.1} dB", row.gpu_frame_ms, row.flip, row.psnr_db);
    }
}

/// A scene's name without its explanation in brackets.
fn short(name: &str) -> &str {
    name.split(" (").next().unwrap_or(name)
}

/// Seconds as "42 s", "3 min 05 s" or "1 h 20 min".
fn duration(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    match s {
        0..60 => format!("{s} s"),
        60..3600 => format!("{} min {:02} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, s % 3600 / 60),
    }
}

/// Writes bench.md and the plots again from a run's bench.json (into `out`).
pub fn replot(json: &Path, out: &Path) -> Result<Report> {
    let report = report::read(json)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    write_outputs(out, &report)?;
    Ok(report)
}

fn write_outputs(dir: &Path, report: &Report) -> Result<()> {
    report::write(dir, report)?;
    plots::write_plots(dir, report)
}
