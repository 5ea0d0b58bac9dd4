//! `yamidama play`: a window and a swapchain, with the game (a level with a player spawn:
//! `game_session.rs`) or a fly camera (any other scene). Resizing, minimising and
//! out-of-date swapchains are ordinary flow. In the game Esc pauses (Q then quits); in the
//! viewer Esc quits.

use std::collections::HashSet;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use ash::{khr, vk};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{DeviceEvent, DeviceId, ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::{Window, WindowId};

use super::game_session::GameSession;
use super::{create_context, Context, DeviceOptions};
use crate::render::frame_data::{Camera, View};
use crate::render::stats::Stats;
use crate::render::{FrameOutcome, OutputKind, Renderer, RendererOptions};
use crate::scene::Scene;
use crate::settings::{PresentMode, Settings};
use crate::vk::swapchain::Swapchain;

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
    pub level: std::path::PathBuf,
    pub seed: u64,
    /// Write the player's input here as a replay.
    pub record: Option<std::path::PathBuf>,
    /// Play this replay instead of the player's input.
    pub playback: Option<crate::game::input::Replay>,
    /// Start at the title screen (replays go straight into play).
    pub title: bool,
    /// The settings file (None: defaults, never written).
    pub config: Option<std::path::PathBuf>,
    /// The enemy state scripts' root (None: the built-in brains).
    pub scripts: Option<crate::script::Sources>,
    /// With `playback`: when the replay ends, go back to the title instead of closing, and
    /// play it again from the start on Start (the soak: `yamidama soak`); pausing is allowed.
    pub loop_playback: bool,
}

/// True when some display server is reachable (X11 or Wayland).
pub fn display_available() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

/// What a scripted driver (tests, demos) asks the window to do next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriverAction {
    Continue,
    Resize(u32, u32),
    Minimize,
    Restore,
    /// Behave as if the window manager reported a zero-sized window (a window dragged to
    /// nothing, or minimised where minimising reports size 0).
    ZeroSize,
    /// A key (winit's name, `Enter`, `ArrowDown`...) goes down (true) or up, as the game would
    /// get it from the keyboard.
    Key(&'static str, bool),
    Exit,
}

/// What the driver sees each tick.
#[derive(Clone, Debug)]
pub struct WindowState {
    pub tick: u64,
    pub frames_presented: u64,
    /// The window has zero area and nothing is being rendered.
    pub paused: bool,
    pub size: (u32, u32),
    /// The game's menu on screen and its selected row (None while playing, or no game).
    pub menu: Option<(crate::game::menu::Screen, usize)>,
    /// The game's outcome line once the fight is over (`outcome: victory ...`).
    pub outcome: Option<String>,
    /// Renderers made so far (a new quality preset makes a new one).
    pub renderers_created: u64,
}

/// What a driver that asks for it is shown of the running program.
#[derive(Clone, Debug)]
pub struct Observation {
    /// The current renderer's stats (None between renderers, e.g. while minimised).
    pub stats: Option<Stats>,
    /// Validation messages so far, over every renderer of this window.
    pub validation: crate::vk::ValidationCounts,
    pub swapchain_recreations: u64,
}

pub trait WindowDriver {
    fn next(&mut self, state: &WindowState) -> DriverAction;
    /// Whether `observe` should be called before this tick's `next` (stats cost a little:
    /// a soak asks every few seconds, tests never).
    fn wants_observation(&mut self, _state: &WindowState) -> bool {
        false
    }
    fn observe(&mut self, _seen: &Observation) {}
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

/// Presents after which a replaced swapchain is destroyed.
const RETIRED_SWAPCHAIN_PRESENTS: u64 = 8;

struct Running {
    // Field order is drop order after `Drop::drop` below has released the GPU side.
    window: Arc<Window>,
    renderer: Option<Renderer>,
    swapchain: Option<Swapchain>,
    /// Replaced swapchains, kept for a few presents: the presentation engine may still wait
    /// on their semaphores, and without VK_EXT_swapchain_maintenance1 nothing says when it
    /// is done. (frame number when replaced, swapchain)
    retired: Vec<(u64, Swapchain)>,
    surface_loader: khr::surface::Instance,
    surface: vk::SurfaceKHR,
    context: Option<Context>,
}

impl Drop for Running {
    fn drop(&mut self) {
        self.renderer = None;
        self.swapchain = None;
        self.retired.clear();
        // SAFETY: the swapchain made from this surface is gone; the instance still lives.
        unsafe { self.surface_loader.destroy_surface(self.surface, None) };
        self.context = None;
    }
}

#[derive(Default)]
struct Input {
    keys: HashSet<KeyCode>,
    looking: bool,
    mouse_delta: (f64, f64),
}

struct App {
    args: PlayArgs,
    scene: Scene,
    camera: Camera,
    input: Input,
    running: Option<Running>,
    driver: Option<Box<dyn WindowDriver>>,
    game: Option<GameSession>,
    /// Gamepads (None when the system has no gamepad support, udev say).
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
}

impl App {
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let attrs = Window::default_attributes()
            .with_title("YAMIDAMA")
            .with_inner_size(PhysicalSize::new(self.args.width, self.args.height));
        let window = Arc::new(event_loop.create_window(attrs).context("creating the window")?);
        let display = window.display_handle().context("getting the display handle")?.as_raw();
        let handle = window.window_handle().context("getting the window handle")?.as_raw();
        let exts = ash_window::enumerate_required_extensions(display).context("finding surface extensions")?;
        // SAFETY: ash_window returns static NUL-terminated extension names.
        let exts = exts.iter().map(|p| unsafe { std::ffi::CStr::from_ptr(*p) }).collect();
        let context = create_context(&self.args.device, exts, true)?;
        // SAFETY: the handles come from a live window that outlives the surface (Running's Drop).
        let surface = unsafe {
            ash_window::create_surface(&context.instance.entry, &context.instance.raw, display, handle, None)
        }
        .context("creating the window surface")?;
        let surface_loader = khr::surface::Instance::new(&context.instance.entry, &context.instance.raw);
        let size = window.inner_size();
        self.size = (size.width, size.height);
        self.running = Some(Running {
            window,
            renderer: None,
            swapchain: None,
            retired: Vec::new(),
            surface_loader,
            surface,
            context: Some(context),
        });
        self.needs_swapchain = true;
        Ok(())
    }

    /// (Re)creates the swapchain and sizes the renderer to it; false while the window has no area.
    fn ensure_swapchain(&mut self) -> Result<bool> {
        let Some(run) = self.running.as_mut() else {
            return Ok(false);
        };
        if !self.needs_swapchain && run.swapchain.is_some() {
            return Ok(true);
        }
        if self.size.0 == 0 || self.size.1 == 0 {
            return Ok(false);
        }
        let gpu = run.context.as_ref().map(|c| c.gpu.clone()).context("no device")?;
        let present = match self.args.settings.present {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        };
        // A minimised window can report zero area before the resize event arrives: keep the
        // old swapchain until the surface has area again.
        if !Swapchain::surface_has_area(&gpu, &run.surface_loader, run.surface)? {
            return Ok(false);
        }
        let old = run.swapchain.take();
        let new = Swapchain::new(&gpu, &run.surface_loader, run.surface, self.size, present, old.as_ref())?;
        if let Some(old) = old {
            run.retired.push((self.frames, old));
        }
        let Some(sc) = new else { return Ok(false) };
        let (w, h) = (sc.extent.width, sc.extent.height);
        let format_changed =
            run.renderer.as_ref().map(|r| r.output() != OutputKind::Swapchain(sc.format)).unwrap_or(true);
        if format_changed {
            run.renderer = None;
            let mut r = Renderer::new(
                &gpu,
                &self.scene,
                RendererOptions {
                    width: w,
                    height: h,
                    output: OutputKind::Swapchain(sc.format),
                    view: self.args.view,
                    settings: self.args.settings.clone(),
                },
            )?;
            r.bind_outputs(&sc.views)?;
            run.renderer = Some(r);
            self.renderers_created += 1;
        } else if let Some(r) = run.renderer.as_mut() {
            r.resize(w, h, &sc.views)?;
        }
        run.swapchain = Some(sc);
        self.needs_swapchain = false;
        self.recreations += 1;
        Ok(true)
    }

    fn update_camera(&mut self, dt: f32) {
        let i = &mut self.input;
        if i.looking {
            self.camera.yaw -= i.mouse_delta.0 as f32 * 0.003;
            self.camera.pitch = (self.camera.pitch - i.mouse_delta.1 as f32 * 0.003).clamp(-1.5, 1.5);
        }
        i.mouse_delta = (0.0, 0.0);
        let speed = if i.keys.contains(&KeyCode::ShiftLeft) { 12.0 } else { 4.0 } * dt;
        let (f, r) = (self.camera.forward(), self.camera.right());
        let mut m = glam::Vec3::ZERO;
        let k = |c| i.keys.contains(&c);
        if k(KeyCode::KeyW) {
            m += f;
        }
        if k(KeyCode::KeyS) {
            m -= f;
        }
        if k(KeyCode::KeyD) {
            m += r;
        }
        if k(KeyCode::KeyA) {
            m -= r;
        }
        if k(KeyCode::KeyE) || k(KeyCode::Space) {
            m += glam::Vec3::Y;
        }
        if k(KeyCode::KeyQ) || k(KeyCode::ControlLeft) {
            m -= glam::Vec3::Y;
        }
        self.camera.position += m.normalize_or_zero() * speed;
    }

    fn frame(&mut self) -> Result<()> {
        let now = Instant::now();
        let elapsed = (now - self.last_frame).as_secs_f64();
        let dt = elapsed.min(0.1) as f32;
        self.last_frame = now;
        if self.game.is_some() {
            // Mouse: 0.003 rad a pixel, in stick units of the camera's turn rate.
            let d = std::mem::take(&mut self.input.mouse_delta);
            let per_pixel = 0.003 / crate::game::camera::LOOK_RATE;
            let mouse = glam::Vec2::new(d.0 as f32 * per_pixel, -(d.1 as f32) * per_pixel);
            let scale = self.running.as_ref().map_or(1.0, |r| r.window.scale_factor() as f32);
            self.poll_pads();
            let renderer = self.running.as_mut().and_then(|r| r.renderer.as_mut());
            let mut requests = Vec::new();
            if let Some(g) = self.game.as_mut() {
                requests = g.frame(elapsed, mouse, self.input.looking, renderer, scale);
                self.camera = g.camera();
            }
            for r in requests {
                self.apply_request(r);
            }
        } else {
            self.update_camera(dt);
        }
        if !self.ensure_swapchain()? {
            return Ok(());
        }
        if self.occluded {
            return Ok(());
        }
        let camera = self.camera;
        let Some(run) = self.running.as_mut() else {
            return Ok(());
        };
        let frames = self.frames;
        run.retired.retain(|(replaced_at, _)| frames < replaced_at + RETIRED_SWAPCHAIN_PRESENTS);
        let (Some(renderer), Some(sc)) = (run.renderer.as_mut(), run.swapchain.as_ref()) else {
            return Ok(());
        };
        match renderer.render_to_swapchain(sc, &camera)? {
            FrameOutcome::Presented => self.frames += 1,
            FrameOutcome::RecreateSwapchain => self.needs_swapchain = true,
        }
        self.title_frames += 1;
        let elapsed = self.title_timer.elapsed();
        if elapsed >= Duration::from_millis(500) {
            let ms = elapsed.as_secs_f64() * 1e3 / self.title_frames as f64;
            let gpu = run.context.as_ref().map(|c| c.gpu.info.name.clone()).unwrap_or_default();
            let what = self.game.as_ref().map_or_else(|| self.scene.name.clone(), |g| g.status());
            run.window.set_title(&format!("YAMIDAMA - {what} - {ms:.2} ms ({:.0} fps) - {gpu}", 1e3 / ms));
            self.title_timer = Instant::now();
            self.title_frames = 0;
        }
        Ok(())
    }

    /// Gamepad buttons become key names (`PadSouth`...) for the game; the first connected
    /// pad's sticks drive moving and the camera.
    fn poll_pads(&mut self) {
        let (Some(pads), Some(g)) = (self.pads.as_mut(), self.game.as_mut()) else { return };
        while let Some(ev) = pads.next_event() {
            let (button, down) = match ev.event {
                gilrs::EventType::ButtonPressed(b, _) => (b, true),
                gilrs::EventType::ButtonReleased(b, _) => (b, false),
                _ => continue,
            };
            g.key(&format!("Pad{button:?}"), down);
        }
        if let Some((_, pad)) = pads.gamepads().next() {
            use gilrs::Axis;
            let v = |a| pad.value(a);
            let left = glam::Vec2::new(v(Axis::LeftStickX), v(Axis::LeftStickY));
            let right = glam::Vec2::new(v(Axis::RightStickX), v(Axis::RightStickY));
            g.pad_sticks(left, right);
        }
    }

    /// Carries out what the game asked for.
    fn apply_request(&mut self, r: super::game_session::Request) {
        use super::game_session::Request;
        match r {
            Request::Quit => self.quit = true,
            Request::Display { width, height, fullscreen, vsync } => {
                self.args.settings.present = if vsync { PresentMode::Fifo } else { PresentMode::Mailbox };
                self.needs_swapchain = true;
                if let Some(run) = &self.running {
                    let full = fullscreen.then_some(winit::window::Fullscreen::Borderless(None));
                    if run.window.fullscreen().is_some() != fullscreen {
                        run.window.set_fullscreen(full);
                    }
                    if !fullscreen {
                        let _ = run.window.request_inner_size(PhysicalSize::new(width, height));
                    }
                }
            }
            Request::Quality(q) => {
                if self.args.settings.apply(&format!("quality={q}")).is_ok() {
                    // A renderer of the new quality on the next frame.
                    if let Some(run) = self.running.as_mut() {
                        run.renderer = None;
                    }
                    self.needs_swapchain = true;
                }
            }
        }
    }

    fn set_size(&mut self, w: u32, h: u32) {
        if (w, h) != self.size {
            self.size = (w, h);
            self.needs_swapchain = true;
        }
    }

    fn drive(&mut self, event_loop: &ActiveEventLoop) {
        let Some(driver) = self.driver.as_mut() else {
            return;
        };
        let paused = self.size.0 == 0 || self.size.1 == 0;
        let state = WindowState {
            tick: self.tick,
            frames_presented: self.frames,
            paused,
            size: self.size,
            menu: self.game.as_ref().and_then(|g| g.menu_state()),
            outcome: self.game.as_ref().and_then(|g| g.outcome_line()),
            renderers_created: self.renderers_created,
        };
        if driver.wants_observation(&state) {
            let run = self.running.as_ref();
            let seen = Observation {
                stats: run.and_then(|r| r.renderer.as_ref()).map(|r| r.stats()),
                validation: run.and_then(|r| r.context.as_ref()).map(|c| c.counters.counts()).unwrap_or_default(),
                swapchain_recreations: self.recreations,
            };
            driver.observe(&seen);
        }
        let action = driver.next(&state);
        let window = self.running.as_ref().map(|r| r.window.clone());
        match action {
            DriverAction::Continue => {}
            DriverAction::Resize(w, h) => {
                if let Some(win) = window {
                    let _ = win.request_inner_size(PhysicalSize::new(w, h));
                }
            }
            DriverAction::Minimize => {
                if let Some(win) = window {
                    win.set_minimized(true);
                }
            }
            DriverAction::Restore => {
                if let Some(win) = window {
                    win.set_minimized(false);
                    let s = win.inner_size();
                    self.set_size(s.width, s.height);
                }
            }
            DriverAction::ZeroSize => self.set_size(0, 0),
            DriverAction::Key(name, down) => {
                if let Some(g) = self.game.as_mut() {
                    g.key(name, down);
                }
            }
            DriverAction::Exit => event_loop.exit(),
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
        let Some(mut run) = self.running.take() else {
            return;
        };
        let stats = run.renderer.as_ref().map(|r| r.stats());
        let (counters, validation) = run
            .context
            .as_ref()
            .map(|c| (Some(c.counters.clone()), c.instance.validation_enabled))
            .unwrap_or((None, false));
        run.renderer = None;
        drop(run);
        if let (Some(mut s), Some(c)) = (stats, counters.as_ref()) {
            s.set_validation(validation, c.counts());
            self.final_stats = Some(s);
        }
        if let Some(c) = counters {
            self.messages = c.messages();
        }
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.running.is_none() {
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
                    let pressed = event.state == ElementState::Pressed && !event.repeat;
                    match &mut self.game {
                        Some(g) if !event.repeat => g.key(&format!("{code:?}"), event.state == ElementState::Pressed),
                        None if pressed && code == KeyCode::Escape => event_loop.exit(),
                        _ => {}
                    }
                    // V cycles the debug views; C switches light culling (tiled, brute force).
                    if event.state == ElementState::Pressed && !event.repeat {
                        if let Some(r) = self.running.as_mut().and_then(|run| run.renderer.as_mut()) {
                            match code {
                                KeyCode::KeyV => {
                                    let all = crate::render::frame_data::View::ALL;
                                    let i = all.iter().position(|v| *v == r.view).unwrap_or(0);
                                    r.view = all[(i + 1) % all.len()];
                                }
                                KeyCode::KeyC => {
                                    use crate::settings::Culling;
                                    r.settings.culling = if r.settings.culling == Culling::Tiled {
                                        Culling::None
                                    } else {
                                        Culling::Tiled
                                    };
                                }
                                _ => {}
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
            if let Some(run) = &self.running {
                run.window.request_redraw();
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
        running: None,
        driver,
        pads: if game.is_some() {
            gilrs::Gilrs::new().map_err(|e| log::warn!("gamepads unavailable: {e}")).ok()
        } else {
            None
        },
        game,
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
