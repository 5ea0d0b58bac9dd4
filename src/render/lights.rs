//! The point and spot lights as the renderer stores them (set 0 `lights`, which the light_data
//! pass copies into the image the lighting pass reads), and the
//! `lights=N` knob: a scene's own lights, then extra ones placed deterministically inside its
//! bounds until there are N (or the first N when the scene has more).

use glam::Vec3;

use crate::scene::{PointLight, Scene};

/// `Light` in brdf.glsl: 48 bytes, std430.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GpuLight {
    /// xyz: world position; w: radius in metres.
    pub position_radius: [f32; 4],
    /// rgb: linear colour x intensity (candela); w: cos of a spot's outer angle, or -2.
    pub color: [f32; 4],
    /// xyz: a spot's unit direction; w: cos of its inner angle.
    pub direction: [f32; 4],
}

impl GpuLight {
    pub fn from_light(l: &PointLight) -> GpuLight {
        let finite = |v: Vec3| if v.is_finite() { v } else { Vec3::ZERO };
        let radius = if l.radius.is_finite() && l.radius > 0.0 { l.radius } else { 0.0 };
        let c = finite(l.color.max(Vec3::ZERO) * l.intensity.max(0.0));
        let (dir, inner, outer) = match l.spot {
            Some((d, inner, outer)) => (d.normalize_or(Vec3::NEG_Y), inner, outer),
            None => (Vec3::NEG_Y, 1.0, -2.0),
        };
        GpuLight {
            position_radius: finite(l.position).extend(radius).to_array(),
            color: c.extend(outer).to_array(),
            direction: dir.extend(inner).to_array(),
        }
    }
}

pub fn as_bytes(lights: &[GpuLight]) -> &[u8] {
    // SAFETY: repr(C) f32 data without padding.
    unsafe { std::slice::from_raw_parts(lights.as_ptr().cast::<u8>(), std::mem::size_of_val(lights)) }
}

/// A small integer hash to [0, 1): the same extra lights on every run.
fn unit(i: u32, salt: u32) -> f32 {
    let mut h = i.wrapping_mul(0x9E37_79B9) ^ salt.wrapping_mul(0x85EB_CA6B);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7FEB_352D);
    h ^= h >> 15;
    (h >> 8) as f32 / 16_777_216.0
}

/// The scene's bounds (draws' vertices), for placing extra lights.
fn bounds(scene: &Scene) -> (Vec3, Vec3) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for d in &scene.draws {
        for v in &scene.meshes[d.mesh].vertices {
            let p = d.transform.transform_point3(Vec3::from(v.position));
            if p.is_finite() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (Vec3::splat(-10.0), Vec3::splat(10.0));
    }
    (lo, hi)
}

/// The lights to draw: the scene's own, trimmed or extended to `count` when given.
pub fn scene_lights(scene: &Scene, count: Option<usize>) -> Vec<GpuLight> {
    let mut out: Vec<GpuLight> = scene.lights.iter().map(GpuLight::from_light).collect();
    let Some(n) = count else { return out };
    out.truncate(n);
    if out.len() < n {
        let (lo, hi) = bounds(scene);
        let size = (hi - lo).max(Vec3::splat(1.0));
        // Radii scale with the scene so that a light covers a few percent of it.
        let base_radius = (size.x * size.z / n.max(1) as f32).sqrt().clamp(1.0, 12.0) * 1.5;
        for i in out.len()..n {
            let i32_ = i as u32;
            let p = lo + Vec3::new(unit(i32_, 1), 0.05 + 0.5 * unit(i32_, 2), unit(i32_, 3)) * size;
            let hue = unit(i32_, 4);
            let color = Vec3::new(1.0, 0.45 + 0.4 * hue, 0.2 + 0.5 * (1.0 - hue));
            let radius = base_radius * (0.6 + 0.8 * unit(i32_, 5));
            out.push(GpuLight::from_light(&PointLight {
                position: p,
                color,
                intensity: radius * radius * 0.15,
                radius,
                spot: None,
            }));
        }
    }
    out
}
