//! The start camera for a file without one: it frames every draw as the first frame shows it.

use std::collections::HashMap;

use glam::{Mat4, Vec3};

use crate::anim::{Pose, Rig};
use crate::scene::{CameraStart, Draw, Mesh};

/// A camera that frames the draws as they appear in the first frame: skinned meshes posed by
/// their joints' rest transforms (their mesh space alone may be rotated or scaled away).
/// Every vertex of every draw is transformed, unless a mesh shared by very many draws makes
/// that too much work; draws then contribute their mesh's transformed bounding box (skinned
/// ones still every vertex, once per mesh and skin, since their node does not place them).
/// The camera stands in front of and above the bounds' centre, far enough back for their
/// bounding sphere to fit the vertical field of view.
pub(super) fn frame_camera(meshes: &[Mesh], draws: &[Draw], rig: Option<&Rig>) -> CameraStart {
    const EXACT_WORK: usize = 1 << 25;
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let world = rig.map(|r| r.world(&Pose::new()));
    let work: usize = draws.iter().map(|d| meshes[d.mesh].vertices.len()).sum();
    let mut mesh_bounds: HashMap<usize, Option<(Vec3, Vec3)>> = HashMap::new();
    let mut skinned_done = std::collections::HashSet::new();
    for d in draws {
        let mesh = &meshes[d.mesh];
        let joints = match (rig, &world, d.anim.and_then(|a| a.skin)) {
            (Some(r), Some(w), Some(s)) if mesh.skin.len() == mesh.vertices.len() => Some((s, r.joint_matrices(s, w))),
            _ => None,
        };
        if work > EXACT_WORK {
            match &joints {
                Some((s, _)) if !skinned_done.insert((d.mesh, *s)) => continue,
                Some(_) => {}
                None => {
                    if let Some((a, b)) = *mesh_bounds.entry(d.mesh).or_insert_with(|| mesh.bounds()) {
                        for k in 0..8 {
                            let corner = Vec3::new(
                                if k & 1 == 0 { a.x } else { b.x },
                                if k & 2 == 0 { a.y } else { b.y },
                                if k & 4 == 0 { a.z } else { b.z },
                            );
                            let p = d.transform.transform_point3(corner);
                            if p.is_finite() {
                                lo = lo.min(p);
                                hi = hi.max(p);
                            }
                        }
                    }
                    continue;
                }
            }
        }
        let joints = joints.map(|(_, j)| j);
        for (i, v) in mesh.vertices.iter().enumerate() {
            let m = match &joints {
                Some(j) => {
                    let sv = &mesh.skin[i];
                    (0..4).fold(Mat4::ZERO, |acc, k| {
                        acc + *j.get(sv.joints[k] as usize).unwrap_or(&Mat4::IDENTITY) * sv.weights[k]
                    })
                }
                None => d.transform,
            };
            let p = m.transform_point3(Vec3::from(v.position));
            if p.is_finite() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
    }
    // In f64: finite f32 bounds may lie up to 2^128 apart, and already a box of 1e20 has a
    // squared diagonal past f32::MAX (an infinite radius, a camera at infinity; the fuzzer
    // found it: fuzz/regressions/gltf).
    let (lo, hi) = (lo.as_dvec3(), hi.as_dvec3());
    let centre = (lo + hi) * 0.5;
    let radius = ((hi - lo).length() * 0.5).max(1e-3);
    let fov_y_degrees = 45.0f32;
    let distance = radius / (f64::from(fov_y_degrees).to_radians() * 0.5).sin() * 1.1;
    let dir = glam::DVec3::new(0.35, 0.35, 1.0).normalize();
    let (position, target) = ((centre + dir * distance).as_vec3(), centre.as_vec3());
    if position.is_finite() && target.is_finite() {
        CameraStart { position, target, fov_y_degrees }
    } else {
        // Bounds near f32::MAX: no f32 camera stands far enough back; frame the origin.
        CameraStart { position: Vec3::new(0.35, 0.35, 1.0).normalize() * 4.0, target: Vec3::ZERO, fov_y_degrees }
    }
}
