//! `yamidama play` (the default): the game on its level, or the fly-camera viewer on any
//! other scene, in a window.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::render::RenderOpts;
use super::{script_sources, SceneOpts};
use crate::app::window::{display_available, play, GameOptions, PlayArgs};
use crate::app::{parse_size, DeviceOptions};
use crate::render::frame_data::View;
use crate::settings::Settings;

// `yamidama play`'s options: each field's doc comment is its line in --help.
#[derive(Args, Clone)]
pub struct PlayOpts {
    #[command(flatten)]
    pub common: SceneOpts,
    /// Window size, WIDTHxHEIGHT (default: the settings file's, or 1280x720).
    #[arg(long)]
    pub size: Option<String>,
    /// A mod (a folder with a mod.toml) stacked over the shipped scripts/; repeat it to stack
    /// several, in order. A folder without mod.toml is a whole script root instead (first only).
    #[arg(long)]
    pub scripts: Vec<PathBuf>,
    /// Neither read nor write the settings file (defaults for this run).
    #[arg(long)]
    pub no_config: bool,
    /// Record your input into this replay file (play it back with `yamidama replay FILE`).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Seed of the game's random numbers.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// When the window closes, write the last renderer's stats as JSON here (render's schema,
    /// docs/stats.md; its `profile` has the last seconds' per-pass GPU times and the game's
    /// CPU phases: input, scripts, physics, game, record, submit).
    #[arg(long, value_name = "FILE")]
    pub stats_json: Option<PathBuf>,
}

/// `yamidama play`: the game (or the viewer) in a window; without a display, one frame of the
/// scene rendered headless.
pub fn run(opts: &PlayOpts) -> Result<()> {
    let settings = Settings::from_pairs(&opts.common.set)?;
    let (width, height) = parse_size(opts.size.as_deref().unwrap_or("1280x720"))?;
    let view = View::parse(&opts.common.view)?;
    if !display_available() {
        let out = PathBuf::from("out/play.png");
        eprintln!("no display found (neither DISPLAY nor WAYLAND_DISPLAY is set): rendering the demo headless instead");
        let ropts = RenderOpts {
            common: opts.common.clone(),
            out: out.clone(),
            size: opts.size.clone().unwrap_or_else(|| "1280x720".into()),
            frames: 1,
            stats_json: opts.stats_json.clone(),
            scripts: Vec::new(),
            capture_frame: None,
            watch: false,
        };
        super::render::run(&ropts)?;
        let abs = std::fs::canonicalize(&out).unwrap_or(out);
        println!("no window was opened; the frame is at {}", abs.display());
        return Ok(());
    }
    let device = DeviceOptions::new(opts.common.gpu.as_deref(), &settings);
    let config = (!opts.no_config).then(crate::game::config::default_path);
    let sources = script_sources(&opts.scripts)?;
    let game = game_level(opts.common.scene.as_deref())?.map(|level| GameOptions {
        level,
        seed: opts.seed,
        record: opts.record.clone(),
        playback: None,
        title: true,
        config: config.clone(),
        scripts: Some(sources.clone()),
        loop_playback: false,
    });
    // The window's size: --size, else the settings file's (in the game), else 1280x720.
    let (width, height) = match (&opts.size, &game, &config) {
        (None, Some(_), Some(path)) => {
            let (c, _) = crate::game::config::Config::load_quiet(path);
            (c.width, c.height)
        }
        _ => (width, height),
    };
    let cli_pairs = opts.common.set.clone();
    let args = PlayArgs { scene: opts.common.scene.clone(), width, height, view, settings, device, game, cli_pairs };
    let report = play(args, None)?;
    println!("played {} frames", report.frames_presented);
    if let Some(path) = &opts.stats_json {
        match &report.stats {
            Some(stats) => {
                crate::app::write_stats(path, stats)?;
                println!("wrote {}", path.display());
            }
            None => eprintln!("no stats to write to {}: no frame was rendered", path.display()),
        }
    }
    if let Some(o) = report.outcome {
        println!("{o}");
    }
    Ok(())
}

/// The level `play` runs as a game: the fortress without `--scene`, or a scene file with a
/// `player` spawn; None for anything else (the fly-camera viewer).
fn game_level(scene: Option<&str>) -> Result<Option<PathBuf>> {
    let Some(s) = scene else { return Ok(Some(crate::game::level::default_scene())) };
    if !s.ends_with(".toml") {
        return Ok(None);
    }
    let file = crate::assets::scene_file::load(std::path::Path::new(s))?;
    Ok(file.spawns.iter().any(|p| p.name == "player").then(|| PathBuf::from(s)))
}
