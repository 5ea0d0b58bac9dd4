//! Enemies: the engine's side (state, timers, attacks, animation, movement requests) and the
//! built-in fallback behaviour of the soldier, the sentinel and the boss. The fallback uses
//! only the methods a state script can call (`script/api/`), so scripts replace it one for
//! one.
//!
//! The engine owns transitions: a brain asks for a state with `set_state`, and the change
//! happens after its turn (`exit` of the old state, the timer reset, `enter` of the new). The
//! engine's own transitions win over a brain's: a hit's `damage` and, above all, `death`
//! once HP is 0 (`next_state`); death is final.
//!
//! An enemy itself and what a brain reads of it are here; the rest is in one module each:
//! the kinds (`kinds`), what an enemy senses, hears and sends (`events`), what a brain makes
//! it do (`actions`), the engine's transitions and the hits that force them (`transitions`),
//! the brains' interface (`brains`) and the built-in behaviour (`built_in`).

mod actions;
mod brains;
mod built_in;
mod events;
mod kinds;
mod transitions;

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::Vec3;

use super::attacks::AttackSet;
use super::combat::ActiveAttack;
use super::physics::CharacterBody;

pub use brains::{built_in_states, Brains, BuiltIn};
pub use built_in::{boss_enraged, fallback_enter, fallback_event, fallback_update, ALERT_RADIUS, LOST_AFTER};
pub use events::{
    ClipLengths, Datum, EnemyEvent, Message, Recipients, Senses, StateEvent, MAX_COOLDOWNS, MAX_EVENTS, MAX_INBOX,
    MAX_MEMORY_KEYS, MAX_NAME_BYTES, MAX_TAGS, MAX_TEXT_BYTES, MAX_TIMERS,
};
pub use kinds::{
    register_kind, Kind, KindDef, Role, BOSS_NAME, MAX_KINDS, MAX_SPAWNED, MAX_SPAWN_SLOTS, SENTINEL_NAME,
};
pub use transitions::POISE_DELAY;

#[derive(Clone, Debug)]
pub struct Enemy {
    /// Its id: its place in the level's spawn order from 1, or a spawned enemy's new number.
    pub id: u32,
    pub kind: Kind,
    pub feet: Vec3,
    pub yaw: f32,
    pub home: Vec3,
    pub home_yaw: f32,
    pub hp: f32,
    pub state: String,
    pub state_time: f32,
    /// The state its brain asked for this tick (`set_state`).
    pending: Option<String>,
    /// The state the engine sends it to (a hit's `damage`); wins over `pending`, and death
    /// (HP at 0) wins over both (`next_state`).
    forced: Option<String>,
    /// Clip, its time, looping.
    pub clip: (&'static str, f32, bool),
    /// How fast the clip plays (an attack's speed; 1 otherwise).
    pub clip_speed: f32,
    pub attack: Option<ActiveAttack>,
    /// The attacks its kind has (the scripts' layered data, or the shipped data).
    pub attacks: Arc<AttackSet>,
    pub cooldowns: BTreeMap<String, f32>,
    /// The current state's tags (`busy`, `invulnerable`, `attack`, ...), shared with its
    /// script (an enemy is copied for every script call: this keeps that cheap).
    pub tags: Arc<[&'static str]>,
    /// Its kind's settings (`kind.toml` [settings]) as its scripts read them.
    pub settings: Arc<BTreeMap<String, Datum>>,
    /// What its scripts keep for it (`self:memory()`), across states and hot reloads.
    pub memory: BTreeMap<String, Datum>,
    /// Named timers (seconds left): each fires `on_event(name)` when it runs out.
    pub timers: Vec<(String, f32)>,
    /// The next entry of its state's timeline to run (the scripts' cursor, reset on entry).
    pub timeline_next: usize,
    /// Events waiting for its next turn (timers, messages from other enemies).
    pub inbox: Vec<StateEvent>,
    /// Messages it sent this tick (`game.broadcast`); the world delivers them.
    pub outbox: Vec<Message>,
    pub body: CharacterBody,
    /// Horizontal velocity asked for this tick.
    pub velocity: Vec3,
    pub vertical: f32,
    /// On the ground after the last move (a grounded enemy standing still is not moved).
    pub grounded: bool,
    /// A leap in flight: (from, to, seconds of flight, height) and its visual lift now.
    pub leap: Option<(Vec3, Vec3, f32, f32)>,
    pub lift: f32,
    /// The boss waits, unseen by its brain, until the fight starts.
    pub active: bool,
    /// Taken out of the world (`despawn`): no brain, no body, not drawn. Asked for during
    /// its turn, done after it.
    pub despawned: bool,
    pub despawn_requested: bool,
    pub events: Vec<EnemyEvent>,
    /// The path it follows: the corners still ahead (`Surroundings::move_to`), the goal it
    /// was searched for, its age in seconds, and why the last search fell short.
    pub path: Vec<Vec3>,
    pub path_goal: Vec3,
    pub path_age: f32,
    pub path_error: Option<super::nav::PathError>,
    /// The tick it last searched for a path (one search an enemy a tick).
    pub searched: Option<u64>,
    /// Whether it saw the hero, and the tick it looked (one look a tick); the tick it last
    /// saw it.
    pub sight: Option<(u64, bool)>,
    pub saw_hero: Option<u64>,
    /// Which way it circles (1 anticlockwise seen from above, -1 the other way).
    pub circle_direction: f32,
    /// Its kind's attack-token pool, the token it holds, and seconds held without attacking.
    pub token_pool: Option<&'static str>,
    pub token: Option<&'static str>,
    pub token_idle: f32,
    /// Microseconds its script calls took this tick (for the debug overlay).
    pub script_us: f32,
    /// Spawned by a script: which of its kind's spawn slots (and figures) it has.
    pub spawn_slot: Option<u32>,
    /// Poise left (a hit that takes it to 0 staggers), and seconds since it was last hit.
    pub poise: f32,
    pub since_hit: f32,
    /// Ticks of hit-stop left: its clocks stand still and it takes no turn.
    pub hitstop: u32,
    /// A knockback's velocity (m/s, horizontal), decaying over KNOCKBACK_TIME.
    pub push: Vec3,
}

impl Enemy {
    pub fn new(id: u32, kind: Kind, feet: Vec3, yaw: f32, body: CharacterBody) -> Enemy {
        Enemy {
            id,
            kind,
            feet,
            yaw,
            home: feet,
            home_yaw: yaw,
            hp: kind.max_hp(),
            state: kind.first_state().to_string(),
            state_time: 0.0,
            pending: None,
            forced: None,
            clip: ("idle", 0.0, true),
            clip_speed: 1.0,
            attack: None,
            attacks: super::attacks::shipped(kind.name()),
            cooldowns: BTreeMap::new(),
            tags: Arc::new([]),
            settings: Arc::default(),
            memory: BTreeMap::new(),
            timers: Vec::new(),
            timeline_next: 0,
            inbox: Vec::new(),
            outbox: Vec::new(),
            body,
            velocity: Vec3::ZERO,
            vertical: 0.0,
            grounded: false,
            leap: None,
            lift: 0.0,
            active: kind.role() != Role::Boss,
            despawned: false,
            despawn_requested: false,
            events: Vec::new(),
            path: Vec::new(),
            path_goal: Vec3::splat(f32::INFINITY),
            path_age: 0.0,
            path_error: None,
            searched: None,
            sight: None,
            saw_hero: None,
            circle_direction: if id.is_multiple_of(2) { 1.0 } else { -1.0 },
            token_pool: super::tokens::shipped_pool(kind.name()),
            token: None,
            token_idle: 0.0,
            script_us: 0.0,
            spawn_slot: None,
            poise: kind.poise(),
            since_hit: 10.0,
            hitstop: 0,
            push: Vec3::ZERO,
        }
    }

    /// This tick's share of its knockback (m/s), which then decays.
    pub fn take_push(&mut self, dt: f32) -> Vec3 {
        let now = self.push;
        let fade = (1.0 - dt / super::hero::KNOCKBACK_TIME).max(0.0);
        self.push = if now.length_squared() * fade * fade < 1e-4 { Vec3::ZERO } else { now * fade };
        now
    }

    pub fn alive(&self) -> bool {
        self.state != "death" && !self.despawned
    }

    pub fn distance_to(&self, p: Vec3) -> f32 {
        let d = p - self.feet;
        (d.x * d.x + d.z * d.z).sqrt()
    }

    pub fn direction_to(&self, p: Vec3) -> Vec3 {
        let d = p - self.feet;
        Vec3::new(d.x, 0.0, d.z).normalize_or_zero()
    }

    /// The running clip has played through (never for looping clips).
    pub fn animation_done(&self, durations: &BTreeMap<String, f32>) -> bool {
        !self.clip.2 && self.clip.1 >= durations.get(self.clip.0).copied().unwrap_or(1.0)
    }

    pub fn cooldown_ready(&self, name: &str) -> bool {
        self.cooldowns.get(name).is_none_or(|t| *t <= 0.0)
    }

    pub fn has_tag(&self, tag: &str) -> bool {
        self.tags.contains(&tag)
    }
}
