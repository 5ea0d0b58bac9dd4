//! Level shapes made of boxes, for the navigation's and the crowd's tests.

use glam::Vec3;

use super::LevelShape;

/// Boxes' triangles, for a LevelShape.
pub fn boxes(list: &[(Vec3, Vec3)], gates: Vec<(Vec3, Vec3)>) -> LevelShape {
    let mut v = Vec::new();
    let mut t = Vec::new();
    for (lo, hi) in list {
        let b = v.len() as u32;
        for k in 0..8 {
            v.push(Vec3::new(
                if k & 1 == 0 { lo.x } else { hi.x },
                if k & 2 == 0 { lo.y } else { hi.y },
                if k & 4 == 0 { lo.z } else { hi.z },
            ));
        }
        for f in [
            [0, 2, 1],
            [1, 2, 3],
            [4, 5, 6],
            [5, 7, 6],
            [0, 1, 4],
            [1, 5, 4],
            [2, 6, 3],
            [3, 6, 7],
            [0, 4, 2],
            [2, 4, 6],
            [1, 3, 5],
            [3, 7, 5],
        ] {
            t.push([b + f[0], b + f[1], b + f[2]]);
        }
    }
    LevelShape::new(v, t, gates).unwrap()
}

/// A 20 x 20 m floor with a pillar (1.2 m square) at the origin and a wall across z = 6 with
/// a gap at x in [6, 8], where a gate stands.
pub fn room() -> LevelShape {
    boxes(
        &[
            (Vec3::new(-10.0, -0.5, -10.0), Vec3::new(10.0, 0.0, 10.0)),
            (Vec3::new(-0.6, 0.0, -0.6), Vec3::new(0.6, 4.0, 0.6)),
            (Vec3::new(-10.0, 0.0, 5.5), Vec3::new(6.0, 4.0, 6.5)),
            (Vec3::new(8.0, 0.0, 5.5), Vec3::new(10.0, 4.0, 6.5)),
        ],
        vec![(Vec3::new(7.0, 1.5, 6.0), Vec3::new(1.0, 1.5, 0.5))],
    )
}
