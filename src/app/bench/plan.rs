//! What the bench measures: its scenes and their viewpoints, each knob's settings as `--set`
//! pairs, the reference's settings, and the order of a scene's steps with the work each takes
//! (for the time left on the terminal and for the test that bounds `--quick`).

use std::collections::BTreeSet;
use std::path::Path;

use anyhow::Result;

use crate::scene::{Effect, Scene};
use crate::settings::{Settings, QUALITY_PRESETS};

/// Point lights in the bench's many-lights scene.
const STRESS_LIGHTS: usize = 1024;

/// One setting of one knob: the `--set` pairs that make it.
#[derive(Clone, Debug)]
pub(super) struct Variant {
    pub knob: &'static str,
    pub setting: String,
    pub pairs: Vec<String>,
}

fn variant(knob: &'static str, setting: impl Into<String>, pairs: &[&str]) -> Variant {
    Variant { knob, setting: setting.into(), pairs: pairs.iter().map(|s| s.to_string()).collect() }
}

/// A scene of the bench: what it loads, its viewpoints (eye, target) and the knobs it varies.
pub(super) struct BenchScene {
    pub name: String,
    pub file: Option<String>,
    /// Effects in place of the scene's own (the demo has only the sky).
    pub effects: Option<&'static str>,
    pub views: Vec<([f32; 3], [f32; 3])>,
    pub knobs: Vec<&'static str>,
    /// `--set` pairs of every run of this scene (its reference included), before the knob's own.
    pub base: Vec<String>,
}

/// Every knob the bench knows, in the order of its tables.
const ALL_KNOBS: &[&str] = &[
    "lights",
    "lights (brute force)",
    "tile",
    "culling",
    "light_pass",
    "position",
    "shadow_size",
    "shadow_moments",
    "shadow_blur",
    "shadow_filter",
    "shadow_cache",
    "static_batching",
    "fxaa",
    "post",
    "render_scale",
    "upscale",
    "bloom_levels",
    "ibl",
    "diffuse",
    "quality",
];

/// The settings of `knob` the bench measures (a few of them with `quick`).
pub(super) fn knob_variants(knob: &'static str, quick: bool) -> Vec<Variant> {
    let pick = |all: &[&'static str], few: &[&'static str]| -> Vec<&'static str> {
        if quick {
            few.to_vec()
        } else {
            all.to_vec()
        }
    };
    // The knob set to each of `values` alone.
    let each = |values: Vec<&'static str>| -> Vec<Variant> {
        values.into_iter().map(|v| variant(knob, v, &[&format!("{knob}={v}")])).collect()
    };
    match knob {
        "lights" | "lights (brute force)" => {
            let brute = knob != "lights";
            // The same few counts tiled and brute force: they share their references. Brute
            // force at 4096 lights took 3.3 s a frame at 160x90 on lavapipe, its reference at
            // 320x180 most of two minutes: more than all the rest of the quick run.
            let few: &[&'static str] = &["64", "256"];
            let culling = if brute { "culling=none" } else { "culling=tiled" };
            pick(&["64", "256", "1024", "4096"], few)
                .into_iter()
                .map(|n| variant(knob, n, &[&format!("lights={n}"), culling]))
                .collect()
        }
        "tile" => each(pick(&["8", "16", "32"], &["8", "16"])),
        "culling" => each(pick(&["tiled", "planes", "none"], &["tiled", "none"])),
        // The same lights in each tile, shaded by the same code (tests/lighting.rs).
        "light_pass" => each(vec!["split", "fused"]),
        "position" => each(vec!["reconstructed", "stored"]),
        "shadow_size" => each(pick(&["512", "1024", "2048", "4096"], &["512", "2048"])),
        "shadow_moments" => each(vec!["32", "16"]),
        "shadow_blur" => each(pick(&["0", "2", "4", "8"], &["0", "4"])),
        "shadow_filter" => each(pick(&["vsm", "hard", "pcf2", "pcf5"], &["vsm", "pcf2"])),
        // The same images either way; on, frames after the first draw only the moving casters.
        "shadow_cache" => each(vec!["on", "off"]),
        // The same draws in fewer calls (tests/static_batches.rs); the time differs.
        "static_batching" => each(vec!["on", "off"]),
        "fxaa" => {
            let mut v = vec![variant("fxaa", "off", &["-fxaa"])];
            for p in pick(&["low", "medium", "high"], &["medium"]) {
                v.push(variant("fxaa", p, &["+fxaa", &format!("fxaa={p}")]));
            }
            v
        }
        // The same image within rounding either way (tests/post_compute.rs); the time differs.
        "post" => each(vec!["compute", "raster"]),
        "render_scale" => each(pick(&["1", "0.75", "0.5"], &["1", "0.5"])),
        // The filters at the smallest scale, where they differ most.
        "upscale" => ["catmull_rom", "bilinear"]
            .into_iter()
            .map(|f| variant(knob, f, &["render_scale=0.5", &format!("upscale={f}")]))
            .collect(),
        "bloom_levels" => each(pick(&["1", "3", "6", "8"], &["3", "6"])),
        "ibl" => each(vec!["prefiltered", "mip"]),
        "diffuse" => each(vec!["burley", "lambert"]),
        "quality" => each(QUALITY_PRESETS.iter().map(|(q, _)| *q).collect()),
        _ => Vec::new(),
    }
}

/// The scenes of a run: `file` alone when given, the demo with `quick`, else the project's.
pub(super) fn scenes(file: Option<&str>, quick: bool) -> Vec<BenchScene> {
    if let Some(file) = file {
        return vec![BenchScene {
            name: file.to_string(),
            file: Some(file.to_string()),
            effects: None,
            views: Vec::new(),
            knobs: ALL_KNOBS.to_vec(),
            base: Vec::new(),
        }];
    }
    if quick {
        return vec![BenchScene {
            name: "demo".into(),
            file: None,
            effects: Some("sky,shadows,bloom,ibl"),
            views: Vec::new(),
            knobs: vec![
                "lights",
                "lights (brute force)",
                "culling",
                "light_pass",
                "shadow_filter",
                "shadow_cache",
                "fxaa",
                "post",
                "render_scale",
                "upscale",
                "ibl",
            ],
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
            knobs: vec!["tile", "culling", "light_pass", "position", "diffuse", "quality"],
            base: vec![format!("lights={STRESS_LIGHTS}")],
        },
        BenchScene {
            name: "shadows (the courtyard's figures)".into(),
            file: Some(format!("{root}/showcase.toml")),
            effects: None,
            views: vec![([1.2, 2.4, 21.5], [0.4, 1.6, 14.0]), ([-4.0, 1.8, 19.0], [1.0, 1.0, 14.0])],
            // The shadow knobs, and the batches (the figures' parts merged as casters).
            knobs: ALL_KNOBS.iter().copied().filter(|k| k.starts_with("shadow_") || *k == "static_batching").collect(),
            base: Vec::new(),
        },
    ]
}

/// The reference's settings: the most accurate of every knob. FXAA is off (supersampling
/// anti-aliases); the shadow test is hard at 4096 texels (exact for the point-like sun once
/// supersampled); bloom gets two more levels to cover the same screen fraction at 4x the size.
pub(super) fn reference_pairs(scene: &Scene, light_pairs: &[String], quick: bool) -> Vec<String> {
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

/// The `lights=` pairs of a setting: the references are keyed by them (a reference shows the
/// same lights as the settings compared with it).
pub(super) fn light_pairs(pairs: &[String]) -> Vec<String> {
    pairs.iter().filter(|p| p.starts_with("lights=")).cloned().collect()
}

/// One step of a scene's run, in the order they run.
#[derive(Clone, Debug)]
pub(super) enum Task {
    /// A reference with these `lights=` pairs, made before the first setting that needs it.
    /// The scene's first is `timed`: measured like a setting and rendered again (the
    /// `reference` row); the others are only rendered for their images, with no warm-up.
    Reference {
        lights: Vec<String>,
        timed: bool,
    },
    Setting(Variant),
}

/// A scene's steps: each setting, each preceded by its reference when none of its lights
/// was made yet.
pub(super) fn tasks(variants: &[Variant]) -> Vec<Task> {
    let mut made = BTreeSet::new();
    let mut out = Vec::new();
    for v in variants {
        let lights = light_pairs(&v.pairs);
        if made.insert(lights.join(",")) {
            out.push(Task::Reference { lights, timed: made.len() == 1 });
        }
        out.push(Task::Setting(v.clone()));
    }
    out
}

/// Lights a scene has of its own before any `lights=` (the fortress has 66): its true count is
/// known only once loaded, and the plan is made before.
const SCENE_LIGHTS_GUESS: usize = 64;

/// Lights at which brute force costs about one frame more than tiled culling, per pixel: fitted
/// on lavapipe at 160x90 (the demo: 35 ms a frame tiled, 97 ms brute force at 64 lights, 3.3 s
/// at 4096). Only the time-left estimate uses it, and it measures what a unit of work costs.
const BRUTE_FORCE_LIGHTS_PER_FRAME: f64 = 40.0;

/// What one step renders: for the time-left estimate and the checks of a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    pub scene: String,
    /// The knob, or "reference".
    pub knob: String,
    pub setting: String,
    /// The size rendered at (a reference's supersampled size).
    pub size: (u32, u32),
    pub views: u32,
    /// Frames rendered per viewpoint: the least warm-up, the measured frames, and for the
    /// timed reference its second rendering too.
    pub frames: u32,
    /// Renderers it makes (the timed reference is rendered twice).
    pub renders: u32,
    /// Point lights drawn (a guess where the scene's own count is used), and whether every
    /// pixel evaluates every one of them (`culling=none`, as the references do).
    pub lights: usize,
    pub brute_force: bool,
    /// The least time its warm-ups take however fast the device (each viewpoint of a timed
    /// rendering warms up for `measure::WARM_UP_SECONDS` at least).
    pub warm_up_seconds: f64,
}

impl Step {
    /// The step's work in pixel-frames, each brute-force pixel weighted by its lights.
    pub fn work(&self) -> f64 {
        let pixels = self.size.0 as f64 * self.size.1 as f64 * self.frames_drawn();
        let weight = if self.brute_force { 1.0 + self.lights as f64 / BRUTE_FORCE_LIGHTS_PER_FRAME } else { 1.0 };
        pixels * weight
    }

    /// Frames it draws over all its viewpoints.
    pub fn frames_drawn(&self) -> f64 {
        self.views as f64 * self.frames as f64
    }
}

/// What every step of a run shares: the size, the references' supersampling, the measured
/// frames a viewpoint, and the least warm-up of a timed rendering (frames and seconds).
pub(super) struct Shape {
    pub size: (u32, u32),
    pub ss: u32,
    pub frames: u32,
    pub warm_up: u32,
    pub warm_up_seconds: f64,
}

/// The `Step` of `task` of scene `bs` under `base` (the run's pairs and the scene's).
pub(super) fn step_of(task: &Task, bs: &BenchScene, base: &[String], shape: &Shape) -> Step {
    let Shape { size, ss, frames, warm_up, warm_up_seconds } = *shape;
    let last_count = |pairs: &[String]| -> Option<usize> {
        pairs.iter().rev().filter_map(|p| p.strip_prefix("lights=")).find_map(|n| n.parse().ok())
    };
    let pairs = match task {
        Task::Reference { lights, .. } => lights,
        Task::Setting(v) => &v.pairs,
    };
    let count = last_count(pairs).or_else(|| last_count(base));
    let views = bs.views.len().max(1) as u32;
    let scene = bs.name.clone();
    match task {
        Task::Reference { timed, .. } => Step {
            scene,
            knob: "reference".into(),
            setting: match count {
                Some(n) => format!("{ss}x{ss} supersampled, {n} lights"),
                None => format!("{ss}x{ss} supersampled, the scene's lights"),
            },
            size: (size.0 * ss, size.1 * ss),
            views,
            // The timed one: warm-up and frames, then the frames again for the second image.
            frames: if *timed { warm_up + 2 * frames } else { frames },
            renders: if *timed { 2 } else { 1 },
            lights: count.unwrap_or(SCENE_LIGHTS_GUESS),
            brute_force: true,
            warm_up_seconds: if *timed { views as f64 * warm_up_seconds } else { 0.0 },
        },
        Task::Setting(v) => Step {
            scene,
            knob: v.knob.to_string(),
            setting: v.setting.clone(),
            size,
            views,
            frames: warm_up + frames,
            renders: 1,
            lights: count.unwrap_or(SCENE_LIGHTS_GUESS),
            brute_force: base
                .iter()
                .chain(pairs)
                .rev()
                .find(|p| p.starts_with("culling="))
                .is_some_and(|p| p == "culling=none"),
            warm_up_seconds: views as f64 * warm_up_seconds,
        },
    }
}

/// The settings of one run: `base`, then the setting's `pairs` over the scene's effects
/// (`+effect`/`-effect` turn one on or off, `effects=` replaces the list).
pub(super) fn settings_for(base: &[String], pairs: &[String], scene: &Scene) -> Result<Settings> {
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
