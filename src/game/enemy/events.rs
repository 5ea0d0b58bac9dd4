//! What passes between an enemy and the rest of the game: what it knows of the hero
//! (`Senses`), what its state hears (`StateEvent`), the messages enemies send each other,
//! the events it raises for sound and effects, the plain data scripts keep and send, and the
//! bounds on all of these.

use std::collections::BTreeMap;

use glam::Vec3;

use super::Kind;

/// A value a script keeps in an enemy's memory or sends with an event: plain data only, so it
/// crosses Lua states (each mod has its own) and replays the same everywhere.
#[derive(Clone, Debug, PartialEq)]
pub enum Datum {
    Bool(bool),
    Int(i64),
    Num(f64),
    Text(String),
}

/// Keys one enemy's memory may hold, and the longest text it keeps.
pub const MAX_MEMORY_KEYS: usize = 64;
pub const MAX_TEXT_BYTES: usize = 256;
/// Timers one enemy may run, and events it may have waiting.
pub const MAX_TIMERS: usize = 16;
pub const MAX_INBOX: usize = 32;
/// Tags one state may carry.
pub const MAX_TAGS: usize = 8;

/// What an enemy's state hears about, besides its tick (`on_hit`, `on_animation_end`,
/// `on_event` in a script).
#[derive(Clone, Debug, PartialEq)]
pub enum StateEvent {
    Hit {
        attacker: &'static str,
        damage: f32,
    },
    AnimationEnd {
        clip: &'static str,
    },
    /// A timer ran out (`from` None) or another enemy sent it (`from` its id).
    Event {
        name: String,
        data: Option<Datum>,
        from: Option<u32>,
    },
}

/// Who a message is for.
#[derive(Clone, Debug, PartialEq)]
pub enum Recipients {
    /// The other enemies within this many metres of the sender (`self:broadcast`).
    Nearby(f32),
    /// One enemy, by id (`self:send`).
    One(u32),
    /// Every other enemy of a kind (`self:send_kind`).
    Kind(Kind),
}

/// An event an enemy sends to others, delivered at the start of their next turn.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub name: String,
    pub data: Option<Datum>,
    pub to: Recipients,
}

/// Cooldown names one enemy may have (the shipped scripts use five).
pub const MAX_COOLDOWNS: usize = 32;
/// The longest name (state, cooldown, clip, sound) a script may use.
pub const MAX_NAME_BYTES: usize = 64;
/// Events (sounds, effects, shakes) one enemy may raise in one tick.
pub const MAX_EVENTS: usize = 32;

/// A figure's clip lengths by clip name, shared (scripts get them on every call).
pub type ClipLengths = std::sync::Arc<BTreeMap<String, f32>>;

/// What an enemy knows of the hero this tick.
#[derive(Clone, Copy, Debug)]
pub struct Senses {
    pub hero_feet: Vec3,
    pub hero_alive: bool,
    pub hero_rolling: bool,
    pub hero_attacking: bool,
    pub hero_hp: f32,
    /// free, roll, attack, hit (staggered), drink or dead.
    pub hero_state: &'static str,
}

impl Default for Senses {
    fn default() -> Senses {
        Senses {
            hero_feet: Vec3::ZERO,
            hero_alive: true,
            hero_rolling: false,
            hero_attacking: false,
            hero_hp: crate::game::hero::MAX_HP,
            hero_state: "free",
        }
    }
}

/// Something an enemy did that the world passes on (sound, camera, effects).
#[derive(Clone, Debug, PartialEq)]
pub enum EnemyEvent {
    Sound(&'static str),
    Shake(f32),
    Sparks,
}
