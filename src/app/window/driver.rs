//! The window driven by a program instead of a person (the window tests, the soak): what a
//! driver sees each tick, what it may ask for, and carrying that out.

use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;

use super::App;
use crate::render::stats::Stats;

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
    /// A key (winit's name, `Enter`, `ArrowDown`, `F1`...) goes down (true) or up, as the game
    /// (or the dev overlay, which takes its keys first) would get it from the keyboard.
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
    /// Shader hot reload: rounds that swapped pipelines in, and the errors on screen now.
    pub shader_reloads: u64,
    pub shader_errors: Vec<String>,
    /// From each save to the first frame presented with it (ms).
    pub shader_saved_to_presented_ms: Vec<f64>,
    /// The bytes of the target `WindowDriver::probe` named, read after the last frame.
    pub probe: Option<Vec<u8>>,
}

pub trait WindowDriver {
    fn next(&mut self, state: &WindowState) -> DriverAction;
    /// Whether `observe` should be called before this tick's `next` (stats cost a little:
    /// a soak asks every few seconds, tests never).
    fn wants_observation(&mut self, _state: &WindowState) -> bool {
        false
    }
    fn observe(&mut self, _seen: &Observation) {}
    /// A render target (by name: "hdr", ...) to read back into `Observation::probe`.
    fn probe(&self) -> Option<&'static str> {
        None
    }
}

impl App {
    /// Shows the driver (if any) this tick's state, and carries out what it asks.
    pub(super) fn drive(&mut self, event_loop: &ActiveEventLoop) {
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
            let probe = driver.probe().and_then(|name| {
                let renderer = self.output.as_mut().and_then(|o| o.renderer.as_mut())?;
                renderer.read_target(name).map_err(|e| log::warn!("probing {name}: {e}")).ok()
            });
            let out = self.output.as_ref();
            let seen = Observation {
                stats: out.and_then(|o| o.renderer.as_ref()).map(|r| r.stats()),
                validation: out.map(|o| o.context.counters.counts()).unwrap_or_default(),
                swapchain_recreations: self.recreations,
                shader_reloads: self.hot_reload.reloads,
                shader_errors: self.hot_reload.error_lines(),
                shader_saved_to_presented_ms: self.hot_reload.saved_to_presented_ms.clone(),
                probe,
            };
            driver.observe(&seen);
        }
        let action = driver.next(&state);
        let window = self.output.as_ref().map(|o| o.window.clone());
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
                if self.dev.key(name, down, false) {
                    return;
                }
                if let Some(g) = self.game.as_mut() {
                    g.key(name, down);
                }
            }
            DriverAction::Exit => event_loop.exit(),
        }
    }
}
