//! Per-draw culling on the CPU: the G-buffer draws only what the camera's frustum holds, the
//! shadow map only the casters inside the sun's box. Draws whose vertices move on the GPU
//! (skinned, morphed) have no bounds and are always drawn. `--set draw_culling=off` draws
//! everything, for measuring; a test checks both give the same pixels.

use glam::{Mat4, Vec3, Vec4};

use super::scene_gpu::GpuDraw;

/// Planes (inside where dot(n, p) + d >= 0) of a Vulkan clip space: the four sides, and
/// `depth` planes: for the camera's infinite reversed-Z projection only the near one (z <= w);
/// for the shadow map's orthographic box both (0 <= z <= w).
pub fn clip_planes(view_proj: Mat4, both_depth_planes: bool) -> Vec<Vec4> {
    let r = [view_proj.row(0), view_proj.row(1), view_proj.row(2), view_proj.row(3)];
    let mut planes = vec![r[3] + r[0], r[3] - r[0], r[3] + r[1], r[3] - r[1], r[3] - r[2]];
    if both_depth_planes {
        planes.push(r[2]);
    }
    planes.into_iter().map(|p| p / p.truncate().length().max(1e-12)).collect()
}

/// The world-space bounds of a box (local bounds through `model`): its eight corners'.
pub fn world_bounds(model: Mat4, (lo, hi): (Vec3, Vec3)) -> (Vec3, Vec3) {
    let mut wlo = Vec3::splat(f32::INFINITY);
    let mut whi = Vec3::splat(f32::NEG_INFINITY);
    for i in 0..8 {
        let c = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let w = model.transform_point3(c);
        wlo = wlo.min(w);
        whi = whi.max(w);
    }
    (wlo, whi)
}

/// Whether a box (local bounds through `model`) may reach inside every plane: the box's world
/// bounds tested corner-nearest-first (conservative: never culls a visible box).
pub fn box_visible(planes: &[Vec4], model: Mat4, bounds: (Vec3, Vec3)) -> bool {
    let (wlo, whi) = world_bounds(model, bounds);
    if !(wlo.is_finite() && whi.is_finite()) {
        return true;
    }
    planes.iter().all(|p| {
        let n = p.truncate();
        // The corner farthest along the plane's normal.
        let far = Vec3::new(
            if n.x >= 0.0 { whi.x } else { wlo.x },
            if n.y >= 0.0 { whi.y } else { wlo.y },
            if n.z >= 0.0 { whi.z } else { wlo.z },
        );
        n.dot(far) + p.w >= 0.0
    })
}

/// One flag per draw: inside the planes, or without bounds.
pub fn visible_draws(draws: &[GpuDraw], planes: &[Vec4]) -> Vec<bool> {
    draws
        .iter()
        .map(|d| d.local_bounds.is_none_or(|b| box_visible(planes, Mat4::from_cols_array(&d.push.model), b)))
        .collect()
}

/// Which draws the camera (`view_proj`) and the sun's map (`shadow_view_proj`, with shadows)
/// hold this frame, after animation moved them; `hidden` draws (a potion picked up) are in
/// neither. With `enabled` off every draw is kept (for measuring).
pub fn cull(
    draws: &[GpuDraw],
    enabled: bool,
    view_proj: Mat4,
    shadow_view_proj: Option<Mat4>,
    hidden: &[bool],
) -> (Vec<bool>, Vec<bool>) {
    let (mut visible, mut shadow) = if enabled {
        let casters = shadow_view_proj.map(|vp| visible_draws(draws, &clip_planes(vp, true)));
        (visible_draws(draws, &clip_planes(view_proj, false)), casters.unwrap_or_default())
    } else {
        (vec![true; draws.len()], vec![true; draws.len()])
    };
    for (i, h) in hidden.iter().enumerate() {
        if *h {
            for list in [&mut visible, &mut shadow] {
                if let Some(v) = list.get_mut(i) {
                    *v = false;
                }
            }
        }
    }
    (visible, shadow)
}

/// World-space bounds of every draw (mesh vertices through the draw's transform), with 2 m
/// of room for animated figures, which move away from their rest pose.
pub fn scene_bounds(scene: &crate::scene::Scene) -> (Vec3, Vec3) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for d in &scene.draws {
        let Some(bounds) = scene.meshes.get(d.mesh).and_then(|m| m.bounds()) else { continue };
        let (wlo, whi) = world_bounds(d.transform, bounds);
        if wlo.is_finite() && whi.is_finite() {
            let pad = if d.anim.is_some() { 2.0 } else { 0.0 };
            lo = lo.min(wlo - pad);
            hi = hi.max(whi + pad);
        }
    }
    if lo.is_finite() && hi.is_finite() {
        (lo, hi)
    } else {
        (Vec3::ZERO, Vec3::ZERO)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::frame_data::Camera;

    #[test]
    fn boxes_in_front_are_kept_and_boxes_behind_or_aside_culled() {
        let cam = Camera::looking_at(Vec3::ZERO, Vec3::new(0.0, 0.0, -1.0), 60.0);
        let planes = clip_planes(cam.projection(1.0) * cam.view(), false);
        let unit = (Vec3::splat(-0.5), Vec3::splat(0.5));
        let at = |p: Vec3| box_visible(&planes, Mat4::from_translation(p), unit);
        assert!(at(Vec3::new(0.0, 0.0, -5.0)), "ahead");
        assert!(at(Vec3::new(0.0, 0.0, -5000.0)), "far ahead: no far plane");
        assert!(!at(Vec3::new(0.0, 0.0, 5.0)), "behind");
        assert!(!at(Vec3::new(50.0, 0.0, -5.0)), "far to the right");
        assert!(at(Vec3::new(3.2, 0.0, -5.0)), "straddling the right edge");
        assert!(at(Vec3::ZERO), "around the eye");
        // A huge box around everything is kept; NaN in a model keeps the draw.
        assert!(box_visible(&planes, Mat4::from_scale(Vec3::splat(1e6)), unit));
        assert!(box_visible(&planes, Mat4::from_cols_array(&[f32::NAN; 16]), unit));
    }
}
