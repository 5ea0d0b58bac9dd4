//! Meshes made in code: boxes, spheres and planes with outward normals and CCW front faces.

use glam::Vec3;

use super::{Mesh, Vertex};

fn v(p: Vec3, n: Vec3, uv: [f32; 2]) -> Vertex {
    Vertex { position: p.to_array(), normal: n.to_array(), uv, uv1: uv, color: [1.0; 4], tangent: [1.0, 0.0, 0.0, 1.0] }
}

/// A unit cube centred on the origin (extent -0.5..0.5), 24 vertices so each face is flat.
pub fn cube() -> Mesh {
    let mut m = Mesh { name: "cube".into(), ..Default::default() };
    let faces = [
        (Vec3::X, Vec3::Y),
        (Vec3::NEG_X, Vec3::Y),
        (Vec3::Y, Vec3::Z),
        (Vec3::NEG_Y, Vec3::Z),
        (Vec3::Z, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y),
    ];
    for (n, up) in faces {
        let right = up.cross(n);
        let base = m.vertices.len() as u32;
        let c = n * 0.5;
        for (sx, sy) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.vertices.push(v(c + right * (0.5 * sx) + up * (0.5 * sy), n, [0.5 + 0.5 * sx, 0.5 - 0.5 * sy]));
        }
        m.indices.extend_from_slice(&[base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    with_tangents(m)
}

/// A UV sphere of radius 0.5.
pub fn sphere(segments: u32, rings: u32) -> Mesh {
    let mut m = Mesh { name: "sphere".into(), ..Default::default() };
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin());
            m.vertices.push(v(n * 0.5, n, [s as f32 / segments as f32, r as f32 / rings as f32]));
        }
    }
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            // The triangle touching a pole with two vertices is degenerate: leave it out.
            if r > 0 {
                m.indices.extend_from_slice(&[a, b, a + 1]);
            }
            if r + 1 < rings {
                m.indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
        }
    }
    with_tangents(m)
}

/// A square in the XZ plane (extent -0.5..0.5), facing +Y.
pub fn plane() -> Mesh {
    let n = Vec3::Y;
    with_tangents(Mesh {
        name: "plane".into(),
        vertices: vec![
            v(Vec3::new(-0.5, 0.0, 0.5), n, [0.0, 1.0]),
            v(Vec3::new(0.5, 0.0, 0.5), n, [1.0, 1.0]),
            v(Vec3::new(0.5, 0.0, -0.5), n, [1.0, 0.0]),
            v(Vec3::new(-0.5, 0.0, -0.5), n, [0.0, 0.0]),
        ],
        indices: vec![0, 1, 2, 0, 2, 3],
        skin: Vec::new(),
        morph_targets: Vec::new(),
    })
}

fn with_tangents(mut m: Mesh) -> Mesh {
    super::tangents::generate(&mut m);
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle must wind counter-clockwise seen from outside (its normal's side).
    fn check_winding(m: &Mesh) {
        for t in m.indices.chunks(3) {
            let p = |i: u32| Vec3::from(m.vertices[i as usize].position);
            let n = Vec3::from(m.vertices[t[0] as usize].normal)
                + Vec3::from(m.vertices[t[1] as usize].normal)
                + Vec3::from(m.vertices[t[2] as usize].normal);
            let face = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            assert!(face.length() > 1e-6, "{}: triangle {t:?} is degenerate", m.name);
            assert!(face.dot(n) > 0.0, "{}: triangle {t:?} winds clockwise", m.name);
        }
    }

    #[test]
    fn generated_meshes_wind_ccw_with_unit_normals() {
        for m in [cube(), sphere(16, 8), plane()] {
            check_winding(&m);
            for v in &m.vertices {
                assert!((Vec3::from(v.normal).length() - 1.0).abs() < 1e-5);
                // Tangents are unit length, perpendicular to the normal, with a sign in w.
                let t = Vec3::from_slice(&v.tangent[..3]);
                assert!((t.length() - 1.0).abs() < 1e-3 && t.dot(Vec3::from(v.normal)).abs() < 1e-3, "{}: {t}", m.name);
                assert!(v.tangent[3].abs() == 1.0);
            }
            assert!(m.indices.iter().all(|&i| (i as usize) < m.vertices.len()));
        }
    }
}
