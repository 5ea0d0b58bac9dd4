//! The scripts as the world's brains: each call the engine makes of an enemy's state goes to
//! its script, and a state without one runs the built-in state of that name.

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::rc::Rc;

use super::calls::Callee;
use super::Runtime;
use crate::game::enemy::{
    fallback_enter, fallback_event, fallback_update, Brains, ClipLengths, Enemy, Kind, StateEvent,
};
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;

/// The scripts as the world's brains (shared, so the session can hot-reload them). States
/// without a script run the built-in behaviour of that name.
#[derive(Clone)]
pub struct ScriptBrains(pub Rc<RefCell<Runtime>>);

impl Brains for ScriptBrains {
    fn enter(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng) {
        let mut rt = self.0.borrow_mut();
        rt.arm(e);
        e.tags = rt.tags_of(e);
        e.timeline_next = 0;
        if !rt.call(Callee::Enter, e, w, rng, &ClipLengths::default(), 0.0) {
            fallback_enter(e, w, rng);
        }
    }

    fn update(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, durations: &ClipLengths, dt: f32) {
        let mut rt = self.0.borrow_mut();
        rt.arm(e);
        rt.run_timeline(e, w, rng, durations, dt);
        if !rt.call(Callee::Update, e, w, rng, durations, dt) {
            fallback_update(e, w, rng, durations, dt);
        }
    }

    fn exit(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng) {
        self.0.borrow_mut().call(Callee::Exit, e, w, rng, &ClipLengths::default(), 0.0);
    }

    fn event(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, event: &StateEvent) {
        let mut rt = self.0.borrow_mut();
        // A state without a script hears as the built-in state of its name does.
        if rt.script_of(e).is_none() {
            fallback_event(e, w, rng, event);
            return;
        }
        rt.call(Callee::Event(event), e, w, rng, &ClipLengths::default(), 0.0);
    }

    fn token_budgets(&self) -> BTreeMap<&'static str, u32> {
        self.0.borrow().token_pools.clone()
    }

    fn follow_token_budgets(&self, tokens: &mut crate::game::tokens::Tokens) {
        tokens.follow_budgets(&self.0.borrow().token_pools);
    }

    fn spawn_slots(&self) -> BTreeMap<String, u32> {
        self.0.borrow().spawn_slots.clone()
    }

    /// A state its scripts have, or the built-in behaviour has (a state without a script
    /// runs the built-in one).
    fn has_state(&self, kind: Kind, state: &str) -> bool {
        let rt = self.0.borrow();
        rt.scripts.get(kind.name()).is_some_and(|s| s.contains_key(state))
            || crate::game::enemy::built_in_states(kind).contains(&state)
    }
}
