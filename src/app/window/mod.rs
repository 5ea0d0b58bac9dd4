//! `yamidama play`'s window: winit's event loop around the game (a level with a player
//! spawn: `game_session.rs`) or a fly camera (any other scene). Resizing, minimising and
//! out-of-date swapchains are ordinary flow. In the game Esc pauses (Q then quits); in the
//! viewer Esc quits.
//!
//! `output.rs` holds what the window draws into (surface, swapchains, renderer, device),
//! `input.rs` turns keys, mouse and gamepads into camera moves and game input, `driver.rs`
//! lets a program drive the window (tests, the soak).

mod driver;
mod input;
mod output;
mod shader_reload;

use std::path::PathBuf;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{DeviceEvent, DeviceId, ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::WindowId;

pub use driver::{DriverAction, Observation, WindowDriver, WindowState};
use input::Input;
use output::Output;

use super::dev_overlay::DevOverlay;
use super::game_session::{GameSession, Request, TickTimes};
use super::DeviceOptions;
use crate::game::input::Replay;
use crate::render::frame_data::{Camera, View};
use crate::render::stats::Stats;
use crate::render::FrameOutcome;
use crate::scene::Scene;
use crate::settings::{PresentMode, Settings};

#[derive(Clone, Debug)]
pub struct PlayArgs {
    pub scene: Option<String>,
    pub width: u32,
    pub height: u32,
    pub view: View,
    pub settings: Settings,
    pub device: DeviceOptions,
    /// Play the game on this level instead of flying through `scene`.
    pub game: Option<GameOptions>,
    /// The `--set` pairs as given (re-applied over the settings file's choices).
    pub cli_pairs: Vec<String>,
}

#[derive(Clone, Debug)]
pub struct GameOptions {
    pub level: PathBuf,
    pub seed: u64,
    /// Write the player's input here as a replay.
    pub record: Option<PathBuf>,
    /// Play this replay instead of the player's input.
    pub playback: Option<Replay>,
    /// Start at the title screen (replays go straight into play).
    pub title: bool,
    /// The settings file (None: defaults, never written).
    pub config: Option<PathBuf>,
    /// The enemy state scripts' root (None: the built-in brains).
    pub scripts: Option<crate::script::Sources>,
    /// With `playback`: when the replay ends, go back to the title instead of closing, and
    /// play it again from the start on Start (the soak: `yamidama soak`); pausing is allowed.
    pub loop_playback: bool,
}

impl PlayArgs {
    /// A replay played in a window on `level` (the soak, and `yamidama replay` with a display):
    /// straight into play, the built-in brains unless the caller names scripts, no settings
    /// file.
    pub fn replay(playback: Replay, settings: Settings, size: (u32, u32), level: PathBuf) -> PlayArgs {
        PlayArgs {
            scene: None,
            width: size.0,
            height: size.1,
            view: View::Lit,
            device: DeviceOptions::new(None, &settings),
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
}

/// True when some display server is reachable (X11 or Wayland).
pub fn display_available() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

#[derive(Debug)]
pub struct WindowReport {
    pub frames_presented: u64,
    pub swapchain_recreations: u64,
    pub ticks_paused: u64,
    /// Stats of the last renderer, validation counted after the device was destroyed.
    pub stats: Option<Stats>,
    pub validation_messages: Vec<String>,
    /// `outcome: ...` of the game, when one was played.
    pub outcome: Option<String>,
}

struct App {
    args: PlayArgs,
    scene: Scene,
    camera: Camera,
    input: Input,
    output: Option<Output>,
    driver: Option<Box<dyn WindowDriver>>,
    game: Option<GameSession>,
    /// The profiler, the knob panel and the shader errors, over the game or the viewer.
    dev: DevOverlay,
    /// Gamepads (None when the system has no gamepad support: no udev, say).
    pads: Option<gilrs::Gilrs>,
    /// The game asked to quit (its title menu).
    quit: bool,
    /// The game's outcome line when the window closed.
    outcome: Option<String>,
    error: Option<anyhow::Error>,
    needs_swapchain: bool,
    /// Hidden (Wayland sends this instead of a zero size when minimised): render nothing.
    occluded: bool,
    /// The size the window reports; zero while minimised.
    size: (u32, u32),
    tick: u64,
    frames: u64,
    recreations: u64,
    renderers_created: u64,
    ticks_paused: u64,
    last_frame: Instant,
    title_timer: Instant,
    title_frames: u32,
    final_stats: Option<Stats>,
    messages: Vec<String>,
    hot_reload: shader_reload::HotReload,
}

impl App {
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let out = Output::open(event_loop, (self.args.width, self.args.height), &self.args.device)?;
        let size = out.window.inner_size();
        self.size = (size.width, size.height);
        self.output = Some(out);
        self.needs_swapchain = true;
        self.start_shader_watch();
        Ok(())
    }

    /// (Re)creates the swapchain and sizes the renderer to it; false while the window has no area.
    fn ensure_swapchain(&mut self) -> Result<bool> {
        let Some(out) = self.output.as_mut() else {
            return Ok(false);
        };
        if !self.needs_swapchain && out.has_swapchain() {
            return Ok(true);
        }
        if self.size.0 == 0 || self.size.1 == 0 {
            return Ok(false);
        }
        let Some(new_renderer) =
            out.recreate_swapchain(self.size, self.frames, &self.scene, self.args.view, &self.args.settings)?
        else {
            return Ok(false);
        };
        self.renderers_created += u64::from(new_renderer);
        self.needs_swapchain = false;
        self.recreations += 1;
        Ok(true)
    }

    fn frame(&mut self) -> Result<()> {
        let _frame = crate::profiling::span!("window.frame");
        let now = Instant::now();
        let elapsed = (now - self.last_frame).as_secs_f64();
        let dt = elapsed.min(0.1) as f32;
        self.last_frame = now;
        if self.game.is_some() {
            let mouse = self.input.game_look();
            let scale = self.output.as_ref().map_or(1.0, |o| o.window.scale_factor() as f32);
            if let (Some(pads), Some(g)) = (self.pads.as_mut(), self.game.as_mut()) {
                input::poll_pads(pads, g);
            }
            let renderer = self.output.as_mut().and_then(|o| o.renderer.as_mut());
            let mut requests = Vec::new();
            if let Some(g) = self.game.as_mut() {
                requests = g.frame(elapsed, mouse, self.input.looking, renderer, scale);
                self.camera = g.camera();
                self.dev.record_tick(g.tick_times);
            }
            for r in requests {
                self.apply_request(r);
            }
        } else {
            let fly_from = Instant::now();
            self.input.fly(&mut self.camera, dt);
            self.dev.record_tick(TickTimes { input_us: fly_from.elapsed().as_secs_f32() * 1e6, ..Default::default() });
        }
        self.follow_dev_overlay();
        if !self.ensure_swapchain()? || self.occluded {
            return Ok(());
        }
        self.reload_shaders();
        let Some(out) = self.output.as_mut() else {
            return Ok(());
        };
        if let Some(r) = out.renderer.as_mut() {
            // Over whatever the game drew; nothing while the overlay is hidden.
            self.dev.draw(r, out.window.scale_factor() as f32, self.game.is_some());
        }
        let _capture = super::capture::next_frame_if_requested(); // F9's: ends after the present
        match out.present(&self.camera, self.frames)? {
            Some(FrameOutcome::Presented) => {
                self.frames += 1;
                self.hot_reload.presented();
            }
            Some(FrameOutcome::RecreateSwapchain) => self.needs_swapchain = true,
            None => return Ok(()),
        }
        self.title_frames += 1;
        let elapsed = self.title_timer.elapsed();
        if elapsed >= Duration::from_millis(500) {
            let ms = elapsed.as_secs_f64() * 1e3 / self.title_frames as f64;
            let gpu = &out.context.gpu.info.name;
            let what = self.game.as_ref().map_or_else(|| self.scene.name.clone(), |g| g.status());
            out.window.set_title(&format!("YAMIDAMA - {what} - {ms:.2} ms ({:.0} fps) - {gpu}", 1e3 / ms));
            self.title_timer = Instant::now();
            self.title_frames = 0;
        }
        Ok(())
    }

    /// Carries out what the game asked for.
    fn apply_request(&mut self, r: Request) {
        match r {
            Request::Quit => self.quit = true,
            Request::Display { width, height, fullscreen, vsync } => {
                self.args.settings.present = if vsync { PresentMode::Fifo } else { PresentMode::Mailbox };
                self.needs_swapchain = true;
                if let Some(out) = &self.output {
                    let full = fullscreen.then_some(winit::window::Fullscreen::Borderless(None));
                    if out.window.fullscreen().is_some() != fullscreen {
                        out.window.set_fullscreen(full);
                    }
                    if !fullscreen {
                        let _ = out.window.request_inner_size(PhysicalSize::new(width, height));
                    }
                }
            }
            Request::Quality(q) => {
                if self.args.settings.apply(&format!("quality={q}")).is_ok() {
                    // A renderer of the new quality on the next frame.
                    if let Some(out) = self.output.as_mut() {
                        out.renderer = None;
                    }
                    self.needs_swapchain = true;
                }
            }
        }
    }

    /// The knob panel's changes, and in the viewer an overlay pass only while the dev overlay
    /// shows something: either rebuilds the renderer on this frame, as `Request::Quality` does.
    fn follow_dev_overlay(&mut self) {
        let renderer = self.output.as_mut().and_then(|o| o.renderer.as_mut());
        let mut rebuild = self.dev.apply_changes(&mut self.args.settings, renderer);
        let overlay = self.game.is_some() || self.dev.wants_overlay();
        if overlay != self.args.settings.overlay {
            self.args.settings.overlay = overlay;
            rebuild = true;
        }
        if rebuild {
            if let Some(out) = self.output.as_mut() {
                out.renderer = None;
            }
            self.needs_swapchain = true;
        }
    }

    fn set_size(&mut self, w: u32, h: u32) {
        if (w, h) != self.size {
            self.size = (w, h);
            self.needs_swapchain = true;
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        event_loop.exit();
    }

    fn shut_down(&mut self) {
        if let Some(g) = self.game.take() {
            g.save_recording();
            self.outcome = Some(crate::game::replay::outcome(&g.world).to_string());
        }
        if let Some(out) = self.output.take() {
            let (stats, messages) = out.close();
            self.final_stats = stats;
            if let Some(s) = self.final_stats.as_mut() {
                s.profile.cpu.extend(self.dev.cpu_profile());
            }
            self.messages = messages;
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.output.is_none() {
            if let Err(e) = self.start(event_loop) {
                self.fail(event_loop, e);
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => self.set_size(size.width, size.height),
            WindowEvent::Occluded(occluded) => self.occluded = occluded,
            WindowEvent::KeyboardInput { event, .. } => {
                if let PhysicalKey::Code(code) = event.physical_key {
                    // F1, F2 and the knob panel's keys while it shows: the dev overlay's alone.
                    if self.dev.key(&format!("{code:?}"), event.state == ElementState::Pressed, event.repeat) {
                        return;
                    }
                    let pressed = event.state == ElementState::Pressed && !event.repeat;
                    match &mut self.game {
                        Some(g) if !event.repeat => g.key(&format!("{code:?}"), event.state == ElementState::Pressed),
                        None if pressed && code == KeyCode::Escape => event_loop.exit(),
                        _ => {}
                    }
                    if pressed {
                        // V and C, the debug keys, in the game and the viewer alike.
                        if let Some(out) = self.output.as_mut() {
                            let rebuild = out.renderer.as_mut().is_some_and(|r| {
                                let rebuild = input::debug_key(code, r);
                                // A rebuilt renderer keeps the new culling.
                                self.args.settings.culling = r.settings.culling;
                                rebuild
                            });
                            if rebuild {
                                out.renderer = None;
                                self.needs_swapchain = true;
                            }
                        }
                    }
                    match event.state {
                        ElementState::Pressed => self.input.keys.insert(code),
                        ElementState::Released => self.input.keys.remove(&code),
                    };
                }
            }
            WindowEvent::MouseInput { state, button: MouseButton::Right | MouseButton::Left, .. } => {
                self.input.looking = state == ElementState::Pressed;
            }
            WindowEvent::Focused(false) => {
                self.input = Input::default();
                if let Some(g) = self.game.as_mut() {
                    g.release_all();
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame() {
                    self.fail(event_loop, e);
                }
            }
            _ => {}
        }
    }

    fn device_event(&mut self, _event_loop: &ActiveEventLoop, _id: DeviceId, event: DeviceEvent) {
        if let DeviceEvent::MouseMotion { delta } = event {
            self.input.mouse_delta.0 += delta.0;
            self.input.mouse_delta.1 += delta.1;
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        self.tick += 1;
        if self.quit {
            event_loop.exit();
            return;
        }
        let paused = self.size.0 == 0 || self.size.1 == 0 || self.occluded;
        if paused {
            self.ticks_paused += 1;
        }
        self.drive(event_loop);
        if paused && self.driver.is_none() {
            // Minimised: sleep until the window manager tells us something.
            event_loop.set_control_flow(ControlFlow::Wait);
        } else if paused {
            // Scripted: keep ticking so the driver can restore the window.
            event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + Duration::from_millis(5)));
        } else {
            event_loop.set_control_flow(ControlFlow::Poll);
            if let Some(out) = &self.output {
                out.window.request_redraw();
            }
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        self.shut_down();
    }
}

/// Opens the window and plays until it is closed (or the driver says exit).
pub fn play(args: PlayArgs, driver: Option<Box<dyn WindowDriver>>) -> Result<WindowReport> {
    let game = match &args.game {
        Some(g) => Some(GameSession::new(
            &g.level,
            g.seed,
            g.record.clone(),
            g.playback.clone(),
            g.title,
            g.config.clone(),
            g.scripts.clone(),
        )?),
        None => None,
    };
    let mut game = game;
    if let (Some(session), Some(options)) = (game.as_mut(), args.game.as_ref()) {
        session.set_loop_playback(options.loop_playback);
    }
    let mut args = args;
    if let Some(g) = &game {
        // The game draws its HUD and menus on the overlay, at the settings file's quality
        // and vsync (a `--set` on the command line still wins: it is applied after).
        args.settings.overlay = true;
        if args.game.as_ref().is_some_and(|o| o.config.is_some()) {
            let mut s = Settings::from_pairs(&[format!("quality={}", g.config.quality)])?;
            s.present = if g.config.vsync { PresentMode::Fifo } else { PresentMode::Mailbox };
            s.overlay = true;
            s.validation = args.settings.validation;
            for pair in &args.cli_pairs {
                s.apply(pair)?;
            }
            args.settings = s;
        }
    }
    let mut scene = match &game {
        Some(g) => g.level.scene.clone(),
        None => Scene::load(args.scene.as_deref())?,
    };
    args.settings.apply_to_scene(&mut scene);
    let mut builder = EventLoop::builder();
    // Tests drive the window from a test thread; Linux backends allow that when asked.
    #[cfg(target_os = "linux")]
    {
        use winit::platform::wayland::EventLoopBuilderExtWayland;
        use winit::platform::x11::EventLoopBuilderExtX11;
        EventLoopBuilderExtX11::with_any_thread(&mut builder, true);
        EventLoopBuilderExtWayland::with_any_thread(&mut builder, true);
    }
    let event_loop = builder.build().context("opening a connection to the display")?;
    let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    let mut app = App {
        args,
        scene,
        camera,
        input: Input::default(),
        output: None,
        driver,
        pads: if game.is_some() {
            gilrs::Gilrs::new().map_err(|e| log::warn!("gamepads unavailable: {e}")).ok()
        } else {
            None
        },
        game,
        dev: DevOverlay::default(),
        quit: false,
        outcome: None,
        error: None,
        needs_swapchain: true,
        occluded: false,
        size: (0, 0),
        tick: 0,
        frames: 0,
        recreations: 0,
        renderers_created: 0,
        ticks_paused: 0,
        last_frame: Instant::now(),
        title_timer: Instant::now(),
        title_frames: 0,
        final_stats: None,
        messages: Vec::new(),
        hot_reload: Default::default(),
    };
    let run_result = event_loop.run_app(&mut app);
    app.shut_down();
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    run_result.context("running the event loop")?;
    Ok(WindowReport {
        frames_presented: app.frames,
        swapchain_recreations: app.recreations,
        ticks_paused: app.ticks_paused,
        stats: app.final_stats.take(),
        validation_messages: std::mem::take(&mut app.messages),
        outcome: app.outcome.take(),
    })
}
