//! `yamidama render`: frames without a window, the last one written to PNG.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::{script_sources, SceneOpts};
use crate::app::headless::{render, RenderArgs};
use crate::app::{parse_size, DeviceOptions};
use crate::render::frame_data::View;
use crate::settings::Settings;

// `yamidama render`'s options: each field's doc comment is its line in --help.
#[derive(Args, Clone)]
pub struct RenderOpts {
    #[command(flatten)]
    pub common: SceneOpts,
    /// PNG file to write.
    #[arg(long, default_value = "out/render.png")]
    pub out: PathBuf,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Frames to render (GPU times are medians over them); the last one is written.
    #[arg(long, default_value_t = 1)]
    pub frames: u32,
    /// Write stats (device, per-pass GPU ms, validation counts, GPU memory) as JSON here.
    #[arg(long, value_name = "FILE")]
    pub stats_json: Option<PathBuf>,
    /// Mods or a script root, as on play: their enemy kinds are registered and their scripts
    /// checked (a still frame runs no AI; problems are printed). Repeatable.
    #[arg(long)]
    pub scripts: Vec<PathBuf>,
    /// Capture frame N of those rendered (1 = the first) with RenderDoc, every object and pass
    /// named. Needs the process launched under RenderDoc, e.g. `renderdoccmd capture yamidama
    /// render --capture-frame 1` (docs/tools.md); RenderDoc says where it saved the capture.
    #[arg(long, value_name = "N")]
    pub capture_frame: Option<u32>,
    /// Keep running: each save of a shader under shaders_glsl/ (or --set shader_dir=PATH),
    /// includes too, recompiles the shaders that use it, swaps their pipelines and writes the
    /// frame again; a shader that fails keeps its old pipeline and the error is printed.
    #[arg(long, conflicts_with_all = ["capture_frame", "stats_json"])]
    pub watch: bool,
}

fn render_args(opts: &RenderOpts) -> Result<RenderArgs> {
    let settings = Settings::from_pairs(&opts.common.set)?;
    let (width, height) = parse_size(&opts.size)?;
    if opts.frames == 0 {
        anyhow::bail!("--frames must be at least 1");
    }
    Ok(RenderArgs {
        scene: opts.common.scene.clone(),
        out: Some(opts.out.clone()),
        width,
        height,
        frames: opts.frames,
        view: View::parse(&opts.common.view)?,
        device: DeviceOptions::new(opts.common.gpu.as_deref(), &settings),
        settings,
        stats_json: opts.stats_json.clone(),
        capture_frame: opts.capture_frame,
    })
}

/// `yamidama render`: renders, then prints the GPU time of each pass and what it wrote.
pub fn run(opts: &RenderOpts) -> Result<()> {
    if !opts.scripts.is_empty() {
        for p in crate::script::check::check_stack(&script_sources(&opts.scripts)?) {
            eprintln!("script problem: {p}");
        }
    }
    let args = render_args(opts)?;
    if opts.watch {
        return crate::app::watch_render::run(&args);
    }
    let out = render(&args, &[])?;
    let s = &out.stats;
    println!(
        "{} on {} ({}): {}x{}, {} frame(s)",
        s.scene, s.device.name, s.device.device_type, s.size[0], s.size[1], s.frames
    );
    for p in &s.passes {
        match p.gpu_ms {
            Some(ms) => println!("  {:<10} {ms:8.3} ms", p.name),
            None => println!("  {:<10}      n/a", p.name),
        }
    }
    println!("wrote {}", opts.out.display());
    match (&out.capture, opts.capture_frame) {
        (Some(p), Some(n)) => println!("RenderDoc captured frame {n}: {}", p.display()),
        (None, Some(n)) => println!("RenderDoc captured frame {n} (it reported no file)"),
        _ => {}
    }
    if let Some(p) = &opts.stats_json {
        println!("wrote {}", p.display());
    }
    if s.validation.errors + s.validation.warnings > 0 {
        eprintln!("validation: {} error(s), {} warning(s)", s.validation.errors, s.validation.warnings);
    }
    Ok(())
}
