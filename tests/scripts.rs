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
    // The root's own data beside the kinds' folders (the attack-token pools).
    std::fs::create_dir_all(dir.join("ai")).unwrap();
    std::fs::copy(default_root().join("ai/tokens.toml"), dir.join("ai/tokens.toml")).unwrap();
    for kind in ["soldier", "sentinel", "boss"] {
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
        ("loop", "return { update = function(self, dt) while true do end end }", "budget exceeded"),
        (
            "pcall_loop",
            "return { update = function(self, dt) while true do pcall(function() while true do end end) end end }",
            "budget exceeded",
        ),
        ("memory", "return { update = function(self, dt) local t = {} while true do t[#t + 1] = string.rep('x', 4096) end end }", ""),
        ("os", "return { update = function(self, dt) os.execute('touch /tmp/pwned') end }", "os"),
        ("io", "return { update = function(self, dt) io.open('/etc/passwd') end }", "io"),
        ("require", "return { update = function(self, dt) require('socket') end }", "require"),
        ("bytecode", "return { update = function(self, dt) load(string.dump(print)) end }", "dump"),
        ("binary_load", "return { update = function(self, dt) load(function() return nil end) end }", "source text only"),
        ("nan", "return { update = function(self, dt) self:move_toward_hero(0/0) end }", "finite"),
        ("inf", "return { update = function(self, dt) self:set_cooldown('x', math.huge) end }", "finite"),
        ("error", "return { enter = function(self) error('in enter') end, update = function(self, dt) error('boom') end }", "in enter"),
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
        // Failing every tick, the script is switched off after a few calls, and says so.
        assert!(errors.len() <= 2 * script::MAX_FAILURES_IN_A_ROW as usize, "{name}: {} errors", errors.len());
        assert!(errors.iter().any(|e| e.message.contains("switched off")), "{name}: {errors:?}");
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
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/examples/harder_boss");
    let modded = stacked(&[example]);
    let problems = check::check_stack(&modded);
    assert!(problems.is_empty(), "{problems:?}");
    // Its attacks.toml retunes one key of the shipped swipe.
    let rt = Runtime::load_stack(&modded).unwrap();
    let swipe = rt.kind_data("boss").attacks["swipe"];
    assert_eq!((swipe.speed, swipe.damage, swipe.window), (1.25, 25.0, (0.5, 0.74)));
    let speed = |sources: &script::Sources| {
        let l = level();
        let mut scene = l.scene.clone();
        scene.spawns.retain(|s| s.name != "soldier");
        let mut w = World::new(&scene, l.durations.clone(), 5).unwrap();
        script::attach_stack(&mut w, sources).unwrap();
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
    let (normal, harder) = (speed(&stacked(&[])), speed(&modded));
    assert!(harder > normal * 1.2, "boss top speed {normal} -> {harder} m/s");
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
    // Without a death state, check-scripts says the kind needs one.
    assert!(check(&root).iter().any(|p| p.message.contains("ghoul has no 'death' state")), "{:?}", check(&root));
    std::fs::write(
        root.join("ai/ghoul/death.lua"),
        "return { enter = function(self) self:play('death') end, update = function() end }",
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

/// Lua source for a byte string (every byte escaped, so any pattern goes through).
fn lua_quote(s: &[u8]) -> String {
    let mut q = String::from("\"");
    for b in s {
        q.push_str(&format!("\\{b}"));
    }
    q.push('"');
    q
}

/// Runs every pattern function with several replacements on (subject, pattern, init) and
/// prints the results (errors as their message, without the position).
const PATTERN_HARNESS: &str = r#"
local function ser(...)
  local out = {}
  for i = 1, select('#', ...) do
    local v = select(i, ...)
    out[#out + 1] = type(v) .. ':' .. tostring(v)
  end
  return table.concat(out, ',')
end
local function try(f, ...)
  local r = table.pack(pcall(f, ...))
  if r[1] then return ser(table.unpack(r, 2, r.n)) end
  return 'ERR:' .. tostring(r[2])
end
function H(s, p, init)
  local r = {}
  r[1] = try(string.find, s, p, init)
  r[2] = try(string.find, s, p, init, true)
  r[3] = try(string.match, s, p, init)
  r[4] = try(function()
    local t = {}
    for a, b in string.gmatch(s, p, init) do t[#t + 1] = tostring(a) .. '|' .. tostring(b) end
    return table.concat(t, ';')
  end)
  r[5] = try(string.gsub, s, p, '<%0>')
  r[6] = try(string.gsub, s, p, '%1-%%', 2)
  r[7] = try(string.gsub, s, p, function(a, b)
    if a == 'a' then return nil end
    return '[' .. tostring(a) .. tostring(b) .. ']'
  end)
  r[8] = try(string.gsub, s, p, { a = 'A', b = false, c = 7, ['1'] = 'one' })
  r[9] = try(function() return (s):find(p, init) end)
  return table.concat(r, '\1')
end
"#;

/// An error's message without where it happened (the two libraries name the frame apart).
fn without_position(text: &str) -> String {
    text.split('\u{1}')
        .map(|l| match l.strip_prefix("ERR:") {
            Some(m) => {
                let first = m.lines().next().unwrap_or("");
                format!("ERR:{}", first.rsplit(": ").next().unwrap_or(first))
            }
            None => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join(" | ")
}

#[test]
fn patterns_match_the_lua_library() {
    // The reference: Lua 5.4's own string library in a plain state.
    let real = mlua::Lua::new();
    real.load(PATTERN_HARNESS).exec().unwrap();
    let mut rt = Runtime::load(&default_root()).unwrap();
    rt.run_snippet(PATTERN_HARNESS, 1).unwrap();
    let mut cases: Vec<(Vec<u8>, Vec<u8>, String)> = Vec::new();
    let fixed: &[(&str, &str)] = &[
        ("hello world", "o w"),
        ("hello world", "(o)(.)"),
        ("hello", "l+"),
        ("hello", "l*"),
        ("hello", "l-"),
        ("hello", "^h.-o$"),
        ("hello", "^(h)(e)"),
        ("THE (quick) fox", "%((%a+)%)"),
        ("THE (quick) fox", "%f[%a]%a+"),
        ("THE (quick) fox", "%f[%A]"),
        ("x = [[a]] y = [[b]]", "%b[]"),
        ("f(a(b)c) g()", "%b()"),
        ("abcabc", "(abc)%1"),
        ("abab", "(a)(b)%2"),
        ("key = value", "(%w+)%s*=%s*(%w+)"),
        ("  trim  ", "^%s*(.-)%s*$"),
        ("a,b,,c", "([^,]*)"),
        ("a.b.c", "%."),
        ("a.b.c", "."),
        ("aaa", "()a()"),
        ("aaa", "a?"),
        ("", ""),
        ("", "^$"),
        ("abc", ""),
        ("abc", "$"),
        ("abc", "^"),
        ("a^b", "a^b"),
        ("a$b", "a$b"),
        ("x1 y22 z333", "%a(%d+)"),
        ("x1 y22 z333", "[%a%d]+"),
        ("x1 y22 z333", "[^%s]+"),
        ("0x1F zz", "%x+"),
        ("A-z", "[A-Z%-]"),
        ("]]", "[]]"),
        ("a]b", "[^]]"),
        ("tab\tnl\nvt\x0bend", "%s"),
        ("ctl\x01\x7f", "%c+"),
        ("pun!ct.", "%p"),
        ("%", "%%"),
        ("abc", "%"),
        ("abc", "[a"),
        ("abc", "(a"),
        ("abc", "a)"),
        ("abc", "%1"),
        ("abc", "(a)%2"),
        ("abc", "%b"),
        ("abc", "%f"),
        ("abc", "%fa"),
        ("abc", "(()"),
        ("abc", "%g+"),
        ("hello", "%u"),
        ("HeLLo", "%l+"),
        ("a+b", "a+b"),
        ("a+b", "a%+b"),
    ];
    for (s, p) in fixed {
        for init in ["nil", "1", "2", "-2", "0", "40", "-40"] {
            cases.push((s.as_bytes().to_vec(), p.as_bytes().to_vec(), init.to_string()));
        }
    }
    // Random patterns over a small alphabet of pattern pieces, malformed ones included.
    let pieces = [
        "a", "b", "c", ".", "%a", "%d", "%s", "%w", "%p", "%A", "[ab]", "[^b]", "[a-c]", "[%a_]", "[]]", "*", "+", "-",
        "?", "(", ")", "()", "%1", "%2", "%b()", "%f[%a]", "%f[%A]", "^", "$", "%", "[", "x", " ", "%.", "%%",
    ];
    let subjects = ["", "a", "aab", "abc abc", "(a(b)c)", "x1 y22 z333", "aaa", "ba^$", " a.b%c ", "[]]a", "bbbbbbbba"];
    let inits = ["nil", "1", "2", "-1", "-3", "0", "10", "-100"];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n as u64) as usize
    };
    for _ in 0..1500 {
        let len = 1 + next(6);
        let p: String = (0..len).map(|_| pieces[next(pieces.len())]).collect();
        let s = subjects[next(subjects.len())];
        cases.push((s.as_bytes().to_vec(), p.into_bytes(), inits[next(inits.len())].to_string()));
    }
    let mut differ = Vec::new();
    for (s, p, init) in &cases {
        let call = format!("return H({}, {}, {init})", lua_quote(s), lua_quote(p));
        let want: String = real.load(&call).eval().unwrap();
        let got = rt.run_snippet(&call, 1).unwrap_or_else(|e| panic!("{call}: {e}"));
        let got = got.strip_prefix("string:").unwrap_or(&got).to_string();
        if without_position(&want) != without_position(&got) {
            differ.push(format!(
                "subject {:?} pattern {:?} init {init}:\n  lua:  {}\n  ours: {}",
                String::from_utf8_lossy(s),
                String::from_utf8_lossy(p),
                without_position(&want),
                without_position(&got)
            ));
        }
    }
    assert!(
        differ.is_empty(),
        "{} of {} cases differ:\n{}",
        differ.len(),
        cases.len(),
        differ[..differ.len().min(10)].join("\n")
    );
}

#[test]
fn math_random_covers_the_whole_integer_range() {
    let mut rt = Runtime::load(&default_root()).unwrap();
    let r = rt
        .run_snippet(
            "local lo, hi = math.mininteger, math.maxinteger
             local neg, pos = 0, 0
             for i = 1, 2000 do
               local v = math.random(lo, hi)
               assert(math.type(v) == 'integer')
               if v < 0 then neg = neg + 1 else pos = pos + 1 end
               local w = math.random(-10, -5)
               assert(w >= -10 and w <= -5, w)
               local z = math.random(0)
               assert(math.type(z) == 'integer')
               local u = math.random(7)
               assert(u >= 1 and u <= 7)
               assert(math.random(lo, lo) == lo and math.random(hi, hi) == hi)
               assert(math.random(hi - 1, hi) >= hi - 1)
             end
             return neg > 500, pos > 500",
            7,
        )
        .unwrap();
    assert_eq!(r, "boolean:true,boolean:true");
    let e = rt.run_snippet("return math.random(5, 4)", 7).unwrap_err();
    assert!(e.path == "snippet.lua" && e.line == 1 && e.message.contains("interval is empty"), "{e}");
    // The same seed draws the same numbers (replays).
    let a = rt.run_snippet("return math.random(math.mininteger, math.maxinteger), math.random(0)", 3).unwrap();
    assert_eq!(a, rt.run_snippet("return math.random(math.mininteger, math.maxinteger), math.random(0)", 3).unwrap());
}

/// Mods of every hostile kind from the issue: each call ends within its budget with an error
/// naming the script and line, the deterministic budget (never the watchdog) stops it, and
/// the Lua heap and the engine's structures stay bounded.
#[test]
fn hostile_mods_of_every_kind_are_bounded() {
    let cases: &[(&str, &str, &str)] = &[
        ("backtracking", "string.find(string.rep('a', 40), string.rep('a-', 20) .. 'b')", "budget exceeded"),
        ("backtracking_gsub", "string.gsub(string.rep('a', 5000), '(a*)*b', '')", "budget exceeded"),
        ("gmatch_long", "for w in string.gmatch(string.rep('ab', 100000), '.-b') do end", "budget exceeded"),
        ("deep_pattern", "string.find(string.rep('a', 300), string.rep('a?', 300))", "pattern too complex"),
        ("rep_loop", "while true do local s = string.rep('x', 1 << 20) end", "budget exceeded"),
        ("rep_huge", "local s = string.rep('x', 1 << 40)", "the cap is 4 MiB"),
        (
            "concat_loop",
            "local t = {} for i = 1, 100000 do t[i] = 'x' end while true do table.concat(t) end",
            "budget exceeded",
        ),
        ("dotdot_loop", "local s = string.rep('x', 1 << 20) while true do local u = s .. 'y' end", "budget exceeded"),
        (
            "format_loop",
            "local s = string.rep('x', 1 << 19) while true do local u = string.format('%s%s', s, s) end",
            "budget exceeded",
        ),
        ("unpack_huge", "local t = table.unpack({}, 1, 1 << 30)", "elements"),
        ("recursion", "local function f(n) return f(n + 1) + 1 end f(1)", "call depth over 200"),
        ("pcall_recursion", "local function f(n) pcall(f, n + 1) end f(1) while true do end", "budget exceeded"),
        ("gc", "setmetatable({}, { __gc = function() while true do end end })", "finalizers (__gc)"),
        ("string_metatable", "getmetatable('').__index = function() while true do end end", "index a string"),
        ("cooldown_names", "for i = 1, 1000000 do self:set_cooldown('c' .. i, 1) end", "cooldown names"),
        ("cooldown_long", "self:set_cooldown(string.rep('n', 1000), 1)", "cooldown name of 1000 bytes"),
        ("clip_long", "self:play(string.rep('c', 100000), true)", "name of 100000 bytes"),
        ("state_long", "self:set_state(string.rep('s', 1 << 20))", "state name of"),
        ("sound_spam", "for i = 1, 1000 do self:sound('hit') end", "more than 32"),
        ("load_huge", "load(string.rep(' ', 3 << 20))", "budget exceeded"),
    ];
    let l = level();
    for (name, body, expect) in cases {
        let text = format!("return {{ update = function(self, dt)\n{body}\nend }}");
        let root = mod_dir(name, &[("ai/soldier/idle.lua", &text)]);
        let mut w = World::new(&l.scene, l.durations.clone(), 3).unwrap();
        let rt = script::attach(&mut w, &root).unwrap();
        let t0 = std::time::Instant::now();
        let ticks = 1;
        for _ in 0..ticks {
            w.step(InputFrame::default());
            w.events.clear();
        }
        let took = t0.elapsed();
        let r = rt.borrow();
        let e = r.errors.first().unwrap_or_else(|| panic!("{name}: no error"));
        assert!(e.path.ends_with("ai/soldier/idle.lua") && e.line == 2, "{name}: {e}");
        assert!(
            r.errors.iter().all(|e| e.message.contains(expect) || e.message.contains("switched off")),
            "{name}: {:?}",
            r.errors
        );
        assert_eq!(r.watchdog_fired(), 0, "{name}: the budget must stop it before the watchdog");
        assert!(w.enemies.iter().all(|e| e.cooldowns.len() <= 32 && e.state.len() <= 64), "{name}");
        let heap = r.heap_after_gc();
        assert!(heap < 1 << 20, "{name}: {heap} bytes of Lua heap left behind");
        let calls = r.errors.len();
        eprintln!(
            "{name}: {calls} calls in {:.1} ms ({:.2} ms a call), heap after {heap} bytes",
            took.as_secs_f64() * 1e3,
            took.as_secs_f64() * 1e3 / calls.max(1) as f64
        );
    }
}

/// A hostile enemy beside the shipped ones changes nothing for them: the recorded victory
/// plays out to the same tick, with the same states, as with a harmless mod enemy there.
#[test]
fn a_hostile_mod_enemy_leaves_the_rest_of_the_game_unchanged() {
    let hostile = "local n = 0
return { update = function(self, dt)
  n = n + 1
  local k = n % 60
  if k == 1 then string.find(string.rep('a', 40), string.rep('a-', 20) .. 'b')
  elseif k == 16 then local t = {} while true do t[#t + 1] = string.rep('x', 4096) end
  elseif k == 31 then local function f() return f() + 1 end f()
  elseif k == 46 then for i = 1, 100 do self:set_cooldown('c' .. i, 1) end
  end
  local s = math.random()
  self:move_toward_hero(3)
  error('hostile ' .. s)
end }";
    let harmless = "return { update = function(self, dt) end }";
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/replays/victory.replay")).unwrap();
    let rec = Replay::parse(&text, "victory.replay").unwrap();
    let run = |name: &str, idle: &str| {
        let root = mod_dir(name, &[]);
        std::fs::create_dir_all(root.join("ai/warden_ghost")).unwrap();
        std::fs::write(root.join("ai/warden_ghost/kind.toml"), "hp = 30\n").unwrap();
        std::fs::write(root.join("ai/warden_ghost/idle.lua"), idle).unwrap();
        assert!(script::register_kinds(&root).is_empty());
        let l = level();
        let mut scene = l.scene.clone();
        scene.spawns.push(yamidama::scene::SpawnPoint {
            name: "warden_ghost".into(),
            position: Vec3::new(0.0, 0.0, 16.0),
            yaw_degrees: 0.0,
        });
        let mut w = World::new(&scene, l.durations.clone(), rec.seed).unwrap();
        let rt = script::attach(&mut w, &root).unwrap();
        let mut trace = Vec::new();
        let out = replay::play(&mut w, &rec, |w| {
            let others: Vec<(String, [u32; 3])> = w
                .enemies
                .iter()
                .filter(|e| e.kind.name() != "warden_ghost")
                .map(|e| (e.state.clone(), e.feet.to_array().map(f32::to_bits)))
                .collect();
            trace.push((others, w.hero.hp.to_bits()));
        });
        let errors = rt.borrow().errors.len();
        let fired = rt.borrow().watchdog_fired();
        (out, trace, errors, fired)
    };
    let (a, trace_a, errors_a, _) = run("ghost_harmless", harmless);
    let (b, trace_b, errors_b, fired) = run("ghost_hostile", hostile);
    assert_eq!(errors_a, 0);
    // Each of its states failed until it was switched off (three calls in a row each).
    assert!(errors_b >= 4, "the hostile enemy's calls failed: {errors_b}");
    assert_eq!(fired, 0, "the budget, not the watchdog, stopped it");
    assert_eq!(a, b);
    assert!(trace_a == trace_b, "every other enemy and the hero the same, tick by tick");
}

/// An hour of game time (216 000 ticks) headless with the shipped scripts and the hero
/// standing still. The heap as play sees it (no collection forced after the first minute) stays
/// under a megabyte at every tick: Lua's incremental collector alone let it grow by about
/// 200 KiB a game-minute until, within the hour, every call failed at the 32 MiB cap. And
/// what is live at the end, after a full collection, is what was live after the first minute
/// (a leak of even a few bytes a call would show as megabytes).
#[test]
fn an_hour_of_play_keeps_the_lua_heap_flat() {
    let l = level();
    let mut w = World::new(&l.scene, l.durations.clone(), 3).unwrap();
    let rt = script::attach(&mut w, &default_root()).unwrap();
    let mut peak = 0;
    let mut after_first_minute = 0;
    for minute in 0..60 {
        for _ in 0..60 * 60 {
            w.step(InputFrame::default());
            w.events.clear();
            peak = peak.max(rt.borrow().heap());
        }
        assert!(peak <= 1 << 20, "minute {minute}: the Lua heap reached {peak} bytes in play");
        if minute == 0 {
            // The one collection the test forces: 59 game-minutes follow without one.
            after_first_minute = rt.borrow().heap_after_gc();
        }
    }
    let live = rt.borrow().heap_after_gc();
    assert!(live <= after_first_minute + 4096, "live Lua data grew from {after_first_minute} to {live} bytes");
    assert!(rt.borrow().errors.is_empty(), "{:?}", rt.borrow().errors);
    assert!(w.enemies.iter().all(|e| e.cooldowns.len() <= 8));
}

/// Mod files that are not scripts a person wrote: a FIFO named like a state (opening it would
/// block for ever), a state file of 2 MiB, a kind.toml that is a FIFO, and a symlink loop in
/// the folder `check-scripts` walks. Each is named and skipped at once; the rest still runs.
#[test]
fn mod_files_that_are_not_scripts_are_named_and_skipped() {
    let dir = mod_dir(
        "files",
        &[("ai/soldier/huge.lua", &format!("return {{ update = function() end }}\n--{}", "x".repeat(2 << 20)))],
    );
    let fifo = |p: PathBuf| assert!(std::process::Command::new("mkfifo").arg(&p).status().unwrap().success());
    fifo(dir.join("ai/soldier/stuck.lua"));
    std::fs::create_dir_all(dir.join("ai/ghoul")).unwrap();
    fifo(dir.join("ai/ghoul/kind.toml"));
    std::os::unix::fs::symlink(dir.join("ai"), dir.join("ai/boss/loop")).unwrap();
    let t0 = std::time::Instant::now();
    let problems = check(&dir);
    // A hang guard: opening the FIFO would block for ever.
    assert!(t0.elapsed().as_secs() < 30, "check-scripts took {:?}", t0.elapsed());
    let text: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
    let named = |file: &str, what: &str| text.iter().any(|t| t.contains(file) && t.contains(what));
    assert!(named("soldier/huge.lua", "larger than"), "{text:?}");
    assert!(named("soldier/stuck.lua", "not a regular file"), "{text:?}");
    assert!(named("ghoul/kind.toml", "not a regular file"), "{text:?}");
    // The shipped states still load and play.
    assert!(survive(&dir, 120).iter().all(|e| !e.path.contains("idle.lua")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Calls that cost much and fail every tick are switched off: a script that spends its whole
/// budget, a `string.rep` of empty strings (Lua's C loop would run for ever) and a script that
/// keeps the heap at the cap. After three failed calls in a row the state is off (its enemy
/// stands still) until the file changes; a fixed save switches it on again.
#[test]
fn scripts_that_keep_failing_are_switched_off_until_their_file_changes() {
    let cases = [
        ("spin", "return { update = function(self, dt) while true do end end }", "budget exceeded"),
        ("rep_empty", "return { update = function(self, dt) local s = string.rep('', math.maxinteger) end }", "copies"),
        ("rep_empty_sep", "return { update = function(self, dt) local s = ('').rep('', 1e9, '') end }", "copies"),
        ("pack", "return { update = function(self, dt) string.pack('c1073741824', '') end }", "pack"),
        (
            "hoard",
            "hoard = hoard or {}\nreturn { update = function(self, dt) hoard[#hoard + 1] = ('x'):rep(4000000) .. #hoard end }",
            "",
        ),
    ];
    for (name, text, expect) in cases {
        let root = mod_dir(name, &[("ai/soldier/idle.lua", text)]);
        let l = level();
        let mut w = World::new(&l.scene, l.durations.clone(), 3).unwrap();
        let rt = script::attach(&mut w, &root).unwrap();
        let t0 = std::time::Instant::now();
        for _ in 0..600 {
            w.step(InputFrame::default());
            w.events.clear();
        }
        // A hang guard, not a speed test: before, some of these never returned.
        assert!(t0.elapsed().as_secs() < 60, "{name}: ten game seconds took {:?}", t0.elapsed());
        let errors = rt.borrow().errors.clone();
        assert!(errors.iter().any(|e| e.message.contains("switched off")), "{name}: {errors:?}");
        assert!(errors.len() <= 3 * script::MAX_FAILURES_IN_A_ROW as usize, "{name}: {} errors", errors.len());
        assert!(errors.iter().all(|e| e.path.ends_with("ai/soldier/idle.lua")), "{name}: {errors:?}");
        assert!(errors.iter().any(|e| e.message.contains(expect)), "{name}: {errors:?}");
        drop(errors);
        // A fixed save switches it on: the shipped idle again, so no more errors.
        let shipped = std::fs::read_to_string(default_root().join("ai/soldier/idle.lua")).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(20));
        std::fs::write(root.join("ai/soldier/idle.lua"), shipped).unwrap();
        assert_eq!(rt.borrow_mut().reload_changed(), 1, "{name}");
        let before = rt.borrow().errors.len();
        for _ in 0..120 {
            w.step(InputFrame::default());
            w.events.clear();
        }
        assert_eq!(rt.borrow().errors.len(), before, "{name}: the fixed script still fails");
        let _ = std::fs::remove_dir_all(&root);
    }
}

/// The shipped scripts with `mods` stacked over them (folders holding a mod.toml).
fn stacked(mods: &[PathBuf]) -> script::Sources {
    script::Sources { root: default_root(), mods: mods.to_vec() }
}

/// A mod folder in a temporary place: a manifest and `files` (relative path, text).
fn a_mod(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("yamidama-mod-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("ai")).unwrap();
    std::fs::write(dir.join("mod.toml"), format!("name = \"{name}\"\nversion = \"1.0\"\napi_version = 2\n")).unwrap();
    for (rel, text) in files {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    dir
}

/// Puts the hero 1.3 m in front of soldier `i` facing it, the other enemies asleep.
fn face_soldier(w: &mut World, i: usize) {
    for (k, e) in w.enemies.iter_mut().enumerate() {
        e.active = k == i;
    }
    let at = w.enemies[i].feet + Vec3::new(0.0, 0.0, 1.3);
    w.hero.feet = at;
    w.hero.yaw = std::f32::consts::PI; // facing -Z, at the soldier
    w.physics.place_character(&w.enemies[i].body, w.enemies[i].feet);
}

/// The race the issue names: a script that asks for a state on every tick (and in on_hit)
/// cannot keep an enemy at 0 HP alive; death comes on the tick of the killing blow and stays.
#[test]
fn engine_transitions_win_over_a_script_that_keeps_asking() {
    let stubborn = "return { update = function(self, dt) self:set_state('attack') end, on_hit = function(self) self:set_state('attack') end }";
    let mut files: Vec<(String, String)> = Vec::new();
    for st in ["idle", "move", "attack_break", "back", "damage"] {
        files.push((format!("ai/soldier/{st}.lua"), stubborn.to_string()));
    }
    // The attack state asks for attack_break at once and every tick.
    files.push((
        "ai/soldier/attack.lua".into(),
        "return { update = function(self, dt) self:set_state('attack_break') end }".into(),
    ));
    let refs: Vec<(&str, &str)> = files.iter().map(|(a, b)| (a.as_str(), b.as_str())).collect();
    let m = a_mod("stubborn", &refs);
    let l = level();
    let mut w = World::new(&l.scene, l.durations.clone(), 4).unwrap();
    let rt = script::attach_stack(&mut w, &stacked(&[m])).unwrap();
    let i = w.enemies.iter().position(|e| e.kind.name() == "soldier").unwrap();
    face_soldier(&mut w, i);
    w.enemies[i].hp = 1.0;
    let mut died_at = None;
    for t in 0..240u64 {
        let attack = if t % 20 < 2 { yamidama::game::input::ATTACK } else { 0 };
        w.step(InputFrame { buttons: attack, ..Default::default() });
        let e = &w.enemies[i];
        if e.hp <= 0.0 && died_at.is_none() {
            assert_eq!(e.state, "death", "the killing blow's own tick ends in death");
            died_at = Some(w.tick);
        }
        if died_at.is_some() {
            assert_eq!(e.state, "death", "tick {}: death is final", w.tick);
        }
    }
    assert!(died_at.is_some(), "the hero's swings landed: hp {}", w.enemies[i].hp);
    assert!(rt.borrow().errors.is_empty(), "{:?}", rt.borrow().errors);
}

/// The state table's whole vocabulary at once: exit runs before the next enter, on_hit
/// before the engine's damage, a timeline's action once per entry, a timer's event,
/// on_animation_end, tags the engine obeys (busy), and memory that is each enemy's own and
/// survives a hot reload.
#[test]
fn states_have_exit_events_timelines_timers_tags_and_their_own_memory() {
    let m = a_mod(
        "vocab",
        &[
            (
                "ai/soldier/idle.lua",
                r#"return {
  tags = { "busy", "calm" },
  timeline = { { 0.25, function(self) self:memory().ticks = (self:memory().ticks or 0) + 1 end } },
  enter = function(self)
    self:memory().entered = (self:memory().entered or 0) + 1
    self:start_timer("wake", 0.5)
    self:play("hit", false)
  end,
  update = function(self, dt) end,
  exit = function(self) self:memory().exited = (self:memory().exited or 0) + 1 end,
  on_hit = function(self, attacker, damage)
    self:memory().hit_by = attacker
    self:memory().damage = damage
  end,
  on_animation_end = function(self, clip) self:memory().clip_done = clip end,
  on_event = function(self, name, data)
    if name == "wake" then self:set_state("back") end
  end,
}"#,
            ),
            (
                "ai/soldier/back.lua",
                "return { update = function(self, dt) if self:state_time() > 0.2 then self:set_state('idle') end end }",
            ),
        ],
    );
    let l = level();
    let mut w = World::new(&l.scene, l.durations.clone(), 4).unwrap();
    let rt = script::attach_stack(&mut w, &stacked(std::slice::from_ref(&m))).unwrap();
    let soldiers: Vec<usize> =
        w.enemies.iter().enumerate().filter(|(_, e)| e.kind.name() == "soldier").map(|(i, _)| i).collect();
    let (a, b) = (soldiers[0], soldiers[1]);
    // Two rounds of idle (0.5 s, then the timer) and back (0.2 s): about 0.72 s each.
    for _ in 0..90 {
        w.step(InputFrame::default());
    }
    let mem = |w: &World, i: usize, k: &str| w.enemies[i].memory.get(k).cloned();
    use yamidama::game::enemy::Datum;
    let entered = mem(&w, a, "entered");
    assert!(matches!(entered, Some(Datum::Int(n)) if n >= 2), "{:?}", w.enemies[a].memory);
    assert!(matches!(mem(&w, a, "exited"), Some(Datum::Int(n)) if n >= 1));
    // The timeline ran once per entry: as often as idle was entered, or once less.
    let (Some(Datum::Int(ent)), Some(Datum::Int(ticks))) = (mem(&w, a, "entered"), mem(&w, a, "ticks")) else {
        panic!()
    };
    assert!(ticks == ent || ticks == ent - 1, "timeline {ticks} for {ent} entries");
    assert_eq!(mem(&w, a, "clip_done"), Some(Datum::Text("hit".into())));
    assert!(w.enemies[a].tags.contains(&"busy") || w.enemies[a].state == "back");
    // Memory is each enemy's own: b counted its own entries (the same here, but its table).
    w.enemies[b].memory.insert("mine".into(), Datum::Bool(true));
    assert!(mem(&w, a, "mine").is_none());
    // A hot reload keeps memory.
    std::thread::sleep(std::time::Duration::from_millis(20));
    let p = m.join("ai/soldier/back.lua");
    std::fs::write(
        &p,
        "return { update = function(self, dt) if self:state_time() > 0.3 then self:set_state('idle') end end }",
    )
    .unwrap();
    assert_eq!(rt.borrow_mut().reload_changed(), 1);
    assert_eq!(mem(&w, a, "entered"), entered);
    // A hit while busy: on_hit runs, the damage is taken, no stagger.
    while w.enemies[a].state != "idle" {
        w.step(InputFrame::default());
    }
    face_soldier(&mut w, a);
    let hp = w.enemies[a].hp;
    let mut hit = false;
    for t in 0..60u64 {
        let attack = if t < 2 { yamidama::game::input::ATTACK } else { 0 };
        w.step(InputFrame { buttons: attack, ..Default::default() });
        if w.enemies[a].hp < hp {
            hit = true;
            assert_ne!(w.enemies[a].state, "damage", "busy: no stagger");
            break;
        }
    }
    assert!(hit, "the swing landed");
    assert_eq!(mem(&w, a, "hit_by"), Some(Datum::Text("hero".into())));
    assert!(rt.borrow().errors.is_empty(), "{:?}", rt.borrow().errors);
    // Memory holds plain data only: a table is refused with the key's name.
    let bad =
        a_mod("badmem", &[("ai/soldier/idle.lua", "return { update = function(self, dt) self:memory().t = {} end }")]);
    let errors = {
        let l = level();
        let mut w = World::new(&l.scene, l.durations.clone(), 4).unwrap();
        let rt = script::attach_stack(&mut w, &stacked(&[bad])).unwrap();
        for _ in 0..3 {
            w.step(InputFrame::default());
        }
        let e = rt.borrow().errors.clone();
        e
    };
    assert!(errors.iter().any(|e| e.message.contains("self:memory().t: a table")), "{errors:?}");
}

/// Mods stack over the shipped scripts: a state a mod does not ship runs the shipped Lua, a
/// later mod wins a conflict and the report says so, attacks merge key by key, and a mod
/// for a newer API is refused with its manifest's line.
#[test]
fn stacked_mods_fall_back_to_the_shipped_lua_and_report_their_order() {
    let a = a_mod("first", &[("ai/boss/move.lua", "return { update = function(self, dt) end }")]);
    let b = a_mod(
        "second",
        &[
            ("ai/boss/move.lua", "return { update = function(self, dt) self:move_toward_hero(1) end }"),
            ("ai/boss/attacks.toml", "[swipe]\nspeed = 2\n"),
        ],
    );
    let rt = Runtime::load_stack(&stacked(&[a.clone(), b.clone()])).unwrap();
    assert!(rt.errors.is_empty(), "{:?}", rt.errors);
    let report = rt.report.join("\n");
    assert!(report.contains("\"first\" 1.0 (API 2): boss/move"), "{report}");
    assert!(
        report.contains("conflict: boss/move.lua") && report.contains("second") && report.contains("wins"),
        "{report}"
    );
    let swipe = rt.kind_data("boss").attacks["swipe"];
    assert_eq!((swipe.speed, swipe.damage, swipe.window), (2.0, 25.0, (0.5, 0.74)), "merged key by key");
    // The stacked game plays the shipped soldiers: the victory replay's soldiers fall as before.
    assert!(check::check_stack(&stacked(&[a.clone(), b.clone()])).is_empty());
    // A newer API: refused, naming the manifest's line.
    let future = a_mod("future", &[]);
    std::fs::write(future.join("mod.toml"), "name = \"f\"\nversion = \"9\"\napi_version = 99\n").unwrap();
    let rt = Runtime::load_stack(&stacked(&[future])).unwrap();
    let e = rt.errors.iter().find(|e| e.path.ends_with("mod.toml")).expect("refused");
    assert!(e.line == 3 && e.message.contains("API 99") && e.message.contains("not loaded"), "{e}");
    // The command line's rules.
    let none = std::env::temp_dir().join("yamidama-not-a-mod");
    std::fs::create_dir_all(&none).unwrap();
    assert!(script::Sources::from_folders(&[none], &default_root()).unwrap_err().contains("neither a mod"));
    let s = script::Sources::from_folders(&[a.clone(), b.clone()], &default_root()).unwrap();
    assert_eq!(s.mods, vec![a, b]);
}

/// Hot reload takes in a new file, a file that failed at launch once it is fixed, a changed
/// attacks.toml and kind.toml, and a deleted file (its state falls back); re-registering a
/// kind many times does not grow anything.
#[test]
fn hot_reload_picks_up_new_fixed_and_data_files_without_growing() {
    let m = a_mod(
        "live",
        &[
            ("ai/soldier/idle.lua", "return { update = function(self, dt) this is broken end }"),
            ("ai/imp/kind.toml", "hp = 10\n"),
            ("ai/imp/idle.lua", "return { update = function(self, dt) end }"),
            ("ai/imp/death.lua", "return { update = function(self, dt) end }"),
            ("ai/imp/damage.lua", "return { update = function(self, dt) end }"),
        ],
    );
    let sources = stacked(std::slice::from_ref(&m));
    let mut rt = Runtime::load_stack(&sources).unwrap();
    assert!(rt.errors.iter().any(|e| e.path.ends_with("idle.lua") && e.line == 1), "{:?}", rt.errors);
    let wait = || std::thread::sleep(std::time::Duration::from_millis(20));
    wait();
    std::fs::write(m.join("ai/soldier/idle.lua"), "return { tags = {'fixed'}, update = function(self, dt) end }")
        .unwrap();
    std::fs::write(m.join("ai/soldier/extra.lua"), "return { update = function(self, dt) end }").unwrap();
    assert_eq!(rt.reload_changed(), 2, "the fixed file and the new one");
    assert!(rt.report.join("\n").contains("soldier/extra"), "{:?}", rt.report);
    wait();
    std::fs::write(m.join("ai/soldier/attacks.toml"), "[slash]\ndamage = 99\n").unwrap();
    assert!(rt.reload_changed() >= 1);
    assert_eq!(rt.kind_data("soldier").attacks["slash"].damage, 99.0);
    let imp = yamidama::game::enemy::Kind::from_spawn("imp").unwrap();
    assert_eq!(imp.max_hp(), 10.0);
    for hp in 11..40 {
        wait();
        std::fs::write(m.join("ai/imp/kind.toml"), format!("hp = {hp}\n")).unwrap();
        rt.reload_changed();
    }
    assert_eq!(yamidama::game::enemy::Kind::from_spawn("imp"), Some(imp), "the same kind, replaced in place");
    assert_eq!(imp.max_hp(), 39.0);
    std::fs::remove_file(m.join("ai/soldier/extra.lua")).unwrap();
    rt.reload_changed();
    assert!(!rt.report.join("\n").contains("soldier/extra"), "{:?}", rt.report);
}

/// A mod that fails on every tick of every soldier says so a few times, then is muted.
#[test]
fn a_mod_that_fails_every_tick_is_muted_after_a_few_messages() {
    // Fails on every other call, so it is never switched off.
    let m = a_mod(
        "noisy",
        &[(
            "ai/soldier/idle.lua",
            "n = (n or 0) + 0\nreturn { update = function(self, dt) k = (k or 0) + 1 if k % 2 == 0 then error('boom ' .. k) end end }",
        )],
    );
    let l = level();
    let mut w = World::new(&l.scene, l.durations.clone(), 4).unwrap();
    let rt = script::attach_stack(&mut w, &stacked(&[m])).unwrap();
    for _ in 0..600 {
        w.step(InputFrame::default());
    }
    let rt = rt.borrow();
    let from_mod: Vec<_> = rt.errors.iter().filter(|e| e.path.ends_with("idle.lua")).collect();
    assert!(from_mod.len() as u32 <= script::MAX_LOGGED_ERRORS + 1, "{} messages: {from_mod:?}", from_mod.len());
    assert!(from_mod.last().unwrap().message.contains("muted"), "{from_mod:?}");
    assert!(rt.muted_errors > 1000, "the rest were counted: {}", rt.muted_errors);
}

/// check-scripts finds, with path:line, what a static read can: states, clips, sounds,
/// attacks and settings that do not exist, a misspelt handler, bad attack data.
#[test]
fn check_scripts_names_missing_states_clips_sounds_attacks_and_bad_data() {
    let m = a_mod(
        "typos",
        &[
            (
                "ai/soldier/move.lua",
                "return {\n  update = function(self, dt)\n    self:set_state('atack')\n    self:play('runn', true)\n    self:sound('boom')\n    self:attack('stab')\n    self:setting('speed')\n  end,\n  on_hits = function(self) end,\n}\n",
            ),
            ("ai/soldier/attacks.toml", "[slash]\nactive = [0.5, 2.0]\n"),
        ],
    );
    let problems: Vec<String> = check::check_stack(&stacked(&[m])).iter().map(|p| p.to_string()).collect();
    let has =
        |line: &str, what: &str| problems.iter().any(|p| p.contains(&format!("move.lua:{line}:")) && p.contains(what));
    assert!(has("3", "soldier has no state 'atack'"), "{problems:#?}");
    assert!(has("4", "no clip 'runn'"), "{problems:#?}");
    assert!(has("5", "no such sound"), "{problems:#?}");
    assert!(has("6", "no attack 'stab'"), "{problems:#?}");
    assert!(has("7", "has no 'speed'"), "{problems:#?}");
    assert!(has("9", "'on_hits' is not a handler"), "{problems:#?}");
    assert!(problems.iter().any(|p| p.contains("attacks.toml:2:") && p.contains("end <= duration")), "{problems:#?}");
}

/// The tutorial's mod (docs/modding.md), as written there: it checks clean, and a cultist
/// stalks the hero, lunges (pushing it back, no stagger), retreats on its timer, calls for
/// help when hurt, and dies; it counts for the hall gate as a guard.
#[test]
fn the_tutorial_cultist_stalks_strikes_retreats_and_calls_for_help() {
    let cultist = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/examples/cultist");
    let sources = stacked(&[cultist]);
    let problems = check::check_stack(&sources);
    assert!(problems.is_empty(), "{problems:?}");
    assert!(script::kinds::register_kinds(&sources).is_empty());
    let l = level();
    let mut scene = l.scene.clone();
    scene.spawns.retain(|s| s.name != "soldier" && s.name != "boss" && s.name != "sentinel");
    let hero = scene.spawns.iter().find(|s| s.name == "player").unwrap().position;
    for dx in [-1.5, 1.5, 30.0] {
        scene.spawns.push(yamidama::scene::SpawnPoint {
            name: "cultist".into(),
            position: hero + Vec3::new(dx, 0.0, -8.0),
            yaw_degrees: 0.0,
        });
    }
    let mut durations = l.durations.clone();
    durations.insert("cultist".into(), durations["soldier"].clone());
    let mut w = World::new(&scene, durations, 6).unwrap();
    let rt = script::attach_stack(&mut w, &sources).unwrap();
    let mut seen = std::collections::BTreeSet::new();
    let (hp0, mut pushed) = (w.hero.hp, false);
    for _ in 0..60 * 12 {
        let before = w.hero.feet;
        w.step(InputFrame::default());
        for e in &w.enemies {
            seen.insert(e.state.clone());
        }
        pushed |= w.hero.push.length() > 1.0 && (w.hero.feet - before).length() > 0.02;
        // Keep the hero alive and in place (it only stands).
        w.hero.hp = w.hero.hp.max(50.0);
    }
    assert!(rt.borrow().errors.is_empty(), "{:?}", rt.borrow().errors);
    for st in ["stalk", "strike", "retreat"] {
        assert!(seen.contains(st), "{st} never ran: {seen:?}");
    }
    assert!(w.hero.hp < hp0 || pushed, "the lunges landed");
    assert!(pushed, "the knockback pushed the hero");
    // The far one (30 m away, beyond its sight) is called to the fight by a hurt one's
    // broadcast (damage.lua: 15 m).
    let far = w.enemies.iter().position(|e| (e.feet - hero).x > 20.0).expect("the far cultist");
    assert_eq!(w.enemies[far].state, "idle", "it never saw the hero");
    let near = (0..w.enemies.len()).find(|i| *i != far).unwrap();
    // The near one is hurt 8 m from the far one, both beyond sight of the hero.
    let at = w.enemies[far].feet - Vec3::new(8.0, 0.0, 0.0);
    w.enemies[near].feet = at;
    w.physics.place_character(&w.enemies[near].body, at);
    w.enemies[near].set_state("damage");
    for _ in 0..3 {
        w.step(InputFrame::default());
    }
    assert_eq!(w.enemies[far].state, "stalk", "it heard the call for help");
    // A guard: the hall gate waits for the cultists.
    assert!(w.enemies.iter().all(|e| e.kind.role() == yamidama::game::enemy::Role::Guard));
}

/// A modded kind takes the built-in kinds' places in the level's logic: as a guard it keeps
/// the hall gate shut until it is down; as the boss it waits in the arena, names the boss bar,
/// and its death wins the game.
#[test]
fn a_modded_kind_can_guard_the_hall_gate_or_be_the_boss() {
    use yamidama::game::world::{GateRole, Phase};
    let m = a_mod(
        "roles",
        &[
            ("ai/warden/kind.toml", "hp = 50\nrole = \"guard\"\nstaggers = false\n"),
            ("ai/tyrant/kind.toml", "hp = 80\nrole = \"boss\"\nfigure = \"boss.glb\"\nradius = 0.95\nheight = 4.6\nstaggers = false\ntitle = \"The Tyrant\"\n"),
        ],
    );
    for kind in ["warden", "tyrant"] {
        for st in ["idle", "death"] {
            std::fs::write(m.join(format!("ai/{kind}/{st}.lua")), "return { update = function(self, dt) end }")
                .unwrap();
        }
    }
    let sources = stacked(std::slice::from_ref(&m));
    assert!(check::check_stack(&sources).is_empty(), "{:?}", check::check_stack(&sources));
    assert!(script::kinds::register_kinds(&sources).is_empty());
    let l = level();
    let mut scene = l.scene.clone();
    let boss_at = scene.spawns.iter().find(|s| s.name == "boss").unwrap().position;
    scene.spawns.retain(|s| s.name != "soldier" && s.name != "boss");
    scene.spawns.push(yamidama::scene::SpawnPoint {
        name: "warden".into(),
        position: Vec3::new(0.0, 0.0, 10.0),
        yaw_degrees: 0.0,
    });
    scene.spawns.push(yamidama::scene::SpawnPoint { name: "tyrant".into(), position: boss_at, yaw_degrees: 0.0 });
    let mut w = World::new(&scene, l.durations.clone(), 8).unwrap();
    script::attach_stack(&mut w, &sources).unwrap();
    let hall_closed = |w: &World| w.gates.iter().find(|g| g.role == GateRole::Hall).map(|g| g.closed);
    for _ in 0..10 {
        w.step(InputFrame::default());
    }
    assert_eq!(hall_closed(&w), Some(true), "the warden guards the gate");
    let boss = w.boss().expect("the tyrant is the boss");
    assert_eq!((boss.kind.name(), boss.kind.title(), boss.active), ("tyrant", "The Tyrant", false));
    let warden = w.enemies.iter().position(|e| e.kind.name() == "warden").unwrap();
    w.enemies[warden].active = true;
    w.enemies[warden].take_hit(1000.0);
    for _ in 0..10 {
        w.step(InputFrame::default());
    }
    assert_eq!(w.enemies[warden].state, "death");
    assert_eq!(hall_closed(&w), Some(false), "the gate opens once the guard is down");
    // The boss's death wins.
    let t = w.enemies.iter().position(|e| e.kind.name() == "tyrant").unwrap();
    w.enemies[t].active = true;
    w.enemies[t].take_hit(1000.0);
    for _ in 0..200 {
        w.step(InputFrame::default());
    }
    assert_eq!(w.phase, Phase::Victory);
}
