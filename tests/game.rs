//! The game, headless and deterministic: routes, dodges, a boss fight, no falling out of the
//! level, replays that play back the same game. No GPU and no window.

use glam::{Vec2, Vec3};
use yamidama::game::enemy::Kind;
use yamidama::game::hero::HeroState;
use yamidama::game::input::{self, InputFrame, Replay};
use yamidama::game::level::{default_scene, Level};
use yamidama::game::replay::{self, stick_for, Autopilot};
use yamidama::game::rng::Rng;
use yamidama::game::world::{GateRole, Phase, World};

fn level() -> Level {
    Level::load(&default_scene()).expect("the fortress loads")
}

fn world(l: &Level, seed: u64) -> World {
    World::new(&l.scene, l.durations.clone(), seed).expect("a world")
}

/// A level without some spawns (the route test walks an empty fortress). The sentinel goes
/// with the soldiers: it shuts the arena's way while it stands.
fn without(l: &Level, name: &str) -> World {
    let mut scene = l.scene.clone();
    scene.spawns.retain(|s| s.name != name && !(name == "soldier" && s.name == "sentinel"));
    World::new(&scene, l.durations.clone(), 1).unwrap()
}

#[test]
fn the_hero_walks_from_the_spawn_to_the_boss_arena() {
    let l = level();
    let mut w = without(&l, "soldier");
    assert!(w.gates.iter().any(|g| g.role == GateRole::Hall) && w.gates.iter().any(|g| g.role == GateRole::Arena));
    let start = w.hero.feet;
    let mut pilot = Autopilot::new(false, false);
    let mut lowest = f32::INFINITY;
    while w.phase == Phase::Exploring && w.tick < 60 * 60 {
        let i = pilot.next(&w);
        w.step(i);
        lowest = lowest.min(w.hero.feet.y);
    }
    assert_eq!(w.phase, Phase::BossFight, "stuck at {:?} after {} s", w.hero.feet, w.seconds());
    assert!(w.hero.feet.y > 2.5, "up the stairs: {:?}", w.hero.feet);
    assert!(lowest > -0.3, "never sank through the floor: {lowest}");
    assert!(start.distance(w.hero.feet) > 90.0);
    // The arena gate drops behind the hero: walking back out is blocked.
    for _ in 0..150 {
        w.step(InputFrame::default());
    }
    let gate_z = -60.0;
    for _ in 0..300 {
        let i = InputFrame { movement: stick_for(Vec3::Z, w.camera.yaw), buttons: input::DASH, ..Default::default() };
        w.step(i);
        if w.hero.stamina < 1.0 {
            w.step(InputFrame::default());
        }
    }
    assert!(w.hero.feet.z < gate_z - 0.3, "the closed arena gate holds: {:?}", w.hero.feet);
}

#[test]
fn the_hall_gate_stays_shut_while_soldiers_live() {
    let l = level();
    let mut w = world(&l, 3);
    // Take the soldiers out of the fight (far away and asleep) but alive.
    for (k, e) in w.enemies.iter_mut().enumerate().filter(|(_, e)| e.kind == Kind::Soldier) {
        e.active = false;
        // Out of the way, by the hall's side walls.
        e.feet = Vec3::new(if k % 2 == 0 { -7.5 } else { 7.5 }, 0.0, -6.0 - 3.0 * k as f32);
        w.physics.place_character(&e.body, e.feet);
    }
    w.physics.step();
    let mut pilot = Autopilot::new(false, false);
    for _ in 0..60 * 30 {
        let i = pilot.next(&w);
        w.step(i);
    }
    assert!(w.hero.feet.z > -32.0, "the gate stops the hero: {:?}", w.hero.feet);
    assert!(w.hero.feet.z < -28.0, "it got to the gate: {:?}", w.hero.feet);
}

/// A soldier in front of the hero swings; returns the hero's HP after the swing, rolling
/// (away) `roll_at` seconds after the soldier starts its attack, or never.
fn soldier_swing(l: &Level, roll_at: Option<f32>) -> f32 {
    let mut w = world(l, 5);
    let hero = w.hero.feet;
    let soldier = w.enemies.iter().position(|e| e.kind == Kind::Soldier).unwrap();
    // Put one soldier 1.4 m in front of the hero, the others asleep.
    for (k, e) in w.enemies.iter_mut().enumerate() {
        e.active = k == soldier;
    }
    let e = &mut w.enemies[soldier];
    e.feet = hero + Vec3::new(0.0, 0.0, -1.4);
    e.home = e.feet;
    w.physics.place_character(&w.enemies[soldier].body, hero + Vec3::new(0.0, 0.0, -1.4));
    w.physics.step();
    let mut started = None;
    for _ in 0..120 {
        let e = &w.enemies[soldier];
        if e.state == "attack" && started.is_none() {
            started = Some(w.tick);
        }
        let since = started.map(|s| (w.tick - s) as f32 / 60.0);
        let roll = matches!((roll_at, since), (Some(r), Some(s)) if (s - r).abs() < 0.01);
        let i = if roll {
            InputFrame { movement: stick_for(Vec3::Z, w.camera.yaw), buttons: input::ROLL, ..Default::default() }
        } else {
            InputFrame::default()
        };
        w.step(i);
        if since.is_some_and(|s| s > 1.0) {
            break;
        }
    }
    assert!(started.is_some(), "the soldier attacked");
    w.hero.hp
}

#[test]
fn a_roll_dodges_a_hit_that_lands_without_it() {
    let l = level();
    let hit = soldier_swing(&l, None);
    assert!(hit < 100.0, "standing still, the slash lands: hp {hit}");
    // Rolling just before the hit window (0.45 s) makes the hero invulnerable through it.
    let dodged = soldier_swing(&l, Some(0.3));
    assert_eq!(dodged, 100.0, "the roll dodges");
}

#[test]
fn a_scripted_fight_kills_the_boss_and_wins() {
    let l = level();
    let mut w = world(&l, 11);
    let mut pilot = Autopilot::skilled();
    let (rec, out) = replay::record(&mut w, &mut pilot, 11, 60 * 60 * 7);
    assert_eq!(out.result, "victory", "{out} (hero at {:?}, boss hp {:?})", w.hero.feet, w.boss().map(|b| b.hp));
    assert!(w.enemies.iter().all(|e| !e.alive()));
    // The recording replays to the same game, to the tick.
    let mut again = world(&l, rec.seed);
    let back = Replay::parse(&rec.to_text(), "fight.replay").unwrap();
    let out2 = replay::play(&mut again, &back, |_| {});
    assert_eq!(out, out2);
    assert_eq!(again.hero.feet, w.hero.feet);
}

#[test]
fn the_same_seed_and_inputs_give_the_same_game() {
    let l = level();
    let run = |seed: u64| {
        let mut w = world(&l, seed);
        let mut rng = Rng::new(99);
        let mut trace = Vec::new();
        for k in 0..60 * 20 {
            let i = if k % 30 == 0 {
                InputFrame {
                    movement: Vec2::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0)),
                    look: Vec2::new(rng.range(-1.0, 1.0), 0.0),
                    buttons: (rng.next_u64() % 512) as u16,
                }
            } else {
                InputFrame { movement: Vec2::new(0.0, 1.0), ..Default::default() }
            };
            w.step(i);
            trace.push((w.hero.feet, w.hero.hp, w.enemies.iter().map(|e| (e.feet, e.hp)).collect::<Vec<_>>()));
        }
        trace
    };
    assert!(run(4) == run(4));
}

#[test]
fn falling_off_the_map_is_impossible() {
    let l = level();
    let mut w = without(&l, "soldier");
    let mut rng = Rng::new(2024);
    let mut input = InputFrame::default();
    for k in 0..60 * 90 {
        if k % 20 == 0 {
            let a = rng.range(0.0, std::f32::consts::TAU);
            let b = [0, input::DASH, input::ROLL, input::DASH | input::ROLL][(rng.next_u64() % 4) as usize];
            input = InputFrame {
                movement: Vec2::new(a.cos(), a.sin()),
                look: Vec2::new(rng.range(-1.0, 1.0), 0.0),
                buttons: b,
            };
        }
        w.step(input);
        let p = w.hero.feet;
        assert!(p.is_finite() && p.y > -0.3, "tick {k}: {p:?}");
        assert!(p.x.abs() < 40.0 && p.z < 40.0 && p.z > -100.0, "outside the fortress at {p:?}");
    }
}

#[test]
fn hostile_input_and_long_frames_keep_everything_finite() {
    let l = level();
    let mut w = world(&l, 8);
    for k in 0..600 {
        let v = [f32::NAN, f32::INFINITY, -1e30, 1e30][k % 4];
        w.step(InputFrame { movement: Vec2::new(v, -v), look: Vec2::new(v, v), buttons: u16::MAX });
        assert!(w.hero.feet.is_finite() && w.camera.eye.is_finite() && w.hero.hp.is_finite());
    }
    assert!(!matches!(w.hero.state, HeroState::Dead { .. }) || w.hero.hp == 0.0);
}

#[test]
fn the_boss_is_dangerous_to_a_hero_who_never_dodges() {
    let l = level();
    // Straight to the boss: no soldiers, no dodging.
    let mut w = without(&l, "soldier");
    let mut pilot = Autopilot::new(true, false);
    let mut lowest = f32::INFINITY;
    let mut hits = 0;
    while w.tick < 60 * 60 * 6 && !w.over() {
        let i = pilot.next(&w);
        w.step(i);
        if w.phase == Phase::BossFight {
            lowest = lowest.min(w.hero.hp);
            hits += w.events.iter().filter(|e| matches!(e, yamidama::game::world::GameEvent::HeroHit)).count();
        }
        w.events.clear();
    }
    eprintln!("{} (boss hits {hits}, lowest hp {lowest})", replay::outcome(&w));
    assert!(hits >= 2, "the boss landed {hits} hits");
}

#[test]
fn the_boss_leaps_and_the_camera_shakes_when_it_lands() {
    let l = level();
    let mut w = without(&l, "soldier");
    let mut pilot = Autopilot::new(false, false);
    while w.phase == Phase::Exploring && w.tick < 60 * 60 {
        let i = pilot.next(&w);
        w.step(i);
    }
    assert_eq!(w.phase, Phase::BossFight);
    // Stand 9 m from the boss (its leap range) and wait for the jump.
    let mut landed_trauma = 0.0f32;
    let mut leapt = false;
    for _ in 0..60 * 40 {
        let b = w.boss().unwrap();
        let (bf, d) = (b.feet, b.distance_to(w.hero.feet));
        leapt |= b.state == "jump_attack";
        let away = (w.hero.feet - bf).normalize_or_zero();
        let dir = if d < 8.0 {
            away
        } else if d > 10.0 {
            -away
        } else {
            Vec3::ZERO
        };
        let was_leaping = b.leap.is_some();
        w.step(InputFrame { movement: stick_for(dir, w.camera.yaw), ..Default::default() });
        if was_leaping && w.boss().unwrap().leap.is_none() {
            landed_trauma = w.camera.trauma;
            break;
        }
        if !w.hero.alive() {
            break;
        }
    }
    assert!(leapt, "the boss never chose its leap");
    assert!(landed_trauma > 0.5, "the landing shook the camera: trauma {landed_trauma}");
}

#[test]
fn dashing_and_rolling_into_a_wall_never_tunnel_through_it() {
    let l = level();
    let mut w = without(&l, "soldier");
    // The courtyard's west wall stands at x = -16; run and roll at it for 10 s.
    for k in 0..600 {
        let buttons = if k % 50 == 0 { input::ROLL } else { input::DASH };
        w.step(InputFrame { movement: stick_for(Vec3::NEG_X, w.camera.yaw), buttons, ..Default::default() });
        assert!(w.hero.feet.x > -16.0, "through the wall at tick {k}: {:?}", w.hero.feet);
    }
    assert!(w.hero.feet.x < -13.0, "it reached the wall: {:?}", w.hero.feet);
}
