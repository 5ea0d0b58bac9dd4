//! Lines over the scene on a canvas that has no line primitive: world points projected to
//! pixels, segments clipped before the divide by w (nothing behind the camera is drawn), and
//! lines as runs of small squares evenly spaced on screen.

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::ui::canvas::MAX_QUADS;
use crate::ui::Canvas;

/// Clip-space w at or below which a point counts as behind the camera. The camera's near plane
/// is a few centimetres, so cutting here never hides anything the scene shows.
pub(super) const MIN_W: f32 = 1e-3;
/// How far past the screen's edges lines are kept, in NDC (1 is the edge): a dot at the edge
/// still shows whole, and the part of a line far off to a side costs no quads.
pub(super) const GUARD: f32 = 1.1;
/// The most dots one line (a ring, a path) uses: a longer line spaces its dots wider.
pub(super) const MAX_DOTS: usize = 200;
/// Points on a ring (a circle drawn as a closed polyline).
const RING_POINTS: usize = 20;

/// Quads the canvas still takes this frame.
pub(super) fn room(c: &Canvas<'_>) -> usize {
    MAX_QUADS.saturating_sub(c.quads.len())
}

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
pub(super) fn clip_segment(a: Vec4, b: Vec4) -> Option<(Vec4, Vec4)> {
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

/// How a line is dotted: a square of `size` every `step` (logical pixels), in `colour`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Dots {
    pub step: f32,
    pub size: f32,
    pub colour: [f32; 4],
}

/// A small square centred on `p`.
pub(super) fn square(c: &mut Canvas<'_>, p: Vec2, size: f32, colour: [f32; 4]) {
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

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::*;
    use crate::ui::Canvas;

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
}
