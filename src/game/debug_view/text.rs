//! The overlay's text: the label over each enemy (kind, state, HP and its bar, tags, token,
//! sight, script time), kept clear of the others', and the panel at the top right (token
//! pools, path searches, the scripts' time, the last script error); what each costs in
//! quads.

use glam::{Mat4, Vec3};

use super::lines::{project, room};
use super::{DebugFrame, EnemyDebug};
use crate::ui::canvas::srgb;
use crate::ui::{Align, Canvas, FontFace};

/// Text sizes in logical pixels.
const LABEL_PX: f32 = 12.5;
const PANEL_PX: f32 = 13.0;
/// The last script error is cut into lines this long, and this many at most.
const ERROR_LINE_CHARS: usize = 90;
const ERROR_LINES: usize = 3;

/// Whether two rectangles (x, y, w, h) overlap.
fn overlaps(a: [f32; 4], b: [f32; 4]) -> bool {
    a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]
}

// Colours (linear; `srgb` is not const, hence functions).

fn text_colour(alive: bool) -> [f32; 4] {
    if alive {
        srgb(0.93, 0.93, 0.9, 1.0)
    } else {
        srgb(0.55, 0.55, 0.55, 0.9)
    }
}

fn gold() -> [f32; 4] {
    srgb(1.0, 0.8, 0.25, 1.0)
}

fn orange() -> [f32; 4] {
    srgb(1.0, 0.6, 0.2, 1.0)
}

fn backing() -> [f32; 4] {
    [0.0, 0.0, 0.0, 0.55]
}

/// A run of text in one colour.
#[derive(Clone, Debug, PartialEq)]
struct Span {
    text: String,
    colour: [f32; 4],
}

/// A line of a label: spans two spaces apart, and an HP bar (its fill) after them.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Line {
    spans: Vec<Span>,
    bar: Option<f32>,
}

impl Line {
    fn text(text: String, colour: [f32; 4]) -> Line {
        Line { spans: vec![Span { text, colour }], bar: None }
    }
}

/// What an enemy's label says, top to bottom.
pub(super) fn label_lines(e: &EnemyDebug) -> Vec<Line> {
    let white = text_colour(e.alive);
    let mut lines = vec![
        Line::text(format!("#{} {}", e.id, e.kind), white),
        Line::text(format!("{}  t={:.1}s", e.state, e.state_time), white),
    ];
    lines.push(if e.alive {
        let fill = if e.max_hp > 0.0 { e.hp / e.max_hp } else { 0.0 };
        Line { bar: Some(fill), ..Line::text(format!("HP {:.0}/{:.0}", e.hp, e.max_hp), white) }
    } else {
        Line::text("dead".into(), white)
    });
    if !e.tags.is_empty() {
        lines.push(Line::text(e.tags.join(" "), white));
    }
    let mut markers = Vec::new();
    if let Some(pool) = &e.token {
        markers.push(Span { text: format!("TOKEN({pool})"), colour: if e.alive { gold() } else { white } });
    }
    if let Some(sees) = e.sees_hero {
        markers.push(Span { text: if sees { "sees hero" } else { "no sight" }.into(), colour: white });
    }
    markers.push(Span { text: format!("lua {:.0}us", e.script_us), colour: white });
    lines.push(Line { spans: markers, bar: None });
    lines
}

/// Quads a text block costs at most: two per glyph with pixels (the shadow and the text),
/// a backing rect and, per line, a bar's four.
pub(super) fn text_cost(lines: &[Line]) -> usize {
    let glyphs: usize = lines.iter().flat_map(|l| &l.spans).map(|s| s.text.chars().filter(|c| *c != ' ').count()).sum();
    2 * glyphs + 1 + 4 * lines.len()
}

/// The label above an enemy's head: its lines centred on a translucent dark backing, the
/// block's bottom just above the head. Skipped when the head is off screen, or when drawing it
/// would leave fewer than `keep` quads (the panel's) free.
pub(super) fn label(c: &mut Canvas<'_>, view_proj: Mat4, e: &EnemyDebug, keep: usize, placed: &mut Vec<[f32; 4]>) {
    let Some(anchor) = project(view_proj, e.feet + Vec3::new(0.0, e.height + 0.35, 0.0), c) else { return };
    if anchor.x < 0.0 || anchor.x > c.width || anchor.y < 0.0 || anchor.y > c.height {
        return;
    }
    let lines = label_lines(e);
    if room(c) < text_cost(&lines) + keep {
        return;
    }
    let s = c.scale;
    let size = LABEL_PX * s;
    let line_h = size * 1.25;
    let pad = 4.0 * s;
    let gap = c.measure(FontFace::Sans, size, "  ");
    let (bar_w, bar_h, bar_gap) = (36.0 * s, 4.0 * s, 6.0 * s);
    let line_w = |c: &Canvas<'_>, l: &Line| {
        let spans: f32 = l.spans.iter().map(|sp| c.measure(FontFace::Sans, size, &sp.text)).sum();
        let gaps = gap * l.spans.len().saturating_sub(1) as f32;
        spans + gaps + if l.bar.is_some() { bar_gap + bar_w } else { 0.0 }
    };
    let widths: Vec<f32> = lines.iter().map(|l| line_w(c, l)).collect();
    let w = widths.iter().copied().fold(0.0, f32::max) + 2.0 * pad;
    let h = lines.len() as f32 * line_h + 2.0 * pad;
    // Kept whole on screen: a head near an edge pushes its label inwards.
    let cx = anchor.x.clamp(w * 0.5, (c.width - w * 0.5).max(w * 0.5));
    let mut top = (anchor.y - h).max(0.0);
    // Up above any label already there (a few tries; a crowd may still overlap at the top).
    for _ in 0..8 {
        let Some(hit) = placed.iter().find(|r| overlaps(**r, [cx - w * 0.5, top, w, h])) else { break };
        top = hit[1] - h - 2.0 * s;
    }
    if top < 0.0 {
        return;
    }
    if top + h < anchor.y - 2.0 * s {
        // Moved up: a dotted lead down to the head it belongs to.
        let (from, to) = (top + h, anchor.y);
        let step = (4.0 * s).max((to - from) / 40.0).max(1.0);
        let mut y = from;
        while y < to && room(c) > text_cost(&lines) + keep {
            c.rect(cx - 0.5 * s, y, s.max(1.0), (1.5 * s).max(1.0), [0.6, 0.6, 0.6, 0.7]);
            y += step;
        }
    }
    placed.push([cx - w * 0.5, top, w, h]);
    c.rect(cx - w * 0.5, top, w, h, backing());
    for (i, (line, lw)) in lines.iter().zip(widths).enumerate() {
        let y = top + pad + i as f32 * line_h;
        // Each line centred on the head: spans laid left to right from its left end.
        let mut x = cx - lw * 0.5;
        for span in &line.spans {
            c.shadowed(FontFace::Sans, size, x, y, Align::Left, span.colour, &span.text);
            x += c.measure(FontFace::Sans, size, &span.text) + gap;
        }
        if let Some(fill) = line.bar {
            let x = x - gap + bar_gap;
            c.bar(x, y + (size - bar_h) * 0.5, bar_w, bar_h, fill, fill, srgb(0.8, 0.12, 0.08, 1.0));
        }
    }
}

/// `text` cut into lines of at most `width` characters (at its own line breaks too), at most
/// `max_lines` of them; a cut-off tail ends in "...".
fn wrap(text: &str, width: usize, max_lines: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for raw in text.lines() {
        let chars: Vec<char> = raw.chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
        lines.extend(chars.chunks(width.max(1)).map(|chunk| chunk.iter().collect::<String>()));
    }
    if lines.len() > max_lines {
        lines.truncate(max_lines);
        if let Some(last) = lines.last_mut() {
            *last = last.chars().take(width.saturating_sub(3)).collect::<String>() + "...";
        }
    }
    lines
}

/// What the panel says, top to bottom.
pub(super) fn panel_lines(frame: &DebugFrame) -> Vec<Line> {
    let white = text_colour(true);
    let mut lines = vec![Line::text("debug overlay (F3)".into(), white)];
    for (pool, held, budget) in &frame.tokens {
        lines.push(Line::text(format!("tokens {pool} {held}/{budget}"), white));
    }
    lines.push(Line::text(
        format!(
            "paths: {} searches, {} expansions / {} budget",
            frame.path_searches, frame.path_expansions, frame.path_budget
        ),
        white,
    ));
    lines.push(Line::text(format!("scripts: {:.2} ms this tick", frame.scripts_us / 1000.0), white));
    if let Some(error) = &frame.last_error {
        lines.extend(wrap(error, ERROR_LINE_CHARS, ERROR_LINES).into_iter().map(|l| Line::text(l, orange())));
    }
    lines
}

/// The panel at the top right: the overlay's name, the token pools, the path searches, the
/// scripts' time and the last script error, on a translucent dark backing.
pub(super) fn panel(c: &mut Canvas<'_>, lines: &[Line]) {
    let s = c.scale;
    let size = PANEL_PX * s;
    let line_h = size * 1.3;
    let (pad, margin) = (6.0 * s, 8.0 * s);
    let widths: Vec<f32> = lines.iter().map(|l| c.measure(FontFace::Sans, size, &l.spans[0].text)).collect();
    let w = widths.iter().copied().fold(0.0, f32::max) + 2.0 * pad;
    let h = lines.len() as f32 * line_h + 2.0 * pad;
    let x = c.width - margin - w;
    c.rect(x, margin, w, h, backing());
    for (i, line) in lines.iter().enumerate() {
        let y = margin + pad + i as f32 * line_h;
        let span = &line.spans[0];
        c.shadowed(FontFace::Sans, size, x + pad, y, Align::Left, span.colour, &span.text);
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::*;

    #[test]
    fn labels_and_the_panel_say_what_they_should() {
        let text = |lines: Vec<Line>| -> Vec<String> {
            lines.iter().map(|l| l.spans.iter().map(|s| s.text.as_str()).collect::<Vec<_>>().join("|")).collect()
        };
        assert_eq!(
            text(label_lines(&enemy())),
            ["#7 ghoul", "chase  t=1.3s", "HP 45/60", "aggro flank", "TOKEN(melee)|sees hero|lua 12us"]
        );
        let lines = label_lines(&enemy());
        assert_eq!(lines[2].bar, Some(0.75));
        assert_eq!(lines[4].spans[0].colour, gold());
        let dead = EnemyDebug { alive: false, tags: vec![], token: None, sees_hero: Some(false), ..enemy() };
        assert_eq!(text(label_lines(&dead)), ["#7 ghoul", "chase  t=1.3s", "dead", "no sight|lua 12us"]);
        assert!(label_lines(&dead).iter().flat_map(|l| &l.spans).all(|s| s.colour == text_colour(false)));
        assert_eq!(
            text(panel_lines(&frame(vec![]))),
            [
                "debug overlay (F3)",
                "tokens melee 1/2",
                "paths: 3 searches, 120 expansions / 500 budget",
                "scripts: 0.42 ms this tick",
                "scripts/ghoul.lua:12: attempt to index a nil value",
            ]
        );
        let long = wrap(&"x".repeat(1000), ERROR_LINE_CHARS, ERROR_LINES);
        assert_eq!(long.len(), 3);
        assert!(long.iter().all(|l| l.chars().count() <= ERROR_LINE_CHARS));
        assert!(long[2].ends_with("..."));
        assert_eq!(wrap("a\nb", 90, 3), ["a", "b"]);
    }
}
