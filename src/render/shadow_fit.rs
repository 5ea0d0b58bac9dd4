//! Fitting the sun's orthographic shadow projection to what the camera sees.
//!
//! The map covers the bounding sphere of the camera's frustum from the near plane to the
//! shadow distance. A sphere's size does not change as the camera turns, so the map's texels
//! keep their size in the world; its centre is then snapped to a light-space grid fixed in the
//! world, so a moving camera moves the map by whole texels and shadow edges do not swim.
//!
//! The grid is coarse, SNAP_TEXELS texels, and the map is that much wider than the sphere: the
//! map (and its depth range, snapped the same way) then stays put while the camera moves
//! within a step, so the shadow cache (shadow_cache.rs), which must redraw the static casters
//! whenever the projection changes, redraws once a step instead of on every frame a walking
//! camera moves a texel. The depth range spans the scene's bounds towards the sun (casters
//! outside the view still cast) and stops past the far side of the sphere.

use glam::{Mat4, Vec3, Vec4Swizzles};

use crate::render::frame_data::Camera;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowFit {
    /// World to shadow clip space: x, y in [-1, 1] over the map, depth 0 (towards the sun) to 1.
    pub view_proj: Mat4,
    /// A texel's edge in metres.
    pub texel_m: f32,
    /// The depth range in metres (normalised depth 1 is this far).
    pub depth_range_m: f32,
}

/// The frustum slice's bounding sphere (centre, radius) from the near plane to `distance`.
pub fn frustum_sphere(camera: &Camera, aspect: f32, distance: f32) -> (Vec3, f32) {
    let forward = camera.forward();
    let right = camera.right();
    let up = right.cross(forward);
    let ty = (camera.fov_y * 0.5).tan();
    let tx = ty * aspect.max(1e-6);
    let mut corners = Vec::with_capacity(8);
    for d in [camera.near, distance.max(camera.near * 2.0)] {
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            corners.push(camera.position + forward * d + right * (sx * tx * d) + up * (sy * ty * d));
        }
    }
    let centre = corners.iter().copied().sum::<Vec3>() / corners.len() as f32;
    let radius = corners.iter().map(|c| c.distance(centre)).fold(0.0f32, f32::max);
    // Rounded up to 1/16 m so float noise in the corners never changes the map's scale.
    (centre, (radius * 16.0).ceil() / 16.0)
}

/// The step, in texels, by which the map's centre moves (see the module's comment): at 2048
/// texels the map is 3% wider than the sphere, at 1024 6.7%.
pub const SNAP_TEXELS: f32 = 32.0;

/// The sun's view (from the world origin, looking along the light).
fn light_view(towards_sun: Vec3) -> Mat4 {
    let dir = -towards_sun.normalize_or(Vec3::Y);
    let up = if dir.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    glam::camera::rh::view::look_to_mat4(Vec3::ZERO, dir, up)
}

/// Fits the map to the camera. `scene_bounds` (min, max) hold every caster.
pub fn fit(
    camera: &Camera,
    aspect: f32,
    towards_sun: Vec3,
    distance: f32,
    map_size: u32,
    scene_bounds: (Vec3, Vec3),
) -> ShadowFit {
    let (centre, radius) = frustum_sphere(camera, aspect, distance);
    let view = light_view(towards_sun);
    // The centre moves in steps of SNAP_TEXELS, so the sphere is at most half a step off it:
    // the map's half-width is the radius and that half step, in texels of the wider map.
    let size = map_size.max(1) as f32;
    let steps_across = (size / SNAP_TEXELS).max(2.0);
    let half = radius * steps_across / (steps_across - 1.0);
    let texel = 2.0 * half / size;
    let step = SNAP_TEXELS.min(size / 2.0) * texel;
    let c = view.transform_point3(centre);
    let snap = |x: f32| (x / step).round() * step;
    let (cx, cy) = (snap(c.x), snap(c.y));
    // Light-space z of the scene's corners (the view looks down -z: larger z is nearer the sun).
    let (lo, hi) = scene_bounds;
    // The depth range moves in steps too (the same length), past the sphere's either side.
    let mut z_max = ((c.z + radius) / step).ceil() * step;
    let mut z_min = ((c.z - radius) / step).floor() * step;
    let mut nearest_caster = f32::NEG_INFINITY;
    for i in 0..8 {
        let p = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        nearest_caster = nearest_caster.max(view.transform_point3(p).z);
    }
    if nearest_caster.is_finite() {
        z_max = z_max.max(nearest_caster);
    }
    // A metre's margin each way keeps casters on the bounds off the clip planes.
    z_max += 1.0;
    z_min -= 1.0;
    let proj =
        glam::camera::rh::proj::directx::orthographic(cx - half, cx + half, cy - half, cy + half, -z_max, -z_min);
    ShadowFit { view_proj: proj * view, texel_m: texel, depth_range_m: z_max - z_min }
}

/// Where a world point lands in the map, in texels (x, y) and normalised depth (z).
pub fn to_map(fit: &ShadowFit, map_size: u32, p: Vec3) -> Vec3 {
    let c = fit.view_proj * p.extend(1.0);
    let s = c.xyz() / c.w;
    Vec3::new((s.x * 0.5 + 0.5) * map_size as f32, (s.y * 0.5 + 0.5) * map_size as f32, s.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera(at: Vec3, yaw: f32) -> Camera {
        Camera { position: at, yaw, pitch: -0.2, fov_y: 60f32.to_radians(), near: 0.05 }
    }

    const BOUNDS: (Vec3, Vec3) = (Vec3::new(-50.0, -1.0, -50.0), Vec3::new(50.0, 20.0, 50.0));
    const SUN: Vec3 = Vec3::new(-0.35, 0.55, 0.75);

    #[test]
    fn the_view_is_inside_the_map_and_the_scene_inside_its_depth() {
        for yaw in [0.0f32, 0.7, 2.0, -2.9] {
            let cam = camera(Vec3::new(3.0, 2.0, 5.0), yaw);
            let f = fit(&cam, 16.0 / 9.0, SUN, 30.0, 2048, BOUNDS);
            let (centre, radius) = frustum_sphere(&cam, 16.0 / 9.0, 30.0);
            for p in [centre, cam.position + cam.forward() * 29.0, cam.position + cam.forward() * 0.1] {
                let m = to_map(&f, 2048, p);
                assert!((0.0..=2048.0).contains(&m.x) && (0.0..=2048.0).contains(&m.y), "{p} -> {m}");
                assert!((0.0..=1.0).contains(&m.z), "{p} -> depth {}", m.z);
            }
            // Casters anywhere up the scene's bounds towards the sun fall in front of the map.
            let high = centre + SUN.normalize() * 15.0;
            let z = to_map(&f, 2048, high).z;
            assert!((0.0..=1.0).contains(&z), "caster depth {z}");
            let steps = 2048.0 / SNAP_TEXELS;
            assert!((f.texel_m - 2.0 * radius * steps / (steps - 1.0) / 2048.0).abs() < 1e-6);
        }
    }

    #[test]
    fn turning_keeps_the_texel_size_and_moving_snaps_to_whole_texels() {
        let a = fit(&camera(Vec3::ZERO, 0.0), 1.5, SUN, 30.0, 1024, BOUNDS);
        let b = fit(&camera(Vec3::ZERO, 1.3), 1.5, SUN, 30.0, 1024, BOUNDS);
        assert_eq!(a.texel_m, b.texel_m, "the sphere's size does not depend on where the camera looks");
        // A fixed world point's position in the map changes only by whole texels as the camera
        // slides by sub-texel steps: shadow edges stay put.
        let p = Vec3::new(1.234, 0.0, -2.345);
        let reference = to_map(&a, 1024, p);
        for step in 1..40 {
            let cam = camera(Vec3::new(step as f32 * 0.0137, 0.0, step as f32 * -0.0071), 0.0);
            let m = to_map(&fit(&cam, 1.5, SUN, 30.0, 1024, BOUNDS), 1024, p);
            for (x, r) in [(m.x, reference.x), (m.y, reference.y)] {
                let d = x - r;
                assert!((d - d.round()).abs() < 2e-3, "moved by {d} texels: not a whole number");
            }
        }
    }

    #[test]
    fn the_map_holds_still_while_the_camera_moves_within_a_step() {
        let at = |x: f32| fit(&camera(Vec3::new(x, 2.0, 0.0), 0.3), 1.5, SUN, 30.0, 1024, BOUNDS);
        let first = at(0.0);
        // 32 texels of a 1024 map over a ~30 m sphere are about 2 m: small steps keep the map.
        let same = (1..20).filter(|i| at(*i as f32 * 0.01).view_proj == first.view_proj).count();
        assert!(same >= 15, "the map moved on {} of 19 steps of 1 cm", 19 - same);
        // Walking 20 m moves it, and every view point stays inside.
        let far = at(20.0);
        assert_ne!(far.view_proj, first.view_proj);
        let cam = camera(Vec3::new(20.0, 2.0, 0.0), 0.3);
        let (centre, radius) = frustum_sphere(&cam, 1.5, 30.0);
        for p in [centre + Vec3::X * radius * 0.99, centre - Vec3::Z * radius * 0.99, centre] {
            let m = to_map(&far, 1024, p);
            assert!((0.0..=1024.0).contains(&m.x) && (0.0..=1024.0).contains(&m.y), "{p} -> {m}");
        }
    }

    #[test]
    fn a_sun_straight_overhead_still_gives_a_valid_projection() {
        let f = fit(&camera(Vec3::ZERO, 0.0), 1.0, Vec3::Y, 20.0, 512, BOUNDS);
        assert!(f.view_proj.to_cols_array().iter().all(|x| x.is_finite()));
        let m = to_map(&f, 512, Vec3::new(0.0, 0.0, -5.0));
        assert!((0.0..=512.0).contains(&m.x) && (0.0..=1.0).contains(&m.z));
    }
}
