//! The `yamidama` command line: `play` (default), `render`, `bench`, `replay`,
//! `check-scripts`, `gpus`, `bake` and `soak`. Parsing and dispatch only: each command's
//! options and body are in `src/app/cli/`.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use yamidama::app::cli::{self, bake::BakeOpts, bench::BenchOpts, check_scripts::CheckOpts, play::PlayOpts};
use yamidama::app::cli::{render::RenderOpts, replay::ReplayOpts, soak::SoakOpts};
use yamidama::app::list_gpus;
use yamidama::settings::help_text;
use yamidama::vk::VkError;

#[derive(Parser)]
#[command(
    name = "yamidama",
    version,
    about = "YAMIDAMA: a dark-fantasy action game on an explicit Vulkan tiled-deferred renderer"
)]
#[command(
    after_help = "Without a subcommand, `play` runs. Run `yamidama <command> --help` for each command's options."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    play: PlayOpts,
}

#[derive(Subcommand)]
enum Command {
    /// Play in a window (the default). Without a display, renders the demo headless instead.
    #[command(
        after_help = "Developer keys, in the game and the viewer: F1 the frame profiler (per-pass GPU ms, CPU phases, memory, counts), F2 the knob panel (arrows select and change, PageUp/PageDown by five), F3 the enemies' debug overlay (game), F9 a RenderDoc capture of the next frame (when launched under RenderDoc), V cycles the debug views, C the light culling. Shader hot reload: --set shader_reload=on (on by default in debug builds) recompiles edited shaders_glsl/ files while the window runs; errors show at the top of the window. docs/tools.md."
    )]
    Play(PlayOpts),
    /// Render frames without a window and write the last one to PNG.
    #[command(after_help = help_text())]
    Render(RenderOpts),
    /// Measure what every quality knob costs in GPU time and how far it is from the reference
    /// (FLIP, PSNR, worst tile), with memory; writes DIR/bench.md, DIR/bench.json and plots.
    #[command(
        after_help = "Full run: the fortress and the courtyard's figures, every knob (docs/bench). --quick: the demo and a few settings at 160x90 and 3 frames, for the test suite (about half a minute on lavapipe, 2 cores). A full run takes minutes on a GPU, about 15 on lavapipe at 320x180."
    )]
    Bench(BenchOpts),
    /// Play a recorded input file back on the fixed tick and print one line,
    /// `outcome: victory|death|timeout time=SECONDSs hp=HP`.
    #[command(
        after_help = "Replay files: docs/game.md. `--record-autopilot` first lets the built-in scripted player play (fighting and dodging) and writes its input to FILE. Replays are deterministic: the same file gives the same outcome, to the tick."
    )]
    Replay(ReplayOpts),
    /// Load every enemy state script and report syntax errors and calls of names the API
    /// does not have, with path:line; exits non-zero if anything is wrong.
    CheckScripts(CheckOpts),
    /// List the Vulkan devices and which one is chosen by default.
    Gpus,
    /// Make the game's content (fortress, figures, props, textures, the level's scene file)
    /// from code and write it under assets/. Deterministic: the same bytes every time.
    Bake(BakeOpts),
    /// Leave the game running in a window for a long time (a replay on a loop, resizes, the
    /// menus and the settings screen) and sample its memory: writes soak.tsv, soak.png and
    /// soak.md.
    #[command(
        after_help = "A tool for a developer's machine, not a test: run it under Xvfb on lavapipe with `tools/soak.sh MINUTES` (validation on), or in a real session. docs/perf.md has a run's figures."
    )]
    Soak(SoakOpts),
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match &cli.command {
        None => cli::play::run(&cli.play),
        Some(Command::Play(p)) => cli::play::run(p),
        Some(Command::Render(r)) => cli::render::run(r),
        Some(Command::Bench(b)) => cli::bench::run(b),
        Some(Command::Replay(r)) => cli::replay::run(r),
        Some(Command::CheckScripts(c)) => cli::check_scripts::run(c),
        Some(Command::Gpus) => list_gpus().map(|s| print!("{s}")),
        Some(Command::Bake(b)) => cli::bake::run(b),
        Some(Command::Soak(s)) => cli::soak::run(s),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            let missing_driver = e.chain().any(|c| c.downcast_ref::<VkError>().is_some_and(VkError::is_missing_driver));
            ExitCode::from(if missing_driver { 2 } else { 1 })
        }
    }
}
