//! The AI trials: committed replays on small scenes (assets/scenes/trial_*.toml) that show
//! what the shipped soldiers do with sight, paths and tokens, each checked tick by tick, and
//! each beside a control (a mod that takes the feature away) showing the check can fail.
//!
//! - trial_pillar: a soldier hidden behind a pillar hears its comrade's shout and goes round
//!   the pillar to the hero (a straight chase stays stuck behind it).
//! - trial_wall: a soldier 6 m from the hero with the keep's wall between them does not notice
//!   it, and does once the hero steps through the door (one that needs no sight would).
//! - trial_turns: six soldiers around the hero, never more than the melee budget swinging at
//!   once, the others circling (with a budget of six, more swing at once).

use std::path::{Path, PathBuf};

use glam::Vec3;
use yamidama::app::replay::scene_of;
use yamidama::game::input::Replay;
use yamidama::game::level::{default_scene, Level};
use yamidama::game::world::World;
use yamidama::script::{self, default_root, Sources};

fn replay(name: &str) -> Replay {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/replays").join(name);
    Replay::load(&p).unwrap()
}

/// A mod folder (with a mod.toml) holding `files` (path under the mod, text).
fn a_mod(tag: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("yamidama-trial-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("mod.toml"), format!("name = \"{tag}\"\nversion = \"1\"\napi_version = 3\n")).unwrap();
    for (rel, text) in files {
        let p = dir.join(rel);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    dir
}

/// Plays `rec` on its scene with the shipped scripts and `mods` stacked over them, calling
/// `each` after every tick; no script may fail.
fn play(rec: &Replay, mods: Vec<PathBuf>, mut each: impl FnMut(&World)) {
    let sources = Sources { root: default_root(), mods };
    let level = Level::load(&scene_of(None, Some(rec)).unwrap_or_else(default_scene)).unwrap();
    let mut w = World::new(&level.scene, level.durations.clone(), rec.seed).unwrap();
    assert!(w.nav.is_some(), "the trial's level has navigation");
    let rt = script::attach_stack(&mut w, &sources).unwrap();
    while w.tick < rec.end {
        w.step(rec.input_at(w.tick));
        each(&w);
        w.events.clear();
    }
    let errors = rt.borrow().errors.clone();
    assert!(errors.is_empty(), "{errors:?}");
}

/// The fortress from the arena's checkpoint with `mods`, the skilled autopilot playing, for
/// at most `ticks` (or the outcome); `each` after every tick.
fn play_live(mods: Vec<PathBuf>, ticks: u64, mut each: impl FnMut(&World)) {
    let sources = Sources { root: default_root(), mods };
    let level = Level::load(&default_scene()).unwrap();
    let mut w = World::new(&level.scene, level.durations.clone(), 7).unwrap();
    let rt = script::attach_stack(&mut w, &sources).unwrap();
    w.start_at_checkpoint().unwrap();
    let mut pilot = yamidama::game::replay::Autopilot::skilled();
    while w.tick < ticks && !w.over() {
        let i = pilot.next(&w);
        w.step(i);
        each(&w);
        w.events.clear();
    }
    let errors = rt.borrow().errors.clone();
    assert!(errors.is_empty(), "{errors:?}");
}

/// The closest the first soldier came to the hero over the trial, and the first tick it
/// was within `reach`.
fn closest_approach(rec: &Replay, mods: Vec<PathBuf>, reach: f32) -> (f32, Option<u64>, bool) {
    let mut closest = f32::INFINITY;
    let mut first = None;
    let mut went_round = false;
    play(rec, mods, |w| {
        let e = &w.enemies[0];
        let d = e.distance_to(w.hero.feet);
        closest = closest.min(d);
        if d < reach && first.is_none() {
            first = Some(w.tick);
        }
        // A path with a corner on the way: it is going round something.
        went_round |= e.path.len() >= 2;
    });
    (closest, first, went_round)
}

#[test]
fn a_soldier_goes_round_the_pillar_to_the_hero() {
    let rec = replay("trial_pillar.replay");
    let level = Level::load(&scene_of(None, Some(&rec)).unwrap()).unwrap();
    let w = World::new(&level.scene, level.durations.clone(), rec.seed).unwrap();
    // The premise: the pillar stands between them, for sight and for walking.
    let nav = w.nav.as_ref().unwrap();
    let (a, hero) = (w.enemies[0].feet, w.hero.feet);
    assert!(!nav.shape.clear_line(a + Vec3::Y * 1.6, hero + Vec3::Y * 1.4, &[true]));
    assert!(!nav.grid_for(0.38).unwrap().walkable_line(a, hero, &[true]));

    let (closest, reached, went_round) = closest_approach(&rec, Vec::new(), 2.0);
    assert!(went_round, "it followed a path with corners");
    let reached = reached.unwrap_or_else(|| panic!("it never came within 2 m (closest {closest:.2} m)"));
    assert!(reached < 6 * 60, "it took {:.1} s to reach the hero", reached as f32 / 60.0);

    // The control: chasing in a straight line, it stays behind the pillar.
    let straight = a_mod(
        "straight-chase",
        &[(
            "ai/soldier/move.lua",
            "return { enter = function(self) self:play('run', true) end,\n\
             update = function(self, dt) if self:distance_to_hero() > 1.5 then self:move_toward_hero(3.2) end end }",
        )],
    );
    let (closest, reached, _) = closest_approach(&rec, vec![straight], 2.0);
    assert!(
        reached.is_none(),
        "a straight chase reached the hero too (closest {closest:.2} m): the trial shows nothing"
    );
}

#[test]
fn a_soldier_does_not_see_through_the_wall_but_sees_through_the_door() {
    let rec = replay("trial_wall.replay");
    let noticed = |mods: Vec<PathBuf>| {
        let mut first = None;
        let mut hidden_until = 0;
        play(&rec, mods, |w| {
            let e = &w.enemies[0];
            // The hero is in the hall (behind the facade) until it steps out of the door.
            if w.hero.feet.z < -1.0 {
                hidden_until = w.tick;
                assert!(e.distance_to(w.hero.feet) < 9.0, "the hero is within the soldier's 9 m");
            }
            if e.state != "idle" && first.is_none() {
                first = Some(w.tick);
            }
        });
        (first, hidden_until)
    };
    let (first, hidden_until) = noticed(Vec::new());
    assert!(hidden_until > 5 * 60, "the hero stood behind the wall for {hidden_until} ticks");
    let first = first.expect("it noticed the hero once it came through the door");
    assert!(
        first > hidden_until,
        "it noticed at tick {first}, through the wall (the hero was hidden until {hidden_until})"
    );
    assert!(first < hidden_until + 2 * 60, "it took {} ticks after the hero showed itself", first - hidden_until);

    // The control: a guard that only measures distance notices at once.
    let blind = a_mod(
        "no-sight",
        &[(
            "ai/soldier/idle.lua",
            "return { update = function(self, dt) if self:distance_to_hero() < 9 then self:set_state('move') end end }",
        )],
    );
    let (first, hidden_until) = noticed(vec![blind]);
    assert!(first.is_some_and(|f| f < hidden_until), "without sight it should notice through the wall");
}

/// Per tick of the turns trial: how many soldiers had an attack running, and how many were
/// circling near the hero (within 4 m, moving, not attacking).
fn turns(mods: Vec<PathBuf>) -> (Vec<usize>, usize) {
    let rec = replay("trial_turns.replay");
    let mut attackers = Vec::new();
    let mut circling_ticks = 0;
    play(&rec, mods, |w| {
        if !w.hero.alive() {
            return;
        }
        let swinging = w.enemies.iter().filter(|e| e.alive() && e.attacking()).count();
        let circling = w
            .enemies
            .iter()
            .filter(|e| e.alive() && !e.attacking() && e.distance_to(w.hero.feet) < 4.0 && e.velocity.length() > 0.5)
            .count();
        if swinging == 2 && circling > 0 {
            circling_ticks += 1;
        }
        attackers.push(swinging);
    });
    (attackers, circling_ticks)
}

#[test]
fn soldiers_take_turns_within_the_token_budget_and_circle_while_they_wait() {
    let (attackers, circling) = turns(Vec::new());
    let most = attackers.iter().copied().max().unwrap_or(0);
    assert_eq!(most, 2, "the melee budget is 2: at most two swing at once, and two do");
    assert!(attackers.len() > 5 * 60, "the hero lived {} ticks", attackers.len());
    assert!(circling > 30, "others circled while two swung ({circling} ticks)");

    // The control: with a budget of six they crowd in.
    let crowd = a_mod("crowd", &[("ai/tokens.toml", "melee = 6\n")]);
    let (attackers, _) = turns(vec![crowd]);
    assert!(attackers.iter().any(|n| *n > 2), "with six tokens more than two should swing at once");
}

#[test]
fn reinforcements_spawn_within_their_slots_and_the_dead_are_carried_off() {
    // The example mod: the boss's roars spawn soldiers (4 slots), the dead despawn after 6 s.
    // Played live from the checkpoint by the skilled autopilot (a recording of the shipped
    // game would not fit a game with more soldiers in it).
    let example = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/examples/reinforcements");
    let (mut most, mut spawned_ids, mut carried_off) = (0, Vec::new(), 0);
    let mut gate_shut_in_fight = false;
    play_live(vec![example], 60 * 120, |w| {
        let live: Vec<_> = w.enemies.iter().filter(|e| e.spawn_slot.is_some() && !e.despawned).collect();
        most = most.max(live.len());
        for e in &live {
            if !spawned_ids.contains(&e.id) {
                spawned_ids.push(e.id);
                assert!(
                    e.feet.is_finite() && w.nav.as_ref().unwrap().grid_for(0.38).unwrap().standable_at(e.feet, &[])
                );
            }
        }
        carried_off = w.enemies.iter().filter(|e| e.spawn_slot.is_some() && e.despawned).count().max(carried_off);
        // Reinforcements are not the hall's guards: the hall gate stays open behind the hero.
        if w.phase == yamidama::game::world::Phase::BossFight {
            gate_shut_in_fight |= w.gates.iter().any(|g| g.role == yamidama::game::world::GateRole::Hall && g.closed);
        }
        // No spawned enemy shares an id with another in the game.
        let mut ids: Vec<u32> = w.enemies.iter().filter(|e| !e.despawned).map(|e| e.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), w.enemies.iter().filter(|e| !e.despawned).count());
    });
    assert!(spawned_ids.len() >= 2, "the boss's entrance spawns two soldiers ({spawned_ids:?})");
    assert!(most <= 4, "at most the four slots at once ({most})");
    assert!(!gate_shut_in_fight, "spawned guards shut the hall gate");
    // The autopilot kills what comes at it: the dead are carried off, freeing their slots.
    assert!(carried_off >= 1 || spawned_ids.len() <= 4, "slots were reused without despawning");
}

/// Runs the turns trial's scene for `ticks` with a mod whose soldier `move.lua` is `text`;
/// returns the script errors and the world (which must have survived).
fn hostile(tag: &str, files: &[(&str, &str)], ticks: u64) -> (Vec<script::ScriptError>, World) {
    let m = a_mod(tag, files);
    let sources = Sources { root: default_root(), mods: vec![m] };
    let (_, slots) = script::kinds::register_kinds_and_slots(&sources);
    let rec = replay("trial_turns.replay");
    let level = Level::load_with_spares(&scene_of(None, Some(&rec)).unwrap(), &slots).unwrap();
    let mut w = World::new(&level.scene, level.durations.clone(), 5).unwrap();
    let rt = script::attach_stack(&mut w, &sources).unwrap();
    let budget = rt.borrow().token_pools.get("melee").copied().unwrap_or(0) as usize;
    for _ in 0..ticks {
        w.step(rec.input_at(w.tick));
        w.events.clear();
        assert!(w.enemies.iter().all(|e| e.feet.is_finite() && e.hp.is_finite()));
        assert!(w.enemies.iter().filter(|e| e.attacking()).count() <= budget.max(2));
        assert!(w.enemies.len() <= 6 + slots.values().sum::<u32>() as usize, "the enemy list is bounded");
    }
    let errors = rt.borrow().errors.clone();
    (errors, w)
}

#[test]
fn the_new_calls_refuse_what_they_cannot_do_and_name_the_line() {
    let cases: &[(&str, &str, &str)] = &[
        ("spawn_nan", "game.spawn('soldier', 0/0, 0, 0)", "finite"),
        ("spawn_kind", "game.spawn('dragon', 0, 0, 16)", "no enemy kind 'dragon'"),
        ("nearby_inf", "self:nearby(math.huge)", "finite"),
        ("move_nan", "self:move_to(0/0, 0, 0, 3)", "finite"),
        ("send_table", "self:send(1, 'x', {})", "message data"),
        ("send_kind", "self:send_kind('nope', 'x')", "no enemy kind 'nope'"),
        ("flood", "for i = 1, 100 do self:broadcast('x', nil, 5) end", "more than 32 messages"),
        ("circle_inf", "self:circle_hero(2, math.huge)", "finite"),
        ("see_nan", "self:can_see(0/0, 1, 1)", "finite"),
        // Asking the world is charged to the call's budget: a loop of rays or paths ends.
        ("ray_loop", "for i = 1, 1000000 do self:can_see(0, 1, 16) end", "budget"),
        ("path_loop", "for i = 1, 1000000 do self:move_to(i % 7, 0, 16, 3) end", "budget"),
    ];
    for (tag, call, expect) in cases {
        let text = format!("return {{ update = function(self, dt)\n  {call}\nend }}");
        let (errors, _) = hostile(tag, &[("ai/soldier/move.lua", &text)], 90);
        let e = errors.iter().find(|e| e.message.contains(expect)).unwrap_or_else(|| panic!("{tag}: {errors:?}"));
        assert!(e.path.ends_with("ai/soldier/move.lua") && e.line == 2, "{tag}: {e}");
    }
}

#[test]
fn spawning_and_tokens_stay_bounded_under_a_storm_of_calls() {
    // Every soldier asks for 50 spawns and grabs and drops tokens a thousand times a tick.
    let storm = "return { update = function(self, dt)\n\
                 local x, y, z = self:position()\n\
                 for i = 1, 50 do local id, why = game.spawn('soldier', x, y, z + 1) end\n\
                 for i = 1, 1000 do self:take_token() self:release_token() end\n\
                 self:take_token()\n\
                 self:nearby(50)\n\
                 self:move_to_hero(3)\n\
                 end }";
    let (errors, w) = hostile(
        "storm",
        &[("ai/soldier/kind.toml", "token_pool = \"melee\"\nspawn_slots = 3\n"), ("ai/soldier/move.lua", storm)],
        120,
    );
    assert!(errors.is_empty(), "{errors:?}");
    let spawned = w.enemies.iter().filter(|e| e.spawn_slot.is_some() && !e.despawned).count();
    assert_eq!(spawned, 3, "the three slots fill, and no more");
    let (used, budget) = w.surroundings.tokens.usage("melee");
    assert!(used <= budget && budget == 2, "{used} of {budget} tokens held");
}

#[test]
fn a_token_given_back_mid_swing_stays_until_the_swing_ends() {
    // Every soldier swings and at once gives its token back: were the token free at once,
    // all six would swing together.
    let cheat = "return { enter = function(self) self:attack('slash') self:release_token() end,\n\
                 update = function(self, dt) if self:attack_done() then self:set_state('move') end end }";
    let (errors, _) = hostile("cheat", &[("ai/soldier/attack.lua", cheat)], 600);
    assert!(errors.is_empty(), "{errors:?}");
}

#[test]
fn a_loop_of_rays_is_charged_to_the_call_and_ends() {
    let m = a_mod(
        "rays",
        &[(
            "ai/soldier/move.lua",
            "return { update = function(self, dt)\n  for i = 1, 1000000 do self:can_see(0, 1, 16) end\nend }",
        )],
    );
    let sources = Sources { root: default_root(), mods: vec![m] };
    let rec = replay("trial_turns.replay");
    let level = Level::load(&scene_of(None, Some(&rec)).unwrap()).unwrap();
    let mut w = World::new(&level.scene, level.durations.clone(), 5).unwrap();
    let rt = script::attach_stack(&mut w, &sources).unwrap();
    let mut most = 0;
    for _ in 0..60 {
        w.step(rec.input_at(w.tick));
        most = most.max(w.surroundings.cost.rays);
    }
    // Six soldiers, each call out of budget after CALL_BUDGET / 200 rays (plus its looks).
    let per_call = script::CALL_BUDGET as u32 / 200 + 2;
    assert!(most > 0 && most <= 6 * per_call + 12, "{most} rays in one tick");
    assert!(rt.borrow().errors.iter().any(|e| e.message.contains("budget exceeded")));
}
