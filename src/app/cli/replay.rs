//! `yamidama replay FILE`: a recorded game played back, and the autopilot that records one.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use super::script_sources;
use crate::app::window::{display_available, play, PlayArgs};
use crate::app::{parse_size, DeviceOptions};
use crate::settings::Settings;

// `yamidama replay`'s options: each field's doc comment is its line in --help.
#[derive(Args, Clone)]
pub struct ReplayOpts {
    /// A mod (a folder with a mod.toml) stacked over the shipped scripts/; repeat it to stack
    /// several, in order. A folder without mod.toml is a whole script root instead (first only).
    #[arg(long)]
    pub scripts: Vec<PathBuf>,
    /// Use the built-in Rust brains instead of the state scripts.
    #[arg(long)]
    pub builtin_ai: bool,
    /// The replay file (text: docs/game.md).
    pub file: PathBuf,
    /// Simulate only: no window, no GPU (the only mode for now; a window replay comes with
    /// the game's window).
    #[arg(long)]
    pub headless: bool,
    /// Level scene file. Default: assets/scenes/fortress.toml.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Let the autopilot play first and write its input to FILE, with this seed.
    #[arg(long, value_name = "SEED")]
    pub record_autopilot: Option<u64>,
    /// With --record-autopilot: instead of playing, walk to these points and stand at each
    /// ("X,Z[,WAIT] ...": metres, and seconds to stand there), as the AI trials' replays are
    /// recorded.
    #[arg(long, value_name = "POINTS")]
    pub route: Option<String>,
    /// With --record-autopilot: how the autopilot plays: skilled (parries, blocks, rolls,
    /// locks on), fighter (rolls, never blocks), reckless (never rolls nor blocks), turtle
    /// (only holds the shield up).
    #[arg(long, default_value = "skilled", value_parser = ["skilled", "fighter", "reckless", "turtle"])]
    pub pilot: String,
    /// With --record-autopilot: start at the boss arena's checkpoint (the replay says so).
    #[arg(long)]
    pub from_checkpoint: bool,
    /// Simulate on past the outcome to the replay's last tick (for the AI's cost at scale).
    #[arg(long)]
    pub to_end: bool,
    /// The longest game the autopilot plays, in seconds.
    #[arg(long, default_value_t = 600.0)]
    pub max_seconds: f32,
    /// Render the game at this many seconds into the replay to --out (a PNG) and stop.
    #[arg(long, value_name = "SECONDS")]
    pub screenshot_at: Option<f32>,
    /// Add this many soldiers over the courtyard and the hall (a stress test of the
    /// simulation; the step's median and worst time are printed either way).
    #[arg(long, default_value_t = 0)]
    pub extra_soldiers: usize,
    /// What --screenshot-at draws over the game: hud, debug (the HUD and the enemies' debug
    /// overlay, F3 in the game), title, pause, settings or none.
    #[arg(long, default_value = "hud")]
    pub overlay: String,
    /// Where --screenshot-at writes.
    #[arg(long, default_value = "out/game.png")]
    pub out: PathBuf,
    /// Screenshot size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// A knob for the screenshot's renderer, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// In a window: when the replay ends, write the last renderer's stats as JSON here
    /// (render's schema, docs/stats.md; `cpu_frame_ms` and `passes` are medians over the run).
    #[arg(long, value_name = "FILE")]
    pub stats_json: Option<PathBuf>,
}

/// "X,Z[,WAIT] ..." as points on the floor and seconds to stand at each (at most 64).
fn parse_route(text: &str) -> Result<Vec<(glam::Vec3, f32)>> {
    let mut out = Vec::new();
    for (i, p) in text.split_whitespace().enumerate() {
        let xz: Vec<f32> = p
            .split(',')
            .map(|v| v.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| anyhow::anyhow!("--route: point {} '{p}' is not X,Z (two numbers)", i + 1))?;
        let ok = |v: f32| v.is_finite() && v.abs() < 1e4;
        match xz[..] {
            [x, z] if ok(x) && ok(z) => out.push((glam::Vec3::new(x, 0.0, z), 0.0)),
            [x, z, w] if ok(x) && ok(z) && (0.0..=3600.0).contains(&w) => out.push((glam::Vec3::new(x, 0.0, z), w)),
            _ => anyhow::bail!(
                "--route: point {} '{p}' is not X,Z or X,Z,WAIT (metres within 10 km, seconds up to an hour)",
                i + 1
            ),
        }
    }
    if out.is_empty() || out.len() > 64 {
        anyhow::bail!("--route: 1 to 64 points, X,Z or X,Z,WAIT each, separated by spaces");
    }
    Ok(out)
}

/// `yamidama replay`: checks the options, then records the autopilot, takes a screenshot,
/// plays in a window or simulates headless, and prints the outcome.
pub fn run(opts: &ReplayOpts) -> Result<()> {
    let longest = crate::game::input::MAX_REPLAY_TICKS as f32 / 60.0;
    if !(opts.max_seconds > 0.0 && opts.max_seconds <= longest) {
        anyhow::bail!("--max-seconds {}: must be in (0, {longest}] (four hours)", opts.max_seconds);
    }
    if let Some(at) = opts.screenshot_at.filter(|at| !(*at >= 0.0 && *at <= longest)) {
        anyhow::bail!("--screenshot-at {at}: must be in [0, {longest}] seconds");
    }
    // Each soldier is a physics body and a brain: thousands would make every tick take seconds.
    const MAX_EXTRA_SOLDIERS: usize = 1000;
    if opts.extra_soldiers > MAX_EXTRA_SOLDIERS {
        anyhow::bail!("--extra-soldiers {}: at most {MAX_EXTRA_SOLDIERS}", opts.extra_soldiers);
    }
    let args = crate::app::replay::ReplayArgs {
        file: opts.file.clone(),
        scene: opts.scene.clone(),
        record_autopilot: opts.record_autopilot.map(|s| (s, opts.max_seconds)),
        extra_soldiers: opts.extra_soldiers,
        scripts: if opts.builtin_ai { None } else { Some(script_sources(&opts.scripts)?) },
        route: opts.route.as_deref().map(parse_route).transpose()?,
        to_end: opts.to_end,
        pilot: opts.pilot.clone(),
        from_checkpoint: opts.from_checkpoint,
    };
    if let (Some(_), Some(path)) = (opts.screenshot_at, &opts.stats_json) {
        anyhow::bail!("--stats-json {}: written by a replay in a window, not with --screenshot-at", path.display());
    }
    if let Some(at) = opts.screenshot_at {
        let settings = Settings::from_pairs(&opts.set)?;
        let device = DeviceOptions::new(None, &settings);
        let size = parse_size(&opts.size)?;
        return crate::app::replay::screenshot(&args, at, &opts.overlay, size, &settings, &device, &opts.out);
    }
    if !opts.headless && display_available() && opts.record_autopilot.is_none() {
        let playback = crate::game::input::Replay::load(&opts.file)?;
        let settings = Settings::from_pairs(&opts.set)?;
        let (width, height) = parse_size(&opts.size)?;
        let level = crate::app::replay::scene_of(opts.scene.as_deref(), Some(&playback))
            .unwrap_or_else(crate::game::level::default_scene);
        let scripts = args.scripts.clone();
        let mut args = PlayArgs::replay(playback, settings, (width, height), level);
        if let Some(game) = args.game.as_mut() {
            game.scripts = scripts;
        }
        let report = play(args, None)?;
        if let Some(s) = &report.stats {
            let ms = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.2} ms"));
            eprintln!(
                "{} frames presented on {}; median frame: CPU {}, GPU {}",
                report.frames_presented,
                s.device.name,
                ms(s.cpu_frame_ms),
                ms(s.gpu_frame_ms)
            );
        }
        println!("{}", report.outcome.unwrap_or_else(|| "outcome: timeout".into()));
        if let Some(path) = &opts.stats_json {
            let stats = report.stats.as_ref().with_context(|| {
                format!("--stats-json {}: no frame was rendered, so there are no stats", path.display())
            })?;
            crate::app::write_stats(path, stats)?;
        }
        return Ok(());
    }
    if let Some(path) = &opts.stats_json {
        anyhow::bail!(
            "--stats-json {}: this replay renders nothing (without a display, with --headless or --record-autopilot); stats come from a replay in a window (xvfb-run gives one)",
            path.display()
        );
    }
    let out = crate::app::replay::run_headless(&args)?;
    println!("{out}");
    Ok(())
}
