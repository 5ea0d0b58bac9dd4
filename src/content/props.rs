//! Props: the healing potion, the gate between the first hall and the corridor, a polished
//! floor for looking at reflections, and a standalone torch (the fortress carries its own
//! torches; this one is for scenes and mods).

use glam::{Quat, Vec3};
use serde_json::json;

use super::fortress::{flame, textured};
use super::gltf_writer::{GltfWriter, MaterialDesc, PrimitiveData};
use super::shapes::{add_aabb, add_box, add_cylinder, add_sphere};
use super::textures;

/// A small flask of glowing red liquid with a wooden cork, 0.3 m tall.
pub fn potion() -> Vec<u8> {
    let mut w = GltfWriter::new();
    let mut glass = MaterialDesc::plain("glass", [0.6, 0.65, 0.7], 0.0, 0.08);
    glass.double_sided = false;
    let glass = w.material(&glass);
    let mut liquid = MaterialDesc::plain("healing draught", [0.5, 0.02, 0.03], 0.0, 0.2);
    liquid.emissive = [0.9, 0.05, 0.08];
    liquid.emissive_strength = 2.0;
    let liquid = w.material(&liquid);
    let cork = w.material(&MaterialDesc::plain("cork", [0.35, 0.22, 0.12], 0.0, 0.85));
    let (mut g, mut l, mut c) = <(PrimitiveData, PrimitiveData, PrimitiveData)>::default();
    add_sphere(&mut l, Vec3::new(0.0, 0.1, 0.0), Vec3::splat(0.095), 16, 10);
    add_cylinder(&mut g, Vec3::new(0.0, 0.17, 0.0), 0.035, 0.03, 0.08, 12, 0.1);
    add_cylinder(&mut g, Vec3::new(0.0, 0.0, 0.0), 0.07, 0.07, 0.01, 12, 0.1);
    add_cylinder(&mut c, Vec3::new(0.0, 0.245, 0.0), 0.028, 0.032, 0.05, 10, 0.1);
    let mesh = w.mesh("potion", &[(&l, liquid), (&g, glass), (&c, cork)]);
    let node = w.node(json!({ "name": "potion", "mesh": mesh, "extras": { "pickup": "potion" } }));
    w.finish("potion", &[node])
}

/// A portcullis-like gate of planks bound in iron, 4 m wide and 4.5 m high, centred on x = 0
/// and standing on y = 0; tagged for collision and as the gate the game opens.
pub fn gate() -> Vec<u8> {
    let mut w = GltfWriter::new();
    let wood_m = textured(&mut w, &textures::wood(128), 1.0);
    let metal_m = textured(&mut w, &textures::metal(128, 1.0), 1.0);
    let (mut wood, mut metal) = <(PrimitiveData, PrimitiveData)>::default();
    for i in 0..8 {
        let x = -1.75 + i as f32 * 0.5;
        add_aabb(&mut wood, Vec3::new(x - 0.23, 0.0, -0.1), Vec3::new(x + 0.23, 4.5, 0.1), 1.0);
    }
    for y in [0.6, 2.25, 3.9] {
        add_aabb(&mut metal, Vec3::new(-2.0, y - 0.09, -0.14), Vec3::new(2.0, y + 0.09, 0.14), 0.5);
        for i in 0..8 {
            let x = -1.75 + i as f32 * 0.5;
            add_box(&mut metal, Vec3::new(x, y, 0.15), Vec3::splat(0.035), Quat::from_rotation_z(0.785), 0.5);
            add_box(&mut metal, Vec3::new(x, y, -0.15), Vec3::splat(0.035), Quat::from_rotation_z(0.785), 0.5);
        }
    }
    let mesh = w.mesh("gate", &[(&wood, wood_m), (&metal, metal_m)]);
    let node = w.node(json!({ "name": "gate", "mesh": mesh, "extras": { "collision": true, "gate": true } }));
    w.finish("gate", &[node])
}

/// A wall torch with its light (the wall behind it at z = 0, facing +Z).
pub fn torch() -> Vec<u8> {
    let mut w = GltfWriter::new();
    let wood_m = textured(&mut w, &textures::wood(64), 1.0);
    let metal_m = textured(&mut w, &textures::metal(64, 1.0), 1.0);
    let flame_m = flame(&mut w);
    let (wood, metal, fire) = super::fortress::torch_parts();
    let mesh = w.mesh("torch", &[(&wood, wood_m), (&metal, metal_m), (&fire, flame_m)]);
    let light = w.point_light("torch", [1.0, 0.58, 0.28], 6.0, 8.0);
    let light_node = w.node(json!({
        "name": "torch light", "translation": [0.0, 0.5, 0.35],
        "extensions": { "KHR_lights_punctual": { "light": light } }
    }));
    let node = w.node(json!({ "name": "torch", "mesh": mesh, "children": [light_node] }));
    w.finish("torch", &[node])
}

/// A 24 m square floor of polished dark stone (roughness 0.06), 0.1 m thick with its top at
/// y = 0: a mirror-like surface for looking at reflections of the sky (image-based lighting).
pub fn polished_floor() -> Vec<u8> {
    let mut w = GltfWriter::new();
    let stone = w.material(&MaterialDesc::plain("polished stone", [0.03, 0.03, 0.035], 0.0, 0.06));
    let mut floor = PrimitiveData::default();
    add_aabb(&mut floor, Vec3::new(-12.0, -0.1, -12.0), Vec3::new(12.0, 0.0, 12.0), 1.0);
    let mesh = w.mesh("polished floor", &[(&floor, stone)]);
    let node = w.node(json!({ "name": "polished floor", "mesh": mesh, "extras": { "collision": true } }));
    w.finish("polished_floor", &[node])
}
