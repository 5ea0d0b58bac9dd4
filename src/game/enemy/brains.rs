//! What decides an enemy's behaviour, as the engine calls it (`Brains`), and the built-in
//! behaviour as one such (`BuiltIn`, its states in `built_in.rs`).

use std::collections::BTreeMap;

use super::built_in::{fallback_enter, fallback_event, fallback_update};
use super::{ClipLengths, Enemy, Kind, StateEvent};
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;

/// What decides an enemy's behaviour: the built-in brains (`built_in.rs`), or the Lua state
/// scripts (`script/`). The engine calls `update` every tick, `event` for what the state hears of,
/// and on a transition `exit` (in the old state) then `enter` (in the new one). Each gets
/// the world as enemies see it this tick (`Surroundings`: the hero, sight, paths, the
/// others, the tokens).
pub trait Brains {
    fn enter(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng);
    fn update(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, durations: &ClipLengths, dt: f32);
    fn exit(&mut self, _e: &mut Enemy, _w: &mut Surroundings, _rng: &mut Rng) {}
    fn event(&mut self, _e: &mut Enemy, _w: &mut Surroundings, _rng: &mut Rng, _event: &StateEvent) {}
    /// The attack-token pools' budgets these brains play with.
    fn token_budgets(&self) -> BTreeMap<&'static str, u32> {
        crate::game::tokens::shipped()
    }
    /// Brings `tokens` to these brains' budgets (every tick: a hot reload may change them).
    fn follow_token_budgets(&self, tokens: &mut crate::game::tokens::Tokens) {
        tokens.follow_budgets(&crate::game::tokens::shipped());
    }
    /// How many enemies of each kind may have been spawned at once (the built-in brains
    /// spawn none).
    fn spawn_slots(&self) -> BTreeMap<String, u32> {
        BTreeMap::new()
    }
    /// Whether `kind` has a state named `state` (where a parry sends an attacker).
    fn has_state(&self, kind: Kind, state: &str) -> bool {
        built_in_states(kind).contains(&state)
    }
}

/// The states the built-in behaviour has for `kind` (none for a modded kind).
pub fn built_in_states(kind: Kind) -> &'static [&'static str] {
    match kind {
        Kind::Soldier => &["idle", "move", "attack", "attack_break", "back", "damage", "death"],
        Kind::Sentinel => &["idle", "move", "sweep", "cleave", "thrust", "recover", "damage", "stagger", "death"],
        Kind::Boss => &["start", "idle", "move", "swipe_attack", "jump_attack", "slam_attack", "scream", "death"],
        Kind::Custom(_) => &[],
    }
}

/// The built-in behaviour, in Rust.
pub struct BuiltIn;

impl Brains for BuiltIn {
    fn enter(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng) {
        fallback_enter(e, w, rng);
    }
    fn update(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, durations: &ClipLengths, dt: f32) {
        fallback_update(e, w, rng, durations, dt);
    }
    fn event(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, event: &StateEvent) {
        fallback_event(e, w, rng, event);
    }
}
