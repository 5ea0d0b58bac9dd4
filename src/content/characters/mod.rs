//! The game's figures, skinned and animated, made in code: the hero (sword and shield, with
//! wood and metal parts of their own materials), the soldier, the boss (large, horned, with
//! jump, swipe and scream clips), and the sentinel (a knight in plate with a greatsword held
//! in both hands, the mini-boss). One humanoid skeleton of 16 joints serves all four; body
//! parts are rigid pieces bound to one joint each, and clips are sampled at 30 keys per
//! second from closed-form poses (LINEAR rotation and translation channels). The sentinel's
//! clips are key poses of the body and the sword, its arms solved onto the grip (two-bone
//! IK), so both fists stay on the sword.
//!
//! Model space: +Y up, the figure faces +Z (glTF's convention for an asset's front), its left
//! hand is at +X. Feet stand on y = 0.
//!
//! The figures, their dress and the GLB they become are here; the skeleton and its poses are
//! in `skeleton`, the humanoid clips in `clips`, the arms solved onto what the hands hold in
//! `arms`, the sentinel's key-pose clips in `sentinel` (its key poses in `sentinel_keys`), and
//! the body parts in `parts`.

mod arms;
mod clips;
mod parts;
mod sentinel;
mod sentinel_keys;
mod skeleton;

use glam::{Mat4, Quat, Vec3};
use serde_json::json;

use super::gltf_writer::{AnimChannel, AnimValues, GltfWriter, MaterialDesc, PrimitiveData};
use super::shapes::bind_rigid;
use super::textures::{self, png_bytes};
use clips::{ClipDef, BOSS_CLIPS, HERO_CLIPS, SOLDIER_CLIPS};
use parts::parts;
use sentinel::SENTINEL_CLIPS;
use skeleton::{head, Pose, BONES, HIPS, ROOT};

/// Materials a figure is dressed in.
struct Dress {
    cloth: usize,
    metal: usize,
    wood: usize,
    leather: usize,
    skin: usize,
    /// Emissive eyes (the boss) or eye slit (the sentinel).
    glow: usize,
}

/// Which figure, with its size and build.
#[derive(Clone, Copy, PartialEq)]
pub enum Figure {
    Hero,
    Soldier,
    Boss,
    Sentinel,
}

impl Figure {
    pub const ALL: [Figure; 4] = [Figure::Hero, Figure::Soldier, Figure::Boss, Figure::Sentinel];

    pub fn name(self) -> &'static str {
        match self {
            Figure::Hero => "hero",
            Figure::Soldier => "soldier",
            Figure::Boss => "boss",
            Figure::Sentinel => "sentinel",
        }
    }

    /// Uniform scale of the skeleton, and extra girth of the body parts.
    fn build(self) -> (f32, f32) {
        match self {
            Figure::Hero => (1.0, 1.0),
            Figure::Soldier => (1.02, 1.1),
            Figure::Boss => (2.6, 1.5),
            Figure::Sentinel => (1.35, 1.25),
        }
    }

    fn clips(self) -> &'static [ClipDef] {
        match self {
            Figure::Hero => HERO_CLIPS,
            Figure::Soldier => SOLDIER_CLIPS,
            Figure::Boss => BOSS_CLIPS,
            Figure::Sentinel => SENTINEL_CLIPS,
        }
    }
}

fn dress(w: &mut GltfWriter, fig: Figure) -> Dress {
    let size = 128;
    let mut eyes = MaterialDesc::plain("eyes", [0.1, 0.0, 0.0], 0.0, 0.5);
    eyes.emissive = [1.0, 0.1, 0.05];
    eyes.emissive_strength = 6.0;
    let eyes = if fig == Figure::Boss { w.material(&eyes) } else { usize::MAX };
    // The sentinel's eye slit: a dimmer, cold glow.
    let mut visor = MaterialDesc::plain("visor", [0.02, 0.03, 0.05], 0.0, 0.5);
    visor.emissive = [0.3, 0.62, 1.0];
    visor.emissive_strength = 1.8;
    let visor = if fig == Figure::Sentinel { w.material(&visor) } else { usize::MAX };
    let mut textured = |set: textures::TextureSet, tint: [f32; 3]| {
        let albedo = w.png_texture(&format!("{} {}_albedo", fig.name(), set.name), &png_bytes(&set.albedo));
        let normal = w.png_texture(&format!("{} {}_normal", fig.name(), set.name), &png_bytes(&set.normal));
        let orm = w.png_texture(&format!("{} {}_orm", fig.name(), set.name), &png_bytes(&set.orm));
        let mut m = MaterialDesc::plain(set.name, tint, 1.0, 1.0);
        m.base_color_texture = Some(albedo);
        m.normal_texture = Some(normal);
        m.orm_texture = Some(orm);
        w.material(&m)
    };
    match fig {
        Figure::Hero => Dress {
            glow: usize::MAX,
            cloth: textured(textures::cloth("cloth", size, Vec3::new(0.25, 0.05, 0.04)), [1.0; 3]),
            metal: textured(textures::metal(size, 0.2), [1.0; 3]),
            wood: textured(textures::wood(size), [1.0; 3]),
            leather: textured(textures::cloth("leather", size, Vec3::new(0.14, 0.08, 0.04)), [1.0; 3]),
            skin: usize::MAX,
        },
        Figure::Soldier => Dress {
            glow: usize::MAX,
            cloth: textured(textures::cloth("cloth", size, Vec3::new(0.05, 0.08, 0.05)), [1.0; 3]),
            metal: textured(textures::metal(size, 0.5), [0.55, 0.55, 0.6]),
            wood: textured(textures::wood(size), [0.8; 3]),
            leather: textured(textures::cloth("leather", size, Vec3::new(0.08, 0.06, 0.05)), [1.0; 3]),
            skin: usize::MAX,
        },
        Figure::Boss => Dress {
            glow: eyes,
            cloth: usize::MAX,
            metal: textured(textures::metal(size, 0.3), [0.35, 0.3, 0.3]),
            wood: usize::MAX,
            leather: textured(textures::cloth("hide", size, Vec3::new(0.1, 0.05, 0.05)), [1.0; 3]),
            skin: textured(textures::scales(size, Vec3::new(0.22, 0.07, 0.06)), [1.0; 3]),
        },
        Figure::Sentinel => Dress {
            glow: visor,
            cloth: textured(textures::cloth("tabard", size, Vec3::new(0.045, 0.03, 0.065)), [1.0; 3]),
            metal: textured(textures::metal(size, 0.15), [0.62, 0.64, 0.72]),
            wood: usize::MAX,
            leather: textured(textures::cloth("leather", size, Vec3::new(0.06, 0.045, 0.035)), [1.0; 3]),
            skin: usize::MAX,
        },
    }
}

/// The figure as GLB bytes: a skinned mesh (one primitive per material), its skeleton, and
/// its clips. Returns the clip names too.
pub fn build(fig: Figure) -> (Vec<u8>, Vec<&'static str>) {
    let (scale, girth) = fig.build();
    let mut w = GltfWriter::new();
    let d = dress(&mut w, fig);

    // Joints: one node each, translated from its parent's head in the rest pose.
    let joint_nodes: Vec<usize> = (0..BONES.len())
        .map(|j| {
            let (name, parent, _) = BONES[j];
            let local = head(j, scale) - parent.map(|p| head(p, scale)).unwrap_or(Vec3::ZERO);
            w.node(json!({ "name": name, "translation": local.to_array() }))
        })
        .collect();
    for (j, node) in joint_nodes.iter().enumerate() {
        let children: Vec<usize> =
            (0..BONES.len()).filter(|k| BONES[*k].1 == Some(j)).map(|k| joint_nodes[k]).collect();
        w.set_children(*node, &children);
    }
    let inverse_bind: Vec<[f32; 16]> =
        (0..BONES.len()).map(|j| Mat4::from_translation(-head(j, scale)).to_cols_array()).collect();
    let skin = w.skin(fig.name(), &joint_nodes, &inverse_bind, joint_nodes[ROOT]);

    // Merge the rigid parts into one primitive per material.
    let mut by_material: Vec<(usize, PrimitiveData)> = Vec::new();
    for (joint, mut p, material) in parts(fig, scale, girth, &d) {
        bind_rigid(&mut p, 0, joint as u16);
        match by_material.iter_mut().find(|(m, _)| *m == material) {
            Some((_, acc)) => acc.append(&p),
            None => by_material.push((material, p)),
        }
    }
    let prims: Vec<(&PrimitiveData, usize)> = by_material.iter().map(|(m, p)| (p, *m)).collect();
    let mesh = w.mesh(fig.name(), &prims);
    let body = w.node(json!({ "name": format!("{} body", fig.name()), "mesh": mesh, "skin": skin }));

    // Clips: every joint's rotation and the hips' translation, 30 keys per second.
    let mut names = Vec::new();
    for clip in fig.clips() {
        let keys = (clip.length * 30.0).round().max(2.0) as usize;
        let times: Vec<f32> = (0..=keys).map(|k| clip.length * k as f32 / keys as f32).collect();
        let poses: Vec<Pose> = times.iter().map(|t| (clip.pose)(*t, clip.length)).collect();
        let mut channels = Vec::new();
        for (j, node) in joint_nodes.iter().enumerate().skip(1) {
            if poses.iter().all(|p| p.rot[j].abs_diff_eq(Quat::IDENTITY, 1e-6)) {
                continue;
            }
            // Neighbouring keys on the same hemisphere, so interpolation takes the short way.
            let mut prev = Quat::IDENTITY;
            let values: Vec<[f32; 4]> = poses
                .iter()
                .map(|p| {
                    let mut q = p.rot[j].normalize();
                    if q.dot(prev) < 0.0 {
                        q = -q;
                    }
                    prev = q;
                    q.to_array()
                })
                .collect();
            channels.push(AnimChannel { node: *node, times: times.clone(), values: AnimValues::Rotation(values) });
        }
        let rest = head(HIPS, scale) - head(ROOT, scale);
        channels.push(AnimChannel {
            node: joint_nodes[HIPS],
            times: times.clone(),
            values: AnimValues::Translation(poses.iter().map(|p| (rest + p.hips * scale).to_array()).collect()),
        });
        w.animation(clip.name, &channels);
        names.push(clip.name);
    }
    // The skinned mesh's node is a root: parent transforms would not move it anyway.
    (w.finish(fig.name(), &[joint_nodes[ROOT], body]), names)
}
