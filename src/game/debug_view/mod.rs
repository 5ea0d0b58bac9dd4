//! What the in-game debug overlay shows (a key toggles it): for every enemy its kind, state,
//! tags, state time and HP, its hit shapes and attack window, the path it follows, whether it
//! holds an attack token and sees the hero, and what its script cost this tick; the token
//! pools and the last script error. `DebugFrame::of` gathers it from the world (plain data,
//! no renderer); `draw` lays it out on the overlay canvas over the scene.
//!
//! What it shows and the frame's drawing order are here; projecting and dotting lines are in
//! `lines`, the enemies' shapes in `shapes`, and the labels and the panel in `text`.

mod lines;
mod shapes;
#[cfg(test)]
mod test_support;
mod text;

use glam::{Mat4, Vec3};

use crate::ui::Canvas;
pub(crate) use lines::{polyline, project, ring, Dots};
use text::{label, panel, panel_lines, text_cost};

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
        shapes::shapes(c, view_proj, e, keep_for_panel + LABEL_RESERVE);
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

/// Quads kept free for the labels while the shapes draw (besides the panel's).
const LABEL_RESERVE: usize = 1024;

#[cfg(test)]
mod tests {
    use super::lines::MAX_DOTS;
    use super::shapes::MAX_CORNERS;
    use super::test_support::*;
    use super::*;
    use crate::ui::canvas::MAX_QUADS;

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
