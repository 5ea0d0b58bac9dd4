//! `yamidama bench`: every quality knob's cost and error, written as tables and plots.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::app::{parse_size, DeviceOptions};
use crate::settings::Settings;

/// The full bench's size and measured frames a viewpoint unless told (`--quick` has its own).
const DEFAULT_SIZE: (u32, u32) = (1280, 720);
const DEFAULT_FRAMES: u32 = 20;

// `yamidama bench`'s options: each field's doc comment is its line in --help.
#[derive(Args, Clone)]
pub struct BenchOpts {
    /// One scene file instead of the bench's own scenes.
    #[arg(long)]
    pub scene: Option<String>,
    /// Image size, WIDTHxHEIGHT [default: 1280x720; 160x90 with --quick].
    #[arg(long)]
    pub size: Option<String>,
    /// Measured frames per viewpoint and setting, after a warm-up of at least half a second
    /// [default: 20; 3 with --quick].
    #[arg(long)]
    pub frames: Option<u32>,
    /// A quick look, the test suite's run: a few settings of ten knobs on the built-in demo, at
    /// 160x90 and 3 frames unless --size and --frames say otherwise, references 2x2
    /// supersampled with 256 lights at most. About half a minute on lavapipe (2 CPU cores);
    /// on a GPU, little more than its 13 half-second warm-ups. The full bench on lavapipe:
    /// about 15 minutes at 320x180.
    #[arg(long)]
    pub quick: bool,
    /// Where to write bench.md, bench.json and the plots.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// GPU to use: an index from `yamidama gpus`, or part of its name.
    #[arg(long)]
    pub gpu: Option<String>,
    /// A knob for every run, KEY=VALUE (repeatable); validation is off unless set here.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Bench only these knobs (comma-separated, e.g. quality,shadow_filter). Default: all.
    #[arg(long, value_delimiter = ',')]
    pub knobs: Vec<String>,
    /// Measure nothing: write bench.md and the plots again from this bench.json into --out.
    #[arg(long, value_name = "BENCH_JSON")]
    pub replot: Option<PathBuf>,
}

/// `yamidama bench`: runs the bench (or replots a run) and says what it wrote.
pub fn run(opts: &BenchOpts) -> Result<()> {
    if let Some(json) = &opts.replot {
        let report = crate::app::bench::replot(json, &opts.out)?;
        println!(
            "{} settings on {}: wrote {}/bench.md and plots",
            report.rows.len(),
            report.device,
            opts.out.display()
        );
        return Ok(());
    }
    let (width, height) = match &opts.size {
        Some(size) => parse_size(size)?,
        None if opts.quick => crate::app::bench::QUICK_SIZE,
        None => DEFAULT_SIZE,
    };
    let frames = opts.frames.unwrap_or(if opts.quick { crate::app::bench::QUICK_FRAMES } else { DEFAULT_FRAMES });
    // Validation off unless asked for: it would be timed too.
    let mut base = vec!["validation=off".to_string()];
    base.extend(opts.set.iter().cloned());
    let settings = Settings::from_pairs(&base)?;
    let args = crate::app::bench::BenchArgs {
        scene: opts.scene.clone(),
        width,
        height,
        frames,
        quick: opts.quick,
        out: opts.out.clone(),
        device: DeviceOptions::new(opts.gpu.as_deref(), &settings),
        base,
        knobs: opts.knobs.clone(),
    };
    let report = crate::app::bench::run(&args)?;
    println!(
        "{} settings on {}; wrote {}/bench.md, bench.json and plots",
        report.rows.len(),
        report.device,
        opts.out.display()
    );
    Ok(())
}
