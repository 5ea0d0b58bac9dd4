//! The knob panel (F2): the common `--set` knobs with the running renderer's values, one
//! selected; Left/Right step the selected knob's value (PageUp/PageDown five steps), so a
//! setting is compared in place. A change is a `key=value` pair for `Settings::apply`, the
//! same path as `--set`; knobs the frame's uniforms read apply at once, the others rebuild the
//! renderer (as a new quality preset from the game's menu does).

use anyhow::Result;

use crate::render::Renderer;
use crate::settings::{knobs, Settings};
use crate::ui::{Align, Canvas, FontFace};

/// How a row's values are stepped through.
enum Values {
    /// The knob's own words (`knobs()`' `takes`), wrapping around.
    Words,
    /// These numbers, in order, stopping at either end; the getter reads the current one.
    Ladder(&'static [f64], fn(&Settings) -> Option<f64>),
}

/// One row: a knob's key, its values, and whether the frame's uniforms read it every frame
/// (else the frame graph is planned from it: passes, pipelines, targets, buffers).
struct Row {
    key: &'static str,
    values: Values,
    live: bool,
}

/// The rows, in the panel's order: the knobs one compares while looking at a scene.
fn rows() -> &'static [Row] {
    use Values::{Ladder, Words};
    const ROWS: &[Row] = &[
        Row { key: "quality", values: Words, live: false },
        Row {
            key: "exposure",
            values: Ladder(&[0.25, 0.5, 0.7, 1.0, 1.4, 2.0, 4.0], |s| Some(s.exposure as f64)),
            live: true,
        },
        Row {
            key: "sun_intensity",
            values: Ladder(&[0.0, 0.5, 1.0, 2.0, 4.0, 8.0], |s| Some(s.sun_intensity as f64)),
            live: true,
        },
        Row { key: "tonemap", values: Words, live: true },
        Row { key: "shadow_filter", values: Words, live: false },
        Row {
            key: "shadow_size",
            values: Ladder(&[512.0, 1024.0, 2048.0, 4096.0], |s| Some(s.shadow.size as f64)),
            live: false,
        },
        Row {
            key: "shadow_blur",
            values: Ladder(&[0.0, 1.0, 2.0, 4.0, 8.0, 16.0], |s| Some(s.shadow.blur_radius as f64)),
            live: false,
        },
        Row {
            key: "bloom",
            values: Ladder(&[0.0, 0.2, 0.4, 0.8, 1.2, 2.0], |s| Some(s.bloom.intensity as f64)),
            live: true,
        },
        Row {
            key: "bloom_levels",
            values: Ladder(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0], |s| Some(s.bloom.levels as f64)),
            live: false,
        },
        Row { key: "fxaa", values: Words, live: false },
        Row { key: "culling", values: Words, live: false },
        Row {
            key: "lights",
            values: Ladder(&[0.0, 8.0, 32.0, 128.0, 512.0, 2048.0, 8192.0], |s| s.lights.map(|n| n as f64)),
            live: false,
        },
        Row { key: "tile", values: Words, live: false },
        Row { key: "ibl", values: Words, live: false },
        Row { key: "diffuse", values: Words, live: false },
        Row { key: "draw_culling", values: Words, live: true },
        Row { key: "static_batching", values: Words, live: false },
    ];
    ROWS
}

/// The keys of the panel's rows, in order (tests find a row by its key).
pub fn row_keys() -> Vec<&'static str> {
    rows().iter().map(|r| r.key).collect()
}

/// The words a choice knob takes, as `--help` shows them.
fn words(key: &str) -> Vec<&'static str> {
    knobs().iter().find(|k| k.key == key).map(|k| k.takes.split('|').collect()).unwrap_or_default()
}

/// The word `settings` hold for a choice knob: the one whose `apply` changes nothing (None:
/// none does, e.g. a quality preset with a knob changed after it).
fn current_word(key: &str, settings: &Settings) -> Option<&'static str> {
    words(key).into_iter().find(|w| {
        let mut s = settings.clone();
        s.apply(&format!("{key}={w}")).is_ok() && s == *settings
    })
}

/// A number as the knob reads it: whole numbers without a point, others to three places
/// (an f32 setting of 0.7 reads back as 0.699999988).
fn number_text(v: f64) -> String {
    let t = format!("{v:.3}");
    t.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// The ladder's value `steps` rungs from `current` (None counts as below the first rung going
/// up, above the last going down); a value between rungs steps to the next rung its way.
fn step_ladder(ladder: &[f64], current: Option<f64>, steps: i32) -> Option<f64> {
    const EPS: f64 = 1e-6;
    let last = ladder.len().checked_sub(1)?;
    let i = if steps > 0 {
        let first_above = match current {
            Some(c) => ladder.iter().position(|v| *v > c + EPS)?,
            None => 0,
        };
        (first_above + steps as usize - 1).min(last)
    } else {
        let last_below = match current {
            Some(c) => ladder.iter().rposition(|v| *v < c - EPS)?,
            None => last,
        };
        last_below.saturating_sub((-steps) as usize - 1)
    };
    Some(ladder[i])
}

/// The selected row, and what the last change did.
#[derive(Default)]
pub struct KnobPanel {
    selected: usize,
    /// The last change's line (`shadow_size=1024: renderer rebuilt`), and whether it failed.
    note: Option<(String, bool)>,
}

impl KnobPanel {
    /// Moves the selection by `rows` (wrapping).
    pub fn select(&mut self, rows: i32) {
        let n = self::rows().len() as i32;
        self.selected = (self.selected as i32 + rows).rem_euclid(n) as usize;
    }

    /// The `key=value` pair that steps the selected knob by `steps` from `settings`' value;
    /// None at the end of a ladder.
    pub fn step(&self, settings: &Settings, steps: i32) -> Option<String> {
        let row = &rows()[self.selected];
        let value = match &row.values {
            Values::Words => {
                let words = words(row.key);
                let n = words.len() as i32;
                if n == 0 {
                    return None;
                }
                let at = current_word(row.key, settings).and_then(|c| words.iter().position(|w| *w == c));
                let i = match at {
                    Some(i) => (i as i32 + steps).rem_euclid(n),
                    None if steps > 0 => 0,
                    None => n - 1,
                };
                words[i as usize].to_string()
            }
            Values::Ladder(ladder, get) => number_text(step_ladder(ladder, get(settings), steps)?),
        };
        Some(format!("{}={value}", row.key))
    }

    /// Shows what a change did under the rows.
    pub fn note(&mut self, text: String, failed: bool) {
        self.note = Some((text, failed));
    }

    /// The panel at the top right, `top` pixels down: each row's key and value, the
    /// selected one marked.
    pub fn draw(&self, c: &mut Canvas<'_>, top: f32, settings: &Settings) {
        let s = c.scale;
        let (size, line) = (13.0 * s, 17.0 * s);
        let width = 300.0 * s;
        let x = (c.width - width - 8.0 * s).max(0.0);
        let mut y = top + 8.0 * s;
        let height = line * (rows().len() as f32 + 3.5);
        c.rect(x, y, width, height, [0.0, 0.0, 0.0, 0.72]);
        let (pad, value_x) = (8.0 * s, x + 130.0 * s);
        let white = [0.9, 0.9, 0.9, 1.0];
        let dim = [0.55, 0.55, 0.55, 1.0];
        y += 4.0 * s;
        c.text(FontFace::Sans, size, x + pad, y, Align::Left, white, "knobs (F2)  Up/Down, Left/Right, PgUp/PgDn");
        y += line * 1.3;
        for (i, row) in rows().iter().enumerate() {
            let value = match &row.values {
                Values::Words => current_word(row.key, settings).unwrap_or("custom").to_string(),
                Values::Ladder(_, get) => get(settings).map_or("scene's".to_string(), number_text),
            };
            let chosen = i == self.selected;
            if chosen {
                c.rect(x + 2.0 * s, y - 1.0 * s, width - 4.0 * s, line, [0.25, 0.35, 0.6, 0.8]);
            }
            let color = if chosen { white } else { [0.75, 0.75, 0.75, 1.0] };
            c.text(FontFace::Sans, size, x + pad, y, Align::Left, color, row.key);
            let shown = if chosen { format!("< {value} >") } else { value };
            c.text(FontFace::Sans, size, value_x, y, Align::Left, color, &shown);
            let how = if row.live { "live" } else { "rebuild" };
            c.text(FontFace::Sans, size * 0.85, x + width - pad, y + 1.0 * s, Align::Right, dim, how);
            y += line;
        }
        if let Some((text, failed)) = &self.note {
            let color = if *failed { [1.0, 0.25, 0.2, 1.0] } else { [0.6, 0.9, 0.6, 1.0] };
            c.text(FontFace::Sans, size, x + pad, y + 0.4 * line, Align::Left, color, text);
        }
    }
}

/// Applies a panel's `key=value` to the window's settings (what the next renderer is made
/// with) and, for a knob read every frame, to the running renderer's; true when the renderer
/// must be rebuilt for it to show.
pub fn apply_change(pair: &str, settings: &mut Settings, renderer: Option<&mut Renderer>) -> Result<bool> {
    settings.apply(pair)?;
    let key = pair.split_once('=').map_or(pair, |(k, _)| k);
    let live = rows().iter().any(|r| r.key == key && r.live);
    match (live, renderer) {
        (true, Some(r)) => {
            r.settings.apply(pair)?;
            Ok(false)
        }
        (true, None) => Ok(false),
        (false, _) => Ok(true),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_is_a_knob_and_its_values_parse() {
        for row in rows() {
            assert!(knobs().iter().any(|k| k.key == row.key), "{} is not a knob", row.key);
            let mut p = KnobPanel { selected: row_keys().iter().position(|k| *k == row.key).unwrap(), note: None };
            let s = Settings::default();
            for steps in [1, -1, 5, -5] {
                if let Some(pair) = p.step(&s, steps) {
                    assert!(Settings::from_pairs(&[pair.as_str()]).is_ok(), "{pair}");
                }
            }
            p.select(1);
        }
    }

    #[test]
    fn stepping_reads_the_current_value_and_stops_at_the_ends() {
        let ladder = [512.0, 1024.0, 2048.0, 4096.0];
        assert_eq!(step_ladder(&ladder, Some(2048.0), 1), Some(4096.0));
        assert_eq!(step_ladder(&ladder, Some(2048.0), -1), Some(1024.0));
        assert_eq!(step_ladder(&ladder, Some(2048.0), 5), Some(4096.0));
        assert_eq!(step_ladder(&ladder, Some(2048.0), -5), Some(512.0));
        assert_eq!(step_ladder(&ladder, Some(4096.0), 1), None);
        assert_eq!(step_ladder(&ladder, Some(1500.0), 1), Some(2048.0));
        assert_eq!(step_ladder(&ladder, Some(1500.0), -1), Some(1024.0));
        assert_eq!(step_ladder(&ladder, None, 1), Some(512.0));
        let s = Settings::from_pairs(&["quality=high"]).unwrap();
        assert_eq!(current_word("quality", &s), Some("high"));
        assert_eq!(current_word("shadow_filter", &s), Some("pcf2"));
        let custom = Settings::from_pairs(&["quality=high", "shadow_size=512"]).unwrap();
        assert_eq!(current_word("quality", &custom), None);
        let p = KnobPanel::default();
        assert_eq!(p.step(&custom, 1).as_deref(), Some("quality=low"), "from custom, the first preset");
        assert_eq!(p.step(&s, 1).as_deref(), Some("quality=ultra"));
        assert_eq!(p.step(&Settings::from_pairs(&["quality=ultra"]).unwrap(), 1).as_deref(), Some("quality=low"));
    }

    #[test]
    fn live_knobs_change_the_running_settings_and_the_rest_ask_for_a_rebuild() {
        let mut s = Settings::default();
        assert!(!apply_change("exposure=2", &mut s, None).unwrap());
        assert_eq!(s.exposure, 2.0);
        assert!(apply_change("shadow_size=1024", &mut s, None).unwrap());
        assert_eq!(s.shadow.size, 1024);
        assert!(apply_change("shadow_size=3", &mut s, None).is_err());
        // The lighting pipelines are specialised on these: a rebuild, not a uniform.
        for pair in ["culling=none", "ibl=mip", "diffuse=lambert"] {
            assert!(apply_change(pair, &mut s, None).unwrap(), "{pair}");
        }
    }
}
