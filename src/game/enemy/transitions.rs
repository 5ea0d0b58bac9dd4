//! The engine's side of an enemy's state: the transition after its turn (death wins over a
//! hit's `damage`, which wins over the brain's request), and the hits and parries that force
//! one, with its poise.

use std::sync::Arc;

use super::{Enemy, EnemyEvent};

/// Seconds without a hit before an enemy's poise comes back (all at once).
pub const POISE_DELAY: f32 = 2.0;

impl Enemy {
    /// The state to change to after its turn, if any: death once HP is 0 (whatever was
    /// asked), else the engine's (a hit's `damage`), else its brain's request; none out of
    /// death, which is final. Clears both requests.
    pub fn next_state(&mut self) -> Option<String> {
        let requested = self.pending.take();
        let forced = self.forced.take();
        if !self.alive() {
            return None;
        }
        let next = if self.hp <= 0.0 { Some("death".to_string()) } else { forced.or(requested) }?;
        (next != self.state).then_some(next)
    }

    /// Drops a request made while leaving a state (`exit` cannot redirect a transition).
    pub fn clear_requests(&mut self) {
        self.pending = None;
        self.forced = None;
    }

    /// Makes `next` the current state: its timer restarts, a running attack stops, the old
    /// state's tags go (the new state's `enter` sets its own).
    pub fn enter_state(&mut self, next: String) {
        self.state = next;
        self.state_time = 0.0;
        self.attack = None;
        self.tags = Arc::new([]);
        self.timeline_next = 0;
    }

    /// Takes a hit; returns whether it landed (not dead, not waiting, not `invulnerable`).
    /// HP at 0 sends it to `death`; otherwise a kind that staggers goes to `damage` when the
    /// blow's `poise` wears its poise out (then its poise is whole again), unless its state
    /// is `busy`.
    pub fn take_hit(&mut self, damage: f32) -> bool {
        self.take_blow(damage, f32::INFINITY)
    }

    /// `take_hit` for a blow that wears `poise` off it.
    pub fn take_blow(&mut self, damage: f32, poise: f32) -> bool {
        if !self.alive() || !self.active || !damage.is_finite() || self.has_tag("invulnerable") {
            return false;
        }
        self.hp = (self.hp - damage.max(0.0)).max(0.0);
        self.since_hit = 0.0;
        self.events.push(EnemyEvent::Sparks);
        self.events.push(EnemyEvent::Sound("hit"));
        if self.hp <= 0.0 {
            self.forced = Some("death".into());
        } else if self.kind.staggers() && !self.has_tag("busy") {
            self.poise -= if poise.is_nan() { 0.0 } else { poise.max(0.0) };
            if self.poise <= 0.0 {
                self.poise = self.kind.poise();
                self.forced = Some("damage".into());
            }
        }
        true
    }

    /// Its blow was parried: it reels (`state`: the kind's `stagger` state, or `damage`),
    /// whatever it was doing, unless it is dead or its state is `unstoppable`.
    pub fn parried(&mut self, state: &str) {
        if self.alive() && !self.has_tag("unstoppable") {
            self.forced = Some(state.to_string());
            self.poise = self.kind.poise();
        }
    }

    /// Poise comes back after POISE_DELAY without a hit.
    pub fn recover_poise(&mut self, dt: f32) {
        self.since_hit += dt;
        if self.since_hit >= POISE_DELAY {
            self.poise = self.kind.poise();
        }
    }
}
