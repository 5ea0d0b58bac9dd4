//! What the overlay's tests share: the font atlas, a camera, an enemy and a frame to draw,
//! and checks on the quads drawn.

use std::sync::OnceLock;

use glam::{Mat4, Vec3};

use super::lines::GUARD;
use super::{draw, DebugFrame, EnemyDebug};
use crate::render::frame_data::Camera;
use crate::ui::canvas::MAX_QUADS;
use crate::ui::{Atlas, Canvas, Quad, Sprite};

pub(super) const W: f32 = 1280.0;
pub(super) const H: f32 = 720.0;

/// Rasterising the fonts takes a while: once for all tests.
pub(super) fn atlas() -> &'static Atlas {
    static ATLAS: OnceLock<Atlas> = OnceLock::new();
    ATLAS.get_or_init(Atlas::build)
}

/// A camera at eye height 5 m behind the origin, looking down -Z at it.
pub(super) fn view_proj() -> Mat4 {
    let cam = Camera::looking_at(Vec3::new(0.0, 1.6, 5.0), Vec3::new(0.0, 1.0, 0.0), 60.0);
    cam.projection(W / H) * cam.view()
}

pub(super) fn enemy() -> EnemyDebug {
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

pub(super) fn frame(enemies: Vec<EnemyDebug>) -> DebugFrame {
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

pub(super) fn drawn(f: &DebugFrame, vp: Mat4) -> Vec<Quad> {
    let mut c = Canvas::new(atlas(), W, H, 1.0);
    draw(f, vp, &mut c);
    assert!(c.quads.len() <= MAX_QUADS);
    c.quads
}

pub(super) fn is_glyph(q: &Quad) -> bool {
    q.uv != atlas().uv(atlas().sprites[&Sprite::White])
}

/// Every quad finite, and within `margin` pixels of the screen.
pub(super) fn assert_bounded(quads: &[Quad], margin: f32) {
    for q in quads {
        assert!(q.rect.iter().chain(&q.color).all(|v| v.is_finite()), "{q:?}");
        let [x0, y0, x1, y1] = q.rect;
        assert!(x0 >= -margin && x1 <= W + margin && y0 >= -margin && y1 <= H + margin, "{q:?}");
    }
}

/// The guard band's reach past the screen, plus a dot's size.
pub(super) fn guard_margin() -> f32 {
    (GUARD - 1.0) * 0.5 * W.max(H) + 8.0
}
