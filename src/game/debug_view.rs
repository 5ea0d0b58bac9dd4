//! What the in-game debug overlay shows (a key toggles it): for every enemy its kind, state,
//! tags, state time and HP, its hit shapes and attack window, the path it follows, whether it
//! holds an attack token and sees the hero, and what its script cost this tick; the token
//! pools and the last script error. `DebugFrame::of` gathers it from the world (plain data,
//! no renderer); `draw` lays it out on the overlay canvas over the scene.

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::ui::canvas::{srgb, MAX_QUADS};
use crate::ui::{Align, Canvas, FontFace};

/// One enemy as the overlay shows it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EnemyDebug {
    pub id: u32,
    pub kind: String,
    pub state: String,
    pub tags: Vec<String>,
    pub state_time: f32,
    pub hp: f32,
    pub max_hp: f32,
    pub alive: bool,
    /// Feet, capsule radius and height (its hurt box is the capsule, slightly larger).
    pub feet: Vec3,
    pub radius: f32,
    pub height: f32,
    pub yaw: f32,
    /// The attack running, if any: the hit ball's centre and radius, and whether its window
    /// is open (the blade can hit) now.
    pub attack: Option<(Vec3, f32, bool)>,
    /// The path it follows, from where it stands: the corners still ahead (world points).
    pub path: Vec<Vec3>,
    /// The attack-token pool it holds a token of.
    pub token: Option<String>,
    /// It saw the hero the last time it looked (None: it did not look this tick).
    pub sees_hero: Option<bool>,
    /// Microseconds its script calls took this tick.
    pub script_us: f32,
}

/// Everything the overlay draws for one frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DebugFrame {
    pub enemies: Vec<EnemyDebug>,
    /// Token pools: name, tokens held, budget.
    pub tokens: Vec<(String, u32, u32)>,
    /// Path searches and their node expansions this tick, and the tick's expansion budget.
    pub path_searches: u32,
    pub path_expansions: u32,
    pub path_budget: u32,
    /// Microseconds all script calls took this tick.
    pub scripts_us: f32,
    /// The last script error (`path:line: message`), if any.
    pub last_error: Option<String>,
}

impl DebugFrame {
    /// What the overlay shows of `world` now; `last_error` is the newest script error.
    pub fn of(world: &super::world::World, last_error: Option<String>) -> DebugFrame {
        let w = &world.surroundings;
        let enemies = world
            .enemies
            .iter()
            .filter(|e| e.active && !e.despawned)
            .map(|e| EnemyDebug {
                id: e.id,
                kind: e.kind.name().to_string(),
                state: e.state.clone(),
                tags: e.tags.iter().map(|t| t.to_string()).collect(),
                state_time: e.state_time,
                hp: e.hp,
                max_hp: e.kind.max_hp(),
                alive: e.alive(),
                feet: e.feet + Vec3::Y * e.lift,
                radius: e.body.radius,
                height: e.body.centre_offset() * 2.0,
                yaw: e.yaw,
                attack: e
                    .attack
                    .as_ref()
                    .filter(|a| !a.done())
                    .map(|a| (a.hit_centre(e.feet, super::hero::facing(e.yaw)), a.def.radius, a.live())),
                path: e.path.clone(),
                token: e.token.map(str::to_string),
                sees_hero: e.sight.filter(|(tick, _)| *tick == w.tick).map(|(_, seen)| seen),
                script_us: e.script_us,
            })
            .collect();
        let tokens = w
            .tokens
            .budgets
            .keys()
            .map(|pool| {
                let (used, budget) = w.tokens.usage(pool);
                (pool.to_string(), used, budget)
            })
            .collect();
        DebugFrame {
            enemies,
            tokens,
            path_searches: w.paths.searches,
            path_expansions: w.paths.spent,
            path_budget: super::surroundings::PATH_EXPANSIONS_PER_TICK,
            scripts_us: world.enemies.iter().map(|e| e.script_us).sum(),
            last_error,
        }
    }
}

/// Draws `frame` over the scene seen through `view_proj` (world to clip space, as the
/// renderer's camera: Vulkan clip space, y down, depth 0..1 or reversed).
///
/// The shapes go first, under the text, then the labels, and the panel last, on top. Each
/// stage leaves room in the canvas for the ones after it, so a crowd of long paths cannot push
/// the text out of the frame's quads.
pub fn draw(frame: &DebugFrame, view_proj: Mat4, c: &mut Canvas<'_>) {
    let panel_lines = panel_lines(frame);
    let keep_for_panel = text_cost(&panel_lines);
    for e in &frame.enemies {
        shapes(c, view_proj, e, keep_for_panel + LABEL_RESERVE);
    }
    // Labels nearest the bottom of the screen (usually nearest the camera) first: they keep
    // their place, and labels that would cover one move up above it.
    let mut order: Vec<(f32, &EnemyDebug)> = frame
        .enemies
        .iter()
        .map(|e| (project(view_proj, e.feet + Vec3::new(0.0, e.height + 0.35, 0.0), c).map_or(f32::MIN, |p| p.y), e))
        .collect();
    order.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut placed = Vec::new();
    for (_, e) in order {
        label(c, view_proj, e, keep_for_panel, &mut placed);
    }
    panel(c, &panel_lines);
}

/// Whether two rectangles (x, y, w, h) overlap.
fn overlaps(a: [f32; 4], b: [f32; 4]) -> bool {
    a[0] < b[0] + b[2] && b[0] < a[0] + a[2] && a[1] < b[1] + b[3] && b[1] < a[1] + a[3]
}

/// Clip-space w at or below which a point counts as behind the camera. The camera's near plane
/// is a few centimetres, so cutting here never hides anything the scene shows.
const MIN_W: f32 = 1e-3;
/// How far past the screen's edges lines are kept, in NDC (1 is the edge): a dot at the edge
/// still shows whole, and the part of a line far off to a side costs no quads.
const GUARD: f32 = 1.1;
/// The most dots one line (a ring, a path) uses: a longer line spaces its dots wider.
const MAX_DOTS: usize = 200;
/// Points on a ring (a circle drawn as a closed polyline).
const RING_POINTS: usize = 20;
/// Path corners marked with a square (the path's end always is).
const MAX_CORNERS: usize = 48;
/// Quads kept free for the labels while the shapes draw (besides the panel's).
const LABEL_RESERVE: usize = 1024;
/// Text sizes in logical pixels.
const LABEL_PX: f32 = 12.5;
const PANEL_PX: f32 = 13.0;
/// The last script error is cut into lines this long, and this many at most.
const ERROR_LINE_CHARS: usize = 90;
const ERROR_LINES: usize = 3;

/// Quads the canvas still takes this frame.
fn room(c: &Canvas<'_>) -> usize {
    MAX_QUADS.saturating_sub(c.quads.len())
}

// ---------------------------------------------------------------------------------------------
// Projection and clipping.

/// `p` in clip space, or None when it (or the matrix) is not finite.
fn to_clip(view_proj: Mat4, p: Vec3) -> Option<Vec4> {
    let q = view_proj * p.extend(1.0);
    (p.is_finite() && q.is_finite()).then_some(q)
}

/// A clip-space point already inside the guard band, in pixels. The clamp only undoes
/// rounding from clipping (a point cut at w = MIN_W may land a hair behind it).
fn clip_to_pixel(q: Vec4, c: &Canvas<'_>) -> Option<Vec2> {
    let ndc = (q.truncate().truncate() / q.w.max(MIN_W)).clamp(Vec2::splat(-GUARD), Vec2::splat(GUARD));
    let px = Vec2::new((ndc.x * 0.5 + 0.5) * c.width, (ndc.y * 0.5 + 0.5) * c.height);
    px.is_finite().then_some(px)
}

/// A world point in pixels, or None when it is behind the camera, beyond the guard band, or
/// not finite.
pub(crate) fn project(view_proj: Mat4, p: Vec3, c: &Canvas<'_>) -> Option<Vec2> {
    let q = to_clip(view_proj, p)?;
    let inside = q.w > MIN_W && q.x.abs() <= GUARD * q.w && q.y.abs() <= GUARD * q.w;
    inside.then(|| clip_to_pixel(q, c)).flatten()
}

/// The part of segment a-b (clip space) in front of the camera and inside the guard band, or
/// None. Clipping happens before the divide by w (Liang-Barsky against each plane's signed
/// distance, linear in clip space), so no end ever sits at or behind w = 0.
fn clip_segment(a: Vec4, b: Vec4) -> Option<(Vec4, Vec4)> {
    let planes: [fn(Vec4) -> f32; 5] =
        [|q| q.w - MIN_W, |q| GUARD * q.w - q.x, |q| GUARD * q.w + q.x, |q| GUARD * q.w - q.y, |q| GUARD * q.w + q.y];
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for d in planes {
        let (da, db) = (d(a), d(b));
        if !(da >= 0.0 || db >= 0.0) {
            return None; // wholly outside this plane (or not a number)
        }
        if da < 0.0 {
            t0 = t0.max(da / (da - db));
        } else if db < 0.0 {
            t1 = t1.min(da / (da - db));
        }
    }
    (t0 <= t1).then(|| (a.lerp(b, t0), a.lerp(b, t1)))
}

/// The visible part of world segment a-b, in pixels. A straight line projects to a straight
/// line, so the two clipped ends say all about it.
fn segment(view_proj: Mat4, a: Vec3, b: Vec3, c: &Canvas<'_>) -> Option<(Vec2, Vec2)> {
    let (a, b) = clip_segment(to_clip(view_proj, a)?, to_clip(view_proj, b)?)?;
    Some((clip_to_pixel(a, c)?, clip_to_pixel(b, c)?))
}

// ---------------------------------------------------------------------------------------------
// Dotted lines: the canvas has no line primitive, so lines are runs of small squares.

/// How a line is dotted: a square of `size` every `step` (logical pixels), in `colour`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dots {
    pub step: f32,
    pub size: f32,
    pub colour: [f32; 4],
}

/// A small square centred on `p`.
fn square(c: &mut Canvas<'_>, p: Vec2, size: f32, colour: [f32; 4]) {
    c.rect(p.x - size * 0.5, p.y - size * 0.5, size, size, colour);
}

/// Dots along the polyline through `points` (world space), evenly spaced on screen across its
/// segments. A line with any point not finite is not drawn at all, nor one that could eat into
/// the `keep` quads kept for what comes after.
pub(crate) fn polyline(c: &mut Canvas<'_>, view_proj: Mat4, points: &[Vec3], style: Dots, keep: usize) {
    if points.iter().any(|p| !p.is_finite()) || room(c) < keep + MAX_DOTS {
        return;
    }
    let pieces: Vec<(Vec2, Vec2)> = points.windows(2).filter_map(|w| segment(view_proj, w[0], w[1], c)).collect();
    let total: f32 = pieces.iter().map(|(a, b)| a.distance(*b)).sum();
    // Past MAX_DOTS dots the spacing grows instead, so the whole line still shows.
    let step = (style.step * c.scale).max(total / MAX_DOTS as f32).max(1.0);
    let size = style.size * c.scale;
    // `next`: how far along the current piece the next dot falls (the spacing carries over
    // from one piece to the next).
    let (mut next, mut placed) = (0.0f32, 0);
    for (a, b) in pieces {
        let len = a.distance(b);
        while next <= len && placed < MAX_DOTS {
            let t = if len > 0.0 { next / len } else { 0.0 };
            square(c, a.lerp(b, t), size, style.colour);
            placed += 1;
            next += step;
        }
        next -= len;
    }
}

/// A closed circle of `radius` around `centre` in the plane spanned by unit vectors u and v.
pub(crate) fn ring(centre: Vec3, u: Vec3, v: Vec3, radius: f32) -> Vec<Vec3> {
    (0..=RING_POINTS)
        .map(|i| {
            let a = i as f32 / RING_POINTS as f32 * std::f32::consts::TAU;
            centre + (u * a.cos() + v * a.sin()) * radius
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
// World shapes.

/// An enemy's capsule footprint and facing, its attack's hit ball and its path, leaving `keep`
/// quads free.
fn shapes(c: &mut Canvas<'_>, view_proj: Mat4, e: &EnemyDebug, keep: usize) {
    let body = Dots {
        step: 5.0,
        size: 2.0,
        colour: if e.alive { srgb(0.45, 1.0, 0.5, 0.8) } else { srgb(0.5, 0.5, 0.5, 0.6) },
    };
    // Feet not finite: nothing that stands on them (rings, facing, path) is drawn.
    if e.feet.is_finite() {
        polyline(c, view_proj, &ring(e.feet, Vec3::X, Vec3::Z, e.radius), body, keep);
        polyline(c, view_proj, &ring(e.feet + Vec3::Y * e.height, Vec3::X, Vec3::Z, e.radius), body, keep);
        let facing = Vec3::new(e.yaw.sin(), 0.0, e.yaw.cos());
        let style = Dots { step: 4.0, size: 3.0, colour: srgb(1.0, 0.95, 0.3, 0.9) };
        polyline(c, view_proj, &[e.feet, e.feet + facing * (e.radius + 0.5)], style, keep);
        path(c, view_proj, e.feet, &e.path, keep);
    }
    if let Some((centre, radius, live)) = e.attack {
        hit_ball(c, view_proj, centre, radius, live, keep);
    }
}

/// The attack's hit ball as three great circles: red and dense while its window is open (it
/// can hit now), orange and faint while it winds up.
fn hit_ball(c: &mut Canvas<'_>, view_proj: Mat4, centre: Vec3, radius: f32, live: bool, keep: usize) {
    let style = if live {
        Dots { step: 3.5, size: 3.0, colour: srgb(1.0, 0.12, 0.08, 0.95) }
    } else {
        Dots { step: 7.0, size: 2.0, colour: srgb(1.0, 0.6, 0.15, 0.5) }
    };
    for (u, v) in [(Vec3::X, Vec3::Z), (Vec3::X, Vec3::Y), (Vec3::Z, Vec3::Y)] {
        polyline(c, view_proj, &ring(centre, u, v, radius), style, keep);
    }
}

/// The path from the feet through each corner ahead, a small square at each corner and a
/// bigger one at its end. A path with any point not finite is not drawn.
fn path(c: &mut Canvas<'_>, view_proj: Mat4, feet: Vec3, path: &[Vec3], keep: usize) {
    let Some(&end) = path.last() else { return };
    if path.iter().any(|p| !p.is_finite()) {
        return;
    }
    let cyan = srgb(0.2, 0.9, 1.0, 0.9);
    let points: Vec<Vec3> = std::iter::once(feet).chain(path.iter().copied()).collect();
    polyline(c, view_proj, &points, Dots { step: 5.0, size: 2.0, colour: cyan }, keep);
    if room(c) < keep + MAX_CORNERS + 1 {
        return;
    }
    // A long path would be a wall of squares; its first corners are the ones that matter.
    for &p in path.iter().take(MAX_CORNERS) {
        if let Some(px) = project(view_proj, p, c) {
            square(c, px, 4.0 * c.scale, cyan);
        }
    }
    if let Some(px) = project(view_proj, end, c) {
        square(c, px, 8.0 * c.scale, cyan);
    }
}

// ---------------------------------------------------------------------------------------------
// Text: the labels over the enemies and the panel.

/// A run of text in one colour.
#[derive(Clone, Debug, PartialEq)]
struct Span {
    text: String,
    colour: [f32; 4],
}

/// A line of a label: spans two spaces apart, and an HP bar (its fill) after them.
#[derive(Clone, Debug, PartialEq)]
struct Line {
    spans: Vec<Span>,
    bar: Option<f32>,
}

impl Line {
    fn text(text: String, colour: [f32; 4]) -> Line {
        Line { spans: vec![Span { text, colour }], bar: None }
    }
}

/// What an enemy's label says, top to bottom.
fn label_lines(e: &EnemyDebug) -> Vec<Line> {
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
fn text_cost(lines: &[Line]) -> usize {
    let glyphs: usize = lines.iter().flat_map(|l| &l.spans).map(|s| s.text.chars().filter(|c| *c != ' ').count()).sum();
    2 * glyphs + 1 + 4 * lines.len()
}

/// The label above an enemy's head: its lines centred on a translucent dark backing, the
/// block's bottom just above the head. Skipped when the head is off screen, or when drawing it
/// would leave fewer than `keep` quads (the panel's) free.
fn label(c: &mut Canvas<'_>, view_proj: Mat4, e: &EnemyDebug, keep: usize, placed: &mut Vec<[f32; 4]>) {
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
fn panel_lines(frame: &DebugFrame) -> Vec<Line> {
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
fn panel(c: &mut Canvas<'_>, lines: &[Line]) {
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
    use std::sync::OnceLock;

    use super::*;
    use crate::render::frame_data::Camera;
    use crate::ui::{Atlas, Quad, Sprite};

    const W: f32 = 1280.0;
    const H: f32 = 720.0;

    /// Rasterising the fonts takes a while: once for all tests.
    fn atlas() -> &'static Atlas {
        static ATLAS: OnceLock<Atlas> = OnceLock::new();
        ATLAS.get_or_init(Atlas::build)
    }

    /// A camera at eye height 5 m behind the origin, looking down -Z at it.
    fn view_proj() -> Mat4 {
        let cam = Camera::looking_at(Vec3::new(0.0, 1.6, 5.0), Vec3::new(0.0, 1.0, 0.0), 60.0);
        cam.projection(W / H) * cam.view()
    }

    fn enemy() -> EnemyDebug {
        EnemyDebug {
            id: 7,
            kind: "ghoul".into(),
            state: "chase".into(),
            tags: vec!["aggro".into(), "flank".into()],
            state_time: 1.3,
            hp: 45.0,
            max_hp: 60.0,
            alive: true,
            feet: Vec3::ZERO,
            radius: 0.4,
            height: 1.8,
            yaw: 0.5,
            attack: Some((Vec3::new(0.0, 1.0, 0.8), 0.5, true)),
            path: vec![Vec3::new(1.0, 0.0, -2.0), Vec3::new(2.0, 0.0, -4.0)],
            token: Some("melee".into()),
            sees_hero: Some(true),
            script_us: 12.3,
        }
    }

    fn frame(enemies: Vec<EnemyDebug>) -> DebugFrame {
        DebugFrame {
            enemies,
            tokens: vec![("melee".into(), 1, 2)],
            path_searches: 3,
            path_expansions: 120,
            path_budget: 500,
            scripts_us: 420.0,
            last_error: Some("scripts/ghoul.lua:12: attempt to index a nil value".into()),
        }
    }

    fn drawn(f: &DebugFrame, vp: Mat4) -> Vec<Quad> {
        let mut c = Canvas::new(atlas(), W, H, 1.0);
        draw(f, vp, &mut c);
        assert!(c.quads.len() <= MAX_QUADS);
        c.quads
    }

    fn is_glyph(q: &Quad) -> bool {
        q.uv != atlas().uv(atlas().sprites[&Sprite::White])
    }

    /// Every quad finite, and within `margin` pixels of the screen.
    fn assert_bounded(quads: &[Quad], margin: f32) {
        for q in quads {
            assert!(q.rect.iter().chain(&q.color).all(|v| v.is_finite()), "{q:?}");
            let [x0, y0, x1, y1] = q.rect;
            assert!(x0 >= -margin && x1 <= W + margin && y0 >= -margin && y1 <= H + margin, "{q:?}");
        }
    }

    /// The guard band's reach past the screen, plus a dot's size.
    fn guard_margin() -> f32 {
        (GUARD - 1.0) * 0.5 * W.max(H) + 8.0
    }

    #[test]
    fn an_enemy_in_front_draws_its_shapes_and_label() {
        let panel_only = drawn(&frame(vec![]), view_proj());
        let quads = drawn(&frame(vec![enemy()]), view_proj());
        assert!(quads.len() > panel_only.len() + 100, "{} vs {}", quads.len(), panel_only.len());
        assert_bounded(&quads, guard_margin());
        // The label's text: glyphs above the enemy's feet, beyond the panel's own.
        let feet = project(view_proj(), Vec3::ZERO, &Canvas::new(atlas(), W, H, 1.0)).unwrap();
        let glyphs = quads.iter().filter(|q| is_glyph(q)).count();
        assert!(glyphs > panel_only.iter().filter(|q| is_glyph(q)).count() + 40, "{glyphs}");
        let above = quads.iter().filter(|q| is_glyph(q) && q.rect[3] < feet.y && (q.rect[0] - feet.x).abs() < 150.0);
        assert!(above.count() > 40);
    }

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

    #[test]
    fn the_panel_sits_at_the_top_right() {
        let quads = drawn(&frame(vec![]), view_proj());
        assert!(!quads.is_empty());
        assert_bounded(&quads, 0.0);
        assert!(quads.iter().all(|q| q.rect[2] > W * 0.5 && q.rect[1] < 200.0), "{quads:?}");
    }

    #[test]
    fn an_enemy_behind_the_camera_draws_nothing_in_the_world() {
        let panel_only = drawn(&frame(vec![]), view_proj());
        let behind = EnemyDebug {
            feet: Vec3::new(0.0, 0.0, 20.0),
            attack: Some((Vec3::new(0.0, 1.0, 21.0), 0.5, false)),
            path: vec![Vec3::new(3.0, 0.0, 25.0), Vec3::new(-3.0, 0.0, 30.0)],
            ..enemy()
        };
        assert_eq!(drawn(&frame(vec![behind]), view_proj()), panel_only);
    }

    #[test]
    fn segments_crossing_behind_the_camera_are_clipped() {
        let vp = view_proj();
        let lines = [
            // From in front, through the camera's plane, to far behind it.
            [Vec3::new(0.5, 1.0, -3.0), Vec3::new(0.5, 1.0, 50.0)],
            [Vec3::new(0.0, 1.6, 4.99), Vec3::new(0.0, 1.6, 5.01)],
            [Vec3::new(-30.0, 0.0, 4.9), Vec3::new(30.0, 3.0, 5.2)],
            [Vec3::new(0.2, 1.5, 0.0), Vec3::new(1e6, -1e6, 1e7)],
        ];
        for [a, b] in lines {
            let mut c = Canvas::new(atlas(), W, H, 1.0);
            polyline(&mut c, vp, &[a, b], Dots { step: 5.0, size: 3.0, colour: [1.0; 4] }, 0);
            assert_bounded(&c.quads, guard_margin());
            assert!(c.quads.len() <= MAX_DOTS);
        }
        let mut c = Canvas::new(atlas(), W, H, 1.0);
        polyline(&mut c, vp, &lines[0], Dots { step: 5.0, size: 3.0, colour: [1.0; 4] }, 0);
        assert!(!c.quads.is_empty(), "the part in front is drawn");
        // Many segments every which way: what survives clipping is in front and in the band.
        let mut seed = 0x2545_f491_u32;
        let mut rand = move || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32 * 100.0 - 50.0
        };
        let mut c = Canvas::new(atlas(), W, H, 1.0);
        for _ in 0..3000 {
            let (a, b) = (Vec3::new(rand(), rand(), rand()), Vec3::new(rand(), rand(), rand()));
            if let Some((p, q)) = clip_segment(vp * a.extend(1.0), vp * b.extend(1.0)) {
                for r in [p, q] {
                    assert!(r.w >= MIN_W * 0.5 - 1e-4 * r.w.abs() && r.x.abs() <= GUARD * r.w + 1e-3, "{r}");
                }
            }
            c.quads.clear();
            polyline(&mut c, vp, &[a, b], Dots { step: 5.0, size: 3.0, colour: [1.0; 4] }, 0);
            assert_bounded(&c.quads, guard_margin());
        }
    }

    #[test]
    fn long_paths_and_huge_shapes_stay_within_the_quad_budget() {
        let vp = view_proj();
        let path: Vec<Vec3> =
            (0..1000).map(|i| Vec3::new(if i % 2 == 0 { -2.0 } else { 2.0 }, 0.0, -(i as f32) * 0.05)).collect();
        let plain = EnemyDebug { path: vec![], ..enemy() };
        let base = drawn(&frame(vec![plain.clone()]), vp).len();
        let long = drawn(&frame(vec![EnemyDebug { path, ..plain.clone() }]), vp);
        assert_bounded(&long, guard_margin());
        assert!(long.len() - base <= MAX_DOTS + MAX_CORNERS + 1, "{}", long.len() - base);
        for radius in [1e3, 1e6, 1e30, f32::MAX] {
            let big = EnemyDebug { radius, attack: Some((Vec3::Y, radius, true)), ..enemy() };
            let quads = drawn(&frame(vec![big]), vp);
            assert_bounded(&quads, guard_margin());
        }
        // A crowd overflows the canvas: the shapes and labels give way, the panel still shows.
        let crowd: Vec<EnemyDebug> = (0..300)
            .map(|i| EnemyDebug { feet: Vec3::new((i % 20) as f32 - 10.0, 0.0, -(i / 20) as f32), ..enemy() })
            .collect();
        let mut c = Canvas::new(atlas(), W, H, 2.0);
        draw(&frame(crowd), vp, &mut c);
        assert!(c.quads.len() <= MAX_QUADS);
        assert_eq!(c.dropped, 0, "every stage left room for the next");
        assert_bounded(&c.quads, guard_margin());
        let last = c.quads.last().unwrap();
        assert!(last.rect[0] > W * 0.5 && last.rect[1] < 300.0, "the panel is drawn last: {last:?}");
    }

    #[test]
    fn numbers_that_are_not_finite_draw_nothing_for_their_item() {
        let vp = view_proj();
        let count = |e: EnemyDebug| drawn(&frame(vec![e]), vp).len();
        let panel_only = drawn(&frame(vec![]), vp).len();
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            // Feet: nothing standing on them (rings, facing, path, label).
            assert_eq!(count(EnemyDebug { feet: Vec3::new(0.0, bad, 0.0), attack: None, ..enemy() }), panel_only);
            // A path point: no path.
            let no_path = count(EnemyDebug { path: vec![], ..enemy() });
            let path = vec![Vec3::new(1.0, 0.0, -2.0), Vec3::new(bad, 0.0, -4.0), Vec3::new(2.0, 0.0, -5.0)];
            assert_eq!(count(EnemyDebug { path, ..enemy() }), no_path);
            // The attack's centre or radius: no hit ball.
            let no_attack = count(EnemyDebug { attack: None, ..enemy() });
            assert_eq!(count(EnemyDebug { attack: Some((Vec3::new(bad, 1.0, 0.0), 0.5, true)), ..enemy() }), no_attack);
            assert_eq!(count(EnemyDebug { attack: Some((Vec3::Y, bad, false)), ..enemy() }), no_attack);
            // Odd numbers elsewhere: still no panic and nothing non-finite.
            let odd =
                EnemyDebug { hp: bad, max_hp: 0.0, state_time: bad, script_us: bad, yaw: bad, height: bad, ..enemy() };
            assert_bounded(&drawn(&frame(vec![odd]), vp), guard_margin());
        }
        // A broken camera: only the panel.
        assert_eq!(drawn(&frame(vec![enemy()]), Mat4::from_cols_array(&[f32::NAN; 16])).len(), panel_only);
    }
}
