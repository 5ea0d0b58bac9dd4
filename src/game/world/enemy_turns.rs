//! What the engine does around the enemies' turns: their clocks (state time, clip, cooldowns,
//! timers, the attack running), their transitions, despawning, the messages they send each
//! other, the enemies scripts spawn, and the attack tokens they hold.

use glam::Vec3;

use super::World;
use crate::game::enemy::{Brains, ClipLengths, Enemy, EnemyEvent, Recipients, StateEvent, MAX_INBOX};
use crate::game::hero::facing;
use crate::game::physics::Physics;
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;
use crate::game::tokens::IDLE_RELEASE;

impl World {
    /// Hands every message sent this tick to the active enemies it is for (never back to its
    /// sender), for their next turn; an inbox holds MAX_INBOX, and messages beyond are lost.
    pub(super) fn deliver_messages(&mut self) {
        let mut sent = Vec::new();
        for e in self.enemies.iter_mut() {
            for m in e.outbox.drain(..) {
                sent.push((e.id, e.feet, m));
            }
        }
        for (from, at, m) in sent {
            for e in self.enemies.iter_mut() {
                let meant = match m.to {
                    Recipients::Nearby(radius) => e.distance_to(at) <= radius,
                    Recipients::One(id) => e.id == id,
                    Recipients::Kind(kind) => e.kind == kind,
                };
                if meant && e.id != from && e.active && !e.despawned && e.inbox.len() < MAX_INBOX {
                    e.inbox.push(StateEvent::Event { name: m.name.clone(), data: m.data.clone(), from: Some(from) });
                }
            }
        }
    }

    /// Makes the enemies scripts asked to spawn this tick: each takes its kind's lowest free
    /// spawn slot (and the figure kept for it) and the place of a despawned spawned enemy
    /// in the list when there is one (so the list stays bounded), then enters its first
    /// state; it takes its first turn next tick.
    pub(super) fn make_spawned(&mut self) {
        let requests = std::mem::take(&mut self.surroundings.spawns);
        for r in requests {
            let limit = self.spawn_slots.get(r.kind.name()).copied().unwrap_or(0);
            let used: Vec<u32> =
                self.enemies.iter().filter(|e| e.kind == r.kind && !e.despawned).filter_map(|e| e.spawn_slot).collect();
            let Some(slot) = (0..limit).find(|s| !used.contains(s)) else {
                // `request_spawn` counts the slots: a bug if this happens.
                log::error!("spawn {} of {} refused after it was granted: no slot free", r.id, r.kind.name());
                continue;
            };
            let index = self.enemies.iter().position(|e| e.despawned && e.spawn_slot.is_some());
            let i = index.unwrap_or(self.enemies.len());
            let (radius, height) = r.kind.capsule();
            let body = self.physics.add_character(r.at, radius, height, i as u32 + 1);
            let mut e = Enemy::new(r.id, r.kind, r.at, r.yaw, body);
            e.spawn_slot = Some(slot);
            e.active = true;
            self.brains.enter(&mut e, &mut self.surroundings, &mut self.rng);
            match index {
                Some(i) => self.enemies[i] = e,
                None => self.enemies.push(e),
            }
        }
    }

    /// Attack tokens go back from holders that have not attacked for IDLE_RELEASE seconds,
    /// are dead, or are gone; enemies' kinds may have left their pool (a hot reload).
    pub(super) fn keep_tokens(&mut self, dt: f32) {
        let tokens = &mut self.surroundings.tokens;
        for e in &mut self.enemies {
            let Some(pool) = e.token else { continue };
            let attacking = e.attacking();
            // A release asked for mid-swing (`release_token`) waits for the swing's end.
            e.token_idle = if attacking && e.token_idle <= IDLE_RELEASE { 0.0 } else { e.token_idle + dt };
            let idle = !attacking && (e.token_idle > IDLE_RELEASE || e.token_pool != Some(pool));
            if idle || !e.alive() || !e.active {
                tokens.give_back(pool, e.id);
                e.token = None;
            }
        }
        // A holder the world no longer has (a despawned or replaced enemy) frees its token.
        let live: Vec<u32> = self.enemies.iter().filter(|e| e.token.is_some()).map(|e| e.id).collect();
        for held in tokens.held.values_mut() {
            held.retain(|id| live.contains(id));
        }
    }
}

/// Advances `e`'s clocks by a tick: its state's time, its clip (at the clip's speed), its
/// cooldowns, its timers, its attack (with a lunge, and the attack's sound as its window
/// opens). Returns what it hears this turn, in order: its one-shot clip ending, timers that
/// ran out (in the order they were started), then its inbox.
pub(super) fn advance_clocks(e: &mut Enemy, durations: &ClipLengths, dt: f32) -> Vec<StateEvent> {
    let mut heard = Vec::new();
    e.state_time += dt;
    let clip_before = e.clip.1;
    e.clip.1 += dt * e.clip_speed;
    if !e.clip.2 {
        let length = durations.get(e.clip.0).copied().unwrap_or(1.0);
        if clip_before < length && e.clip.1 >= length {
            heard.push(StateEvent::AnimationEnd { clip: e.clip.0 });
        }
    }
    for c in e.cooldowns.values_mut() {
        *c -= dt;
    }
    for t in &mut e.timers {
        t.1 -= dt;
    }
    while let Some(i) = e.timers.iter().position(|t| t.1 <= 0.0) {
        let (name, _) = e.timers.remove(i);
        heard.push(StateEvent::Event { name, data: None, from: None });
    }
    heard.append(&mut e.inbox);
    if let Some(a) = &mut e.attack {
        let before = a.t;
        a.advance(dt);
        if before < a.def.window.0 && a.t >= a.def.window.0 {
            if let Some(s) = a.def.sound {
                e.events.push(EnemyEvent::Sound(s));
            }
        }
        if a.t < a.def.window.1 && a.def.lunge > 0.0 {
            e.velocity = facing(e.yaw) * a.def.lunge;
        }
    }
    heard
}

/// `e`'s transition after its turn or a hit, if it has one (`Enemy::next_state`): `exit`
/// in the old state, then the new state and its `enter`. A dead enemy leaves the physics.
pub(super) fn transition(
    brains: &mut dyn Brains,
    physics: &mut Physics,
    e: &mut Enemy,
    w: &mut Surroundings,
    rng: &mut Rng,
) {
    let Some(next) = e.next_state() else { return };
    brains.exit(e, w, rng);
    e.clear_requests();
    e.enter_state(next);
    if e.state == "death" {
        physics.disable_character(&e.body);
        w.release_token(e);
    }
    brains.enter(e, w, rng);
}

/// Takes `e` out of the game: its body leaves the physics, its token goes back, and the
/// world no longer runs, moves or draws it.
pub(super) fn despawn(physics: &mut Physics, e: &mut Enemy, w: &mut Surroundings) {
    physics.remove_character(&e.body);
    w.release_token(e);
    e.despawned = true;
    e.active = false;
    e.velocity = Vec3::ZERO;
    e.attack = None;
    e.path.clear();
    e.inbox.clear();
    e.timers.clear();
}
