//! The `yamidama` command line: `play` (default), `render`, `bench`, `replay`, `gpus`, `bake`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, Parser, Subcommand};

use yamidama::app::headless::{render, RenderArgs};
use yamidama::app::window::{display_available, play, GameOptions, PlayArgs};
use yamidama::app::{list_gpus, parse_size, DeviceOptions};
use yamidama::render::frame_data::View;
use yamidama::settings::{help_text, Settings};
use yamidama::vk::{GpuChoice, VkError};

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
    Play(PlayOpts),
    /// Render frames without a window and write the last one to PNG.
    #[command(after_help = help_text())]
    Render(RenderOpts),
    /// Measure what every quality knob costs in GPU time and how far it is from the reference
    /// (FLIP, PSNR, worst tile), with memory; writes DIR/bench.md, DIR/bench.json and plots.
    #[command(
        after_help = "Full run: the fortress and the courtyard's figures, every knob (docs/bench). --quick: the demo and a few settings, for the test suite. A full run takes minutes on a GPU, about 15 on lavapipe at 320x180."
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

#[derive(Args, Clone)]
struct SoakOpts {
    /// How long to run, in minutes.
    #[arg(long, default_value_t = 60.0)]
    minutes: f64,
    /// Seconds between memory samples.
    #[arg(long, default_value_t = 5.0)]
    sample_every: f64,
    /// The replay played on a loop.
    #[arg(long, default_value = "assets/replays/victory.replay")]
    replay: PathBuf,
    /// Where soak.tsv, soak.png and soak.md go.
    #[arg(long, default_value = "out/soak")]
    out: PathBuf,
    /// A knob for the whole run, KEY=VALUE (repeatable); `validation=on` for zero-message checks.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Args, Clone)]
struct BenchOpts {
    /// One scene file instead of the bench's own scenes.
    #[arg(long)]
    scene: Option<String>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Measured frames per viewpoint and setting (after a warm-up of at least half a second).
    #[arg(long, default_value_t = 20)]
    frames: u32,
    /// Few settings of a few knobs on the demo at a small size (seconds, for tests).
    #[arg(long)]
    quick: bool,
    /// Where to write bench.md, bench.json and the plots.
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// GPU to use: an index from `yamidama gpus`, or part of its name.
    #[arg(long)]
    gpu: Option<String>,
    /// A knob for every run, KEY=VALUE (repeatable); validation is off unless set here.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Bench only these knobs (comma-separated, e.g. quality,shadow_filter). Default: all.
    #[arg(long, value_delimiter = ',')]
    knobs: Vec<String>,
    /// Measure nothing: write bench.md and the plots again from this bench.json into --out.
    #[arg(long, value_name = "BENCH_JSON")]
    replot: Option<PathBuf>,
}

#[derive(Args, Clone)]
struct CheckOpts {
    /// A script root (holding ai/<kind>/<state>.lua) or a mod (with a mod.toml). Default: the
    /// shipped scripts/.
    dir: Option<PathBuf>,
    /// As on play and replay: mods (folders with a mod.toml) stacked over the shipped scripts
    /// in the order given, or one script root first. Repeatable.
    #[arg(long)]
    scripts: Vec<PathBuf>,
    /// Print the LuaLS type stubs for the API (scripts/api/yamidama.lua) and exit.
    #[arg(long)]
    stubs: bool,
    /// Print the API reference table (docs/modding.md) and exit.
    #[arg(long)]
    reference: bool,
}

#[derive(Args, Clone)]
struct ReplayOpts {
    /// A mod (a folder with a mod.toml) stacked over the shipped scripts/; repeat it to stack
    /// several, in order. A folder without mod.toml is a whole script root instead (first only).
    #[arg(long)]
    scripts: Vec<PathBuf>,
    /// Use the built-in Rust brains instead of the state scripts.
    #[arg(long)]
    builtin_ai: bool,
    /// The replay file (text: docs/game.md).
    file: PathBuf,
    /// Simulate only: no window, no GPU (the only mode for now; a window replay comes with
    /// the game's window).
    #[arg(long)]
    headless: bool,
    /// Level scene file. Default: assets/scenes/fortress.toml.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Let the autopilot play first and write its input to FILE, with this seed.
    #[arg(long, value_name = "SEED")]
    record_autopilot: Option<u64>,
    /// With --record-autopilot: instead of playing, walk to these points and stand at each
    /// ("X,Z[,WAIT] ...": metres, and seconds to stand there), as the AI trials' replays are
    /// recorded.
    #[arg(long, value_name = "POINTS")]
    route: Option<String>,
    /// With --record-autopilot: how the autopilot plays: skilled (parries, blocks, rolls,
    /// locks on), fighter (rolls, never blocks), reckless (never rolls nor blocks), turtle
    /// (only holds the shield up).
    #[arg(long, default_value = "skilled", value_parser = ["skilled", "fighter", "reckless", "turtle"])]
    pilot: String,
    /// With --record-autopilot: start at the boss arena's checkpoint (the replay says so).
    #[arg(long)]
    from_checkpoint: bool,
    /// Simulate on past the outcome to the replay's last tick (for the AI's cost at scale).
    #[arg(long)]
    to_end: bool,
    /// The longest game the autopilot plays, in seconds.
    #[arg(long, default_value_t = 600.0)]
    max_seconds: f32,
    /// Render the game at this many seconds into the replay to --out (a PNG) and stop.
    #[arg(long, value_name = "SECONDS")]
    screenshot_at: Option<f32>,
    /// Add this many soldiers over the courtyard and the hall (a stress test of the
    /// simulation; the step's median and worst time are printed either way).
    #[arg(long, default_value_t = 0)]
    extra_soldiers: usize,
    /// What --screenshot-at draws over the game: hud, debug (the HUD and the enemies' debug
    /// overlay, F3 in the game), title, pause, settings or none.
    #[arg(long, default_value = "hud")]
    overlay: String,
    /// Where --screenshot-at writes.
    #[arg(long, default_value = "out/game.png")]
    out: PathBuf,
    /// Screenshot size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// A knob for the screenshot's renderer, KEY=VALUE (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(Args, Clone)]
struct BakeOpts {
    /// Where to write (the files land in DIR/models and DIR/scenes).
    #[arg(long, default_value = "assets")]
    out: PathBuf,
    /// Write nothing; compare with what is in DIR and fail if any file differs.
    #[arg(long)]
    check: bool,
}

#[derive(Args, Clone)]
struct Common {
    /// Scene to load (built-in: demo). Default: demo.
    #[arg(long)]
    scene: Option<String>,
    /// GPU to use: an index from `yamidama gpus`, or part of its name. Default: the best one.
    #[arg(long)]
    gpu: Option<String>,
    /// Set a knob, KEY=VALUE (repeatable); `yamidama render --help` lists the keys.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// What to show: lit, albedo, normal, depth, roughness, metallic, emission, lights (per-tile
    /// heat map), lit_no_post, position.
    #[arg(long, default_value = "lit")]
    view: String,
}

#[derive(Args, Clone)]
struct PlayOpts {
    #[command(flatten)]
    common: Common,
    /// Window size, WIDTHxHEIGHT (default: the settings file's, or 1280x720).
    #[arg(long)]
    size: Option<String>,
    /// A mod (a folder with a mod.toml) stacked over the shipped scripts/; repeat it to stack
    /// several, in order. A folder without mod.toml is a whole script root instead (first only).
    #[arg(long)]
    scripts: Vec<PathBuf>,
    /// Neither read nor write the settings file (defaults for this run).
    #[arg(long)]
    no_config: bool,
    /// Record your input into this replay file (play it back with `yamidama replay FILE`).
    #[arg(long, value_name = "FILE")]
    record: Option<PathBuf>,
    /// Seed of the game's random numbers.
    #[arg(long, default_value_t = 1)]
    seed: u64,
}

#[derive(Args, Clone)]
struct RenderOpts {
    #[command(flatten)]
    common: Common,
    /// PNG file to write.
    #[arg(long, default_value = "out/render.png")]
    out: PathBuf,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Frames to render (GPU times are medians over them); the last one is written.
    #[arg(long, default_value_t = 1)]
    frames: u32,
    /// Write stats (device, per-pass GPU ms, validation counts, GPU memory) as JSON here.
    #[arg(long, value_name = "FILE")]
    stats_json: Option<PathBuf>,
    /// Mods or a script root, as on play: their enemy kinds are registered and their scripts
    /// checked (a still frame runs no AI; problems are printed). Repeatable.
    #[arg(long)]
    scripts: Vec<PathBuf>,
}

fn device_options(common: &Common, settings: &Settings) -> DeviceOptions {
    DeviceOptions {
        gpu: common.gpu.as_deref().map(GpuChoice::parse).unwrap_or_default(),
        validation: settings.validation_enabled(),
        require_validation: std::env::var_os("YAMIDAMA_REQUIRE_VALIDATION").is_some(),
    }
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
        device: device_options(&opts.common, &settings),
        settings,
        stats_json: opts.stats_json.clone(),
    })
}

fn run_render(opts: &RenderOpts) -> Result<()> {
    if !opts.scripts.is_empty() {
        for p in yamidama::script::check::check_stack(&script_sources(&opts.scripts)?) {
            eprintln!("script problem: {p}");
        }
    }
    let args = render_args(opts)?;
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
    if let Some(p) = &opts.stats_json {
        println!("wrote {}", p.display());
    }
    if s.validation.errors + s.validation.warnings > 0 {
        eprintln!("validation: {} error(s), {} warning(s)", s.validation.errors, s.validation.warnings);
    }
    Ok(())
}

fn run_play(opts: &PlayOpts) -> Result<()> {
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
            stats_json: None,
            scripts: Vec::new(),
        };
        run_render(&ropts)?;
        let abs = std::fs::canonicalize(&out).unwrap_or(out);
        println!("no window was opened; the frame is at {}", abs.display());
        return Ok(());
    }
    let device = device_options(&opts.common, &settings);
    let config = (!opts.no_config).then(yamidama::game::config::default_path);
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
            let (c, _) = yamidama::game::config::Config::load_quiet(path);
            (c.width, c.height)
        }
        _ => (width, height),
    };
    let cli_pairs = opts.common.set.clone();
    let args = PlayArgs { scene: opts.common.scene.clone(), width, height, view, settings, device, game, cli_pairs };
    let report = play(args, None)?;
    println!("played {} frames", report.frames_presented);
    if let Some(o) = report.outcome {
        println!("{o}");
    }
    Ok(())
}

/// The level `play` runs as a game: the fortress without `--scene`, or a scene file with a
/// `player` spawn; None for anything else (the fly-camera viewer).
fn game_level(scene: Option<&str>) -> Result<Option<PathBuf>> {
    let Some(s) = scene else { return Ok(Some(yamidama::game::level::default_scene())) };
    if !s.ends_with(".toml") {
        return Ok(None);
    }
    let file = yamidama::scene::file::load(std::path::Path::new(s))?;
    Ok(file.spawns.iter().any(|p| p.name == "player").then(|| PathBuf::from(s)))
}

/// A replay played in a window on `level` (the soak and `yamidama replay` with a display):
/// straight into play, the built-in brains unless the caller names scripts, no settings file.
fn window_replay(
    playback: yamidama::game::input::Replay,
    settings: Settings,
    size: (u32, u32),
    level: PathBuf,
) -> PlayArgs {
    PlayArgs {
        scene: None,
        width: size.0,
        height: size.1,
        view: View::Lit,
        device: DeviceOptions {
            gpu: GpuChoice::default(),
            validation: settings.validation_enabled(),
            require_validation: std::env::var_os("YAMIDAMA_REQUIRE_VALIDATION").is_some(),
        },
        settings,
        game: Some(GameOptions {
            level,
            seed: playback.seed,
            record: None,
            playback: Some(playback),
            title: false,
            config: None,
            scripts: None,
            loop_playback: false,
        }),
        cli_pairs: Vec::new(),
    }
}

fn run_soak(opts: &SoakOpts) -> Result<()> {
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
    let playback = yamidama::game::input::Replay::load(&opts.replay)?;
    let settings = Settings::from_pairs(&opts.set)?;
    let (width, height) = yamidama::app::soak::START_SIZE;
    let mut args = window_replay(playback, settings, (width, height), yamidama::game::level::default_scene());
    if let Some(game) = args.game.as_mut() {
        game.title = true;
        game.scripts = Some(yamidama::script::Sources::root(&yamidama::script::default_root()));
        game.loop_playback = true;
    }
    args.cli_pairs = opts.set.clone();
    let plan = yamidama::app::soak::SoakPlan {
        duration: std::time::Duration::from_secs_f64(opts.minutes * 60.0),
        sample_every: std::time::Duration::from_secs_f64(opts.sample_every),
        out: opts.out.clone(),
    };
    let report = yamidama::app::soak::run(args, plan)?;
    print!("{}", report.summary);
    for m in report.validation_messages.iter().take(5) {
        eprintln!("validation: {m}");
    }
    println!("wrote {}/soak.tsv, soak.png and soak.md", opts.out.display());
    let diverged = yamidama::app::soak::diverged_loops(&report.outcomes);
    if report.validation_total > 0 || diverged > 0 {
        anyhow::bail!(
            "the soak saw {} validation message(s) and {diverged} loop(s) that ended unlike the first",
            report.validation_total
        );
    }
    Ok(())
}

fn run_bake(opts: &BakeOpts) -> Result<()> {
    let t0 = std::time::Instant::now();
    let files = yamidama::content::bake_all(|p| {
        println!("  made {} ({:.1} s)", p.display(), t0.elapsed().as_secs_f64());
    });
    if opts.check {
        let mut differ = Vec::new();
        for f in &files {
            let path = opts.out.join(&f.path);
            if std::fs::read(&path).ok().as_deref() != Some(&f.bytes[..]) {
                differ.push(path.display().to_string());
            }
        }
        if !differ.is_empty() {
            anyhow::bail!("{} baked file(s) differ from what the code makes: {}", differ.len(), differ.join(", "));
        }
        println!("all {} baked files under {} match", files.len(), opts.out.display());
        return Ok(());
    }
    yamidama::content::write_all(&opts.out, &files)
        .map_err(|e| anyhow::anyhow!("cannot write under {}: {e}", opts.out.display()))?;
    for f in &files {
        println!("wrote {} ({} KiB)", opts.out.join(&f.path).display(), f.bytes.len().div_ceil(1024));
    }
    Ok(())
}

/// The `--scripts` folders as what the game runs: mods stacked over the shipped scripts.
fn script_sources(folders: &[PathBuf]) -> Result<yamidama::script::Sources> {
    yamidama::script::Sources::from_folders(folders, &yamidama::script::default_root()).map_err(anyhow::Error::msg)
}

fn run_check_scripts(opts: &CheckOpts) -> Result<()> {
    if opts.stubs {
        print!("{}", yamidama::script::api::stubs());
        return Ok(());
    }
    if opts.reference {
        print!("{}", yamidama::script::api::reference_table());
        return Ok(());
    }
    let folders: Vec<PathBuf> = opts.dir.iter().chain(&opts.scripts).cloned().collect();
    let sources = script_sources(&folders)?;
    let problems = yamidama::script::check::check_stack(&sources);
    if let Ok(rt) = yamidama::script::Runtime::load_stack(&sources) {
        for line in &rt.report {
            println!("{line}");
        }
    }
    for p in &problems {
        println!("{p}");
    }
    let what = std::iter::once(sources.root.display().to_string())
        .chain(sources.mods.iter().map(|m| m.display().to_string()))
        .collect::<Vec<_>>()
        .join(" + ");
    if problems.is_empty() {
        println!("scripts under {what} are fine");
        Ok(())
    } else {
        anyhow::bail!("{} problem(s) in the scripts under {what}", problems.len())
    }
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

fn run_replay(opts: &ReplayOpts) -> Result<()> {
    let longest = yamidama::game::input::MAX_REPLAY_TICKS as f32 / 60.0;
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
    let args = yamidama::app::replay::ReplayArgs {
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
    if let Some(at) = opts.screenshot_at {
        let settings = Settings::from_pairs(&opts.set)?;
        let device = DeviceOptions {
            gpu: GpuChoice::default(),
            validation: settings.validation_enabled(),
            require_validation: std::env::var_os("YAMIDAMA_REQUIRE_VALIDATION").is_some(),
        };
        let size = parse_size(&opts.size)?;
        return yamidama::app::replay::screenshot(&args, at, &opts.overlay, size, &settings, &device, &opts.out);
    }
    if !opts.headless && display_available() && opts.record_autopilot.is_none() {
        let playback = yamidama::game::input::Replay::load(&opts.file)?;
        let settings = Settings::from_pairs(&opts.set)?;
        let (width, height) = parse_size(&opts.size)?;
        let level = yamidama::app::replay::scene_of(opts.scene.as_deref(), Some(&playback))
            .unwrap_or_else(yamidama::game::level::default_scene);
        let scripts = args.scripts.clone();
        let mut args = window_replay(playback, settings, (width, height), level);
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
        return Ok(());
    }
    let out = yamidama::app::replay::run_headless(&args)?;
    println!("{out}");
    Ok(())
}

fn run_bench(opts: &BenchOpts) -> Result<()> {
    if let Some(json) = &opts.replot {
        let report = yamidama::app::bench::replot(json, &opts.out)?;
        println!(
            "{} settings on {}: wrote {}/bench.md and plots",
            report.rows.len(),
            report.device,
            opts.out.display()
        );
        return Ok(());
    }
    let (width, height) = parse_size(&opts.size)?;
    // Validation off unless asked for: it would be timed too.
    let mut base = vec!["validation=off".to_string()];
    base.extend(opts.set.iter().cloned());
    let settings = Settings::from_pairs(&base)?;
    let args = yamidama::app::bench::BenchArgs {
        scene: opts.scene.clone(),
        width,
        height,
        frames: opts.frames,
        quick: opts.quick,
        out: opts.out.clone(),
        device: DeviceOptions {
            gpu: opts.gpu.as_deref().map(GpuChoice::parse).unwrap_or_default(),
            validation: settings.validation_enabled(),
            require_validation: std::env::var_os("YAMIDAMA_REQUIRE_VALIDATION").is_some(),
        },
        base,
        knobs: opts.knobs.clone(),
    };
    let report = yamidama::app::bench::run(&args)?;
    println!(
        "{} settings on {}; wrote {}/bench.md, bench.json and plots",
        report.rows.len(),
        report.device,
        opts.out.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match &cli.command {
        None => run_play(&cli.play),
        Some(Command::Play(p)) => run_play(p),
        Some(Command::Render(r)) => run_render(r),
        Some(Command::Bench(b)) => run_bench(b),
        Some(Command::Replay(r)) => run_replay(r),
        Some(Command::CheckScripts(c)) => run_check_scripts(c),
        Some(Command::Gpus) => list_gpus().map(|s| print!("{s}")),
        Some(Command::Bake(b)) => run_bake(b),
        Some(Command::Soak(s)) => run_soak(s),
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
