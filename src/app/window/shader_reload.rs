//! The window's side of shader hot reload (`app/shader_watch.rs`): the watcher starts with
//! the window when `shader_reload` is on, and between two frames whatever it compiled is
//! handed to the renderer; errors stay on the overlay and in the log until fixed.

use std::time::SystemTime;

use super::App;
use crate::app::shader_watch::{self, ShaderWatcher};

/// What the window keeps of hot reload.
#[derive(Default)]
pub(super) struct HotReload {
    pub watcher: Option<ShaderWatcher>,
    /// Rounds that swapped pipelines in.
    pub reloads: u64,
    /// The watcher's stop has been put on screen.
    pub stop_shown: bool,
    /// When the file behind the last swap was saved, until the frame showing it is presented.
    pub pending_since: Option<SystemTime>,
    /// From a save to the first frame presented with it, per reload (ms).
    pub saved_to_presented_ms: Vec<f64>,
}

impl HotReload {
    /// The shader errors to show (empty when every shader compiles).
    pub fn error_lines(&self) -> Vec<String> {
        self.watcher.as_ref().map(ShaderWatcher::error_lines).unwrap_or_default()
    }

    /// After a frame was presented: how long the last reload took to reach the screen.
    pub fn presented(&mut self) {
        if let Some(seen) = self.pending_since.take() {
            let ms = shader_watch::ms_since(seen);
            log::info!("shader reload: on screen {ms:.0} ms after the save");
            self.saved_to_presented_ms.push(ms);
        }
    }
}

impl App {
    /// Starts watching the shader sources when the settings ask for it; a folder that cannot
    /// be watched is reported and the game goes on without reload.
    /// `auto` (debug builds) is for a window a person drives: a window a program drives (the
    /// tests, the soak) reloads only when asked, so that an edit in the tree while the suite
    /// runs cannot change what those windows draw.
    pub(super) fn start_shader_watch(&mut self) {
        let s = &self.args.settings;
        let wanted = match s.shader_reload {
            Some(on) => on,
            None => s.shader_reload_enabled() && self.driver.is_none(),
        };
        if !wanted || self.hot_reload.watcher.is_some() {
            return;
        }
        let dir = shader_watch::source_dir(self.args.settings.shader_dir.as_deref());
        match ShaderWatcher::start(&dir) {
            Ok(w) => self.hot_reload.watcher = Some(w),
            Err(e) => eprintln!("warning: shader reload is off: {e:#}"),
        }
    }

    /// Between two frames: swaps in what the watcher compiled since the last frame.
    pub(super) fn reload_shaders(&mut self) {
        let (Some(watcher), Some(renderer)) =
            (self.hot_reload.watcher.as_mut(), self.output.as_mut().and_then(|o| o.renderer.as_mut()))
        else {
            return;
        };
        let batch = watcher.poll();
        let stopped_now = watcher.stopped.is_some() && !self.hot_reload.stop_shown;
        if let Some(batch) = batch {
            let saved_at = batch.saved_at;
            let applied = watcher.apply(batch, renderer);
            if !applied.passes.is_empty() {
                self.hot_reload.reloads += 1;
                self.hot_reload.pending_since = saved_at;
            }
        } else if !stopped_now {
            return;
        }
        self.hot_reload.stop_shown |= stopped_now;
        // On screen until fixed (in the viewer the overlay pass comes with the first error).
        self.dev.set_shader_status(watcher.error_lines());
    }
}
