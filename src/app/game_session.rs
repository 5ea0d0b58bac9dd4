//! The game inside the window: the title screen, play, pause and settings menus, fades, the
//! HUD, the settings file, restarting after the outcome, and recording or playing back the
//! input. It speaks to the window through key names and requests, to the renderer through
//! its public calls (poses, placements, overlay quads): no Vulkan here.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use glam::Vec2;

use crate::audio::Audio;
use crate::game::config::Config;
use crate::game::hud::Hud;
use crate::game::input::{self as gi, FixedStep, InputFrame, Replay, TICK};
use crate::game::level::Level;
use crate::game::menu::{Menu, MenuAction, MenuInput, Screen};
use crate::game::present::{status_line, Presenter};
use crate::game::world::World;
use crate::render::frame_data::Camera;
use crate::render::Renderer;
use crate::ui::Canvas;

/// The key that shows and hides the enemies' debug overlay (winit's name).
pub const DEBUG_OVERLAY_KEY: &str = "F3";

/// Seconds the outcome banner stays before the game goes back to the title.
const RESTART_AFTER: f32 = 5.0;
const FADE_OUT: f32 = 0.45;
const FADE_IN: f32 = 0.7;

/// What the session asks the window to do.
#[derive(Clone, Debug, PartialEq)]
pub enum Request {
    Quit,
    /// Resolution, fullscreen and vsync from the settings.
    Display {
        width: u32,
        height: u32,
        fullscreen: bool,
        vsync: bool,
    },
    /// A new quality preset: the renderer is rebuilt with it.
    Quality(String),
}

/// What the last frame's simulation cost on the CPU, in microseconds (the frame profiler's
/// rows: `dev_overlay/`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TickTimes {
    /// Ticks simulated in the frame (0 under a menu).
    pub ticks: u32,
    /// The menus, and the keys and sticks made into the game's input.
    pub input_us: f32,
    /// The enemies' state scripts.
    pub scripts_us: f32,
    /// Characters moved and the physics world stepped.
    pub physics_us: f32,
    /// The rest of the ticks: the hero, the built-in brains, combat, the world's state.
    pub game_us: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Fade {
    /// To black, then do this.
    Out(f32, AfterFade),
    In(f32),
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum AfterFade {
    StartGame,
    ToTitle,
}

pub struct GameSession {
    pub level: Level,
    /// The UI atlas the HUD and menus are laid out against (the renderer has its texture).
    atlas: crate::ui::Atlas,
    pub world: World,
    presenter: Presenter,
    hud: Hud,
    /// None while playing.
    menu: Option<Menu>,
    pub config: Config,
    config_path: Option<PathBuf>,
    /// A message for the player (a bad settings file), and how long it has been shown.
    warning: Option<(String, f32)>,
    fade: Option<Fade>,
    step: FixedStep,
    seed: u64,
    record: Option<(PathBuf, Replay)>,
    playback: Option<Replay>,
    /// At the replay's end, back to the title and, on Start, the replay again (the soak).
    loop_playback: bool,
    over_for: f32,
    held: BTreeSet<String>,
    pressed: Vec<String>,
    requests: Vec<Request>,
    pub audio: Audio,
    /// The music track last asked for.
    music: Option<&'static str>,
    /// The state scripts (shared with the world's brains) and when they were last polled
    /// for changes; errors already shown.
    runtime: Option<std::rc::Rc<std::cell::RefCell<crate::script::Runtime>>>,
    reload_timer: f32,
    shown_errors: u64,
    /// The gamepad's sticks (left: move, right: camera), dead zone applied.
    pad_sticks: (Vec2, Vec2),
    /// Metres the hero has walked since the last footstep.
    stride: f32,
    /// The enemies' debug overlay (F3): kind, state, paths, hit shapes, tokens, script cost.
    debug_overlay: bool,
    last_feet: glam::Vec3,
    /// The last frame's simulation, timed.
    pub tick_times: TickTimes,
}

impl GameSession {
    /// `title`: start at the title screen (else straight into play, as replays do).
    /// `config_path`: the settings file to read and write (None: defaults, never saved).
    pub fn new(
        scene: &Path,
        seed: u64,
        record: Option<PathBuf>,
        playback: Option<Replay>,
        title: bool,
        config_path: Option<PathBuf>,
        scripts: Option<crate::script::Sources>,
    ) -> Result<GameSession> {
        eprintln!("loading {} ...", scene.display());
        let (config, warning) = match &config_path {
            Some(p) => Config::load(p),
            None => (Config::default(), None),
        };
        // A difficulty other than normal is a script layer under the mods (a replay plays
        // with the scripts it names, whatever the settings say).
        let scripts = scripts.map(|mut s| {
            if playback.is_none() {
                if let Some(layer) = crate::game::save::difficulty_layer(&s.root, &config.difficulty) {
                    s.mods.insert(0, layer);
                }
            }
            s
        });
        let mut spares = std::collections::BTreeMap::new();
        if let Some(sources) = &scripts {
            // Kinds the scripts add must exist before the level places their figures, and
            // the kinds scripts may spawn get hidden figures kept ready.
            let (problems, slots) = crate::script::kinds::register_kinds_and_slots(sources);
            for p in problems {
                eprintln!("script error: {p}");
            }
            spares = slots;
        }
        let t0 = std::time::Instant::now();
        let level = Level::load_with_spares(scene, &spares)
            .with_context(|| format!("loading the level {}", scene.display()))?;
        let seed = playback.as_ref().map_or(seed, |r| r.seed);
        let mut world = World::new(&level.scene, level.durations.clone(), seed)?;
        let runtime = match &scripts {
            Some(sources) => {
                let rt = crate::script::attach_stack(&mut world, sources)
                    .map_err(|e| anyhow::anyhow!("loading the scripts: {e}"))?;
                if !sources.mods.is_empty() || rt.borrow().report.len() > 2 {
                    for line in &rt.borrow().report {
                        eprintln!("{line}");
                    }
                }
                Some(rt)
            }
            None => None,
        };
        if let Some(rec) = &playback {
            crate::game::replay::prepare(&mut world, rec).map_err(|m| anyhow::anyhow!("the replay: {m}"))?;
        }
        let recorded_now = crate::app::replay::scripts_now(runtime.as_ref().map(|r| r.borrow()).as_deref());
        if let Some(rec) = &playback {
            let rt = runtime.as_ref().map(|r| r.borrow());
            for n in crate::app::replay::script_notes(rec, "the replay", rt.as_deref()) {
                eprintln!("{n}");
            }
        }
        eprintln!("  level ready in {:.1} s", t0.elapsed().as_secs_f64());
        if let Some(w) = &warning {
            eprintln!("warning: {w}");
        }
        let presenter = Presenter::new(&level);
        // Sounds sit beside the level's folder (assets/scenes -> assets/sounds).
        let sounds = scene.parent().unwrap_or(Path::new(".")).join("../sounds");
        let silent = std::env::var_os("YAMIDAMA_SILENT").is_some();
        let audio = Audio::start(&sounds, silent);
        match &audio.device {
            Some(d) => eprintln!("  sound on {d}"),
            None => eprintln!("  no audio device: the mixer runs on its clock, silently"),
        }
        audio.volumes(config.master_volume, config.music_volume, config.effects_volume);
        let mut warning = warning;
        if let Some(e) = audio.errors.first() {
            let more = audio.errors.len() - 1;
            let text = if more > 0 { format!("{e} (and {more} more sounds)") } else { e.clone() };
            warning = Some(warning.map_or(text.clone(), |w| format!("{w}; {text}")));
        }
        if let Some(e) = runtime.as_ref().and_then(|r| r.borrow().errors.first().cloned()) {
            eprintln!("script error: {e}");
            warning = Some(warning.map_or(e.to_string(), |w| format!("{w}; {e}")));
        }
        let last_feet = world.hero.feet;
        Ok(GameSession {
            atlas: crate::ui::Atlas::build(),
            level,
            world,
            presenter,
            hud: Hud::new(),
            menu: title.then(|| Menu::new(Screen::Title)),
            config,
            config_path,
            warning: warning.map(|w| (w, 0.0)),
            fade: Some(Fade::In(0.0)),
            step: FixedStep::default(),
            seed,
            record: record.map(|p| (p, Replay { seed, scripts: recorded_now, ..Default::default() })),
            playback,
            loop_playback: false,
            over_for: 0.0,
            held: BTreeSet::new(),
            pressed: Vec::new(),
            requests: Vec::new(),
            audio,
            music: None,
            runtime,
            reload_timer: 0.0,
            shown_errors: 0,
            pad_sticks: (Vec2::ZERO, Vec2::ZERO),
            stride: 0.0,
            debug_overlay: false,
            last_feet,
            tick_times: TickTimes::default(),
        })
    }

    /// A victory's time goes into the save file (beside the settings; never the settings
    /// file itself) when it beats the best at this difficulty.
    fn keep_best_time(&mut self) {
        let Some(dir) = self.config_path.as_ref().and_then(|p| p.parent()) else { return };
        let path = dir.join(crate::game::save::FILE_NAME);
        let (mut save, problem) = crate::game::save::Save::load(&path);
        if let Some(p) = problem {
            log::warn!("{p}");
        }
        let seconds = crate::game::replay::outcome(&self.world).seconds;
        if save.record(&self.config.difficulty, seconds) {
            if let Err(e) = save.store(&path) {
                log::warn!("{}: the best time could not be saved: {e}", path.display());
            }
        }
    }

    /// With a replay: at its end go back to the title instead of asking to quit, and play it
    /// from its start again on Start; the pause menu works as in play (`yamidama soak`).
    pub fn set_loop_playback(&mut self, on: bool) {
        self.loop_playback = on && self.playback.is_some();
    }

    /// The menu on screen and its selected row; None while playing.
    pub fn menu_state(&self) -> Option<(Screen, usize)> {
        self.menu.as_ref().map(|m| (m.screen, m.selected))
    }

    /// `outcome: ...` once the fight is over, None before.
    pub fn outcome_line(&self) -> Option<String> {
        self.world.over().then(|| crate::game::replay::outcome(&self.world).to_string())
    }

    /// A key (winit's name, `KeyW`) went down or up.
    pub fn key(&mut self, name: &str, down: bool) {
        if down {
            if self.held.insert(name.to_string()) {
                self.pressed.push(name.to_string());
            }
        } else {
            self.held.remove(name);
        }
    }

    /// The gamepad's sticks this frame (each axis in [-1, 1], up positive).
    pub fn pad_sticks(&mut self, left: Vec2, right: Vec2) {
        let dead = |v: Vec2| if v.is_finite() && v.length() > 0.15 { v.clamp_length_max(1.0) } else { Vec2::ZERO };
        self.pad_sticks = (dead(left), dead(right));
    }

    /// Forgets held keys (the window lost focus).
    pub fn release_all(&mut self) {
        self.held.clear();
    }

    /// The action's key is held, or its gamepad button (both rebindable in the settings).
    fn bound(&self, action: &str) -> bool {
        let pad = self.config.pad_of(action);
        self.held.contains(self.config.key_of(action)) || (!pad.is_empty() && self.held.contains(pad))
    }

    fn was_pressed(&self, action: &str) -> bool {
        let (k, pad) = (self.config.key_of(action), self.config.pad_of(action));
        self.pressed.iter().any(|p| p == k || (!pad.is_empty() && p == pad))
    }

    /// The bindings as the game's input for this frame.
    fn play_input(&self, mouse_attack: bool) -> InputFrame {
        let axis = |p: &str, n: &str| (self.bound(p) as i32 - self.bound(n) as i32) as f32;
        let mut buttons = 0;
        let actions = [
            ("roll", gi::ROLL),
            ("dash", gi::DASH),
            ("attack", gi::ATTACK),
            ("potion", gi::POTION),
            ("block", gi::BLOCK),
            ("lock_on", gi::LOCK),
            ("switch_target", gi::SWITCH),
        ];
        for (action, b) in actions {
            if self.bound(action) {
                buttons |= b;
            }
        }
        if mouse_attack {
            buttons |= gi::ATTACK;
        }
        let keys_move = Vec2::new(axis("move_right", "move_left"), axis("move_forward", "move_back"));
        let keys_look = Vec2::new(axis("camera_right", "camera_left"), axis("camera_up", "camera_down"));
        InputFrame {
            movement: (keys_move + self.pad_sticks.0).clamp_length_max(1.0),
            look: (keys_look + self.pad_sticks.1).clamp(Vec2::splat(-1.0), Vec2::splat(1.0)),
            buttons,
        }
    }

    fn menu_input(&self) -> MenuInput {
        let any = |names: &[&str]| self.pressed.iter().any(|p| names.contains(&p.as_str()));
        let k = |a: &str| self.config.key_of(a).to_string();
        MenuInput {
            up: any(&["ArrowUp", "PadDPadUp", &k("move_forward")]),
            down: any(&["ArrowDown", "PadDPadDown", &k("move_back")]),
            left: any(&["ArrowLeft", "PadDPadLeft", &k("move_left")]),
            right: any(&["ArrowRight", "PadDPadRight", &k("move_right")]),
            confirm: any(&["Enter", "Space", "NumpadEnter", "PadSouth", &k("roll")]),
            back: any(&["Escape", "Backspace", "PadEast"]),
        }
    }

    fn new_world(&mut self) {
        self.save_recording();
        // A replay plays again from its own seed; a new game gets the next seed.
        let seed = self.playback.as_ref().map_or(self.seed, |r| r.seed);
        if let Ok(mut w) = World::new(&self.level.scene, self.level.durations.clone(), seed) {
            if let Some(rt) = &self.runtime {
                w.set_brains(Box::new(crate::script::ScriptBrains(rt.clone())));
            }
            if let Some(rec) = &self.playback {
                if let Err(m) = crate::game::replay::prepare(&mut w, rec) {
                    log::error!("the replay cannot start: {m}");
                }
            }
            self.world = w;
            self.presenter = Presenter::new(&self.level);
            self.hud = Hud::new();
            self.over_for = 0.0;
            self.step = FixedStep::default();
            if let Some((_, rec)) = &mut self.record {
                let scripts = crate::app::replay::scripts_now(self.runtime.as_ref().map(|r| r.borrow()).as_deref());
                *rec = Replay { seed: self.seed, scripts, ..Default::default() };
            }
        }
        self.seed = self.seed.wrapping_add(1);
    }

    fn settings_changed(&mut self, before: &Config) {
        if let Some(p) = &self.config_path {
            if let Err(e) = self.config.save(p) {
                self.warning = Some((format!("cannot save {}: {e}", p.display()), 0.0));
            }
        }
        let c = &self.config;
        if (c.width, c.height, c.fullscreen, c.vsync) != (before.width, before.height, before.fullscreen, before.vsync)
        {
            self.requests.push(Request::Display {
                width: c.width,
                height: c.height,
                fullscreen: c.fullscreen,
                vsync: c.vsync,
            });
        }
        self.audio.volumes(c.master_volume, c.music_volume, c.effects_volume);
        if c.quality != before.quality {
            self.requests.push(Request::Quality(c.quality.clone()));
        }
    }

    /// One window frame, `elapsed` seconds after the last: menus or the simulation's ticks,
    /// then the scene and the overlay for the renderer. Returns what the window should do.
    pub fn frame(
        &mut self,
        elapsed: f64,
        mouse_look: Vec2,
        mouse_attack: bool,
        renderer: Option<&mut Renderer>,
        scale_factor: f32,
    ) -> Vec<Request> {
        let _frame = crate::profiling::span!("game.frame");
        let mut phase = crate::profiling::span!("game.input_and_menus");
        let frame_from = std::time::Instant::now();
        let dt = elapsed.clamp(0.0, 0.25) as f32;
        let key = self.pressed.first().cloned();
        if self.pressed.iter().any(|p| p == DEBUG_OVERLAY_KEY) {
            self.debug_overlay = !self.debug_overlay;
        }
        // Menus.
        if self.fade.is_none() || matches!(self.fade, Some(Fade::In(_))) {
            if let Some(mut menu) = self.menu.take() {
                let before = self.config.clone();
                let action = menu.update(self.menu_input(), key.as_deref(), &mut self.config);
                self.menu = Some(menu);
                match action {
                    Some(MenuAction::Start) => self.fade = Some(Fade::Out(0.0, AfterFade::StartGame)),
                    Some(MenuAction::Resume) => self.menu = None,
                    Some(MenuAction::ToTitle) => self.fade = Some(Fade::Out(0.0, AfterFade::ToTitle)),
                    Some(MenuAction::Quit) => self.requests.push(Request::Quit),
                    Some(MenuAction::Changed) => self.settings_changed(&before),
                    None => {}
                }
            } else if self.was_pressed("pause") && (self.playback.is_none() || self.loop_playback) {
                self.menu = Some(Menu::new(Screen::Paused));
            }
        }
        // The simulation runs only in play (not under a menu or a fade to black).
        let playing = self.menu.is_none() && !matches!(self.fade, Some(Fade::Out(..)));
        let ticks = if playing { self.step.advance(elapsed) } else { 0 };
        let base = self.play_input(mouse_attack);
        crate::profiling::phase!(phase, "game.ticks");
        let ticks_from = std::time::Instant::now();
        let us = |d: std::time::Duration| d.as_secs_f32() * 1e6;
        let mut times = TickTimes { ticks, input_us: us(ticks_from - frame_from), ..Default::default() };
        for _ in 0..ticks {
            let mut i = base;
            i.look += mouse_look / ticks as f32;
            let i = match &self.playback {
                Some(r) => r.input_at(self.world.tick),
                None => i.sanitized(),
            };
            if let Some((_, rec)) = &mut self.record {
                rec.record(self.world.tick, i);
            }
            let before = self.world.events.len();
            self.world.step(i);
            times.scripts_us += self.world.enemies.iter().map(|e| e.script_us).sum::<f32>();
            times.physics_us += self.world.surroundings.cost.physics_us;
            self.hud.update(&self.world, &self.world.events[before..], TICK);
        }
        times.game_us = (us(ticks_from.elapsed()) - times.scripts_us - times.physics_us).max(0.0);
        self.tick_times = times;
        if !playing
            && matches!(
                self.menu.as_ref().map(|m| m.screen),
                Some(Screen::Title)
                    | Some(Screen::Settings { from_title: true })
                    | Some(Screen::Rebind { from_title: true, .. })
            )
        {
            // Behind the title, the camera circles the hero.
            let w = &mut self.world;
            w.camera.yaw += 0.12 * dt;
            w.camera.update(dt, Vec2::ZERO, w.hero.feet, Some(&w.physics));
        }
        // A replay in a window ends a few seconds after its outcome, or after its last tick.
        if let Some(r) = &self.playback {
            if (self.world.over() && self.over_for > 3.0) || self.world.tick > r.end + 180 {
                if !self.loop_playback {
                    self.requests.push(Request::Quit);
                } else if self.fade.is_none() && self.menu.is_none() {
                    self.fade = Some(Fade::Out(0.0, AfterFade::ToTitle));
                }
            }
        }
        if self.world.over() && playing {
            if self.over_for == 0.0 && self.world.phase == crate::game::world::Phase::Victory && self.playback.is_none()
            {
                self.keep_best_time();
            }
            self.over_for += dt;
            if self.over_for > RESTART_AFTER && self.playback.is_none() && self.fade.is_none() {
                self.fade = Some(Fade::Out(0.0, AfterFade::ToTitle));
            }
        }
        // Fades.
        self.fade = match self.fade {
            Some(Fade::Out(t, after)) if t + dt >= FADE_OUT => {
                match after {
                    AfterFade::StartGame => {
                        self.new_world();
                        self.menu = None;
                    }
                    AfterFade::ToTitle => {
                        self.new_world();
                        self.menu = Some(Menu::new(Screen::Title));
                    }
                }
                Some(Fade::In(0.0))
            }
            Some(Fade::Out(t, after)) => Some(Fade::Out(t + dt, after)),
            Some(Fade::In(t)) if t + dt >= FADE_IN => None,
            Some(Fade::In(t)) => Some(Fade::In(t + dt)),
            None => None,
        };
        if let Some((_, t)) = &mut self.warning {
            *t += dt;
            if *t > 12.0 {
                self.warning = None;
            }
        }
        crate::profiling::phase!(phase, "game.sound");
        self.sound();
        crate::profiling::phase!(phase, "game.script_reload");
        self.poll_scripts(dt);
        crate::profiling::phase!(phase, "game.present");
        if let Some(r) = renderer {
            let sim_dt = ticks as f32 * TICK;
            let mut frame = self.presenter.apply(&self.level, &self.world, sim_dt);
            frame.overlay = r.has_overlay().then(|| {
                let e = r.extent();
                let mut c = Canvas::new(&self.atlas, e.width as f32, e.height as f32, scale_factor);
                self.draw_overlay(&mut c);
                c.quads
            });
            r.apply(frame);
        }
        self.world.events.clear();
        self.pressed.clear();
        std::mem::take(&mut self.requests)
    }

    /// Hot reload: twice a second, scripts whose files changed are compiled again (a broken
    /// save keeps the old version running); new errors show on screen with path:line.
    fn poll_scripts(&mut self, dt: f32) {
        let Some(rt) = &self.runtime else { return };
        self.reload_timer += dt;
        if self.reload_timer >= 0.5 {
            self.reload_timer = 0.0;
            let n = rt.borrow_mut().reload_changed();
            if n > 0 {
                self.warning = Some((format!("reloaded {n} script(s)"), 0.0));
            }
        }
        let rt = rt.borrow();
        if rt.errors_seen > self.shown_errors {
            if let Some(e) = rt.errors.last() {
                self.warning = Some((format!("script error: {e}"), 0.0));
            }
            self.shown_errors = rt.errors_seen;
        }
    }

    /// This frame's sounds, footsteps and the music for where the game is.
    fn sound(&mut self) {
        let cam = &self.world.camera;
        let forward = (cam.target - cam.eye).normalize_or_zero();
        let right = forward.cross(glam::Vec3::Y).normalize_or_zero();
        for e in &self.world.events {
            if let crate::game::world::GameEvent::Sound { name, at } = e {
                self.audio.play(name, Some(*at), cam.eye, right);
            }
        }
        let h = &self.world.hero;
        let d = (h.feet - self.last_feet) * glam::Vec3::new(1.0, 0.0, 1.0);
        self.last_feet = h.feet;
        if h.alive() && !h.rolling() && d.length() < 1.0 {
            self.stride += d.length();
            if self.stride > 1.4 {
                self.stride = 0.0;
                self.audio.play("footstep", Some(h.feet), cam.eye, right);
            }
        }
        use crate::game::world::Phase;
        let track = match (self.menu.as_ref().map(|m| m.screen), self.world.phase) {
            (
                Some(Screen::Title | Screen::Settings { from_title: true } | Screen::Rebind { from_title: true, .. }),
                _,
            ) => Some("music_title"),
            (_, Phase::Exploring) => Some("music_explore"),
            (_, Phase::BossFight) => Some("music_boss"),
            (_, Phase::Victory | Phase::Death) => None,
        };
        if track != self.music {
            self.music = track;
            self.audio.music(track);
        }
    }

    fn draw_overlay(&self, c: &mut Canvas<'_>) {
        match &self.menu {
            Some(m) => m.draw(&self.config, c, self.warning.as_ref().map(|(w, _)| w.as_str())),
            None => {
                let cam = self.camera();
                let view_proj = cam.projection(c.width / c.height.max(1.0)) * cam.view();
                self.hud.draw(&self.world, view_proj, c);
                if self.debug_overlay {
                    let last = self.runtime.as_ref().and_then(|r| r.borrow().errors.last().map(|e| e.to_string()));
                    crate::game::debug_view::draw(
                        &crate::game::debug_view::DebugFrame::of(&self.world, last),
                        view_proj,
                        c,
                    );
                }
                // Script errors and reloads show over the game, for the modder at work.
                if let Some((w, _)) = &self.warning {
                    let s = c.scale;
                    let y = c.height - 96.0 * s;
                    let color = crate::ui::canvas::srgb(0.95, 0.6, 0.3, 1.0);
                    c.shadowed(crate::ui::FontFace::Sans, 15.0 * s, 16.0 * s, y, crate::ui::Align::Left, color, w);
                }
            }
        }
        let black = match self.fade {
            Some(Fade::Out(t, _)) => (t / FADE_OUT).min(1.0),
            Some(Fade::In(t)) => 1.0 - (t / FADE_IN).min(1.0),
            None => 0.0,
        };
        if black > 0.0 {
            c.fill([0.0, 0.0, 0.0, black]);
        }
    }

    pub fn camera(&self) -> Camera {
        self.presenter.camera(&self.world)
    }

    pub fn status(&self) -> String {
        match self.menu.as_ref().map(|m| m.screen) {
            Some(Screen::Title) => "title".into(),
            Some(Screen::Paused) => format!("{}  |  paused", status_line(&self.world)),
            Some(_) => "settings".into(),
            None => status_line(&self.world),
        }
    }

    /// Writes the recording so far (on quit, and before a new game).
    pub fn save_recording(&self) {
        if let Some((path, rec)) = &self.record {
            if rec.changes.is_empty() {
                return;
            }
            let mut rec = rec.clone();
            rec.end = rec.end.max(self.world.tick);
            match std::fs::write(path, rec.to_text()) {
                Ok(()) => eprintln!("recorded {} ticks into {}", self.world.tick, path.display()),
                Err(e) => eprintln!("error: cannot write the recording {}: {e}", path.display()),
            }
        }
    }
}
