//! The live tools drawn over the window: the frame profiler (F1: `profiler.rs`), the knob
//! panel (F2: `knob_panel.rs`), and the shader errors the hot reload reports (shown in red at
//! the top while there are any, whatever else is hidden). Laid out with `ui::Canvas` on top of
//! whatever the game draws (docs/rendering.md, "The dev overlay").
//!
//! The overlay pass exists only for a scene that asks for it: the game always has it; the
//! fly-camera viewer gets a renderer with it while something here is shown, and one without
//! it once everything is hidden again (`wants_overlay`; the window rebuilds the renderer, as a
//! new quality preset does).

mod knob_panel;
mod profiler;

use std::collections::BTreeMap;
use std::time::Instant;

pub use knob_panel::row_keys;
use knob_panel::KnobPanel;

use crate::app::game_session::TickTimes;
use crate::frame_input::FrameInput;
use crate::render::profile::{Summary, Timeline};
use crate::render::Renderer;
use crate::settings::Settings;
use crate::ui::{Align, Atlas, Canvas, FontFace};

/// The key that shows and hides the frame profiler (winit's name).
pub const PROFILER_KEY: &str = "F1";
/// The key that shows and hides the knob panel.
pub const KNOB_PANEL_KEY: &str = "F2";

/// The app's CPU rows, in the profiler's order: the game's (`TickTimes`) and the overlay's
/// own layout.
const APP_ROWS: [&str; 5] = ["input", "scripts", "physics", "game", "overlay"];

/// Shader status lines shown at most (the rest are counted).
const MAX_STATUS_LINES: usize = 8;

#[derive(Default)]
pub struct DevOverlay {
    profiler: bool,
    /// Some while the knob panel is shown (it then takes the arrows and PageUp/PageDown).
    panel: Option<KnobPanel>,
    /// Steps the panel was asked for since the last frame, resolved against the settings then.
    steps: Vec<i32>,
    shader_status: Vec<String>,
    /// Built on first use (the same atlas the renderer's overlay texture is made from).
    atlas: Option<Atlas>,
    /// The app's CPU phases over the last seconds (`APP_ROWS`).
    cpu: Timeline,
}

impl DevOverlay {
    /// A key (winit's name) went down (`down`, `repeat` when held) or up: true when it is the
    /// overlay's, and neither the game nor the fly camera may see it. F1 and F2 always are;
    /// while the panel is shown, the arrows and PageUp/PageDown pressed are too (releases go
    /// on, so a key held into the panel's opening is not left held in the game).
    pub fn key(&mut self, name: &str, down: bool, repeat: bool) -> bool {
        match name {
            PROFILER_KEY => {
                if down && !repeat {
                    self.profiler = !self.profiler;
                }
                return true;
            }
            KNOB_PANEL_KEY => {
                if down && !repeat {
                    self.panel = match self.panel.take() {
                        Some(_) => None,
                        None => Some(KnobPanel::default()),
                    };
                }
                return true;
            }
            _ => {}
        }
        let Some(panel) = self.panel.as_mut().filter(|_| down) else { return false };
        match name {
            "ArrowUp" => panel.select(-1),
            "ArrowDown" => panel.select(1),
            "ArrowLeft" => self.steps.push(-1),
            "ArrowRight" => self.steps.push(1),
            "PageUp" => self.steps.push(5),
            "PageDown" => self.steps.push(-5),
            _ => return false,
        }
        true
    }

    /// Shader errors to show at the top (`shaders_glsl/deferred/lighting.comp:42: error: ...`),
    /// replacing the last ones; empty hides them.
    pub fn set_shader_status(&mut self, lines: Vec<String>) {
        self.shader_status = lines;
    }

    /// Something is shown: the viewer needs a renderer with the overlay pass.
    pub fn wants_overlay(&self) -> bool {
        self.profiler || self.panel.is_some() || !self.shader_status.is_empty()
    }

    /// The game's last frame's CPU phases (in the viewer: the fly camera's input only).
    pub fn record_tick(&mut self, t: TickTimes) {
        let now = Instant::now();
        let ms = |us: f32| us as f64 / 1e3;
        self.cpu.record("input", ms(t.input_us), now);
        if t.ticks > 0 {
            self.cpu.record("scripts", ms(t.scripts_us), now);
            self.cpu.record("physics", ms(t.physics_us), now);
            self.cpu.record("game", ms(t.game_us), now);
        }
        self.cpu.prune(now);
    }

    /// The app's CPU phases over the last seconds, for `--stats-json`'s `profile.cpu`.
    pub fn cpu_profile(&self) -> BTreeMap<String, Summary> {
        APP_ROWS.iter().filter_map(|n| Some((n.to_string(), self.cpu.summary(n)?))).collect()
    }

    /// Carries out the panel's steps since the last frame on `settings` (what the next renderer
    /// is made with) and the running renderer's; true when the renderer must be rebuilt.
    pub fn apply_changes(&mut self, settings: &mut Settings, mut renderer: Option<&mut Renderer>) -> bool {
        let Some(panel) = self.panel.as_mut() else {
            self.steps.clear();
            return false;
        };
        let mut rebuild = false;
        for steps in std::mem::take(&mut self.steps) {
            // What is on screen is the renderer's (the C key changes its culling alone).
            let shown = renderer.as_ref().map_or(&*settings, |r| &r.settings).clone();
            let Some(pair) = panel.step(&shown, steps) else { continue };
            match knob_panel::apply_change(&pair, settings, renderer.as_deref_mut()) {
                Ok(true) => {
                    rebuild = true;
                    panel.note(format!("{pair}: renderer rebuilt"), false);
                }
                Ok(false) => panel.note(format!("{pair}: live"), false),
                Err(e) => panel.note(format!("{pair}: {e}"), true),
            }
        }
        rebuild
    }

    /// Lays out what is shown for `r`'s next frame and hands it over: over the game's quads
    /// (`over_game`) or as the whole overlay (the viewer). Nothing when nothing is shown.
    pub fn draw(&mut self, r: &mut Renderer, scale: f32, over_game: bool) {
        if !self.wants_overlay() || !r.has_overlay() {
            return;
        }
        // Built once, before the clock starts: the row times the layout alone.
        let atlas = self.atlas.get_or_insert_with(Atlas::build);
        let t0 = Instant::now();
        let e = r.extent();
        let mut c = Canvas::new(atlas, e.width as f32, e.height as f32, scale);
        let top = draw_status(&mut c, &self.shader_status);
        if self.profiler {
            let rows: Vec<profiler::CpuRow> = APP_ROWS.iter().map(|n| (*n, self.cpu.summary(n))).collect();
            profiler::draw(&mut c, top, &r.profile_snapshot(), &rows);
        }
        if let Some(panel) = &self.panel {
            panel.draw(&mut c, top, &r.settings);
        }
        let quads = c.quads;
        if over_game {
            r.append_overlay(&quads);
        } else {
            r.apply(FrameInput { overlay: Some(quads), ..Default::default() });
        }
        let now = Instant::now();
        self.cpu.record("overlay", (now - t0).as_secs_f64() * 1e3, now);
    }
}

/// The shader errors in red across the top; returns where the panels below may start.
fn draw_status(c: &mut Canvas<'_>, lines: &[String]) -> f32 {
    if lines.is_empty() {
        return 0.0;
    }
    let s = c.scale;
    let (size, line) = (13.0 * s, 17.0 * s);
    let shown = lines.len().min(MAX_STATUS_LINES);
    let more = lines.len() > shown;
    let height = line * (shown + more as usize) as f32 + 8.0 * s;
    c.rect(0.0, 0.0, c.width, height, [0.25, 0.0, 0.0, 0.9]);
    let red = [1.0, 0.22, 0.18, 1.0];
    let mut y = 4.0 * s;
    for text in &lines[..shown] {
        c.text(FontFace::Sans, size, 8.0 * s, y, Align::Left, red, text);
        y += line;
    }
    if more {
        c.text(FontFace::Sans, size, 8.0 * s, y, Align::Left, red, &format!("(and {} more)", lines.len() - shown));
    }
    height
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn f1_and_f2_are_always_the_overlays_and_the_arrows_only_while_the_panel_shows() {
        let mut d = DevOverlay::default();
        assert!(!d.wants_overlay());
        assert!(!d.key("ArrowLeft", true, false), "the game's camera key while the panel is hidden");
        assert!(d.key("F1", true, false) && d.key("F1", false, false));
        assert!(d.wants_overlay());
        assert!(d.key("F2", true, false));
        assert!(d.key("ArrowRight", true, false) && d.key("PageDown", true, true));
        assert!(!d.key("ArrowRight", false, false), "releases reach the game");
        assert!(!d.key("KeyW", true, false));
        assert_eq!(d.steps, vec![1, -5]);
        d.key("F2", true, false);
        d.key("F1", true, false);
        assert!(!d.wants_overlay());
        d.set_shader_status(vec!["shaders_glsl/deferred/lighting.comp:42: error: x".into()]);
        assert!(d.wants_overlay(), "shader errors show with everything else hidden");
    }

    #[test]
    fn a_panel_step_changes_the_settings_and_says_whether_to_rebuild() {
        let mut d = DevOverlay::default();
        d.key("F2", true, false);
        let at = |key: &str| row_keys().iter().position(|k| *k == key).unwrap() as i32;
        d.panel.as_mut().unwrap().select(at("shadow_size"));
        d.key("ArrowLeft", true, false);
        let mut s = Settings::default();
        assert!(d.apply_changes(&mut s, None));
        assert_eq!(s.shadow.size, 1024);
        d.panel.as_mut().unwrap().select(at("exposure") - at("shadow_size"));
        d.key("ArrowRight", true, false);
        assert!(!d.apply_changes(&mut s, None));
        assert_eq!(s.exposure, 1.4);
    }

    #[test]
    fn status_lines_are_capped_and_laid_out_in_red() {
        let atlas = Atlas::build();
        let mut c = Canvas::new(&atlas, 640.0, 480.0, 1.0);
        let lines: Vec<String> = (0..20).map(|i| format!("a.comp:{i}: error")).collect();
        let top = draw_status(&mut c, &lines);
        assert!(top > 0.0 && top < 480.0);
        assert!(c.quads.iter().skip(1).all(|q| q.color[0] > 0.9 && q.color[1] < 0.3), "red text");
    }
}
