//! Replays without a window (`yamidama replay FILE`): a recorded game played back on the
//! simulation alone and its outcome, the autopilot's recording, and a screenshot of a moment.

use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};

use crate::game::input::{RecordedScripts, Replay};
use crate::game::level::{default_scene, Level};
use crate::game::replay::{self, Autopilot, Outcome};
use crate::game::world::World;

#[derive(Clone, Debug)]
pub struct ReplayArgs {
    pub file: PathBuf,
    pub scene: Option<PathBuf>,
    /// Record the autopilot's game into `file` first (at most this many seconds), then play it.
    pub record_autopilot: Option<(u64, f32)>,
    /// Extra soldiers, spread over the courtyard and the hall (the simulation's stress test).
    pub extra_soldiers: usize,
    /// The state scripts and the mods stacked over them (None: the built-in brains).
    pub scripts: Option<crate::script::Sources>,
    /// With `record_autopilot`: walk these points and stand at each so many seconds,
    /// instead of playing the game (the AI trials' recordings).
    pub route: Option<Vec<(glam::Vec3, f32)>>,
    /// Simulate on past the outcome to the replay's last tick (the AI's cost at scale goes
    /// on after the hero falls: the enemies walk home).
    pub to_end: bool,
    /// With `record_autopilot`: skilled, fighter, reckless or turtle (`Autopilot::by_name`).
    pub pilot: String,
    /// With `record_autopilot`: start at the boss arena's checkpoint.
    pub from_checkpoint: bool,
}

/// The scene a replay plays on: `--scene` when given, else the one the replay names (in the
/// game's scenes folder), else the fortress.
pub fn scene_of(given: Option<&Path>, rec: Option<&Replay>) -> Option<PathBuf> {
    given.map(Path::to_path_buf).or_else(|| {
        let name = rec?.scene.as_ref()?;
        Some(default_scene().parent().unwrap_or(Path::new(".")).join(name))
    })
}

/// The name a recording gives `scene` (when it is one of the game's scenes, not the fortress).
fn scene_name(scene: Option<&Path>) -> Option<String> {
    let scene = scene?;
    let name = scene.file_name()?.to_str()?.to_string();
    let ours = default_scene().parent().map(|d| d.join(&name));
    let same = ours.and_then(|o| std::fs::canonicalize(o).ok()) == std::fs::canonicalize(scene).ok();
    if !same || !crate::game::input::scene_name_ok(&name) {
        eprintln!(
            "note: {} is not in the game's scenes folder: the recording does not name it (play it with --scene)",
            scene.display()
        );
        return None;
    }
    (name != "fortress.toml").then_some(name)
}

/// Drives `w`'s enemies with the scripts under `root`, reporting compile errors.
fn attach_scripts(
    w: &mut World,
    sources: Option<&crate::script::Sources>,
) -> Result<Option<std::rc::Rc<std::cell::RefCell<crate::script::Runtime>>>> {
    let Some(sources) = sources else { return Ok(None) };
    let rt = crate::script::attach_stack(w, sources).map_err(|e| anyhow::anyhow!("loading the scripts: {e}"))?;
    if !sources.mods.is_empty() {
        for line in &rt.borrow().report {
            eprintln!("{line}");
        }
    }
    for e in &rt.borrow().errors {
        eprintln!("script error: {e}");
    }
    Ok(Some(rt))
}

/// What a game driven by `runtime` records (None: the built-in brains).
pub fn scripts_now(runtime: Option<&crate::script::Runtime>) -> RecordedScripts {
    runtime.map_or(RecordedScripts::Builtin, |rt| rt.recorded_scripts())
}

/// What to tell someone playing `rec` (read from `file`) with `runtime`'s scripts (None:
/// the built-in brains): nothing when they are the scripts it was recorded with.
pub fn script_notes(rec: &Replay, file: &str, runtime: Option<&crate::script::Runtime>) -> Vec<String> {
    let files = |kind: &str| runtime.map(|rt| rt.kind_files(kind)).unwrap_or_default();
    rec.scripts.notes(&scripts_now(runtime), file, &files)
}

/// Prints `script_notes` to stderr.
fn print_script_notes(
    rec: &Replay,
    file: &Path,
    runtime: Option<&std::rc::Rc<std::cell::RefCell<crate::script::Runtime>>>,
) {
    let rt = runtime.map(|r| r.borrow());
    for n in script_notes(rec, &file.display().to_string(), rt.as_deref()) {
        eprintln!("{n}");
    }
}

/// The level with `n` more soldier spawns on a grid over the courtyard and the hall.
fn with_extra_soldiers(mut level: Level, n: usize) -> Level {
    for i in 0..n {
        let (col, row) = ((i % 10) as f32, (i / 10) as f32);
        let z = if row < 5.0 { 24.0 - row * 3.0 } else { -4.0 - (row - 5.0) * 3.0 };
        level.scene.spawns.push(crate::scene::SpawnPoint {
            name: "soldier".into(),
            position: glam::Vec3::new(-12.0 + col * 2.6, 0.0, z),
            yaw_degrees: 180.0,
        });
    }
    level
}

pub fn load_level(scene: Option<&Path>) -> Result<Level> {
    let path = scene.map(Path::to_path_buf).unwrap_or_else(default_scene);
    Level::load(&path).with_context(|| format!("loading the level {}", path.display()))
}

/// Runs the replay without a window: the simulation only.
pub fn run_headless(args: &ReplayArgs) -> Result<Outcome> {
    if let Some(sources) = &args.scripts {
        // Problems are reported once, by attach_scripts.
        let _ = crate::script::kinds::register_kinds(sources);
    }
    if let Some((seed, seconds)) = args.record_autopilot {
        let level = with_extra_soldiers(load_level(args.scene.as_deref())?, args.extra_soldiers);
        let mut w = World::new(&level.scene, level.durations.clone(), seed)?;
        let runtime = attach_scripts(&mut w, args.scripts.as_ref())?;
        let mut pilot = match &args.route {
            Some(route) => Autopilot::walking(route.clone()),
            None => Autopilot::by_name(&args.pilot).ok_or_else(|| anyhow::anyhow!("no autopilot '{}'", args.pilot))?,
        };
        if args.from_checkpoint {
            w.start_at_checkpoint().map_err(|m| anyhow::anyhow!("--from-checkpoint: {m}"))?;
        }
        let (mut rec, out) = replay::record(&mut w, &mut pilot, seed, (seconds * 60.0) as u64);
        rec.at_checkpoint = args.from_checkpoint;
        rec.scripts = scripts_now(runtime.as_ref().map(|r| r.borrow()).as_deref());
        rec.scene = scene_name(args.scene.as_deref());
        std::fs::write(&args.file, rec.to_text()).with_context(|| format!("writing {}", args.file.display()))?;
        eprintln!("recorded the autopilot into {} ({out})", args.file.display());
    }
    let rec = Replay::load(&args.file)?;
    let scene = scene_of(args.scene.as_deref(), Some(&rec));
    let level = with_extra_soldiers(load_level(scene.as_deref())?, args.extra_soldiers);
    let mut w = World::new(&level.scene, level.durations.clone(), rec.seed)?;
    let runtime = attach_scripts(&mut w, args.scripts.as_ref())?;
    print_script_notes(&rec, &args.file, runtime.as_ref());
    replay::prepare(&mut w, &rec).map_err(|m| anyhow::anyhow!("{}: {m}", args.file.display()))?;
    let started = std::time::Instant::now();
    let mut last_report = 0;
    let mut steps = Vec::new();
    let mut ai = AiCost::default();
    let mut t_step = std::time::Instant::now();
    let each_tick = |w: &World| {
        steps.push(t_step.elapsed().as_secs_f64() * 1e3);
        ai.add(w);
        let s = w.tick / 600;
        if s > last_report {
            last_report = s;
            eprintln!(
                "  {:>4.0} s  hp {:>3.0}  phase {:?}  enemies left {}",
                w.seconds(),
                w.hero.hp,
                w.phase,
                w.enemies.iter().filter(|e| e.alive()).count()
            );
        }
        t_step = std::time::Instant::now();
    };
    let out = if args.to_end { play_to_end(&mut w, &rec, each_tick) } else { replay::play(&mut w, &rec, each_tick) };
    steps.sort_by(f64::total_cmp);
    if !steps.is_empty() {
        let at = |q: f64| steps[((steps.len() - 1) as f64 * q) as usize];
        eprintln!(
            "simulation step ({} enemies): median {:.3} ms, p99 {:.3} ms, worst {:.3} ms over {} ticks",
            w.enemies.len(),
            at(0.5),
            at(0.99),
            steps[steps.len() - 1],
            steps.len()
        );
    }
    if let Some(rt) = &runtime {
        let mut us = rt.borrow().call_us.clone();
        us.sort_by(f32::total_cmp);
        if !us.is_empty() {
            let per_tick = us.iter().sum::<f32>() / steps.len().max(1) as f32;
            eprintln!(
                "script calls: {} ({} errors), median {:.1} us, p99 {:.1} us; {:.3} ms of scripts per tick",
                us.len(),
                rt.borrow().errors.len(),
                us[us.len() / 2],
                us[(us.len() - 1) * 99 / 100],
                per_tick / 1000.0
            );
        }
    }
    ai.report();
    eprintln!(
        "simulated {} ticks in {:.2} s ({:.0} ticks/s)",
        w.tick,
        started.elapsed().as_secs_f64(),
        w.tick as f64 / started.elapsed().as_secs_f64().max(1e-9)
    );
    Ok(out)
}

/// `replay::play` that goes on past the outcome, to the replay's last tick.
fn play_to_end(w: &mut World, rec: &Replay, mut each_tick: impl FnMut(&World)) -> Outcome {
    let mut outcome = None;
    while w.tick < rec.end {
        w.step(rec.input_at(w.tick));
        each_tick(w);
        w.events.clear();
        if w.over() && outcome.is_none() {
            outcome = Some(replay::outcome(w));
        }
    }
    outcome.unwrap_or_else(|| replay::outcome(w))
}

/// The enemies' thinking per tick: sight, paths and steering, and their scripts (which
/// include the sight and steering they ask for), as medians over the ticks.
#[derive(Default)]
struct AiCost {
    sight_us: Vec<f32>,
    steering_us: Vec<f32>,
    scripts_us: Vec<f32>,
    rays: u64,
    searches: u64,
    expansions: u64,
    ticks: u64,
}

impl AiCost {
    fn add(&mut self, w: &World) {
        let s = &w.surroundings;
        self.sight_us.push(s.cost.sight_us);
        self.steering_us.push(s.cost.steering_us);
        self.scripts_us.push(w.enemies.iter().map(|e| e.script_us).sum());
        self.rays += s.cost.rays as u64;
        self.searches += s.paths.searches as u64;
        self.expansions += s.paths.spent as u64;
        self.ticks += 1;
    }

    fn report(&mut self) {
        if self.ticks == 0 {
            return;
        }
        let median = |v: &mut Vec<f32>| {
            v.sort_by(f32::total_cmp);
            v[v.len() / 2] / 1000.0
        };
        let (sight, steering, scripts) =
            (median(&mut self.sight_us), median(&mut self.steering_us), median(&mut self.scripts_us));
        let n = self.ticks as f64;
        eprintln!(
            "enemy AI per tick (medians): sight {sight:.3} ms ({:.0} rays), paths and steering {steering:.3} ms \
             ({:.1} searches, {:.0} expansions), scripts {scripts:.3} ms (they include the sight and paths they ask for)",
            self.rays as f64 / n,
            self.searches as f64 / n,
            self.expansions as f64 / n,
        );
    }
}

/// Plays `replay` headless up to `seconds` and renders that moment to a PNG (`size`): the
/// README's game screenshots. The last `settle` ticks are rendered too (particles, blends).
#[allow(clippy::too_many_arguments)] // the replay, the moment, and how to render it
pub fn screenshot(
    args: &ReplayArgs,
    seconds: f32,
    overlay: &str,
    size: (u32, u32),
    settings: &crate::settings::Settings,
    device: &super::DeviceOptions,
    out: &Path,
) -> Result<()> {
    use crate::game::present::Presenter;
    use crate::render::frame_data::View;
    use crate::render::Renderer;
    let spares = args.scripts.as_ref().map(|s| crate::script::kinds::register_kinds_and_slots(s).1).unwrap_or_default();
    let rec = Replay::load(&args.file)?;
    let path = scene_of(args.scene.as_deref(), Some(&rec)).unwrap_or_else(default_scene);
    let level =
        Level::load_with_spares(&path, &spares).with_context(|| format!("loading the level {}", path.display()))?;
    let mut w = World::new(&level.scene, level.durations.clone(), rec.seed)?;
    let runtime = attach_scripts(&mut w, args.scripts.as_ref())?;
    print_script_notes(&rec, &args.file, runtime.as_ref());
    replay::prepare(&mut w, &rec).map_err(|m| anyhow::anyhow!("{}: {m}", args.file.display()))?;
    let mut scene = level.scene.clone();
    settings.apply_to_scene(&mut scene);
    let mut settings = settings.clone();
    settings.overlay = overlay != "none";
    let mut hud = crate::game::hud::Hud::new();
    let menu = match overlay {
        "title" => Some(crate::game::menu::Menu::new(crate::game::menu::Screen::Title)),
        "pause" => Some(crate::game::menu::Menu::new(crate::game::menu::Screen::Paused)),
        "settings" => Some(crate::game::menu::Menu::new(crate::game::menu::Screen::Settings { from_title: true })),
        "hud" | "debug" | "none" => None,
        other => anyhow::bail!("--overlay {other}: expected hud, debug, title, pause, settings or none"),
    };
    let ctx = super::create_context(device, Vec::new(), false)?;
    let mut r = super::offscreen_renderer(&ctx.gpu, &scene, size, View::Lit, &settings)?;
    let mut presenter = Presenter::new(&level);
    // Past the replay's end the world goes on with no input (the outcome's banner, say).
    let target = ((seconds * 60.0) as u64).min(rec.end + 60 * 30);
    let settle = 20;
    let atlas = crate::ui::Atlas::build();
    let draw_overlay = |w: &World, r: &mut Renderer, hud: &crate::game::hud::Hud| {
        if !r.has_overlay() {
            return;
        }
        let mut c = crate::ui::Canvas::new(&atlas, size.0 as f32, size.1 as f32, size.1 as f32 / 720.0);
        let cam = Presenter::camera_of(w);
        let view_proj = cam.projection(size.0 as f32 / size.1 as f32) * cam.view();
        match &menu {
            Some(m) => m.draw(&crate::game::config::Config::default(), &mut c, None),
            None => hud.draw(w, view_proj, &mut c),
        }
        if overlay == "debug" {
            let last = runtime.as_ref().and_then(|r| r.borrow().errors.last().map(|e| e.to_string()));
            crate::game::debug_view::draw(&crate::game::debug_view::DebugFrame::of(w, last), view_proj, &mut c);
        }
        r.apply(crate::frame_input::FrameInput { overlay: Some(c.quads), ..Default::default() });
    };
    while w.tick < target {
        let before = w.events.len();
        let input = if w.tick < rec.end { rec.input_at(w.tick) } else { Default::default() };
        w.step(input);
        hud.update(&w, &w.events[before..], crate::game::input::TICK);
        if w.tick + settle >= target {
            r.apply(presenter.apply(&level, &w, crate::game::input::TICK));
            draw_overlay(&w, &mut r, &hud);
            r.render_offscreen(&presenter.camera(&w))?;
        }
        w.events.clear();
    }
    r.apply(presenter.apply(&level, &w, crate::game::input::TICK));
    draw_overlay(&w, &mut r, &hud);
    r.render_offscreen(&presenter.camera(&w))?;
    let img = r.read_output()?;
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).ok();
    }
    img.save(out).with_context(|| format!("writing {}", out.display()))?;
    eprintln!("{} at {:.1} s: {}", out.display(), w.seconds(), crate::game::present::status_line(&w));
    Ok(())
}
