//! The game's own content: `yamidama bake` is deterministic and the committed assets are what
//! the code makes; every baked glTF loads, passes the official validator (node and the
//! `gltf-validator` package; `make test` installs them and requires them), and the fortress
//! is the level the game needs.

mod common;

use std::path::{Path, PathBuf};

use yamidama::content::{bake_all, Baked};
use yamidama::scene::Scene;

fn assets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("assets")
}

fn baked() -> &'static [Baked] {
    static FILES: std::sync::OnceLock<Vec<Baked>> = std::sync::OnceLock::new();
    FILES.get_or_init(|| bake_all(|_| {}))
}

#[test]
fn baking_twice_gives_identical_bytes_and_matches_the_committed_assets() {
    let again = bake_all(|_| {});
    let first = baked();
    assert_eq!(first.len(), again.len());
    let mut stale = Vec::new();
    for (a, b) in first.iter().zip(&again) {
        assert_eq!(a.path, b.path);
        assert!(a.bytes == b.bytes, "{}: two bakes differ", a.path.display());
        let committed = std::fs::read(assets().join(&a.path)).unwrap_or_default();
        if committed != a.bytes {
            stale.push(a.path.display().to_string());
        }
    }
    assert!(stale.is_empty(), "assets/ is stale for {stale:?}: run `make bake` (yamidama bake) and commit");
}

#[test]
fn baked_models_load_with_their_clips() {
    for f in baked().iter().filter(|f| f.path.extension().is_some_and(|e| e == "glb")) {
        let path = assets().join(&f.path);
        let scene = yamidama::assets::gltf_scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!scene.draws.is_empty(), "{}: nothing to draw", f.path.display());
        for d in &scene.draws {
            let m = &d.material;
            assert!(m.roughness > 0.05 && m.roughness <= 1.0, "{}: roughness {}", f.path.display(), m.roughness);
        }
    }
    let expect: &[(&str, &[&str])] = &[
        ("hero", &["idle", "walk", "run", "roll", "attack1", "attack2", "attack3", "hit", "block", "death"]),
        ("soldier", &["idle", "walk", "run", "attack", "hit", "death"]),
        ("boss", &["idle", "walk", "jump_attack", "swipe_attack", "scream", "hit", "death"]),
        ("sentinel", &["idle", "walk", "run", "sweep", "cleave", "thrust", "hit", "stagger", "death"]),
    ];
    for (name, clips) in expect {
        let path = assets().join(format!("models/{name}.glb"));
        let loaded = yamidama::assets::gltf_scene::load_clips(&path).unwrap_or_else(|e| panic!("{e}"));
        for clip in *clips {
            let c = loaded.iter().find(|c| c.name == *clip).unwrap_or_else(|| panic!("{name}: no clip '{clip}'"));
            assert!(c.duration > 0.2 && !c.channels.is_empty(), "{name}/{clip}");
        }
    }
    // The hero's block loops for as long as the shield is held up.
    let hero = yamidama::assets::gltf_scene::load_clips(&assets().join("models/hero.glb")).unwrap();
    let block = hero.iter().find(|c| c.name == "block").unwrap();
    assert!((block.duration - 1.0).abs() < 1e-4, "the hero's block is {} s", block.duration);
}

/// The figure's height and half its widest reach across (X) and depth (Z) in its rest pose.
fn figure_size(name: &str) -> (f32, f32, f32) {
    let scene = yamidama::assets::gltf_scene::load(&assets().join(format!("models/{name}.glb"))).unwrap();
    let (mut lo, mut hi) = (glam::Vec3::splat(f32::INFINITY), glam::Vec3::splat(f32::NEG_INFINITY));
    for d in &scene.draws {
        for v in &scene.meshes[d.mesh].vertices {
            let p = d.transform.transform_point3(glam::Vec3::from(v.position));
            (lo, hi) = (lo.min(p), hi.max(p));
        }
    }
    assert!(lo.y.abs() < 0.01, "{name} stands on y = 0 (its lowest point is at {})", lo.y);
    (hi.y, lo.x.abs().max(hi.x), lo.z.abs().max(hi.z))
}

/// The sentinel, the mini-boss: its clips are exactly as long as the game's attack tables
/// expect, and it stands between the soldier and the boss, about 2.45 m.
#[test]
fn the_sentinel_is_a_knight_of_its_size_with_its_clips() {
    let path = assets().join("models/sentinel.glb");
    let loaded = yamidama::assets::gltf_scene::load_clips(&path).unwrap();
    let lengths = [
        ("idle", 3.0),
        ("walk", 1.6),
        ("run", 1.0),
        ("sweep", 1.0),
        ("cleave", 1.4),
        ("thrust", 1.3),
        ("hit", 0.6),
        ("stagger", 1.2),
        ("death", 2.5),
    ];
    assert_eq!(loaded.len(), lengths.len());
    for (name, seconds) in lengths {
        let c = loaded.iter().find(|c| c.name == name).unwrap_or_else(|| panic!("no clip '{name}'"));
        assert!((c.duration - seconds).abs() < 1e-4, "{name}: {} s, not {seconds}", c.duration);
    }
    let (height, _, _) = figure_size("sentinel");
    assert!((2.4..=2.5).contains(&height), "the sentinel is {height} m tall");
    let (soldier, _, _) = figure_size("soldier");
    let (boss, _, _) = figure_size("boss");
    assert!(height > soldier * 1.25 && height < boss * 0.6, "sentinel {height}, soldier {soldier}, boss {boss}");
}

#[test]
fn the_fortress_is_a_level() {
    let scene = Scene::load(Some(assets().join("scenes/fortress.toml").to_str().unwrap())).unwrap();
    // Tiled lighting matters: over 60 torches and braziers, each a point light with a range.
    assert!(scene.lights.len() >= 60, "{} lights", scene.lights.len());
    assert!(scene.lights.iter().all(|l| l.radius > 1.0 && l.intensity > 0.0));
    // Walls and floors are tagged for collision; the torches are not.
    assert!(scene.collision_draws.len() >= 10, "{} collision draws", scene.collision_draws.len());
    assert!(scene.collision_draws.len() < scene.draws.len());
    let count = |n: &str| scene.spawns.iter().filter(|s| s.name == n).count();
    assert_eq!(count("player"), 1);
    assert!(count("soldier") >= 3);
    assert_eq!(count("boss"), 1);
    assert_eq!(count("sentinel"), 1);
    assert!(count("potion") >= 1);
    assert!(scene.triggers.iter().any(|t| t.name == "boss_arena"));
    // The boss stands in the arena, beyond its trigger from the player's side.
    let boss = scene.spawns.iter().find(|s| s.name == "boss").unwrap().position;
    let player = scene.spawns.iter().find(|s| s.name == "player").unwrap().position;
    let trigger = scene.triggers.iter().find(|t| t.name == "boss_arena").unwrap();
    assert!(boss.z < trigger.center.z && trigger.center.z < player.z);
    // The sentinel holds the corridor (x -1.9..1.9 between its walls' faces, from the hall's
    // gate at z = -32.6 to the stairs at -52), facing +Z, towards the hero; a potion lies in the
    // corridor on the hero's side of it. Both stand on clear floor.
    let sentinel = scene.spawns.iter().find(|s| s.name == "sentinel").unwrap();
    let at = sentinel.position;
    assert!(at.x.abs() < 1.0 && at.z < -40.0 && at.z > -50.0 && at.y == 0.0, "the sentinel at {at:?}");
    assert_eq!(sentinel.yaw_degrees, 0.0);
    let potion = scene.spawns.iter().filter(|s| s.name == "potion").map(|s| s.position).find(|p| p.z < -32.6);
    let potion = potion.expect("a potion in the corridor");
    assert!(potion.z > at.z + 5.0, "the corridor's potion at {potion:?} is not before the sentinel");
    let tris = collision_triangles(&scene);
    for (what, p, radius, height) in [("sentinel", at, 0.6, 2.5), ("corridor potion", potion, 0.3, 0.5)] {
        let floor =
            tris.iter().filter_map(|t| height_under(t, p)).filter(|y| *y < p.y + 0.5).fold(f32::NEG_INFINITY, f32::max);
        assert!((floor - p.y).abs() < 0.01, "{what}: the floor under {p:?} is at {floor}");
        let (lo, hi) = (p + glam::Vec3::new(-radius, 0.05, -radius), p + glam::Vec3::new(radius, height, radius));
        let blocked = tris.iter().find(|t| {
            let (a, b) = (t[0].min(t[1]).min(t[2]), t[0].max(t[1]).max(t[2]));
            a.cmple(hi).all() && b.cmpge(lo).all()
        });
        assert!(blocked.is_none(), "{what}: level geometry at {blocked:?} within its room at {p:?}");
    }
}

/// The level's collision triangles in world space.
fn collision_triangles(scene: &Scene) -> Vec<[glam::Vec3; 3]> {
    let mut out = Vec::new();
    for &d in &scene.collision_draws {
        let draw = &scene.draws[d];
        let mesh = &scene.meshes[draw.mesh];
        let p = |i: u32| draw.transform.transform_point3(glam::Vec3::from(mesh.vertices[i as usize].position));
        out.extend(mesh.indices.chunks_exact(3).map(|t| [p(t[0]), p(t[1]), p(t[2])]));
    }
    out
}

/// Where a vertical line through `p` meets triangle `t`, if it does.
fn height_under(t: &[glam::Vec3; 3], p: glam::Vec3) -> Option<f32> {
    let xz = |v: glam::Vec3| glam::Vec2::new(v.x, v.z);
    let (a, b, c, q) = (xz(t[0]), xz(t[1]), xz(t[2]), xz(p));
    let area = (b - a).perp_dot(c - a);
    if area.abs() < 1e-9 {
        return None;
    }
    let (u, v) = ((q - a).perp_dot(c - a) / area, (b - a).perp_dot(q - a) / area);
    (u >= 0.0 && v >= 0.0 && u + v <= 1.0).then(|| t[0].y + u * (t[1].y - t[0].y) + v * (t[2].y - t[0].y))
}

#[test]
fn baked_files_pass_the_gltf_validator() {
    if !common::gltf_validator_available() {
        return;
    }
    let files: Vec<PathBuf> = baked()
        .iter()
        .filter(|f| f.path.extension().is_some_and(|e| e == "glb"))
        .map(|f| assets().join(&f.path))
        .collect();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools/validate-gltf.mjs");
    let out = std::process::Command::new("node").arg(script).args(&files).output().expect("node runs");
    assert!(out.status.success(), "validator failed: {}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let reports: Vec<serde_json::Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(reports.len(), files.len());
    assert!(
        reports.iter().any(|r| r["file"].as_str().is_some_and(|f| f.ends_with("sentinel.glb"))),
        "the sentinel was checked"
    );
    for r in &reports {
        eprintln!("{} errors {} warnings {} infos {}", r["file"], r["errors"], r["warnings"], r["infos"]);
        assert_eq!(r["errors"], 0, "{r}");
        assert_eq!(r["warnings"], 0, "{r}");
    }
}
