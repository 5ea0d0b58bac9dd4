//! The game as a player meets it, decided by replays of the autopilots on the fixed tick: the
//! skilled player (parries, blocks, rolls, locks on) wins on several seeds in a run of three
//! to six minutes; a hero who never rolls nor blocks dies to the sentinel and, from the
//! checkpoint, to the boss; one who only holds the shield loses to the boss's unblockable
//! blows; a death in the boss fight starts the fight again at the checkpoint. And the pieces:
//! the shield against a soldier's slash (block, parry, chip damage), poise, hit-stop.

use glam::Vec3;
use yamidama::game::enemy::{Kind, Role};
use yamidama::game::hero::{self, HeroState};
use yamidama::game::input::{self, InputFrame, Replay};
use yamidama::game::level::{default_scene, Level};
use yamidama::game::replay::{self, Autopilot, Outcome};
use yamidama::game::world::{GameEvent, Phase, World};

fn level() -> Level {
    Level::load(&default_scene()).expect("the fortress loads")
}

fn world(l: &Level, seed: u64, drop: &[&str]) -> World {
    let mut scene = l.scene.clone();
    scene.spawns.retain(|s| !drop.contains(&s.name.as_str()));
    World::new(&scene, l.durations.clone(), seed).expect("a world")
}

/// Plays `pilot` for at most `seconds`, calling `watch` after every tick; the outcome.
fn play(w: &mut World, pilot: &mut Autopilot, seconds: f32, mut watch: impl FnMut(&World)) -> Outcome {
    while (w.tick as f32) < seconds * 60.0 && !w.over() {
        let i = pilot.next(w);
        w.step(i);
        watch(w);
        w.events.clear();
    }
    replay::outcome(w)
}

#[test]
fn the_skilled_player_wins_on_five_seeds_in_three_to_six_minutes() {
    let l = level();
    // The built-in brains play the shipped scripts to the tick (tests/scripts.rs), and are
    // several times faster in a debug build: two seeds at a time on the two cores.
    let outcomes: Vec<(u64, Outcome, u32)> = std::thread::scope(|s| {
        let runs: Vec<_> = (1..=5u64)
            .map(|seed| {
                let l = &l;
                s.spawn(move || {
                    let mut w = world(l, seed, &[]);
                    let mut attackers = 0;
                    let out = play(&mut w, &mut Autopilot::skilled(), 420.0, |w| {
                        let n = w.enemies.iter().filter(|e| e.kind == Kind::Soldier && e.attacking()).count();
                        attackers = attackers.max(n as u32);
                    });
                    (seed, out, attackers)
                })
            })
            .collect();
        runs.into_iter().map(|r| r.join().unwrap()).collect()
    });
    for (seed, out, attackers) in &outcomes {
        eprintln!("seed {seed}: {out} (soldiers swinging at once: at most {attackers})");
        assert_eq!(out.result, "victory", "seed {seed}: {out}");
        assert!((180.0..=360.0).contains(&out.seconds), "seed {seed}: a run of {:.0} s", out.seconds);
        assert!(*attackers <= 2, "seed {seed}: {attackers} soldiers swung at once (the melee budget is 2)");
    }
}

#[test]
fn a_reckless_hero_dies_to_the_sentinel() {
    let l = level();
    // The hall emptied: the first fight is the sentinel's.
    let mut w = world(&l, 3, &["soldier"]);
    let mut killer = None;
    let out = play(&mut w, &mut Autopilot::by_name("reckless").unwrap(), 300.0, |w| {
        if !w.hero.alive() && killer.is_none() {
            killer = w.enemies.iter().find(|e| e.alive() && e.kind.role() == Role::Gatekeeper).map(|e| e.hp);
        }
    });
    assert_eq!(out.result, "death", "{out}");
    let hp = killer.expect("the sentinel stood when the hero fell");
    assert!(hp > 0.0 && w.phase == Phase::Death);
    // The control: the skilled player gets past it.
    let mut w = world(&l, 3, &["soldier"]);
    play(&mut w, &mut Autopilot::skilled(), 300.0, |_| {});
    assert!(w.enemies.iter().filter(|e| e.kind.role() == Role::Gatekeeper).all(|e| !e.alive()), "the sentinel fell");
}

#[test]
fn from_the_checkpoint_a_reckless_hero_dies_to_the_boss_and_the_fight_starts_again() {
    let l = level();
    let mut w = world(&l, 4, &[]);
    w.start_at_checkpoint().unwrap();
    let start = w.hero.feet;
    let max = Kind::Boss.max_hp();
    let mut restarted = None;
    let mut fell = 0;
    play(&mut w, &mut Autopilot::by_name("reckless").unwrap(), 240.0, |w| {
        fell += w.events.iter().filter(|e| matches!(e, GameEvent::HeroFell)).count();
        if restarted.is_none() && w.events.iter().any(|e| matches!(e, GameEvent::RestartedAtCheckpoint)) {
            restarted = Some((w.hero.feet, w.hero.hp, w.boss().map(|b| (b.hp, b.feet, b.home)), w.phase));
        }
    });
    assert!(w.deaths >= 1 && fell >= 1, "the boss killed the reckless hero ({} deaths)", w.deaths);
    assert!(!w.over(), "a death in the boss fight is not the end");
    let (feet, hp, boss, phase) = restarted.expect("the fight started again");
    assert!(feet.distance(start) < 0.01 && hp == hero::MAX_HP, "back at the checkpoint, whole: {feet:?} {hp}");
    let (boss_hp, boss_feet, home) = boss.unwrap();
    assert!(boss_hp == max && boss_feet.distance(home) < 0.01, "the boss is whole and at home again");
    assert_eq!(phase, Phase::BossFight);
}

#[test]
fn a_hero_who_only_holds_the_shield_loses_to_the_unblockable_blows() {
    let l = level();
    let mut w = world(&l, 6, &[]);
    w.start_at_checkpoint().unwrap();
    let (mut blocked, mut hit) = (0, 0);
    play(&mut w, &mut Autopilot::turtle(), 180.0, |w| {
        for e in &w.events {
            match e {
                GameEvent::Blocked(_) | GameEvent::Parried(_) => blocked += 1,
                GameEvent::HeroHit => hit += 1,
                _ => {}
            }
        }
    });
    assert!(w.deaths >= 1, "behind its shield the hero still fell to the boss");
    assert!(hit >= 3 && blocked == 0, "the boss's blows went through the shield: {hit} hits, {blocked} blocked");
}

/// One soldier 1.4 m in front of the hero, the others asleep; `react(w, seconds into its
/// slash)` gives the hero's input.
fn against_a_slash(react: impl Fn(f32) -> u16) -> World {
    let l = level();
    let mut w = world(&l, 5, &["sentinel"]);
    let hero_at = w.hero.feet;
    let soldier = w.enemies.iter().position(|e| e.kind == Kind::Soldier).unwrap();
    for (k, e) in w.enemies.iter_mut().enumerate() {
        e.active = k == soldier;
    }
    let e = &mut w.enemies[soldier];
    e.feet = hero_at + Vec3::new(0.0, 0.0, -1.4);
    e.home = e.feet;
    w.physics.place_character(&w.enemies[soldier].body, hero_at + Vec3::new(0.0, 0.0, -1.4));
    w.physics.step();
    // Face the soldier (the hero spawns facing -Z, towards the hall).
    w.hero.yaw = std::f32::consts::PI;
    let mut started = None;
    for _ in 0..150 {
        let e = &w.enemies[soldier];
        if e.state == "attack" && started.is_none() {
            started = Some(w.tick);
        }
        let since = started.map_or(-1.0, |s| (w.tick - s) as f32 / 60.0);
        w.step(InputFrame { buttons: react(since), ..Default::default() });
        if since > 1.2 {
            break;
        }
    }
    assert!(started.is_some(), "the soldier attacked");
    w
}

#[test]
fn the_shield_blocks_with_chip_damage_and_stamina_and_parries_in_its_first_moment() {
    // Raised well before the blow: a block. The slash (15) lets 15% through and costs 2.2
    // stamina a point of damage.
    let w = against_a_slash(|s| if s > 0.0 { input::BLOCK } else { 0 });
    let chip = 15.0 * hero::BLOCK_CHIP;
    assert!((w.hero.hp - (hero::MAX_HP - chip)).abs() < 1e-3, "blocked: hp {}", w.hero.hp);
    assert!(w.hero.stamina < hero::MAX_STAMINA - 15.0 * hero::BLOCK_STAMINA_PER_DAMAGE + 10.0);
    // Raised just before the window opens (0.45 s): a parry. No damage, no stamina.
    let w = against_a_slash(|s| if s > 0.38 { input::BLOCK } else { 0 });
    assert_eq!(w.hero.hp, hero::MAX_HP, "parried: no damage");
    // Without the shield: the full blow.
    let w = against_a_slash(|_| 0);
    assert_eq!(w.hero.hp, hero::MAX_HP - 15.0);
}

#[test]
fn a_parried_soldier_reels_and_the_hero_takes_nothing() {
    let l = level();
    let mut w = world(&l, 5, &["sentinel"]);
    let i = w.enemies.iter().position(|e| e.kind == Kind::Soldier).unwrap();
    let mut parried_state = None;
    let mut raised_at = None;
    for k in 0..400 {
        // Stand by the soldier and raise the shield as its blade comes.
        let e = &w.enemies[i];
        let lead = e.attack.as_ref().map(|a| a.def.window.0 - a.t);
        let block = lead.is_some_and(|l| l < 0.1) || raised_at.is_some_and(|r: u64| w.tick - r < 30);
        if block && raised_at.is_none() {
            raised_at = Some(w.tick);
        }
        if k == 0 {
            w.hero.feet = e.feet + Vec3::new(0.0, 0.0, 1.4);
            w.hero.yaw = std::f32::consts::PI;
            let at = w.hero.feet;
            w.place_hero(at);
        }
        let before = w.events.len();
        w.step(InputFrame { buttons: if block { input::BLOCK } else { 0 }, ..Default::default() });
        if w.events[before..].iter().any(|e| matches!(e, GameEvent::Parried(_))) {
            parried_state = Some(w.enemies[i].state.clone());
            break;
        }
        if !block {
            raised_at = None;
        }
    }
    assert_eq!(parried_state.as_deref(), Some("damage"), "a parried soldier reels");
    assert_eq!(w.hero.hp, hero::MAX_HP);
}

#[test]
fn poise_takes_two_light_blows_to_break_and_a_heavy_one_breaks_it() {
    let l = level();
    let mut w = world(&l, 5, &[]);
    let s = w.enemies.iter().position(|e| e.kind == Kind::Soldier).unwrap();
    let e = &mut w.enemies[s];
    assert!(e.take_blow(20.0, 20.0));
    assert!(e.next_state().is_none(), "one light blow: no stagger");
    assert!(e.take_blow(20.0, 20.0));
    assert_eq!(e.next_state().as_deref(), Some("damage"), "the second breaks its poise");
    assert!(e.take_blow(1.0, 57.0));
    assert_eq!(e.next_state().as_deref(), Some("damage"), "a heavy blow breaks a whole poise");
    // Poise comes back after a pause without hits.
    assert!(e.take_blow(1.0, 20.0));
    e.recover_poise(3.0);
    assert!(e.take_blow(1.0, 20.0));
    assert!(e.next_state().is_none(), "poise recovered");
    // The boss never reels from hits.
    let b = w.enemies.iter_mut().find(|e| e.kind == Kind::Boss).unwrap();
    b.active = true;
    assert!(b.take_blow(50.0, 1000.0) && b.next_state().is_none());
}

#[test]
fn a_landed_blow_stops_both_for_a_moment_and_presses_made_then_are_kept() {
    let mut h = hero::Hero::new(Vec3::ZERO, 0.0);
    h.hitstop = 3;
    let press = InputFrame { buttons: input::ATTACK, ..Default::default() };
    h.update(1.0 / 60.0, &press, input::ATTACK, 0.0, None);
    assert_eq!(h.state, HeroState::Free, "frozen");
    for _ in 0..2 {
        h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0, None);
    }
    h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0, None);
    assert!(h.attacking(), "the press made during the hit-stop started the swing after it");
}

#[test]
fn a_replay_can_start_at_the_checkpoint_and_plays_back_the_same() {
    let l = level();
    let mut w = world(&l, 9, &[]);
    w.start_at_checkpoint().unwrap();
    let (mut rec, out) = replay::record(&mut w, &mut Autopilot::skilled(), 9, 60 * 40);
    rec.at_checkpoint = true;
    let text = rec.to_text();
    assert!(text.contains("\nstart checkpoint\n"));
    let back = Replay::parse(&text, "checkpoint.replay").unwrap();
    let mut again = world(&l, back.seed, &[]);
    replay::prepare(&mut again, &back).unwrap();
    assert_eq!(replay::play(&mut again, &back, |_| {}), out);
    assert_eq!(again.hero.feet, w.hero.feet);
    assert_eq!(again.phase, Phase::BossFight);
    let bad = text.replace("start checkpoint", "start hall");
    let e = Replay::parse(&bad, "bad.replay").unwrap_err();
    assert!(e.to_string().contains("the only start is 'checkpoint'"), "{e}");
}
