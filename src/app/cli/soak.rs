//! `yamidama soak`: the game left running in a window, its memory sampled.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::app::window::{display_available, PlayArgs};
use crate::settings::Settings;

// `yamidama soak`'s options: each field's doc comment is its line in --help.
#[derive(Args, Clone)]
pub struct SoakOpts {
    /// How long to run, in minutes.
    #[arg(long, default_value_t = 60.0)]
    pub minutes: f64,
    /// Seconds between memory samples.
    #[arg(long, default_value_t = 5.0)]
    pub sample_every: f64,
    /// The replay played on a loop.
    #[arg(long, default_value = "assets/replays/victory.replay")]
    pub replay: PathBuf,
    /// Where soak.tsv, soak.png and soak.md go.
    #[arg(long, default_value = "out/soak")]
    pub out: PathBuf,
    /// A knob for the whole run, KEY=VALUE (repeatable); `validation=on` for zero-message checks.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// `yamidama soak`: checks the options, plays the soak and fails on validation messages or
/// loops that ended unlike the first.
pub fn run(opts: &SoakOpts) -> Result<()> {
    // A week at most: the samples stay a few megabytes.
    if !(opts.minutes > 0.0 && opts.minutes <= 7.0 * 24.0 * 60.0) {
        anyhow::bail!("--minutes {}: must be in (0, 10080]", opts.minutes);
    }
    if !(opts.sample_every >= 0.5 && opts.sample_every <= 600.0) {
        anyhow::bail!("--sample-every {}: must be in [0.5, 600] seconds", opts.sample_every);
    }
    if !display_available() {
        anyhow::bail!("the soak needs a display (run it under Xvfb: tools/soak.sh)");
    }
    let playback = crate::game::input::Replay::load(&opts.replay)?;
    let settings = Settings::from_pairs(&opts.set)?;
    let (width, height) = crate::app::soak::START_SIZE;
    let mut args = PlayArgs::replay(playback, settings, (width, height), crate::game::level::default_scene());
    if let Some(game) = args.game.as_mut() {
        game.title = true;
        game.scripts = Some(crate::script::Sources::root(&crate::script::default_root()));
        game.loop_playback = true;
    }
    args.cli_pairs = opts.set.clone();
    let plan = crate::app::soak::SoakPlan {
        duration: std::time::Duration::from_secs_f64(opts.minutes * 60.0),
        sample_every: std::time::Duration::from_secs_f64(opts.sample_every),
        out: opts.out.clone(),
    };
    let report = crate::app::soak::run(args, plan)?;
    print!("{}", report.summary);
    for m in report.validation_messages.iter().take(5) {
        eprintln!("validation: {m}");
    }
    println!("wrote {}/soak.tsv, soak.png and soak.md", opts.out.display());
    let diverged = crate::app::soak::diverged_loops(&report.outcomes);
    if report.validation_total > 0 || diverged > 0 {
        anyhow::bail!(
            "the soak saw {} validation message(s) and {diverged} loop(s) that ended unlike the first",
            report.validation_total
        );
    }
    Ok(())
}
