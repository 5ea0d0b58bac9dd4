//! Shapes the content is built from, appended to a primitive: boxes at any orientation,
//! cylinders, cones and spheres. UVs are planar in world units divided by a tile size, so
//! neighbouring pieces of wall continue each other's texture and blocks keep their size.

use glam::{Quat, Vec3};

use super::gltf_writer::PrimitiveData;

fn push(p: &mut PrimitiveData, pos: Vec3, n: Vec3, uv: [f32; 2]) -> u32 {
    p.positions.push(pos.to_array());
    p.normals.push(n.normalize().to_array());
    p.uvs.push(uv);
    (p.positions.len() - 1) as u32
}

/// A box centred at `center` with half extents `half`, turned by `rot`. Faces are textured
/// by their world-space position over `tile` metres.
pub fn add_box(p: &mut PrimitiveData, center: Vec3, half: Vec3, rot: Quat, tile: f32) {
    let faces = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Y),
        (Vec3::Y, Vec3::NEG_Z),
        (Vec3::NEG_Y, Vec3::Z),
        (Vec3::Z, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    for (n_local, up_local) in faces {
        let right_local = up_local.cross(n_local);
        let n = rot * n_local;
        let (right, up) = (rot * right_local, rot * up_local);
        // Half extents along the face's own axes.
        let ext = |axis: Vec3| (axis.abs() * half).max_element();
        let c = center + n * ext(n_local);
        let (hr, hu) = (ext(right_local), ext(up_local));
        let base = p.positions.len() as u32;
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            let pos = c + right * (hr * sx) + up * (hu * sy);
            push(p, pos, n, [pos.dot(right) / tile, -pos.dot(up) / tile]);
        }
        p.indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
}

/// An axis-aligned box from its two corners.
pub fn add_aabb(p: &mut PrimitiveData, min: Vec3, max: Vec3, tile: f32) {
    add_box(p, (min + max) * 0.5, (max - min) * 0.5, Quat::IDENTITY, tile);
}

/// An upright cylinder (or a frustum with `top_radius`) standing on `base`, with caps.
pub fn add_cylinder(
    p: &mut PrimitiveData,
    base: Vec3,
    radius: f32,
    top_radius: f32,
    height: f32,
    segments: u32,
    tile: f32,
) {
    let slope = (radius - top_radius) / height;
    let first = p.positions.len() as u32;
    for s in 0..=segments {
        let a = std::f32::consts::TAU * s as f32 / segments as f32;
        let dir = Vec3::new(a.cos(), 0.0, -a.sin());
        let n = Vec3::new(dir.x, slope, dir.z);
        let u = a * radius / tile;
        push(p, base + dir * radius, n, [u, -base.y / tile]);
        push(p, base + dir * top_radius + Vec3::Y * height, n, [u, -(base.y + height) / tile]);
    }
    for s in 0..segments {
        let i = first + 2 * s;
        p.indices.extend_from_slice(&[i, i + 2, i + 3, i, i + 3, i + 1]);
    }
    for (y, r, n) in [(0.0, radius, Vec3::NEG_Y), (height, top_radius, Vec3::Y)] {
        if r <= 0.0 {
            continue;
        }
        let centre = push(p, base + Vec3::Y * y, n, [0.5, 0.5]);
        let ring = p.positions.len() as u32;
        for s in 0..segments {
            let a = std::f32::consts::TAU * s as f32 / segments as f32;
            let dir = Vec3::new(a.cos(), 0.0, -a.sin());
            let pos = base + Vec3::Y * y + dir * r;
            push(p, pos, n, [pos.x / tile, pos.z / tile]);
        }
        for s in 0..segments {
            let (a, b) = (ring + s, ring + (s + 1) % segments);
            // CCW seen from outside: upwards for the top cap, downwards for the bottom.
            if n.y > 0.0 {
                p.indices.extend_from_slice(&[centre, a, b]);
            } else {
                p.indices.extend_from_slice(&[centre, b, a]);
            }
        }
    }
}

/// A sphere (squashed by `scale`) with smooth normals.
pub fn add_sphere(p: &mut PrimitiveData, center: Vec3, scale: Vec3, segments: u32, rings: u32) {
    let first = p.positions.len() as u32;
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let d = Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin());
            push(p, center + d * scale, d / scale, [s as f32 / segments as f32, r as f32 / rings as f32]);
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = first + r * row + s;
            let b = a + row;
            if r > 0 {
                p.indices.extend_from_slice(&[a, b, a + 1]);
            }
            if r + 1 < rings {
                p.indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
        }
    }
}

/// A round arch in a wall: voussoir blocks on a half circle of `radius` (to the intrados)
/// springing at `center`, spanning along `along` (unit, horizontal), `depth` deep, in nine
/// blocks.
pub fn add_arch(p: &mut PrimitiveData, center: Vec3, along: Vec3, radius: f32, ring: f32, depth: f32, tile: f32) {
    let blocks = 9;
    let normal = along.cross(Vec3::Y).normalize();
    for i in 0..blocks {
        let a = std::f32::consts::PI * (i as f32 + 0.5) / blocks as f32;
        let mid = radius + ring * 0.5;
        let pos = center + along * (a.cos() * mid) + Vec3::Y * (a.sin() * mid);
        // Each block's local X runs along the arch's radius, Y along the curve.
        let half_len = mid * std::f32::consts::PI / blocks as f32 * 0.5 * 1.04;
        let basis = Quat::from_mat3(&glam::Mat3::from_cols(
            along * a.cos() + Vec3::Y * a.sin(),
            -along * a.sin() + Vec3::Y * a.cos(),
            normal,
        ));
        add_box(p, pos, Vec3::new(ring * 0.5, half_len, depth * 0.5), basis, tile);
    }
}

/// Sets every vertex from `from` on to one joint with full weight (rigid parts of a figure).
pub fn bind_rigid(p: &mut PrimitiveData, from: usize, joint: u16) {
    let n = p.positions.len();
    p.joints.resize(n, [0; 4]);
    p.weights.resize(n, [0.0; 4]);
    for i in from..n {
        p.joints[i] = [joint, 0, 0, 0];
        p.weights[i] = [1.0, 0.0, 0.0, 0.0];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle winds counter-clockwise seen from the side its normals face.
    fn check_winding(p: &PrimitiveData) {
        for t in p.indices.chunks(3) {
            let v = |i: u32| Vec3::from(p.positions[i as usize]);
            let n: Vec3 = t.iter().map(|i| Vec3::from(p.normals[*i as usize])).sum();
            let face = (v(t[1]) - v(t[0])).cross(v(t[2]) - v(t[0]));
            assert!(face.length() > 1e-7, "degenerate triangle {t:?}");
            assert!(face.dot(n) > 0.0, "triangle {t:?} winds clockwise");
        }
    }

    #[test]
    fn shapes_wind_ccw_outwards() {
        let mut p = PrimitiveData::default();
        add_box(&mut p, Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.5, 1.0, 2.0), Quat::from_rotation_y(0.7), 1.0);
        add_cylinder(&mut p, Vec3::ZERO, 0.5, 0.3, 2.0, 12, 1.0);
        add_sphere(&mut p, Vec3::ONE, Vec3::new(1.0, 0.5, 1.0), 12, 6);
        add_arch(&mut p, Vec3::ZERO, Vec3::X, 2.0, 0.5, 1.0, 1.0);
        check_winding(&p);
    }
}
