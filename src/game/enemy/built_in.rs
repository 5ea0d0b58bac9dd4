//! The built-in behaviour, in Rust: each shipped kind's states (`enter`, `update`, what a
//! state does with an event), written with only the calls a state script has, so the
//! shipped scripts replace it one for one.

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::Vec3;

use super::{Datum, Enemy, EnemyEvent, Kind, Message, Recipients, Senses, StateEvent};
use crate::game::hero::facing;
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;

/// The soldier's shout when it notices the hero: the others within this many metres come.
pub const ALERT_RADIUS: f32 = 10.0;
/// Seconds a chasing soldier goes on without seeing the hero before it gives up.
pub const LOST_AFTER: f32 = 5.0;

/// The built-in behaviour: each state's `enter`.
pub fn fallback_enter(e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng) {
    match (e.kind, e.state.as_str()) {
        (_, "idle") => e.play("idle", true),
        (Kind::Sentinel, "move") => e.play("walk", true),
        (_, "move") => e.play("run", true),
        (_, "back") => e.play("walk", true),
        (_, "damage") => e.play("hit", false),
        (_, "death") => {
            e.play("death", false);
            e.events.push(EnemyEvent::Sound(if e.kind == Kind::Boss { "boss_roar" } else { "death" }));
        }
        (Kind::Sentinel, "stagger") => e.play("stagger", false),
        (Kind::Sentinel, "recover") => e.play("idle", true),
        (Kind::Sentinel, "sweep") => {
            e.tags = Arc::new(["attack"]);
            let _ = e.start_attack("sweep");
        }
        (Kind::Sentinel, "cleave") | (Kind::Sentinel, "thrust") => {
            // Its heavy blows have armour: hits do not stop them (a parry does).
            e.tags = Arc::new(["attack", "busy"]);
            let name = if e.state == "cleave" { "cleave" } else { "thrust" };
            let _ = e.start_attack(name);
        }
        (Kind::Soldier, "attack") => {
            let _ = e.start_attack("slash");
        }
        (Kind::Soldier, "attack_break") => {
            e.play("idle", true);
            w.release_token(e);
            let pause = rng.range(0.5, 1.0);
            e.set_cooldown("break", pause);
        }
        (Kind::Boss, "start") | (Kind::Boss, "scream") => {
            e.play("scream", false);
            e.events.push(EnemyEvent::Sound("boss_roar"));
            e.events.push(EnemyEvent::Shake(0.35));
        }
        (Kind::Boss, "swipe_attack") => {
            e.tags = Arc::new(["attack", "busy"]);
            let _ = e.start_attack(if boss_enraged(e) { "swipe_fast" } else { "swipe" });
        }
        (Kind::Boss, "jump_attack") => {
            e.tags = Arc::new(["attack", "busy"]);
            let _ = e.start_attack("jump");
        }
        (Kind::Boss, "slam_attack") => {
            e.tags = Arc::new(["attack", "busy"]);
            let _ = e.start_attack("slam");
        }
        _ => {}
    }
}

/// The built-in behaviour: what a state does with an event (the soldier's idle hears an
/// alert).
pub fn fallback_event(e: &mut Enemy, _w: &mut Surroundings, _rng: &mut Rng, event: &StateEvent) {
    if let (Kind::Soldier, "idle", StateEvent::Event { name, .. }) = (e.kind, e.state.as_str(), event) {
        if name == "alert" {
            // Pass the shout on.
            e.outbox.push(Message { name: "alert".into(), data: None, to: Recipients::Nearby(ALERT_RADIUS) });
            e.set_state("move");
        }
    }
}

/// The built-in behaviour: each state's `update`.
// One arm per state, as a state script reads; guards in the patterns would hide the list.
#[allow(clippy::collapsible_match)]
pub fn fallback_update(e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, durations: &BTreeMap<String, f32>, dt: f32) {
    let s = w.hero;
    let d = e.distance_to(s.hero_feet);
    let t = e.state_time;
    match (e.kind, e.state.as_str()) {
        (Kind::Soldier, "idle") => {
            if s.hero_alive && d < 9.0 && w.sees_hero(e) {
                e.outbox.push(Message { name: "alert".into(), data: None, to: Recipients::Nearby(ALERT_RADIUS) });
                e.set_state("move");
            }
        }
        (Kind::Soldier, "move") => {
            let unseen = w.unseen_for(e);
            if !s.hero_alive
                || e.distance_to(e.home) > 14.0
                || d > 13.0
                || (unseen > LOST_AFTER && e.state_time > LOST_AFTER)
            {
                e.set_state("back");
            } else if d < 3.5 && e.token.is_none() && !(e.cooldown_ready("slash") && w.take_token(e)) {
                // Someone else's turn: wait at a distance, circling.
                w.circle_hero(e, 2.8, 1.8, dt);
            } else if d < 1.9 && e.cooldown_ready("slash") {
                e.set_state("attack");
            } else if d > 1.5 {
                w.move_to(e, s.hero_feet, 3.2, 1.2, dt);
            } else {
                e.turn_toward(s.hero_feet, 6.0, dt);
            }
        }
        (Kind::Soldier, "attack") => {
            if aim_until_done(e, s.hero_feet, 0.3, 5.0, dt) {
                e.set_cooldown("slash", 1.0);
                e.set_state("attack_break");
            }
        }
        (Kind::Soldier, "attack_break") => {
            if e.cooldown_ready("break") {
                e.set_state("move");
            }
        }
        (Kind::Soldier, "back") => {
            if s.hero_alive && d < 6.0 && w.sees_hero(e) {
                e.set_state("move");
            } else if e.distance_to(e.home) < 0.4 {
                e.turn_toward(e.home + facing(e.home_yaw), 4.0, dt);
                if t > 0.5 {
                    e.set_state("idle");
                }
            } else {
                let home = e.home;
                w.move_to(e, home, 2.4, 0.3, dt);
            }
        }
        (Kind::Soldier, "damage") => {
            if e.animation_done(durations) {
                e.set_state("move");
            }
        }
        (Kind::Sentinel, "idle") => {
            if s.hero_alive && d < 12.0 && w.sees_hero(e) {
                e.events.push(EnemyEvent::Sound("sentinel_roar"));
                e.events.push(EnemyEvent::Shake(0.2));
                e.set_state("move");
            }
        }
        (Kind::Sentinel, "move") => {
            if !s.hero_alive {
                e.play("idle", true);
                e.turn_toward(e.home + facing(e.home_yaw), 3.0, dt);
            } else if d < 2.6 && e.cooldown_ready("sweep") {
                e.set_state("sweep");
            } else if d < 3.0 && e.cooldown_ready("cleave") {
                e.set_state("cleave");
            } else if d > 4.5 && d < 9.0 && e.cooldown_ready("thrust") && rng.chance(0.03) {
                e.set_state("thrust");
            } else if d > 2.2 {
                let run = d > 7.0;
                e.play(if run { "run" } else { "walk" }, true);
                w.move_to(e, s.hero_feet, if run { 3.6 } else { 2.4 }, 1.8, dt);
            } else {
                e.play("walk", true);
                e.turn_toward(s.hero_feet, 4.0, dt);
            }
        }
        (Kind::Sentinel, "sweep") | (Kind::Sentinel, "cleave") | (Kind::Sentinel, "thrust") => {
            let (aim, cooldown) = match e.state.as_str() {
                "sweep" => (0.35, 2.2),
                "cleave" => (0.55, 5.0),
                _ => (0.4, 6.0),
            };
            if aim_until_done(e, s.hero_feet, aim, 5.0, dt) {
                let name = e.state.clone();
                e.set_cooldown(&name, cooldown);
                e.set_state("recover");
            }
        }
        (Kind::Sentinel, "recover") => {
            if t > 0.5 {
                e.set_state("move");
            }
        }
        (Kind::Sentinel, "damage") | (Kind::Sentinel, "stagger") => {
            if e.animation_done(durations) {
                e.set_state("move");
            }
        }
        (Kind::Boss, "start") => {
            e.turn_toward(s.hero_feet, 2.0, dt);
            if e.animation_done(durations) {
                e.set_state("idle");
            }
        }
        (Kind::Boss, "idle") => {
            e.turn_toward(s.hero_feet, 3.0, dt);
            if t > 0.6 && s.hero_alive {
                e.set_state("move");
            }
        }
        (Kind::Boss, "move") => {
            let rage = boss_enraged(e);
            if !s.hero_alive {
                e.set_state("idle");
            } else if boss_enrages(e) {
                // Half its health gone: the second phase, from this roar on.
                e.memory.insert("phase".into(), Datum::Int(2));
                e.set_state("scream");
            } else if let Some(next) = boss_punishes(e, s, d) {
                e.set_state(next);
            } else if rage && d < 5.0 && e.cooldown_ready("slam") {
                e.set_state("slam_attack");
            } else if d < 3.8 && e.cooldown_ready("swipe") {
                e.set_state("swipe_attack");
            } else if (6.0..16.0).contains(&d) && e.cooldown_ready("jump") && rng.chance(0.02) {
                e.set_state("jump_attack");
            } else if t > 3.0 && e.cooldown_ready("scream") && rng.chance(0.004) {
                e.set_state("scream");
            } else if d > 3.0 {
                // Faster in its second phase.
                let speed = match (d > 10.0, rage) {
                    (true, false) => 4.6,
                    (true, true) => 5.5,
                    (false, false) => 3.0,
                    (false, true) => 3.6,
                };
                w.move_to(e, s.hero_feet, speed, 2.5, dt);
                if d > 10.0 {
                    e.play("run", true);
                } else {
                    e.play("walk", true);
                }
            } else {
                e.turn_toward(s.hero_feet, 4.0, dt);
            }
        }
        (Kind::Boss, "swipe_attack") => {
            if aim_until_done(e, s.hero_feet, 0.4, 3.0, dt) {
                e.set_cooldown("swipe", if boss_enraged(e) { 1.0 } else { 1.4 });
                e.set_state("idle");
            }
        }
        (Kind::Boss, "jump_attack") => {
            if t < 0.35 {
                e.turn_toward(s.hero_feet, 6.0, dt);
            } else if e.leap.is_none() && t < 0.4 {
                // Take off towards where the hero stands now; land at 1.28 s.
                e.leap_to(s.hero_feet, 0.93, 2.6);
            }
            if !e.attacking() {
                e.set_cooldown("jump", if boss_enraged(e) { 5.0 } else { 7.0 });
                e.set_state("idle");
            }
        }
        (Kind::Boss, "slam_attack") => {
            if !e.attacking() {
                e.set_cooldown("slam", 6.0);
                e.set_state("idle");
            }
        }
        (Kind::Boss, "scream") => {
            if e.animation_done(durations) {
                e.set_cooldown("scream", 12.0);
                e.set_state("move");
            }
        }
        _ => {}
    }
}

/// An attack state's turn: it turns towards `target` at `rate` for the state's first `aim`
/// seconds; true once its attack is over (none running, or the one running done).
fn aim_until_done(e: &mut Enemy, target: Vec3, aim: f32, rate: f32, dt: f32) -> bool {
    if e.state_time < aim {
        e.turn_toward(target, rate, dt);
    }
    !e.attacking()
}

/// The boss is in its second phase (it roared at half health).
pub fn boss_enraged(e: &Enemy) -> bool {
    e.memory.get("phase") == Some(&Datum::Int(2))
}

/// The boss has fallen to half its health and not yet roared into its second phase.
fn boss_enrages(e: &Enemy) -> bool {
    !boss_enraged(e) && e.hp <= e.kind.max_hp() * 0.5
}

/// The boss reads the hero: a potion drunk in reach is answered by a swipe (close) or a
/// leap; a roll close by by a swipe whose blow comes after the roll's safe moment.
fn boss_punishes(e: &mut Enemy, s: Senses, d: f32) -> Option<&'static str> {
    if !s.hero_alive || !e.cooldown_ready("punish") {
        return None;
    }
    let next = match s.hero_state {
        "drink" if d < 4.0 => "swipe_attack",
        "drink" if d < 16.0 => "jump_attack",
        "roll" if d < 6.0 && e.cooldown_ready("swipe") => "swipe_attack",
        _ => return None,
    };
    e.set_cooldown("punish", 3.0);
    Some(next)
}
