//! The enemies' shapes in the world: each one's capsule footprint and facing, its attack's
//! hit ball, and the path it follows.

use glam::{Mat4, Vec3};

use super::lines::{polyline, project, ring, room, square, Dots};
use super::EnemyDebug;
use crate::ui::canvas::srgb;
use crate::ui::Canvas;

/// Path corners marked with a square (the path's end always is).
pub(super) const MAX_CORNERS: usize = 48;

/// An enemy's capsule footprint and facing, its attack's hit ball and its path, leaving `keep`
/// quads free.
pub(super) fn shapes(c: &mut Canvas<'_>, view_proj: Mat4, e: &EnemyDebug, keep: usize) {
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
