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
//! content. Results: `DIR/bench.json`, `DIR/bench.md` and plots (`plot.rs`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context as _, Result};
use serde::{Deserialize, Serialize};

use super::{create_context, DeviceOptions};
use crate::render::frame_data::{Camera, View};
use crate::render::{OutputKind, Renderer, RendererOptions};
use crate::scene::{Effect, Scene};
use crate::settings::Settings;

/// The reference is rendered this many times larger in each direction, then averaged down.
pub const SUPERSAMPLE: u32 = 4;
/// Point lights in the bench's many-lights scene.
const STRESS_LIGHTS: usize = 1024;
/// Edge of the tiles whose mean FLIP gives the worst-tile figure.
const TILE: u32 = 32;

#[derive(Clone, Debug)]
pub struct BenchArgs {
    /// One scene file instead of the bench's scenes.
    pub scene: Option<String>,
    pub width: u32,
    pub height: u32,
    /// Measured frames per viewpoint (after `WARM_UP` more).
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

/// Warm-up before each viewpoint's measured frames: at least this many frames...
const WARM_UP: u32 = 2;
/// ...and at least this long, so that a fast GPU has raised its clocks and filled its caches
/// (with a fixed two frames, H100 medians of short runs landed on the slow first frames).
const WARM_UP_SECONDS: f64 = 0.5;
/// ...but never more frames than this (a slow rasteriser has warmed up long before).
const WARM_UP_MAX: u32 = 240;

/// One setting of one knob: the `--set` pairs that make it.
#[derive(Clone, Debug)]
struct Variant {
    knob: &'static str,
    setting: String,
    pairs: Vec<String>,
}

fn variant(knob: &'static str, setting: impl Into<String>, pairs: &[&str]) -> Variant {
    Variant { knob, setting: setting.into(), pairs: pairs.iter().map(|s| s.to_string()).collect() }
}

/// A scene of the bench: what it loads, its viewpoints (eye, target) and the knobs it varies.
struct BenchScene {
    name: String,
    file: Option<String>,
    /// Effects in place of the scene's own (the demo has only the sky).
    effects: Option<&'static str>,
    views: Vec<([f32; 3], [f32; 3])>,
    knobs: Vec<&'static str>,
    /// `--set` pairs of every run of this scene (its reference included), before the knob's own.
    base: Vec<String>,
}

const ALL_KNOBS: &[&str] = &[
    "lights",
    "lights (brute force)",
    "tile",
    "culling",
    "position",
    "shadow_size",
    "shadow_moments",
    "shadow_blur",
    "shadow_filter",
    "fxaa",
    "bloom_levels",
    "ibl",
    "diffuse",
    "quality",
];

fn knob_variants(knob: &str, quick: bool) -> Vec<Variant> {
    let pick = |all: &[&'static str], few: &[&'static str]| -> Vec<&'static str> {
        if quick {
            few.to_vec()
        } else {
            all.to_vec()
        }
    };
    match knob {
        "lights" | "lights (brute force)" => {
            let brute = knob != "lights";
            let few: &[&'static str] = if brute { &["64", "4096"] } else { &["64", "256"] };
            pick(&["64", "256", "1024", "4096"], few)
                .into_iter()
                .map(|n| {
                    let l = format!("lights={n}");
                    let c = if brute { "culling=none" } else { "culling=tiled" };
                    Variant {
                        knob: if brute { "lights (brute force)" } else { "lights" },
                        setting: n.into(),
                        pairs: vec![l, c.into()],
                    }
                })
                .collect()
        }
        "tile" => pick(&["8", "16", "32"], &["8", "16"])
            .into_iter()
            .map(|t| variant("tile", t, &[&format!("tile={t}")]))
            .collect(),
        "culling" => pick(&["tiled", "planes", "none"], &["tiled", "none"])
            .into_iter()
            .map(|c| variant("culling", c, &[&format!("culling={c}")]))
            .collect(),
        "position" => {
            ["reconstructed", "stored"].iter().map(|p| variant("position", *p, &[&format!("position={p}")])).collect()
        }
        "shadow_size" => pick(&["512", "1024", "2048", "4096"], &["512", "2048"])
            .into_iter()
            .map(|s| variant("shadow_size", s, &[&format!("shadow_size={s}")]))
            .collect(),
        "shadow_moments" => {
            ["32", "16"].iter().map(|b| variant("shadow_moments", *b, &[&format!("shadow_moments={b}")])).collect()
        }
        "shadow_blur" => pick(&["0", "2", "4", "8"], &["0", "4"])
            .into_iter()
            .map(|r| variant("shadow_blur", r, &[&format!("shadow_blur={r}")]))
            .collect(),
        "shadow_filter" => pick(&["vsm", "hard", "pcf2", "pcf5"], &["vsm", "pcf2"])
            .into_iter()
            .map(|f| variant("shadow_filter", f, &[&format!("shadow_filter={f}")]))
            .collect(),
        "fxaa" => {
            let mut v = vec![Variant { knob: "fxaa", setting: "off".into(), pairs: vec!["-fxaa".into()] }];
            for p in pick(&["low", "medium", "high"], &["medium"]) {
                v.push(variant("fxaa", p, &["+fxaa", &format!("fxaa={p}")]));
            }
            v
        }
        "bloom_levels" => pick(&["3", "6", "8"], &["3", "6"])
            .into_iter()
            .map(|l| variant("bloom_levels", l, &[&format!("bloom_levels={l}")]))
            .collect(),
        "ibl" => ["prefiltered", "mip"].iter().map(|m| variant("ibl", *m, &[&format!("ibl={m}")])).collect(),
        "diffuse" => ["burley", "lambert"].iter().map(|d| variant("diffuse", *d, &[&format!("diffuse={d}")])).collect(),
        "quality" => crate::settings::QUALITY_PRESETS
            .iter()
            .map(|(q, _)| variant("quality", *q, &[&format!("quality={q}")]))
            .collect(),
        _ => Vec::new(),
    }
}

fn scenes(args: &BenchArgs) -> Vec<BenchScene> {
    if let Some(file) = &args.scene {
        return vec![BenchScene {
            name: file.clone(),
            file: Some(file.clone()),
            effects: None,
            views: Vec::new(),
            knobs: ALL_KNOBS.to_vec(),
            base: Vec::new(),
        }];
    }
    if args.quick {
        return vec![BenchScene {
            name: "demo".into(),
            file: None,
            effects: Some("sky,shadows,bloom,ibl"),
            views: Vec::new(),
            knobs: vec!["lights", "lights (brute force)", "culling", "shadow_filter", "fxaa", "ibl"],
            base: Vec::new(),
        }];
    }
    // The project's scenes: from the working directory (a packaged run), else the source tree.
    let root = if Path::new("assets/scenes/fortress.toml").exists() {
        "assets/scenes".to_string()
    } else {
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes").to_string()
    };
    vec![
        BenchScene {
            name: "fortress".into(),
            file: Some(format!("{root}/fortress.toml")),
            effects: None,
            views: vec![
                ([0.0, 2.2, -3.0], [1.5, 2.6, -30.0]), // the first hall
                ([0.0, 2.0, 12.0], [0.0, 2.5, -5.0]),  // the courtyard and the gate
            ],
            knobs: ALL_KNOBS.iter().copied().filter(|k| !k.starts_with("shadow_")).collect(),
            base: Vec::new(),
        },
        // The stress case for light culling: the fortress with 1024 point lights (its own, then
        // placed deterministically over its bounds), seen from above so most tiles hold many.
        BenchScene {
            name: format!("many-lights (the fortress with {STRESS_LIGHTS} lights)"),
            file: Some(format!("{root}/fortress.toml")),
            effects: None,
            views: vec![
                ([0.0, 14.0, 26.0], [0.0, 0.0, -4.0]),  // over the courtyard towards the halls
                ([8.0, 9.0, -6.0], [-2.0, 0.0, -24.0]), // down into the first hall
            ],
            knobs: vec!["tile", "culling", "position", "diffuse", "quality"],
            base: vec![format!("lights={STRESS_LIGHTS}")],
        },
        BenchScene {
            name: "shadows (the courtyard's figures)".into(),
            file: Some(format!("{root}/showcase.toml")),
            effects: None,
            views: vec![([1.2, 2.4, 21.5], [0.4, 1.6, 14.0]), ([-4.0, 1.8, 19.0], [1.0, 1.0, 14.0])],
            knobs: vec!["shadow_size", "shadow_moments", "shadow_blur", "shadow_filter"],
            base: Vec::new(),
        },
    ]
}

/// The reference's settings: the most accurate of every knob. FXAA is off (supersampling
/// anti-aliases); the shadow test is hard at 4096 texels (exact for the point-like sun once
/// supersampled); bloom gets two more levels to cover the same screen fraction at 4x the size.
fn reference_pairs(scene: &Scene, light_pairs: &[String], quick: bool) -> Vec<String> {
    let effects: Vec<&str> = scene.effects.iter().filter(|e| **e != Effect::Fxaa).map(|e| e.name()).collect();
    let mut p = vec![
        format!("effects={}", effects.join(",")),
        "culling=none".into(),
        "position=stored".into(),
        format!("shadow_size={}", if quick { 2048 } else { 4096 }),
        "shadow_filter=hard".into(),
        "bloom_levels=8".into(),
        "ibl=prefiltered".into(),
        "diffuse=burley".into(),
    ];
    p.extend(light_pairs.iter().filter(|x| x.starts_with("lights=")).cloned());
    p
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    pub scene: String,
    pub knob: String,
    pub setting: String,
    /// Median GPU ms per pass over every measured frame of every viewpoint.
    pub passes: BTreeMap<String, f64>,
    pub gpu_frame_ms: f64,
    /// 10th and 90th percentiles of the frame's GPU time.
    pub gpu_frame_p10_ms: f64,
    pub gpu_frame_p90_ms: f64,
    pub cpu_frame_ms: f64,
    /// Mean FLIP over the viewpoints (0 = identical to the reference, 1 = as different as can be).
    pub flip: f64,
    pub psnr_db: f64,
    /// The worst 32x32 tile's mean FLIP, over every viewpoint.
    pub worst_tile_flip: f64,
    /// GPU memory of targets and maps (render_targets, shadow_maps, bloom, environment).
    pub memory_bytes: u64,
    /// 10th percentile GPU ms per pass (the least disturbed frames).
    pub passes_p10: BTreeMap<String, f64>,
}

#[derive(Serialize, Deserialize)]
pub struct Report {
    pub device: String,
    pub driver: String,
    pub date: String,
    pub size: [u32; 2],
    pub frames: u32,
    pub supersample: u32,
    pub quick: bool,
    /// Validation messages over the whole run (0 when validation was off).
    pub validation_errors: u32,
    pub validation_warnings: u32,
    pub rows: Vec<Row>,
}

/// What one run of a setting over the scene's viewpoints gives.
struct Measured {
    images: Vec<image::RgbaImage>,
    passes: BTreeMap<String, Vec<f64>>,
    frames: Vec<f64>,
    cpu: Vec<f64>,
    memory: u64,
}

fn percentile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let i = ((s.len() - 1) as f64 * q).round() as usize;
    s[i]
}

fn cameras(scene: &Scene, views: &[([f32; 3], [f32; 3])]) -> Vec<Camera> {
    if views.is_empty() {
        return vec![Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees)];
    }
    views.iter().map(|(e, t)| Camera::looking_at((*e).into(), (*t).into(), scene.camera.fov_y_degrees)).collect()
}

fn measure(
    gpu: &std::sync::Arc<crate::vk::Gpu>,
    scene: &Scene,
    settings: &Settings,
    cams: &[Camera],
    size: (u32, u32),
    frames: u32,
) -> Result<Measured> {
    let mut scene = scene.clone();
    settings.apply_to_scene(&mut scene);
    let mut r = Renderer::new(
        gpu,
        &scene,
        RendererOptions {
            width: size.0,
            height: size.1,
            output: OutputKind::Offscreen,
            view: View::Lit,
            settings: settings.clone(),
        },
    )
    .context("creating the renderer")?;
    let mut m =
        Measured { images: Vec::new(), passes: BTreeMap::new(), frames: Vec::new(), cpu: Vec::new(), memory: 0 };
    for cam in cams {
        let warm = Instant::now();
        let mut warmed = 0;
        while warmed < WARM_UP || (warm.elapsed().as_secs_f64() < WARM_UP_SECONDS && warmed < WARM_UP_MAX) {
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

fn srgb_to_linear(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let s = if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

/// Box-filters an image `factor` times smaller in each direction, averaging in linear light.
pub fn downsample(img: &image::RgbaImage, factor: u32) -> image::RgbaImage {
    let (w, h) = (img.width() / factor, img.height() / factor);
    let lut: Vec<f32> = (0..=255u8).map(srgb_to_linear).collect();
    image::RgbaImage::from_fn(w, h, |x, y| {
        let mut acc = [0.0f32; 3];
        for dy in 0..factor {
            for dx in 0..factor {
                let p = img.get_pixel(x * factor + dx, y * factor + dy);
                for c in 0..3 {
                    acc[c] += lut[p.0[c] as usize];
                }
            }
        }
        let n = (factor * factor) as f32;
        image::Rgba([linear_to_srgb(acc[0] / n), linear_to_srgb(acc[1] / n), linear_to_srgb(acc[2] / n), 255])
    })
}

/// (mean FLIP, PSNR in dB, worst tile's mean FLIP) of `test` against `reference`.
pub fn compare(reference: &image::RgbaImage, test: &image::RgbaImage) -> (f64, f64, f64) {
    let (w, h) = reference.dimensions();
    let rgb = |img: &image::RgbaImage| -> Vec<u8> { img.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2]]).collect() };
    let (a, b) = (rgb(reference), rgb(test));
    let mse = a.iter().zip(&b).map(|(x, y)| (*x as f64 - *y as f64).powi(2)).sum::<f64>() / a.len().max(1) as f64;
    let psnr = if mse <= 0.0 { 99.0 } else { (10.0 * (255.0f64 * 255.0 / mse).log10()).min(99.0) };
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, &a),
        nv_flip::FlipImageRgb8::with_data(w, h, &b),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    )
    .to_vec();
    let mean = error.iter().map(|e| *e as f64).sum::<f64>() / error.len().max(1) as f64;
    let mut worst = 0.0f64;
    for ty in 0..h.div_ceil(TILE) {
        for tx in 0..w.div_ceil(TILE) {
            let (mut sum, mut n) = (0.0f64, 0u32);
            for y in ty * TILE..((ty + 1) * TILE).min(h) {
                for x in tx * TILE..((tx + 1) * TILE).min(w) {
                    sum += error[(y * w + x) as usize] as f64;
                    n += 1;
                }
            }
            worst = worst.max(sum / n.max(1) as f64);
        }
    }
    (mean, psnr, worst)
}

fn settings_for(base: &[String], pairs: &[String], scene: &Scene) -> Result<Settings> {
    let mut s = Settings::from_pairs(base)?;
    let mut effects = scene.effects.clone();
    for p in pairs {
        // "-fxaa" / "+fxaa": this setting turns an effect off or on.
        if let Some(e) = p.strip_prefix('-').and_then(Effect::parse) {
            effects.remove(&e);
            continue;
        }
        if let Some(e) = p.strip_prefix('+').and_then(Effect::parse) {
            effects.insert(e);
            continue;
        }
        if let Some(list) = p.strip_prefix("effects=") {
            effects = list.split(',').filter(|n| !n.is_empty()).filter_map(Effect::parse).collect();
            continue;
        }
        s.apply(p)?;
    }
    s.effects = Some(effects);
    Ok(s)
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
    let plan: Vec<(BenchScene, Vec<Variant>)> = scenes(args)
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
                let m = measure(&gpu, &scene, &settings, &cams, (size.0 * ss, size.1 * ss), frames)?;
                let images: Vec<image::RgbaImage> = m.images.iter().map(|i| downsample(i, ss)).collect();
                if references.is_empty() {
                    // The reference itself, rendered again: its error must be exactly zero (the
                    // renderer is deterministic), and its time is what accuracy costs at most.
                    let again = measure(&gpu, &scene, &settings, &cams, (size.0 * ss, size.1 * ss), frames)?;
                    let again: Vec<image::RgbaImage> = again.images.iter().map(|i| downsample(i, ss)).collect();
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

/// The date (UTC) from the system clock, as YYYY-MM-DD.
fn today() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let days = (secs / 86_400) as i64;
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The settings on the Pareto front of (time, error) among `rows`: none faster and more
/// accurate at once.
pub fn pareto(rows: &[&Row]) -> Vec<bool> {
    rows.iter()
        .map(|a| {
            !rows.iter().any(|b| {
                b.gpu_frame_ms <= a.gpu_frame_ms
                    && b.flip <= a.flip
                    && (b.gpu_frame_ms < a.gpu_frame_ms || b.flip < a.flip)
            })
        })
        .collect()
}

/// Writes bench.md and the plots again from a run's bench.json (into `out`).
pub fn replot(json: &Path, out: &Path) -> Result<Report> {
    let text = std::fs::read_to_string(json).with_context(|| format!("reading {}", json.display()))?;
    let report: Report =
        serde_json::from_str(&text).with_context(|| format!("{} is not a bench.json", json.display()))?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    write_outputs(out, &report)?;
    Ok(report)
}

fn write_outputs(dir: &Path, report: &Report) -> Result<()> {
    let json = serde_json::to_string_pretty(report)?;
    std::fs::write(dir.join("bench.json"), json).with_context(|| format!("writing {}/bench.json", dir.display()))?;
    let mut md = String::new();
    md.push_str(&format!(
        "# Bench: {} ({})\n\n{}; {}x{}, {} measured frames per viewpoint after a warm-up of {WARM_UP_SECONDS} s (at least {WARM_UP}, at most {WARM_UP_MAX} frames); reference \
         supersampled {}x in each direction. Time: median GPU frame (p10-p90). Error against the reference: FLIP \
         (mean; worst 32x32 tile) and PSNR. Memory: targets and maps. Rows marked * are on the knob's Pareto \
         front of time and FLIP.\n",
        report.device, report.driver, report.date, report.size[0], report.size[1], report.frames, report.supersample
    ));
    let mut scenes: Vec<&str> = report.rows.iter().map(|r| r.scene.as_str()).collect();
    scenes.dedup();
    for scene in scenes {
        md.push_str(&format!("\n## {scene}\n"));
        let mut knobs: Vec<&str> = report.rows.iter().filter(|r| r.scene == scene).map(|r| r.knob.as_str()).collect();
        knobs.dedup();
        for knob in knobs {
            let rows: Vec<&Row> = report.rows.iter().filter(|r| r.scene == scene && r.knob == knob).collect();
            let front = pareto(&rows);
            md.push_str(&format!(
                "\n### {knob}\n\n| setting | GPU ms (p10-p90) | CPU ms | FLIP | worst tile | PSNR dB | memory MiB |\n| --- | --- | --- | --- | --- | --- | --- |\n"
            ));
            for (r, f) in rows.iter().zip(front) {
                md.push_str(&format!(
                    "| {}{} | {:.3} ({:.3}-{:.3}) | {:.2} | {:.4} | {:.4} | {:.1} | {:.1} |\n",
                    r.setting,
                    if f { " *" } else { "" },
                    r.gpu_frame_ms,
                    r.gpu_frame_p10_ms,
                    r.gpu_frame_p90_ms,
                    r.cpu_frame_ms,
                    r.flip,
                    r.worst_tile_flip,
                    r.psnr_db,
                    r.memory_bytes as f64 / (1024.0 * 1024.0)
                ));
            }
        }
    }
    std::fs::write(dir.join("bench.md"), md).with_context(|| format!("writing {}/bench.md", dir.display()))?;
    super::plot::write_plots(dir, report)?;
    Ok(())
}
