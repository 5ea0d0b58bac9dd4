//! The fortress, the game's level, made in code: a courtyard under the night sky, the keep's
//! first hall with two arcades of pillars (the soldiers' hall), a gate, a torch-lit corridor
//! (the sentinel's), a stair up, and an octagonal boss arena open to the sky. Walls, floors,
//! pillars and stairs are nodes tagged `"collision": true` in their extras; 64 torches and
//! braziers carry `KHR_lights_punctual` point lights.
//!
//! Axes: +Y up, the player starts in the courtyard at +Z and goes towards -Z. Metres.

use glam::{Quat, Vec2, Vec3};
use serde_json::json;

use super::gltf_writer::{GltfWriter, MaterialDesc, PrimitiveData};
use super::shapes::{add_aabb, add_arch, add_box, add_cylinder, add_sphere};
use super::textures::{self, png_bytes, TextureSet};

/// Where things stand in the fortress, for the scene file written beside it.
pub struct FortressLayout {
    pub spawns: Vec<(&'static str, Vec3, f32)>,
    /// The gate between the first hall and the corridor: its position and opening width.
    pub gate: Vec3,
    /// Entering this box starts the boss fight (centre, half extents).
    pub arena_trigger: (Vec3, Vec3),
    pub torches: usize,
    pub braziers: usize,
}

/// Geometry of one part of the keep, by material.
#[derive(Default)]
struct Part {
    wall: PrimitiveData,
    floor: PrimitiveData,
    wood: PrimitiveData,
    metal: PrimitiveData,
}

const WALL_TILE: f32 = 3.0;
const FLOOR_TILE: f32 = 4.0;

/// A straight wall from `a` to `b` (XZ), standing on `y0`, with door openings given as
/// (distance along the wall to the door's centre, width, height). Each door gets a
/// decorative arch over its lintel on both faces.
fn wall(p: &mut Part, a: Vec2, b: Vec2, y0: f32, height: f32, thick: f32, doors: &[(f32, f32, f32)]) {
    let d = (b - a).normalize();
    let len = (b - a).length();
    let rot = Quat::from_rotation_y((-d.y).atan2(d.x));
    let along = Vec3::new(d.x, 0.0, d.y);
    let at = |t: f32, y: f32| Vec3::new(a.x, y, a.y) + along * t;
    let mut piece = |t0: f32, t1: f32, ya: f32, yb: f32| {
        if t1 - t0 > 1e-3 && yb - ya > 1e-3 {
            let c = at((t0 + t1) * 0.5, (ya + yb) * 0.5);
            add_box(&mut p.wall, c, Vec3::new((t1 - t0) * 0.5, (yb - ya) * 0.5, thick * 0.5), rot, WALL_TILE);
        }
    };
    let mut t = 0.0;
    let mut doors = doors.to_vec();
    doors.sort_by(|x, y| x.0.total_cmp(&y.0));
    for (centre, width, door_h) in &doors {
        let (t0, t1) = (centre - width * 0.5, centre + width * 0.5);
        piece(t, t0, y0, y0 + height);
        piece(t0, t1, y0 + door_h, y0 + height);
        t = t1;
    }
    piece(t, len, y0, y0 + height);
    for (centre, width, door_h) in &doors {
        let spring = at(*centre, y0 + door_h);
        if door_h + width * 0.5 + 0.4 < height {
            add_arch(&mut p.wall, spring, along, width * 0.5, 0.45, thick + 0.3, WALL_TILE);
        }
    }
}

/// Battlements along the top of a wall.
fn merlons(p: &mut Part, a: Vec2, b: Vec2, top: f32, thick: f32) {
    let d = (b - a).normalize();
    let len = (b - a).length();
    let rot = Quat::from_rotation_y((-d.y).atan2(d.x));
    let n = (len / 1.6).floor() as i32;
    for i in 0..n {
        let t = (i as f32 + 0.5) * len / n as f32;
        let c = Vec3::new(a.x + d.x * t, top + 0.45, a.y + d.y * t);
        add_box(&mut p.wall, c, Vec3::new(0.4, 0.45, thick * 0.5), rot, WALL_TILE);
    }
}

fn pillar(p: &mut Part, base: Vec3, height: f32, radius: f32) {
    add_aabb(
        &mut p.wall,
        base + Vec3::new(-radius - 0.15, 0.0, -radius - 0.15),
        base + Vec3::new(radius + 0.15, 0.4, radius + 0.15),
        WALL_TILE,
    );
    add_cylinder(&mut p.wall, base + Vec3::Y * 0.4, radius, radius * 0.92, height - 0.8, 16, WALL_TILE);
    add_aabb(
        &mut p.wall,
        base + Vec3::new(-radius - 0.2, height - 0.4, -radius - 0.2),
        base + Vec3::new(radius + 0.2, height, radius + 0.2),
        WALL_TILE,
    );
}

/// A light-bearing fixture: (position, facing yaw in radians, is a brazier).
struct Fixture {
    pos: Vec3,
    yaw: f32,
    brazier: bool,
}

/// A torch on a wall at `pos` (on the wall's face), facing the direction `out` (XZ).
fn torch(list: &mut Vec<Fixture>, pos: Vec3, out: Vec2) {
    list.push(Fixture { pos, yaw: out.x.atan2(out.y), brazier: false });
}

fn brazier(list: &mut Vec<Fixture>, pos: Vec3) {
    list.push(Fixture { pos, yaw: 0.0, brazier: true });
}

/// The torch's meshes in its own frame: the wall behind it at z = 0, +Z out into the room.
pub(crate) fn torch_parts() -> (PrimitiveData, PrimitiveData, PrimitiveData) {
    let (mut wood, mut metal, mut flame) = Default::default();
    add_box(&mut metal, Vec3::new(0.0, 0.0, 0.06), Vec3::new(0.08, 0.12, 0.06), Quat::IDENTITY, 0.5);
    add_box(&mut metal, Vec3::new(0.0, 0.0, 0.2), Vec3::new(0.025, 0.025, 0.12), Quat::IDENTITY, 0.5);
    add_cylinder(&mut wood, Vec3::new(0.0, -0.2, 0.3), 0.035, 0.05, 0.5, 8, 0.5);
    add_cylinder(&mut metal, Vec3::new(0.0, 0.22, 0.3), 0.06, 0.07, 0.1, 8, 0.5);
    add_sphere(&mut flame, Vec3::new(0.0, 0.42, 0.3), Vec3::new(0.07, 0.14, 0.07), 8, 6);
    (wood, metal, flame)
}

/// A standing brazier: a stand, a bowl and glowing coals, 1.3 m high.
fn brazier_parts() -> (PrimitiveData, PrimitiveData) {
    let (mut metal, mut coals) = <(PrimitiveData, PrimitiveData)>::default();
    add_cylinder(&mut metal, Vec3::ZERO, 0.3, 0.22, 0.08, 12, 0.5);
    add_cylinder(&mut metal, Vec3::new(0.0, 0.08, 0.0), 0.06, 0.06, 0.9, 8, 0.5);
    add_cylinder(&mut metal, Vec3::new(0.0, 0.98, 0.0), 0.2, 0.45, 0.3, 16, 0.5);
    add_sphere(&mut coals, Vec3::new(0.0, 1.27, 0.0), Vec3::new(0.38, 0.08, 0.38), 12, 4);
    (metal, coals)
}

/// Builds the four shared PBR materials' textures and materials in a writer.
pub struct Materials {
    pub stone_wall: usize,
    pub stone_floor: usize,
    pub wood: usize,
    pub metal: usize,
    pub flame: usize,
}

/// A material with a texture set's three maps.
pub fn textured(w: &mut GltfWriter, set: &TextureSet, normal_scale: f32) -> usize {
    let albedo = w.png_texture(&format!("{}_albedo", set.name), &png_bytes(&set.albedo));
    let normal = w.png_texture(&format!("{}_normal", set.name), &png_bytes(&set.normal));
    let orm = w.png_texture(&format!("{}_orm", set.name), &png_bytes(&set.orm));
    let mut m = MaterialDesc::plain(set.name, [1.0; 3], 1.0, 1.0);
    m.base_color_texture = Some(albedo);
    m.orm_texture = Some(orm);
    m.normal_texture = Some(normal);
    m.normal_scale = normal_scale;
    w.material(&m)
}

/// Fire: dark, rough, and emitting strongly (it is drawn unshadowed and blooms later).
pub fn flame(w: &mut GltfWriter) -> usize {
    let mut flame = MaterialDesc::plain("flame", [0.05, 0.02, 0.0], 0.0, 1.0);
    flame.emissive = [1.0, 0.45, 0.12];
    flame.emissive_strength = 12.0;
    w.material(&flame)
}

pub fn materials(w: &mut GltfWriter, size: u32) -> Materials {
    let stone_wall = textured(w, &textures::stone_wall(size), 1.0);
    let stone_floor = textured(w, &textures::stone_floor(size), 1.0);
    let wood = textured(w, &textures::wood(size), 1.0);
    let metal = textured(w, &textures::metal(size, 1.0), 1.0);
    let flame = flame(w);
    Materials { stone_wall, stone_floor, wood, metal, flame }
}

/// The fortress as GLB bytes, and where its spawns, gate and trigger are.
pub fn build(texture_size: u32) -> (Vec<u8>, FortressLayout) {
    let mut w = GltfWriter::new();
    let mats = materials(&mut w, texture_size);
    let mut fixtures = Vec::new();
    let mut parts: Vec<(&str, Part)> = Vec::new();

    // Courtyard: x -16..16, z 0..32, walls 7 m with battlements, open to the sky.
    let mut c = Part::default();
    add_aabb(&mut c.floor, Vec3::new(-16.0, -0.5, -0.8), Vec3::new(16.0, 0.0, 32.0), FLOOR_TILE);
    for (a, b) in [((-16.0, 32.0), (-16.0, 0.0)), ((16.0, 0.0), (16.0, 32.0)), ((16.0, 32.0), (-16.0, 32.0))] {
        let (a, b) = (Vec2::from(a), Vec2::from(b));
        wall(&mut c, a, b, 0.0, 7.0, 1.2, &[]);
        merlons(&mut c, a, b, 7.0, 1.2);
    }
    for z in [6.0, 14.0, 22.0, 28.0] {
        brazier(&mut fixtures, Vec3::new(-10.0, 0.0, z));
        brazier(&mut fixtures, Vec3::new(10.0, 0.0, z));
    }
    // The keep's façade, with its door into the first hall.
    wall(&mut c, Vec2::new(-16.0, 0.0), Vec2::new(16.0, 0.0), 0.0, 12.0, 1.6, &[(16.0, 4.0, 5.0)]);
    merlons(&mut c, Vec2::new(-16.0, 0.0), Vec2::new(16.0, 0.0), 12.0, 1.6);
    torch(&mut fixtures, Vec3::new(-3.2, 3.0, 0.8), Vec2::new(0.0, 1.0));
    torch(&mut fixtures, Vec3::new(3.2, 3.0, 0.8), Vec2::new(0.0, 1.0));
    parts.push(("courtyard", c));

    // First hall: x -10..10, z -32..0, 9 m high under a ceiling, two arcades of pillars.
    let mut h = Part::default();
    add_aabb(&mut h.floor, Vec3::new(-10.0, -0.5, -32.6), Vec3::new(10.0, 0.0, -0.8), FLOOR_TILE);
    add_aabb(&mut h.wall, Vec3::new(-10.6, 9.0, -32.6), Vec3::new(10.6, 9.8, -0.8), WALL_TILE);
    wall(&mut h, Vec2::new(-10.0, -0.8), Vec2::new(-10.0, -32.0), 0.0, 9.0, 1.2, &[]);
    wall(&mut h, Vec2::new(10.0, -32.0), Vec2::new(10.0, -0.8), 0.0, 9.0, 1.2, &[]);
    wall(&mut h, Vec2::new(10.0, -32.0), Vec2::new(-10.0, -32.0), 0.0, 9.0, 1.2, &[(10.0, 4.0, 4.5)]);
    for (i, z) in [-4.0f32, -10.0, -16.0, -22.0, -28.0].iter().enumerate() {
        for x in [-5.0f32, 5.0] {
            pillar(&mut h, Vec3::new(x, 0.0, *z), 6.0, 0.55);
            // A torch on the pillar's face towards the hall's centre line.
            torch(&mut fixtures, Vec3::new(x - x.signum() * 0.55, 3.0, *z), Vec2::new(-x.signum(), 0.0));
            if i > 0 {
                add_arch(&mut h.wall, Vec3::new(x, 5.6, *z + 3.0), Vec3::Z, 2.45, 0.5, 0.9, WALL_TILE);
            }
        }
    }
    for z in [-3.0, -9.0, -15.0, -21.0, -27.0] {
        torch(&mut fixtures, Vec3::new(-9.4, 3.2, z - 4.0), Vec2::new(1.0, 0.0));
        torch(&mut fixtures, Vec3::new(9.4, 3.2, z - 4.0), Vec2::new(-1.0, 0.0));
    }
    torch(&mut fixtures, Vec3::new(-3.0, 3.0, -31.4), Vec2::new(0.0, 1.0));
    torch(&mut fixtures, Vec3::new(3.0, 3.0, -31.4), Vec2::new(0.0, 1.0));
    // Benches along the walls.
    for z in [-7.0, -13.0, -19.0, -25.0] {
        add_aabb(&mut h.wood, Vec3::new(-9.4, 0.0, z - 1.5), Vec3::new(-8.8, 0.5, z + 1.5), 1.0);
        add_aabb(&mut h.wood, Vec3::new(8.8, 0.0, z - 1.5), Vec3::new(9.4, 0.5, z + 1.5), 1.0);
    }
    parts.push(("first_hall", h));

    // Corridor: x -2.5..2.5, z -52..-32, 5 m high.
    let mut k = Part::default();
    add_aabb(&mut k.floor, Vec3::new(-2.5, -0.5, -52.0), Vec3::new(2.5, 0.0, -32.6), FLOOR_TILE);
    add_aabb(&mut k.wall, Vec3::new(-3.1, 5.0, -52.0), Vec3::new(3.1, 5.6, -32.6), WALL_TILE);
    wall(&mut k, Vec2::new(-2.5, -32.6), Vec2::new(-2.5, -52.0), 0.0, 5.0, 1.2, &[]);
    wall(&mut k, Vec2::new(2.5, -52.0), Vec2::new(2.5, -32.6), 0.0, 5.0, 1.2, &[]);
    for z in [-35.0, -39.0, -43.0, -47.0, -51.0] {
        torch(&mut fixtures, Vec3::new(-1.9, 2.6, z), Vec2::new(1.0, 0.0));
        torch(&mut fixtures, Vec3::new(1.9, 2.6, z), Vec2::new(-1.0, 0.0));
        // Ceiling beams.
        add_aabb(&mut k.wood, Vec3::new(-1.9, 4.6, z + 1.8), Vec3::new(1.9, 5.0, z + 2.2), 1.0);
    }
    parts.push(("corridor", k));

    // Stairs: up 3 m in 12 steps over z -52..-60, walled, under a ceiling at 8 m.
    let mut s = Part::default();
    for i in 0..12 {
        let z0 = -52.0 - i as f32 * (8.0 / 12.0);
        let top = (i + 1) as f32 * 0.25;
        add_aabb(&mut s.floor, Vec3::new(-2.5, -0.5, z0 - 8.0 / 12.0), Vec3::new(2.5, top, z0), FLOOR_TILE);
    }
    add_aabb(&mut s.wall, Vec3::new(-3.1, 8.0, -60.0), Vec3::new(3.1, 8.6, -52.0), WALL_TILE);
    wall(&mut s, Vec2::new(-2.5, -52.0), Vec2::new(-2.5, -60.0), -0.5, 8.5, 1.2, &[]);
    wall(&mut s, Vec2::new(2.5, -60.0), Vec2::new(2.5, -52.0), -0.5, 8.5, 1.2, &[]);
    // The corridor's ceiling ends at 5 m; close the gap up to the stair's ceiling.
    wall(&mut s, Vec2::new(-2.5, -52.0), Vec2::new(2.5, -52.0), 5.0, 3.6, 0.6, &[]);
    torch(&mut fixtures, Vec3::new(-1.9, 4.2, -56.0), Vec2::new(1.0, 0.0));
    torch(&mut fixtures, Vec3::new(1.9, 4.2, -56.0), Vec2::new(-1.0, 0.0));
    parts.push(("stairs", s));

    // Boss arena: an octagon of apothem 18 around (0, 3, -78), walls 14 m, open to the sky.
    let mut a = Part::default();
    let centre = Vec3::new(0.0, 3.0, -78.0);
    let apothem = 18.0;
    let radius = apothem / (std::f32::consts::PI / 8.0).cos();
    let corner = |i: i32| {
        let ang = std::f32::consts::PI / 8.0 + i as f32 * std::f32::consts::PI / 4.0 - std::f32::consts::FRAC_PI_2;
        Vec2::new(centre.x + radius * ang.cos(), centre.z - radius * ang.sin())
    };
    // Floor: an octagon's bounding square is enough under walls this thick.
    add_aabb(
        &mut a.floor,
        Vec3::new(-apothem - 1.0, 2.5, -78.0 - apothem - 1.0),
        Vec3::new(apothem + 1.0, 3.0, -60.0),
        FLOOR_TILE,
    );
    for i in 0..8 {
        let (p0, p1) = (corner(i + 1), corner(i));
        let side_len = (p1 - p0).length();
        // The side facing +Z (towards the stairs) has the door.
        let mid = (p0 + p1) * 0.5;
        let doors: Vec<(f32, f32, f32)> = if mid.y > -61.0 { vec![(side_len * 0.5, 5.0, 6.0)] } else { vec![] };
        wall(&mut a, p0, p1, 2.5, 14.5, 1.6, &doors);
        merlons(&mut a, p0, p1, 17.0, 1.6);
    }
    for i in 0..8 {
        // Half a step off the doorway's axis, so no pillar stands in front of the door.
        let ang = (i as f32 + 0.5) * std::f32::consts::PI / 4.0;
        let dir = Vec2::new(ang.sin(), ang.cos());
        let pos = Vec3::new(centre.x + dir.x * 12.0, centre.y, centre.z + dir.y * 12.0);
        pillar(&mut a, pos, 8.0, 0.8);
        torch(&mut fixtures, pos + Vec3::new(-dir.x * 0.8, 3.4, -dir.y * 0.8), -dir);
        for k in [-1.0f32, 1.0] {
            let b = ang + k * std::f32::consts::PI / 16.0 * 1.5;
            let bdir = Vec2::new(b.sin(), b.cos());
            // Keep the doorway clear.
            if bdir.y < 0.9 {
                brazier(&mut fixtures, Vec3::new(centre.x + bdir.x * 15.5, centre.y, centre.z + bdir.y * 15.5));
            }
        }
    }
    parts.push(("boss_arena", a));

    // One mesh per part (a primitive per material), tagged for collision.
    let mut roots = Vec::new();
    for (name, p) in &parts {
        let mesh = w.mesh(
            name,
            &[(&p.wall, mats.stone_wall), (&p.floor, mats.stone_floor), (&p.wood, mats.wood), (&p.metal, mats.metal)],
        );
        roots.push(w.node(json!({ "name": name, "mesh": mesh, "extras": { "collision": true } })));
    }

    // Fixtures: shared meshes, one node each with a child light at the flame.
    let (tw, tm, tf) = torch_parts();
    let torch_mesh = w.mesh("torch", &[(&tw, mats.wood), (&tm, mats.metal), (&tf, mats.flame)]);
    let (bm, bc) = brazier_parts();
    let brazier_mesh = w.mesh("brazier", &[(&bm, mats.metal), (&bc, mats.flame)]);
    let torch_light = w.point_light("torch", [1.0, 0.58, 0.28], 6.0, 8.0);
    let brazier_light = w.point_light("brazier", [1.0, 0.5, 0.22], 20.0, 13.0);
    let mut fixture_nodes = Vec::new();
    let (mut torches, mut braziers) = (0, 0);
    for f in &fixtures {
        let (mesh, light, name, light_at) = if f.brazier {
            braziers += 1;
            (brazier_mesh, brazier_light, format!("brazier {braziers}"), [0.0, 1.6, 0.0])
        } else {
            torches += 1;
            (torch_mesh, torch_light, format!("torch {torches}"), [0.0, 0.5, 0.35])
        };
        let light_node = w.node(json!({
            "name": format!("{name} light"), "translation": light_at,
            "extensions": { "KHR_lights_punctual": { "light": light } }
        }));
        let q = Quat::from_rotation_y(f.yaw);
        fixture_nodes.push(w.node(json!({
            "name": name, "mesh": mesh, "children": [light_node],
            "translation": f.pos.to_array(), "rotation": q.to_array(),
        })));
    }
    let group = w.node(json!({ "name": "fixtures" }));
    w.set_children(group, &fixture_nodes);
    roots.push(group);

    let layout = FortressLayout {
        spawns: vec![
            ("player", Vec3::new(0.0, 0.0, 26.0), 180.0),
            ("soldier", Vec3::new(-3.0, 0.0, -9.0), 0.0),
            ("soldier", Vec3::new(3.0, 0.0, -9.0), 0.0),
            ("soldier", Vec3::new(0.0, 0.0, -15.0), 0.0),
            ("soldier", Vec3::new(-3.0, 0.0, -22.0), 0.0),
            ("soldier", Vec3::new(3.0, 0.0, -22.0), 0.0),
            // The mini-boss holds the corridor, six metres short of the stairs, facing the gate.
            ("sentinel", Vec3::new(0.0, 0.0, -46.0), 0.0),
            ("boss", Vec3::new(0.0, 3.0, -84.0), 0.0),
            ("potion", Vec3::new(-13.0, 0.0, 29.0), 0.0),
            ("potion", Vec3::new(8.5, 0.0, -30.5), 0.0),
            // Just inside the gate, by the corridor's left wall: taken before the sentinel.
            ("potion", Vec3::new(-1.4, 0.0, -36.0), 0.0),
            // The arena's door: a second gate, raised, drops here when the fight starts.
            ("arena_gate", Vec3::new(0.0, 3.0, -60.0), 0.0),
        ],
        gate: Vec3::new(0.0, 0.0, -32.0),
        arena_trigger: (Vec3::new(0.0, 5.0, -72.0), Vec3::new(6.0, 2.5, 4.0)),
        torches,
        braziers,
    };
    (w.finish("fortress", &roots), layout)
}
