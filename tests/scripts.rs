//! The Lua state scripts: the shipped ones drive the same fight as the built-in brains; hostile
//! scripts are survived with errors naming file and line; hot reload keeps the enemy's state
//! and survives a broken save; the example mod loads and changes the boss.

use std::path::{Path, PathBuf};

use glam::Vec3;
use yamidama::game::input::{InputFrame, Replay};
use yamidama::game::level::{default_scene, Level};
use yamidama::game::replay;
use yamidama::game::world::World;
use yamidama::script::{self, check, default_root, Runtime};

fn level() -> Level {
    Level::load(&default_scene()).unwrap()
}

/// A copy of the shipped scripts in a temporary folder, with `edits` (relative path, text).
fn mod_dir(name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("yamidama-scripts-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for kind in ["soldier", "boss"] {
        let from = default_root().join("ai").join(kind);
        let to = dir.join("ai").join(kind);
        std::fs::create_dir_all(&to).unwrap();
        for f in std::fs::read_dir(&from).unwrap().flatten() {
            std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
        }
    }
    for (rel, text) in edits {
        std::fs::write(dir.join(rel), text).unwrap();
    }
    dir
}

#[test]
fn the_shipped_scripts_check_clean_and_play_the_recorded_victory() {
    let problems = check(&default_root());
    assert!(problems.is_empty(), "{problems:?}");
    let l = level();
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/replays/victory.replay")).unwrap();
    let rec = Replay::parse(&text, "victory.replay").unwrap();
    let mut builtin = World::new(&l.scene, l.durations.clone(), rec.seed).unwrap();
    let a = replay::play(&mut builtin, &rec, |_| {});
    let mut scripted = World::new(&l.scene, l.durations.clone(), rec.seed).unwrap();
    let rt = script::attach(&mut scripted, &default_root()).unwrap();
    let b = replay::play(&mut scripted, &rec, |_| {});
    assert!(rt.borrow().errors.is_empty(), "{:?}", rt.borrow().errors);
    assert_eq!(a, b, "the scripts are the built-in brains, to the tick");
}

/// Runs `root`'s scripts with the hero standing near the first soldiers for `ticks`; returns
/// the runtime's errors (the world must survive).
fn survive(root: &Path, ticks: u32) -> Vec<script::ScriptError> {
    let l = level();
    let mut w = World::new(&l.scene, l.durations.clone(), 3).unwrap();
    let rt = script::attach(&mut w, root).unwrap();
    // Walk in among the soldiers, then stand.
    w.hero.feet = Vec3::new(0.0, 0.0, -6.0);
    for _ in 0..ticks {
        w.step(InputFrame::default());
        assert!(w.hero.feet.is_finite());
        assert!(w.enemies.iter().all(|e| e.feet.is_finite() && e.hp.is_finite()));
    }
    let errors = rt.borrow().errors.clone();
    errors
}

#[test]
fn hostile_scripts_are_survived_and_named() {
    let cases: &[(&str, &str, &str)] = &[
        ("loop", "return { update = function(self, dt) while true do end end }", "instruction budget"),
        (
            "pcall_loop",
            "return { update = function(self, dt) while true do pcall(function() while true do end end) end end }",
            "instruction budget",
        ),
        ("memory", "return { update = function(self, dt) local t = {} while true do t[#t + 1] = string.rep('x', 4096) end end }", ""),
        ("os", "return { update = function(self, dt) os.execute('touch /tmp/pwned') end }", "os"),
        ("io", "return { update = function(self, dt) io.open('/etc/passwd') end }", "io"),
        ("require", "return { update = function(self, dt) require('socket') end }", "require"),
        ("bytecode", "return { update = function(self, dt) load(string.dump(print)) end }", "dump"),
        ("binary_load", "return { update = function(self, dt) load(function() return nil end) end }", "source text only"),
        ("nan", "return { update = function(self, dt) self:move_toward_hero(0/0) end }", "finite"),
        ("inf", "return { update = function(self, dt) self:set_cooldown('x', math.huge) end }", "finite"),
        ("error", "return { enter = function(self) error('in enter') end, update = function(self, dt) error('boom') end }", "boom"),
        ("bad_attack", "return { update = function(self, dt) self:attack('fireball') end }", "fireball"),
    ];
    for (name, text, expect) in cases {
        let root = mod_dir(name, &[("ai/soldier/idle.lua", text)]);
        let errors = survive(&root, 40);
        assert!(!errors.is_empty(), "{name}: no error recorded");
        let e = &errors[0];
        assert!(e.path.ends_with("ai/soldier/idle.lua"), "{name}: {e}");
        if !expect.is_empty() {
            assert!(errors.iter().any(|e| e.message.contains(expect)), "{name}: {errors:?}");
        }
        assert!(e.line > 0 || name == &"memory", "{name}: no line in {e}");
    }
    assert!(!Path::new("/tmp/pwned").exists());
}

#[test]
fn a_handle_kept_past_its_call_is_an_error_not_a_crash() {
    let root = mod_dir(
        "stale",
        &[(
            "ai/soldier/idle.lua",
            "local kept\nreturn { update = function(self, dt)\n if kept then kept:hp() end\n kept = self\nend }",
        )],
    );
    let errors = survive(&root, 10);
    assert!(errors.iter().any(|e| e.line == 3), "{errors:?}");
}

#[test]
fn hot_reload_keeps_state_and_survives_a_broken_save() {
    let root = mod_dir("reload", &[]);
    let l = level();
    let mut w = World::new(&l.scene, l.durations.clone(), 3).unwrap();
    let rt = script::attach(&mut w, &root).unwrap();
    w.hero.feet = Vec3::new(0.0, 0.0, -6.0);
    for _ in 0..30 {
        w.step(InputFrame::default());
    }
    let state_before: Vec<String> = w.enemies.iter().map(|e| e.state.clone()).collect();
    // A save that does not compile: the old version keeps running.
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(root.join("ai/soldier/move.lua"), "return { update = function(self, dt) this is not lua end }")
        .unwrap();
    assert_eq!(rt.borrow_mut().reload_changed(), 0);
    assert!(rt.borrow().errors.last().is_some_and(|e| e.path.ends_with("move.lua") && e.line == 1));
    // A good save: soldiers that chase now chase at 6 m/s, in the state they were in.
    std::thread::sleep(std::time::Duration::from_millis(20));
    let fast = std::fs::read_to_string(default_root().join("ai/soldier/move.lua")).unwrap().replace("3.2", "6.0");
    std::fs::write(root.join("ai/soldier/move.lua"), fast).unwrap();
    assert_eq!(rt.borrow_mut().reload_changed(), 1);
    let state_after: Vec<String> = w.enemies.iter().map(|e| e.state.clone()).collect();
    assert_eq!(state_before, state_after, "reloading keeps every enemy's state");
    let chaser = w.enemies.iter().position(|e| e.state == "move").expect("a soldier chases");
    w.hero.feet = Vec3::new(6.0, 0.0, -6.0);
    let p0 = w.enemies[chaser].feet;
    w.step(InputFrame::default());
    let v = (w.enemies[chaser].feet - p0).length() * 60.0;
    assert!(v > 5.0, "the reloaded script runs: {v} m/s");
}

#[test]
fn the_example_mod_loads_and_makes_the_boss_faster() {
    let root = mod_dir("example", &[]);
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/examples/harder_boss/ai/boss");
    for f in std::fs::read_dir(&example).unwrap().flatten() {
        std::fs::copy(f.path(), root.join("ai/boss").join(f.file_name())).unwrap();
    }
    assert!(check(&root).is_empty(), "{:?}", check(&root));
    let speed = |root: &Path| {
        let l = level();
        let mut scene = l.scene.clone();
        scene.spawns.retain(|s| s.name != "soldier");
        let mut w = World::new(&scene, l.durations.clone(), 5).unwrap();
        script::attach(&mut w, root).unwrap();
        // Wake the boss and stand far from it.
        w.hero.feet = Vec3::new(0.0, 3.0, -70.0);
        let mut best = 0.0f32;
        for _ in 0..600 {
            let p0 = w.boss().unwrap().feet;
            w.step(InputFrame::default());
            w.hero.feet = Vec3::new(0.0, 3.0, -62.0);
            let b = w.boss().unwrap();
            if b.state == "move" {
                best = best.max((b.feet - p0).length() * 60.0);
            }
        }
        best
    };
    let (normal, harder) = (speed(&mod_dir("example_base", &[])), speed(&root));
    assert!(harder > normal * 1.2, "boss top speed {normal} -> {harder} m/s");
    let _ = Runtime::load(&root).unwrap();
}

#[test]
fn the_docs_and_the_editor_stubs_match_the_registered_api() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let stubs = std::fs::read_to_string(root.join("scripts/api/yamidama.lua")).unwrap();
    assert_eq!(stubs, script::api::stubs(), "regenerate: yamidama check-scripts --stubs > scripts/api/yamidama.lua");
    let doc = std::fs::read_to_string(root.join("docs/modding.md")).unwrap();
    assert!(
        doc.contains(&script::api::reference_table()),
        "docs/modding.md's API table is out of date (check-scripts --reference)"
    );
    // Every registered self method exists on the handle: calling each one with no arguments
    // either works or complains about its arguments, never "no such method".
    let mut missing = Vec::new();
    for (table, name, ..) in script::api::API.iter().filter(|(t, ..)| *t == "self") {
        let text = format!("return {{ update = function(self, dt) local ok, e = pcall(function() return self:{name}() end) if not ok and tostring(e):find('attempt to call') then error('missing {name}') end end }}");
        let dir = mod_dir(&format!("api-{name}"), &[("ai/soldier/idle.lua", &text)]);
        let errors = survive(&dir, 2);
        if errors.iter().any(|e| e.message.contains("missing")) {
            missing.push(format!("{table}:{name}"));
        }
    }
    assert!(missing.is_empty(), "registered in API but not implemented: {missing:?}");
}

#[test]
fn scripted_soldiers_chase_a_near_hero_and_go_home_when_it_runs_far() {
    let l = level();
    let mut scene = l.scene.clone();
    // One soldier, the first.
    let mut seen = false;
    scene.spawns.retain(|s| {
        let keep = s.name != "soldier" || !seen;
        seen |= s.name == "soldier";
        keep
    });
    let mut w = World::new(&scene, l.durations.clone(), 9).unwrap();
    script::attach(&mut w, &default_root()).unwrap();
    let home = w.enemies[0].feet;
    // Near: within 9 m it gives chase.
    w.hero.feet = home + Vec3::new(0.0, 0.0, 7.0);
    for _ in 0..30 {
        w.step(InputFrame::default());
    }
    assert_eq!(w.enemies[0].state, "move");
    assert!(w.enemies[0].feet.distance(home) > 0.5, "it moved towards the hero");
    // Far: past 13 m it walks back and stands at its post again.
    w.hero.feet = home + Vec3::new(0.0, 0.0, 30.0);
    let mut went_back = false;
    for _ in 0..60 * 15 {
        w.step(InputFrame::default());
        went_back |= w.enemies[0].state == "back";
    }
    assert!(went_back);
    assert_eq!(w.enemies[0].state, "idle");
    assert!(w.enemies[0].feet.distance(home) < 0.6, "home again: {:?} vs {home:?}", w.enemies[0].feet);
}

#[test]
fn a_mod_adds_a_new_enemy_kind_with_a_folder() {
    let root = mod_dir("ghoul", &[]);
    std::fs::create_dir_all(root.join("ai/ghoul")).unwrap();
    std::fs::write(root.join("ai/ghoul/kind.toml"), "hp = 30\nfigure = \"soldier.glb\"\nstaggers = false\n").unwrap();
    std::fs::write(
        root.join("ai/ghoul/idle.lua"),
        "return { update = function(self, dt) if self:distance_to_hero() < 20 then self:set_state('move') end end }",
    )
    .unwrap();
    std::fs::write(
        root.join("ai/ghoul/move.lua"),
        "return { update = function(self, dt) self:move_toward_hero(5) end }",
    )
    .unwrap();
    assert!(check(&root).is_empty(), "{:?}", check(&root));
    assert!(script::register_kinds(&root).is_empty());
    let l = level();
    let mut scene = l.scene.clone();
    scene.spawns.retain(|s| s.name != "soldier");
    scene.spawns.push(yamidama::scene::SpawnPoint {
        name: "ghoul".into(),
        position: Vec3::new(0.0, 0.0, 16.0),
        yaw_degrees: 0.0,
    });
    let mut w = World::new(&scene, l.durations.clone(), 2).unwrap();
    let rt = script::attach(&mut w, &root).unwrap();
    let g = w.enemies.iter().position(|e| e.kind.name() == "ghoul").expect("the ghoul spawned");
    assert_eq!(w.enemies[g].hp, 30.0);
    let start = w.enemies[g].feet.distance(w.hero.feet);
    for _ in 0..60 {
        w.step(InputFrame::default());
    }
    assert!(rt.borrow().errors.is_empty(), "{:?}", rt.borrow().errors);
    assert_eq!(w.enemies[g].state, "move");
    assert!(w.enemies[g].feet.distance(w.hero.feet) < start - 3.0, "it came for the hero");
    // A bad kind file is named with its line.
    std::fs::write(root.join("ai/ghoul/kind.toml"), "hp = \"lots\"\n").unwrap();
    let p = script::register_kinds(&root);
    assert!(p.len() == 1 && p[0].path.ends_with("ghoul/kind.toml") && p[0].line == 1, "{p:?}");
}
