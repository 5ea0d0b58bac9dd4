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
        ("hero", &["idle", "walk", "run", "roll", "attack1", "attack2", "attack3", "hit", "death"]),
        ("soldier", &["idle", "walk", "run", "attack", "hit", "death"]),
        ("boss", &["idle", "walk", "jump_attack", "swipe_attack", "scream", "hit", "death"]),
    ];
    for (name, clips) in expect {
        let path = assets().join(format!("models/{name}.glb"));
        let loaded = yamidama::assets::gltf_scene::load_clips(&path).unwrap_or_else(|e| panic!("{e}"));
        for clip in *clips {
            let c = loaded.iter().find(|c| c.name == *clip).unwrap_or_else(|| panic!("{name}: no clip '{clip}'"));
            assert!(c.duration > 0.2 && !c.channels.is_empty(), "{name}/{clip}");
        }
    }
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
    assert!(count("potion") >= 1);
    assert!(scene.triggers.iter().any(|t| t.name == "boss_arena"));
    // The boss stands in the arena, beyond its trigger from the player's side.
    let boss = scene.spawns.iter().find(|s| s.name == "boss").unwrap().position;
    let player = scene.spawns.iter().find(|s| s.name == "player").unwrap().position;
    let trigger = scene.triggers.iter().find(|t| t.name == "boss_arena").unwrap();
    assert!(boss.z < trigger.center.z && trigger.center.z < player.z);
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
    for r in &reports {
        eprintln!("{} errors {} warnings {} infos {}", r["file"], r["errors"], r["warnings"], r["infos"]);
        assert_eq!(r["errors"], 0, "{r}");
        assert_eq!(r["warnings"], 0, "{r}");
    }
}
