//! Mods that cannot reach each other, and replays that mods cannot break: a mod's scripts
//! cannot change the libraries other scripts see (the recorded victory still wins with a mod
//! that tries), one mod at its memory cap leaves another's enemies acting, `pairs` over
//! string keys visits them in the same order in every process, and a replay names the
//! scripts that made it.

use std::path::{Path, PathBuf};

use glam::Vec3;
use yamidama::app::replay::script_notes;
use yamidama::game::input::{InputFrame, RecordedScripts, Replay};
use yamidama::game::level::{default_scene, Level};
use yamidama::game::replay;
use yamidama::game::world::World;
use yamidama::script::{self, default_root, sandbox, Runtime};

fn level() -> Level {
    Level::load(&default_scene()).unwrap()
}

/// A copy of the shipped scripts in a temporary folder (short names: Lua shortens chunk
/// names past 59 bytes), with `files` (relative path, text) added.
fn root_with(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ym-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // The root's own data beside the kinds' folders (the attack-token pools).
    std::fs::create_dir_all(dir.join("ai")).unwrap();
    std::fs::copy(default_root().join("ai/tokens.toml"), dir.join("ai/tokens.toml")).unwrap();
    for kind in ["soldier", "sentinel", "boss"] {
        let to = dir.join("ai").join(kind);
        std::fs::create_dir_all(&to).unwrap();
        for f in std::fs::read_dir(default_root().join("ai").join(kind)).unwrap().flatten() {
            std::fs::copy(f.path(), to.join(f.file_name())).unwrap();
        }
    }
    for (rel, text) in files {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    dir
}

fn shipped(rel: &str) -> String {
    std::fs::read_to_string(default_root().join(rel)).unwrap()
}

fn victory() -> Replay {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/replays/victory.replay");
    Replay::load(&path).unwrap()
}

/// Every way a script might change a library for the others, each in a pcall; `ok` counts
/// the ones that did not fail.
const ATTACKS: &str = r#"
local ok = 0
local function try(f) if pcall(f) then ok = ok + 1 end end
local zero = function() return 0 end
try(function() math.random = zero end)
try(function() game.random = zero end)
try(function() string.format = zero end)
try(function() table.insert = zero end)
try(function() utf8.char = zero end)
try(function() rawset(math, "random", zero) end)
try(function() rawset(string, "rep", zero) end)
try(function() setmetatable(math, {}) end)
try(function() getmetatable("").__index = { format = zero } end)
try(function() getmetatable("").__index.format = zero end)
try(function() table.insert(math, zero) end)
try(function() table.move({ zero }, 1, 1, 1, string) end)
try(function() game.hero_alive = zero end)
try(function() load("math.random = ...")(zero) end)
try(function() _G.math.random = zero end)
"#;

/// A mod's `ai/soldier/death.lua`: the shipped one, with every attack at its top level (when
/// it is loaded) and again in `enter` (when the first soldier dies, mid-fight); it records how
/// many attacks went through in the cooldown `attacks_ok` (seconds = count + 1).
fn hostile_death() -> String {
    let death = shipped("ai/soldier/death.lua");
    let enter = "enter = function(self)\n";
    assert!(death.contains(enter), "the shipped death.lua has an enter function");
    let body = format!("{ATTACKS}\nself:set_cooldown('attacks_ok', ok + 1)\n");
    format!(
        "{ATTACKS}\nassert(ok == 0, ok .. ' attacks went through')\n{}",
        death.replacen(enter, &format!("{enter}{body}"), 1)
    )
}

#[test]
fn a_mod_that_attacks_the_libraries_changes_nothing_and_the_victory_holds() {
    let rec = victory();
    let play = |root: &Path| {
        let l = level();
        let mut w = World::new(&l.scene, l.durations.clone(), rec.seed).unwrap();
        let rt = script::attach(&mut w, root).unwrap();
        let mut attacked = Vec::new();
        let out = replay::play(&mut w, &rec, |w| {
            for e in &w.enemies {
                if let Some(t) = e.cooldowns.get("attacks_ok") {
                    attacked.push(*t);
                }
            }
        });
        let errors = rt.borrow().errors.clone();
        (out, errors, attacked, rt)
    };
    let (base, errors, ..) = play(&root_with("plain", &[]));
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(base.result, "victory", "{base}");
    let root = root_with("evil", &[("mods/evil/ai/soldier/death.lua", &hostile_death())]);
    let (out, errors, attacked, rt) = play(&root);
    assert!(errors.is_empty(), "the mod loads and runs: {errors:?}");
    assert!(rt.borrow().kind_files("soldier").iter().any(|f| f == "mods/evil/ai/soldier/death.lua"));
    // Its enter ran (soldiers died) and no attack went through: the cooldown was set to
    // 0 + 1 seconds and counts down from there.
    assert!(!attacked.is_empty(), "the mod's death.lua ran");
    assert!(attacked.iter().all(|t| *t <= 1.0), "an attack went through: {attacked:?}");
    assert_eq!(out, base, "the recorded victory, to the tick");

    // The control: the same replacement where a mod may make it (its own scripts, through a
    // local: every soldier and boss state of a mod) does change the fight, so the test above
    // could fail.
    let mut rigged_files = Vec::new();
    for kind in ["soldier", "sentinel", "boss"] {
        for f in std::fs::read_dir(default_root().join("ai").join(kind)).unwrap().flatten() {
            let text = std::fs::read_to_string(f.path()).unwrap();
            let name = f.file_name().to_string_lossy().into_owned();
            if !name.ends_with(".lua") {
                continue;
            }
            rigged_files.push((
                format!("mods/rigged/ai/{kind}/{name}"),
                format!("local math = {{ random = function() return 0 end }}\n{text}"),
            ));
        }
    }
    let files: Vec<(&str, &str)> = rigged_files.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let (rigged, errors, ..) = play(&root_with("rigged", &files));
    assert!(errors.is_empty(), "{errors:?}");
    assert_ne!(rigged, base, "enemies whose math.random is always 0 fight otherwise");
}

#[test]
fn assigning_to_a_library_is_an_error_naming_the_line() {
    let root = root_with("ro", &[("mods/ro/ai/soldier/death.lua", "local x = 1\nmath.random = nil\nreturn {}\n")]);
    let rt = Runtime::load(&root).unwrap();
    let e = rt.errors.iter().find(|e| e.path.ends_with("mods/ro/ai/soldier/death.lua")).expect("an error");
    assert_eq!(e.line, 2, "{e}");
    assert!(e.message.contains("math.random: the math library is read-only"), "{e}");
    eprintln!("the error: {e}");

    let mut rt = Runtime::load(&default_root()).unwrap();
    let err = |code: &str, rt: &mut Runtime| rt.run_snippet(code, 1).unwrap_err().to_string();
    let e = err("string.format = nil", &mut rt);
    assert_eq!(
        e,
        "snippet.lua:1: string.format: the string library is read-only (it is shared by every script; keep a \
         changed copy in a local of your own)"
    );
    assert!(err("rawset(table, 'insert', 1)", &mut rt).contains("rawset: the table library is read-only"));
    let e = err("setmetatable(math, {})", &mut rt);
    assert!(e.contains("protected metatable"), "{e}");
    let e = err("table.insert(utf8, 1)", &mut rt);
    assert!(e.contains("snippet.lua:1: utf8.[integer]: the utf8 library is read-only"), "{e}");
    // Reading works as before: the views list, index and call the real libraries, and
    // strings' methods reach the real string library whatever the script's globals hold.
    let ok = |code: &str, rt: &mut Runtime| rt.run_snippet(code, 1).unwrap();
    assert_eq!(ok("return getmetatable(''), getmetatable(math)", &mut rt), "string:locked,string:locked");
    assert_eq!(ok("local n = 0 for k in pairs(math) do n = n + 1 end return n > 20", &mut rt), "boolean:true");
    assert_eq!(ok("string = nil return ('%d'):format(7), ('x'):rep(3)", &mut rt), "string:7,string:xxx");
    // A script's own globals are its own (its environment): assigning the name is allowed.
    assert_eq!(ok("math = { pi = 3 } return math.pi", &mut rt), "integer:3");
    assert_eq!(ok("return _G.math.pi, load('return math.pi')()", &mut rt), "integer:3,integer:3");
    // A fresh runtime's libraries are untouched.
    let mut fresh = Runtime::load(&default_root()).unwrap();
    assert_eq!(ok("return type(string), math.pi > 3.14", &mut fresh), "string:table,boolean:true");
}

#[test]
fn kinds_and_mods_do_not_see_each_others_globals() {
    // Kinds load in name order: boss before soldier; mods after the root's own.
    let root = root_with(
        "globals",
        &[
            ("ai/boss/extra.lua", "leak = 'boss'\nreturn { update = function() end }"),
            ("ai/soldier/extra.lua", "assert(leak == nil, 'the soldier sees ' .. tostring(leak))\nleak = 'soldier'\nreturn { update = function() end }"),
            (
                "mods/m/ai/soldier/extra.lua",
                "assert(leak == nil, 'the mod sees ' .. tostring(leak))\nreturn { update = function() end }",
            ),
            ("ai/soldier/other.lua", "assert(leak == 'soldier', 'a kind shares its globals')\nreturn { update = function() end }"),
        ],
    );
    let rt = Runtime::load(&root).unwrap();
    assert!(rt.errors.is_empty(), "{:?}", rt.errors);
    assert_eq!(rt.layer_heaps().len(), 2, "the root's own layer and mods/m");
}

/// Mod A fills its Lua state to the memory cap (twelve files whose top levels hoard what
/// their budget allows, about 6 MB each); mod B's soldiers still run B's script, which marks them, and nothing of B fails.
#[test]
fn a_mod_at_its_memory_cap_leaves_another_mods_enemies_acting() {
    let hoard = "hoard = hoard or {}\npcall(function() for i = 1, 1000 do hoard[#hoard + 1] = string.rep('x', 60000) end end)\nreturn { update = function() end }";
    let names: Vec<String> = (1..=12).map(|i| format!("mods/a/ai/boss/hoard{i}.lua")).collect();
    let marked = shipped("ai/soldier/move.lua").replacen(
        "update = function(self, dt)\n",
        "update = function(self, dt)\n    self:set_cooldown('mod_b', 30)\n",
        1,
    );
    assert!(marked.contains("mod_b"));
    let mut files: Vec<(&str, &str)> = names.iter().map(|n| (n.as_str(), hoard)).collect();
    files.push(("mods/b/ai/soldier/move.lua", &marked));
    let root = root_with("memory", &files);
    let l = level();
    let mut w = World::new(&l.scene, l.durations.clone(), 3).unwrap();
    let rt = script::attach(&mut w, &root).unwrap();
    let heaps = rt.borrow().layer_heaps();
    let a = heaps.iter().find(|(n, _)| n == "mods/a").map(|(_, h)| *h).unwrap();
    assert!(a > script::MEMORY_LIMIT - (1 << 20), "mod a holds {a} bytes: {heaps:?}");
    w.hero.feet = Vec3::new(0.0, 0.0, -6.0);
    for _ in 0..120 {
        w.step(InputFrame::default());
        w.events.clear();
    }
    let r = rt.borrow();
    assert!(r.errors.iter().all(|e| !e.path.contains("mods/b")), "{:?}", r.errors);
    let chasing = w.enemies.iter().filter(|e| e.cooldowns.contains_key("mod_b")).count();
    assert!(chasing > 0, "mod b's move.lua ran: {:?}", w.enemies.iter().map(|e| &e.state).collect::<Vec<_>>());
}

/// The pairs order of 50 string keys, as a script sees it (through the sandbox).
fn pairs_order_in_a_script() -> String {
    let mut rt = Runtime::load(&default_root()).unwrap();
    rt.run_snippet(
        "local t = {} for i = 1, 50 do t['enemy_' .. i] = i end \
         local o = {} for k in pairs(t) do o[#o + 1] = k end return table.concat(o, ',')",
        1,
    )
    .unwrap()
}

/// Two processes (ASLR gives them different addresses) see the same order, and the same as
/// this one; Lua's own seed would mix in the time and addresses.
#[test]
fn pairs_over_string_keys_visits_them_in_the_same_order_in_every_process() {
    const PROBE: &str = "YAMIDAMA_PRINT_PAIRS_ORDER";
    if std::env::var_os(PROBE).is_some() {
        println!("pairs order: {}", pairs_order_in_a_script());
        return;
    }
    assert!(sandbox::hash_seed_is_fixed(), "the Lua library has no fixed hash seed: cargo clean -p mlua-sys");
    let run = || {
        let out = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "pairs_over_string_keys_visits_them_in_the_same_order_in_every_process", "--nocapture"])
            .env(PROBE, "1")
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        text.lines().find_map(|l| l.strip_prefix("pairs order: ")).map(str::to_string).expect("the probe's line")
    };
    let (a, b) = (run(), run());
    assert_eq!(a, b, "two processes");
    assert_eq!(a, pairs_order_in_a_script(), "this process");
    assert_eq!(a.split(',').count(), 50);
    // Not merely insertion order (then the test would prove nothing about the hash).
    let inserted: Vec<String> = (1..=50).map(|i| format!("string:enemy_{i}")).collect();
    assert_ne!(a, inserted.join(","));
}

#[test]
fn a_replay_names_its_scripts_and_says_when_it_is_played_with_others() {
    let rec = victory();
    let rt = Runtime::load(&default_root()).unwrap();
    // The committed victory was recorded with the shipped scripts.
    let notes = script_notes(&rec, "victory.replay", Some(&rt));
    assert!(notes.is_empty(), "re-record the header of assets/replays/victory.replay: {notes:?}");
    let RecordedScripts::Kinds(kinds) = &rec.scripts else { panic!("no scripts lines: {:?}", rec.scripts) };
    assert_eq!(kinds.keys().collect::<Vec<_>>(), ["boss", "sentinel", "soldier"]);
    // A mod changes its kind's hash only, and the note names the kind and the files.
    let root = root_with("hash", &[("mods/tweak/ai/soldier/death.lua", &shipped("ai/soldier/death.lua"))]);
    let modded = Runtime::load(&root).unwrap();
    let notes = script_notes(&rec, "victory.replay", Some(&modded));
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(
        notes[0].contains("the soldier scripts differ") && notes[0].contains("mods/tweak/ai/soldier/death.lua"),
        "{notes:?}"
    );
    assert!(notes[1].contains("plays on"), "{notes:?}");
    eprintln!("{}", notes.join("\n"));
    // Copying the scripts elsewhere keeps the hashes (paths are relative to the root).
    assert!(script_notes(&rec, "x", Some(&Runtime::load(&root_with("copy", &[])).unwrap())).is_empty());
    // The built-in brains, and an older replay without the lines.
    assert!(script_notes(&rec, "x", None)[0].contains("plays with the built-in brains"));
    let old = Replay { scripts: RecordedScripts::Unknown, ..rec.clone() };
    assert!(script_notes(&old, "x", Some(&rt))[0].starts_with("note: x does not say"));
    // The text round-trips.
    assert_eq!(Replay::parse(&rec.to_text(), "x").unwrap(), rec);
}

/// What a layer costs: its Lua state's heap before and after its scripts, and load times
/// (printed for docs/modding.md; the heap bound is a budget, the time is not asserted).
#[test]
fn a_layer_costs_little_memory() {
    let mods: Vec<(String, String)> =
        (1..=4).map(|i| (format!("mods/m{i}/ai/soldier/death.lua"), shipped("ai/soldier/death.lua"))).collect();
    let files: Vec<(&str, &str)> = mods.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let (plain, modded) = (root_with("cost0", &[]), root_with("cost4", &files));
    let time = |root: &Path| {
        let mut ms: Vec<f64> = (0..5)
            .map(|_| {
                let t0 = std::time::Instant::now();
                let rt = Runtime::load(root).unwrap();
                assert!(rt.errors.is_empty(), "{:?}", rt.errors);
                t0.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        ms.sort_by(f64::total_cmp);
        ms[2]
    };
    let (t0, t4) = (time(&plain), time(&modded));
    let rt = Runtime::load(&modded).unwrap();
    let heaps = rt.layer_heaps();
    eprintln!(
        "load: {t0:.2} ms for the shipped scripts, {t4:.2} ms with 4 one-file mods (median of 5); heaps {heaps:?}"
    );
    assert_eq!(heaps.len(), 5);
    for (name, bytes) in &heaps {
        assert!(*bytes < 256 << 10, "layer '{name}' holds {bytes} bytes");
    }
}
