//! The figures' body parts: rigid pieces, each bound to one joint and dressed in one of the
//! figure's materials (limbs, armour, heads, weapons, the hero's shield, the boss's horns and
//! claws, the sentinel's plate, tabard and greatsword).

use std::f32::consts::TAU;

use glam::{Mat4, Quat, Vec3};

use super::arms::{BLADE_END, BLADE_START, FIST, GRIP_HALF, GRIP_MID, POINT, POMMEL};
use super::skeleton::*;
use super::{Dress, Figure};
use crate::content::gltf_writer::PrimitiveData;
use crate::content::shapes::{add_box, add_cylinder, add_sphere};

/// The figure's rigid parts: (joint, primitive, material).
pub(super) fn parts(fig: Figure, scale: f32, girth: f32, d: &Dress) -> Vec<(usize, PrimitiveData, usize)> {
    let mut out: Vec<(usize, PrimitiveData, usize)> = Vec::new();
    let mut part = |j: usize, m: usize, f: &dyn Fn(&mut PrimitiveData)| {
        let mut p = PrimitiveData::default();
        f(&mut p);
        out.push((j, p, m));
    };
    let s = scale;
    let g = girth * scale;
    let q = Quat::IDENTITY;
    let bx = |p: &mut PrimitiveData, c: Vec3, h: Vec3| add_box(p, c * s, h, q, 0.4 * s);
    // Limbs: a box from a joint's head halfway to the next one down.
    let limb = |p: &mut PrimitiveData, a: usize, b: usize, w: f32| {
        let (ha, hb) = (head(a, s), head(b, s));
        add_box(p, (ha + hb) * 0.5, Vec3::new(w * g, (ha - hb).length() * 0.5 + 0.02 * s, w * g), q, 0.4 * s);
    };
    let (body, armour) = match fig {
        Figure::Hero => (d.cloth, d.metal),
        Figure::Soldier => (d.leather, d.metal),
        Figure::Boss => (d.skin, d.metal),
        Figure::Sentinel => (d.metal, d.metal),
    };
    // The sentinel's plate is covered at the waist by its tabard.
    let waist = if fig == Figure::Sentinel { d.cloth } else { body };
    part(HIPS, waist, &|p| bx(p, Vec3::new(0.0, 0.98, 0.0), Vec3::new(0.16 * g, 0.09 * g, 0.1 * g)));
    part(SPINE, waist, &|p| bx(p, Vec3::new(0.0, 1.2, 0.0), Vec3::new(0.15 * g, 0.1 * g, 0.09 * g)));
    part(CHEST, armour, &|p| bx(p, Vec3::new(0.0, 1.42, 0.01), Vec3::new(0.2 * g, 0.13 * g, 0.12 * g)));
    if fig != Figure::Sentinel {
        part(HEAD, if fig == Figure::Boss { d.skin } else { armour }, &|p| {
            add_sphere(p, Vec3::new(0.0, 1.68, 0.0) * s, Vec3::new(0.11, 0.13, 0.12) * g, 12, 8);
        });
    }
    for (up, fore, hand, side) in [(UPPER_ARM_L, FOREARM_L, HAND_L, 1.0f32), (UPPER_ARM_R, FOREARM_R, HAND_R, -1.0)] {
        part(up, body, &|p| limb(p, up, fore, 0.05));
        part(fore, armour, &|p| limb(p, fore, hand, 0.046));
        part(hand, d.leather, &|p| bx(p, head(hand, 1.0) - Vec3::Y * 0.05, Vec3::splat(0.04 * g)));
        // Shoulder guards.
        part(up, armour, &|p| {
            add_sphere(p, head(up, s) + Vec3::new(0.02 * side, 0.02, 0.0) * s, Vec3::new(0.08, 0.06, 0.08) * g, 8, 4)
        });
        if fig == Figure::Boss {
            // Claws.
            part(hand, d.metal, &|p| {
                for k in [-1.0f32, 0.0, 1.0] {
                    add_cylinder(
                        p,
                        (head(hand, 1.0) + Vec3::new(0.02 * k, -0.12, 0.03)) * s,
                        0.012 * g,
                        0.0,
                        0.12 * s,
                        6,
                        0.2,
                    );
                }
            });
        }
    }
    for (thigh, shin, side) in [(THIGH_L, SHIN_L, 1.0f32), (THIGH_R, SHIN_R, -1.0)] {
        part(thigh, body, &|p| limb(p, thigh, shin, 0.075));
        part(shin, armour, &|p| {
            let (a, b) = (head(shin, s), Vec3::new(0.1 * side, 0.1, 0.0) * s);
            add_box(p, (a + b) * 0.5, Vec3::new(0.062 * g, (a - b).length() * 0.5, 0.065 * g), q, 0.4 * s);
            // The foot.
            add_box(p, Vec3::new(0.1 * side, 0.045, 0.05) * s, Vec3::new(0.06 * g, 0.045 * s, 0.12 * s), q, 0.4 * s);
        });
    }
    match fig {
        Figure::Hero | Figure::Soldier => {
            // The sword in the right hand, pointing forward: wooden grip, iron guard and blade.
            let hand = head(HAND_R, s) - Vec3::Y * 0.05 * s;
            part(HAND_R, d.wood, &|p| add_box(p, hand, Vec3::new(0.018, 0.018, 0.08) * s, q, 0.2));
            part(HAND_R, d.metal, &|p| {
                add_box(p, hand + Vec3::Z * 0.09 * s, Vec3::new(0.1, 0.02, 0.015) * s, q, 0.2);
                let len = if fig == Figure::Hero { 0.45 } else { 0.4 };
                add_box(p, hand + Vec3::Z * (0.1 + len) * s, Vec3::new(0.008, 0.035, len) * s, q, 0.2);
            });
            // The helmet's visor and nose guard.
            part(HEAD, d.metal, &|p| {
                let centre = Vec3::new(0.0, 1.68 * s, 0.0);
                add_box(p, centre + Vec3::new(0.0, 0.02, 0.105) * g, Vec3::new(0.1, 0.018, 0.03) * g, q, 0.4);
                add_box(p, centre + Vec3::new(0.0, -0.03, 0.12) * g, Vec3::new(0.012, 0.05, 0.015) * g, q, 0.4);
            });
            if fig == Figure::Hero {
                // A round wooden shield with an iron rim and boss on the left forearm.
                let c = (head(FOREARM_L, s) + head(HAND_L, s)) * 0.5 + Vec3::X * 0.09 * s;
                let turn = Quat::from_rotation_z(-std::f32::consts::FRAC_PI_2);
                part(FOREARM_L, d.wood, &|p| {
                    let mut disc = PrimitiveData::default();
                    add_cylinder(&mut disc, Vec3::ZERO, 0.27 * s, 0.27 * s, 0.03 * s, 20, 0.3);
                    transform_into(p, &disc, Mat4::from_rotation_translation(turn, c));
                });
                part(FOREARM_L, d.metal, &|p| {
                    let mut rim = PrimitiveData::default();
                    add_cylinder(&mut rim, Vec3::Y * 0.03 * s, 0.08 * s, 0.05 * s, 0.04 * s, 12, 0.3);
                    for i in 0..12 {
                        let a = TAU * i as f32 / 12.0;
                        let at = Vec3::new(a.cos() * 0.26, 0.015, a.sin() * 0.26) * s;
                        add_box(&mut rim, at, Vec3::new(0.03, 0.022, 0.075) * s, Quat::from_rotation_y(-a), 0.3);
                    }
                    transform_into(p, &rim, Mat4::from_rotation_translation(turn, c));
                });
            } else {
                // The soldier's helmet crest.
                part(HEAD, d.cloth, &|p| bx(p, Vec3::new(0.0, 1.82, -0.02), Vec3::new(0.02 * g, 0.05 * g, 0.12 * g)));
            }
        }
        Figure::Boss => {
            // Glowing eyes.
            part(HEAD, d.glow, &|p| {
                // On the head sphere's front (its radius grows with girth, not only scale).
                for side in [-1.0f32, 1.0] {
                    let at = Vec3::new(0.0, 1.68 * s, 0.0) + Vec3::new(0.045 * side, 0.025, 0.105) * g;
                    add_sphere(p, at, Vec3::new(0.025, 0.015, 0.02) * g, 8, 4);
                }
            });
            // Horns.
            for side in [-1.0f32, 1.0] {
                part(HEAD, d.metal, &|p| {
                    let mut horn = PrimitiveData::default();
                    add_cylinder(&mut horn, Vec3::ZERO, 0.04 * s, 0.0, 0.3 * s, 8, 0.2);
                    let m = Mat4::from_rotation_translation(
                        Quat::from_rotation_z(-side * 0.7),
                        Vec3::new(0.09 * side, 1.76, 0.0) * s,
                    );
                    transform_into(p, &horn, m);
                });
            }
        }
        Figure::Sentinel => sentinel_parts(&mut part, s, g, d),
    }
    out
}

/// Adds a rigid part: (joint, material, what to append to its primitive).
type AddPart<'a> = dyn FnMut(usize, usize, &dyn Fn(&mut PrimitiveData)) + 'a;

/// The sentinel's own pieces: a great helm with a glowing eye slit, a gorget, layered
/// pauldrons, knee cops, a dark tabard over the plate, a belt, and the greatsword.
fn sentinel_parts(part: &mut AddPart, s: f32, g: f32, d: &Dress) {
    let q = Quat::IDENTITY;
    let tile = 0.4 * s;
    // The great helm: a drum with a low dome, a brow band, a flat face plate with the eye slit
    // and a breathing ridge below it (a T-shaped visor). Sized by the scale alone, not girth,
    // so the head stays in proportion.
    let c = Vec3::new(0.0, 1.68, 0.0) * s;
    part(HEAD, d.metal, &|p| {
        add_cylinder(p, Vec3::new(0.0, 1.545, 0.0) * s, 0.112 * s, 0.104 * s, 0.235 * s, 14, tile);
        add_sphere(p, Vec3::new(0.0, 1.78, 0.0) * s, Vec3::new(0.104, 0.032, 0.104) * s, 14, 4);
        add_cylinder(p, Vec3::new(0.0, 1.735, 0.0) * s, 0.117 * s, 0.116 * s, 0.022 * s, 14, tile);
        add_box(p, c + Vec3::new(0.0, -0.02, 0.095) * s, Vec3::new(0.085, 0.1, 0.025) * s, q, tile);
        add_box(p, c + Vec3::new(0.0, -0.045, 0.123) * s, Vec3::new(0.009, 0.05, 0.006) * s, q, tile);
    });
    part(HEAD, d.glow, &|p| {
        add_box(p, c + Vec3::new(0.0, 0.035, 0.121) * s, Vec3::new(0.066, 0.011, 0.004) * s, q, tile);
    });
    // The gorget, between the breastplate and the helm.
    part(CHEST, d.metal, &|p| add_cylinder(p, Vec3::new(0.0, 1.49, 0.0) * s, 0.115 * s, 0.1 * s, 0.075 * s, 14, tile));
    // The tabard: panels over the breastplate and the back plate (the waist is cloth already),
    // and flaps before and behind each thigh, hanging from the belt to above the knee.
    for side in [1.0f32, -1.0] {
        part(CHEST, d.cloth, &|p| {
            let z = 0.01 * s + side * (0.12 * g + 0.006 * s);
            add_box(p, Vec3::new(0.0, 1.42 * s - 0.035 * g, z), Vec3::new(0.11 * g, 0.095 * g, 0.006 * s), q, tile);
        });
    }
    for (thigh, side) in [(THIGH_L, 1.0f32), (THIGH_R, -1.0)] {
        part(thigh, d.cloth, &|p| {
            for face in [1.0f32, -1.0] {
                let at = Vec3::new(0.1 * side * s, 0.795 * s, face * (0.1 * g - 0.008 * s));
                add_box(p, at, Vec3::new(0.1 * s, 0.195 * s, 0.008 * s), q, tile);
            }
        });
        // A knee cop on the shin's top.
        part(thigh + 1, d.metal, &|p| {
            add_sphere(p, head(thigh + 1, s) + Vec3::new(0.0, 0.0, 0.04 * g), Vec3::splat(0.055 * g), 8, 4);
        });
    }
    part(HIPS, d.leather, &|p| {
        add_box(p, Vec3::new(0.0, 1.08 * s, 0.0), Vec3::new(0.163 * g, 0.028 * s, 0.103 * g), q, tile);
    });
    part(HIPS, d.metal, &|p| {
        add_box(p, Vec3::new(0.0, 1.08 * s, 0.103 * g), Vec3::new(0.035, 0.03, 0.008) * s, q, tile);
    });
    // Pauldrons: two lames under each shoulder guard, sloping outwards.
    for (up, side) in [(UPPER_ARM_L, 1.0f32), (UPPER_ARM_R, -1.0)] {
        part(up, d.metal, &|p| {
            for (k, drop) in [0.05f32, 0.095].iter().enumerate() {
                let at = head(up, s) + Vec3::new((0.035 + 0.012 * k as f32) * side * s, -drop * s, 0.0);
                let half = Vec3::new(0.07 - 0.01 * k as f32, 0.022, 0.085 - 0.008 * k as f32) * g;
                add_box(p, at, half, Quat::from_rotation_z(-0.35 * side), tile);
            }
        });
    }
    // The greatsword, in the right fist along its +Z: a long grip with room for both hands,
    // a pommel, a crossguard in the blade's plane, a broad blade and its point.
    let fist = head(HAND_R, s) + FIST * s;
    part(HAND_R, d.leather, &|p| {
        add_box(p, fist + Vec3::Z * GRIP_MID * s, Vec3::new(0.02, 0.02, GRIP_HALF) * s, q, 0.2);
    });
    part(HAND_R, d.metal, &|p| {
        add_sphere(p, fist + Vec3::Z * POMMEL * s, Vec3::new(0.036, 0.036, 0.03) * s, 8, 4);
        add_box(p, fist + Vec3::Z * 0.11 * s, Vec3::new(0.022, 0.17, 0.024) * s, q, 0.2);
        let blade_mid = (BLADE_START + BLADE_END) * 0.5;
        let half = Vec3::new(0.011, 0.045, (BLADE_END - BLADE_START) * 0.5) * s;
        add_box(p, fist + Vec3::Z * blade_mid * s, half, q, 0.2);
        add_point(p, fist + Vec3::Z * BLADE_END * s, half.x, half.y, (POINT - BLADE_END) * s);
    });
}

/// A blade's point: a four-sided pyramid from a `hx` by `hy` rectangle at `base` (facing
/// +Z) to an apex `len` further along +Z, with flat faces.
fn add_point(p: &mut PrimitiveData, base: Vec3, hx: f32, hy: f32, len: f32) {
    let apex = base + Vec3::Z * len;
    let corners = [Vec3::new(hx, hy, 0.0), Vec3::new(-hx, hy, 0.0), Vec3::new(-hx, -hy, 0.0), Vec3::new(hx, -hy, 0.0)];
    for k in 0..4 {
        let (a, b) = (base + corners[k], base + corners[(k + 1) % 4]);
        let n = (b - a).cross(apex - a).normalize();
        let first = p.positions.len() as u32;
        for v in [a, b, apex] {
            p.positions.push(v.to_array());
            p.normals.push(n.to_array());
            p.uvs.push([v.x * 4.0 + v.y * 4.0, v.z * 4.0]);
        }
        p.indices.extend_from_slice(&[first, first + 1, first + 2]);
    }
}

/// Appends `src` moved by `m` (normals by its rotation) to `dst`.
fn transform_into(dst: &mut PrimitiveData, src: &PrimitiveData, m: Mat4) {
    let mut moved = src.clone();
    for p in &mut moved.positions {
        *p = m.transform_point3(Vec3::from(*p)).to_array();
    }
    for n in &mut moved.normals {
        *n = m.transform_vector3(Vec3::from(*n)).normalize().to_array();
    }
    dst.append(&moved);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sentinel's own shapes (the point, the helm, the tabard) wind counter-clockwise seen
    /// from the side their normals face, as glTF's front faces do.
    #[test]
    fn the_sentinels_parts_wind_outwards() {
        let d = Dress { cloth: 0, metal: 1, wood: usize::MAX, leather: 2, skin: usize::MAX, glow: 3 };
        let (scale, girth) = Figure::Sentinel.build();
        for (joint, p, _) in parts(Figure::Sentinel, scale, girth, &d) {
            for t in p.indices.chunks(3) {
                let v = |i: u32| Vec3::from(p.positions[i as usize]);
                let n: Vec3 = t.iter().map(|i| Vec3::from(p.normals[*i as usize])).sum();
                let face = (v(t[1]) - v(t[0])).cross(v(t[2]) - v(t[0]));
                assert!(face.length() > 1e-9 && face.dot(n) > 0.0, "joint {joint}: triangle {t:?}");
            }
        }
    }
}
