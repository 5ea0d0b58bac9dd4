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
//! `plan.rs` says what is measured, `measure.rs` renders and times it, `compare.rs` measures
//! the error, `report.rs` holds the rows and writes the tables, `plots.rs` draws them; this
//! file runs them in that order.

mod compare;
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
use measure::{cameras, measure, percentile, Measured};
use plan::{knob_variants, reference_pairs, scenes, settings_for, BenchScene, Variant};
use report::today;
pub use report::{pareto, Report, Row};

/// The reference is rendered this many times larger in each direction, then averaged down.
pub const SUPERSAMPLE: u32 = 4;

#[derive(Clone, Debug)]
pub struct BenchArgs {
    /// One scene file instead of the bench's scenes.
    pub scene: Option<String>,
    pub width: u32,
    pub height: u32,
    /// Measured frames per viewpoint (after a warm-up: `measure::WARM_UP_SECONDS`).
    pub frames: u32,
    /// Few settings, the demo scene, small images: the test suite's run.
    pub quick: bool,
    pub out: PathBuf,
    pub device: DeviceOptions,
    /// Knobs applied to every run (validation=off, say).
    pub base: Vec<String>,
    /// Only these knobs (empty: every knob of each scene).
    pub knobs: Vec<String>,
}

/// Runs the bench and writes its results under `args.out`.
pub fn run(args: &BenchArgs) -> Result<Report> {
    let ctx = create_context(&args.device, Vec::new(), false)?;
    let gpu = ctx.gpu.clone();
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let frames = args.frames.max(1);
    let mut base = args.base.clone();
    if args.quick {
        // Small maps: the VSM blur is the costliest pass on a CPU rasteriser.
        base.insert(0, "shadow_size=512".into());
    }
    let args = &BenchArgs { base, ..args.clone() };
    let size = (args.width, args.height);
    let ss = if args.quick { 2 } else { SUPERSAMPLE };
    let mut rows = Vec::new();
    let plan: Vec<(BenchScene, Vec<Variant>)> = scenes(args.scene.as_deref(), args.quick)
        .into_iter()
        .map(|s| {
            let v = s
                .knobs
                .iter()
                .filter(|k| args.knobs.is_empty() || args.knobs.iter().any(|x| x == *k))
                .flat_map(|k| knob_variants(k, args.quick))
                .collect();
            (s, v)
        })
        .collect();
    // Every setting, and the reference of each scene rendered again.
    let total: usize = plan.iter().map(|(_, v)| v.len() + 1).sum();
    let mut done = 0;
    let started = Instant::now();
    for (bs, variants) in &plan {
        let base: Vec<String> = args.base.iter().chain(&bs.base).cloned().collect();
        let mut scene = Scene::load(bs.file.as_deref()).with_context(|| format!("loading {}", bs.name))?;
        if let Some(list) = bs.effects {
            scene.effects = list.split(',').filter_map(Effect::parse).collect();
        }
        let cams = cameras(&scene, &bs.views);
        let mut references: BTreeMap<String, Vec<image::RgbaImage>> = BTreeMap::new();
        for v in variants {
            let light_key: Vec<String> = v.pairs.iter().filter(|p| p.starts_with("lights=")).cloned().collect();
            let key = light_key.join(",");
            if !references.contains_key(&key) {
                let pairs = reference_pairs(&scene, &light_key, args.quick);
                let settings = settings_for(&base, &pairs, &scene)?;
                eprintln!("  reference for {} {} ({}x supersampled)", bs.name, key, ss);
                // Rendered `ss` times larger each way, then box-filtered down to size.
                let supersampled = || -> Result<(Measured, Vec<image::RgbaImage>)> {
                    let m = measure(&gpu, &scene, &settings, &cams, (size.0 * ss, size.1 * ss), frames)?;
                    let images = m.images.iter().map(|i| downsample(i, ss)).collect();
                    Ok((m, images))
                };
                let (m, images) = supersampled()?;
                if references.is_empty() {
                    // The reference itself, rendered again: its error must be exactly zero (the
                    // renderer is deterministic), and its time is what accuracy costs at most.
                    let (_, again) = supersampled()?;
                    rows.push(row_of(&bs.name, "reference", &format!("{ss}x{ss} supersampled"), &m, &images, &again));
                    done += 1;
                    progress(done, total, rows.last(), &started);
                }
                references.insert(key.clone(), images);
            }
            let settings = settings_for(&base, &v.pairs, &scene)?;
            let m = measure(&gpu, &scene, &settings, &cams, size, frames)?;
            let row = row_of(&bs.name, v.knob, &v.setting, &m, &references[&key], &m.images);
            rows.push(row);
            done += 1;
            progress(done, total, rows.last(), &started);
        }
    }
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

/// A line per setting on the terminal: the run takes minutes.
fn progress(done: usize, total: usize, row: Option<&Row>, started: &Instant) {
    let Some(row) = row else { return };
    eprintln!(
        "[{done:>3}/{total}] {:<10} {:<22} {:<14} {:9.3} ms  FLIP {:.4}  PSNR {:5.1} dB  ({:.0} s)",
        truncate(&row.scene, 10),
        row.knob,
        row.setting,
        row.gpu_frame_ms,
        row.flip,
        row.psnr_db,
        started.elapsed().as_secs_f64()
    );
}

fn truncate(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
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
