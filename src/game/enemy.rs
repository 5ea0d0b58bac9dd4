//! Enemies: the engine's side (state, timers, attacks, animation, movement requests) and the
//! built-in fallback behaviour of the soldier and the boss. The fallback uses only the
//! methods a state script can call (see the Lua issue), so scripts replace it one for one.
//!
//! The engine owns transitions: a brain asks for a state with `set_state`, and the change
//! happens after its turn (`exit` of the old state, the timer reset, `enter` of the new). The
//! engine's own transitions win over a brain's: a hit's `damage` and, above all, `death`
//! once HP is 0 (`next_state`); death is final.

use std::collections::BTreeMap;

use glam::Vec3;

use std::sync::Arc;

use super::attacks::AttackSet;
use super::combat::ActiveAttack;
use super::hero::{facing, turn_towards, yaw_of};
use super::physics::CharacterBody;
use super::rng::Rng;
use super::surroundings::Surroundings;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Soldier,
    /// The mini-boss: the arena's way opens when it falls (the original's `FirstWinEnemy`).
    Sentinel,
    Boss,
    /// A kind a mod adds: a folder of state scripts with a `kind.toml` (script/kinds.rs); an
    /// index into the registry below.
    Custom(u16),
}

/// What a kind is to the level: a guard counts for the hall gate (it opens once every guard
/// is down), a gatekeeper for the arena's gate (it opens once every gatekeeper is down, and
/// the HUD gives it a bar), the boss waits in the arena and its death wins the game.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Guard,
    Gatekeeper,
    Boss,
    None,
}

/// What a modded kind is: its name (the folder and the scene's spawn name), hit points,
/// capsule, figure model, first state, whether hits stagger it, its role and the name the
/// HUD gives it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KindDef {
    pub name: &'static str,
    pub hp: f32,
    pub radius: f32,
    pub height: f32,
    pub figure: &'static str,
    pub first_state: &'static str,
    pub staggers: bool,
    pub role: Role,
    pub title: &'static str,
    /// How much of the hero's blows it takes before it reels (0: every hit staggers it).
    pub poise: f32,
}

/// Kinds the mods may register in one run (names are reused: a kind registered again, as
/// hot reload does, replaces its own entry, so nothing grows).
pub const MAX_KINDS: usize = 256;

/// The kinds mods registered (`register_kind`), by index.
fn custom_kinds() -> &'static std::sync::RwLock<Vec<KindDef>> {
    static KINDS: std::sync::OnceLock<std::sync::RwLock<Vec<KindDef>>> = std::sync::OnceLock::new();
    KINDS.get_or_init(|| std::sync::RwLock::new(Vec::new()))
}

/// Makes `def` a kind scenes can spawn; registering a name again replaces its definition in
/// place (enemies of that kind see the new one from their next tick).
pub fn register_kind(def: KindDef) -> Result<Kind, String> {
    let mut kinds = custom_kinds().write().unwrap_or_else(|p| p.into_inner());
    if let Some(i) = kinds.iter().position(|k| k.name == def.name) {
        kinds[i] = def;
        return Ok(Kind::Custom(i as u16));
    }
    if kinds.len() >= MAX_KINDS {
        return Err(format!("more than {MAX_KINDS} enemy kinds"));
    }
    kinds.push(def);
    Ok(Kind::Custom(kinds.len() as u16 - 1))
}

/// Enemies of one kind scripts may have spawned at once (`spawn_slots` in its kind.toml),
/// and of all kinds together: the level keeps a hidden figure ready for each.
pub const MAX_SPAWN_SLOTS: u32 = 16;
pub const MAX_SPAWNED: u32 = 64;

impl Kind {
    /// The kind a scene's spawn name means, if any.
    pub fn from_spawn(name: &str) -> Option<Kind> {
        match name {
            "soldier" => Some(Kind::Soldier),
            "sentinel" => Some(Kind::Sentinel),
            "boss" => Some(Kind::Boss),
            _ => {
                let kinds = custom_kinds().read().unwrap_or_else(|p| p.into_inner());
                kinds.iter().position(|k| k.name == name).map(|i| Kind::Custom(i as u16))
            }
        }
    }
    /// A modded kind's definition.
    fn def(self) -> Option<KindDef> {
        match self {
            Kind::Custom(i) => custom_kinds().read().unwrap_or_else(|p| p.into_inner()).get(i as usize).copied(),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Kind::Soldier => "soldier",
            Kind::Sentinel => "sentinel",
            Kind::Boss => "boss",
            Kind::Custom(_) => self.def().map_or("?", |d| d.name),
        }
    }
    pub fn max_hp(self) -> f32 {
        match self {
            Kind::Soldier => 60.0,
            Kind::Sentinel => 540.0,
            Kind::Boss => 1050.0,
            Kind::Custom(_) => self.def().map_or(1.0, |d| d.hp),
        }
    }
    /// Capsule (radius, height).
    pub fn capsule(self) -> (f32, f32) {
        match self {
            Kind::Soldier => (0.38, 1.84),
            Kind::Sentinel => (0.55, 2.45),
            Kind::Boss => (0.95, 4.6),
            Kind::Custom(_) => self.def().map_or((0.38, 1.84), |d| (d.radius, d.height)),
        }
    }
    pub fn first_state(self) -> &'static str {
        match self {
            Kind::Soldier | Kind::Sentinel => "idle",
            Kind::Boss => "start",
            Kind::Custom(_) => self.def().map_or("idle", |d| d.first_state),
        }
    }
    /// The figure model (in assets/models).
    pub fn figure(self) -> &'static str {
        match self {
            Kind::Soldier => "soldier.glb",
            Kind::Sentinel => "sentinel.glb",
            Kind::Boss => "boss.glb",
            Kind::Custom(_) => self.def().map_or("soldier.glb", |d| d.figure),
        }
    }
    /// A hit interrupts it (the `damage` state).
    pub fn staggers(self) -> bool {
        match self {
            Kind::Soldier | Kind::Sentinel => true,
            Kind::Boss => false,
            Kind::Custom(_) => self.def().is_some_and(|d| d.staggers),
        }
    }
    /// How much of the hero's blows (their `poise`) it takes before a hit staggers it; it
    /// comes back once it has not been hit for POISE_DELAY.
    pub fn poise(self) -> f32 {
        match self {
            Kind::Soldier => 30.0,
            Kind::Sentinel => 90.0,
            Kind::Boss => 0.0,
            Kind::Custom(_) => self.def().map_or(0.0, |d| d.poise),
        }
    }
    pub fn role(self) -> Role {
        match self {
            Kind::Soldier => Role::Guard,
            Kind::Sentinel => Role::Gatekeeper,
            Kind::Boss => Role::Boss,
            Kind::Custom(_) => self.def().map_or(Role::None, |d| d.role),
        }
    }
    /// The name the HUD shows for it (the boss's bar).
    pub fn title(self) -> &'static str {
        match self {
            Kind::Boss => super::world::BOSS_NAME,
            Kind::Sentinel => SENTINEL_NAME,
            Kind::Custom(_) => self.def().map_or("?", |d| d.title),
            Kind::Soldier => "Soldier",
        }
    }
}

/// The mini-boss's name on its banner.
pub const SENTINEL_NAME: &str = "Ietsuna, the Oathbound Sentinel";
/// Seconds without a hit before an enemy's poise comes back (all at once).
pub const POISE_DELAY: f32 = 2.0;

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
            hero_hp: super::hero::MAX_HP,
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

    // ---- What a brain reads ----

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

    // ---- What a brain does ----

    pub fn set_state(&mut self, name: &str) {
        self.pending = Some(name.to_string());
    }

    /// Moves (horizontally) towards `target` at `speed` m/s this tick, turning towards it.
    pub fn move_toward(&mut self, target: Vec3, speed: f32, dt: f32) {
        let d = self.direction_to(target);
        if d != Vec3::ZERO && speed.is_finite() {
            self.velocity = d * speed.clamp(0.0, 20.0);
            self.yaw = turn_towards(self.yaw, yaw_of(d), 8.0 * dt);
        }
    }

    pub fn move_away(&mut self, target: Vec3, speed: f32, dt: f32) {
        let mirrored = self.feet * 2.0 - target;
        self.move_toward(mirrored, speed, dt);
    }

    pub fn turn_toward(&mut self, target: Vec3, rate: f32, dt: f32) {
        let d = self.direction_to(target);
        if d != Vec3::ZERO && rate.is_finite() {
            self.yaw = turn_towards(self.yaw, yaw_of(d), rate.max(0.0) * dt);
        }
    }

    pub fn play(&mut self, clip: &'static str, looping: bool) {
        if self.clip.0 != clip || self.clip.2 != looping {
            self.clip = (clip, 0.0, looping);
            self.clip_speed = 1.0;
        }
    }

    /// Starts the named attack of its kind (`attacks.rs`: clip, speed, hit box, damage).
    /// An enemy of a token pool must hold a token (`Surroundings::take_token`): without one
    /// the attack does not start (Ok(false)).
    pub fn start_attack(&mut self, name: &str) -> Result<bool, String> {
        let Some(def) = self.attacks.get(name).copied() else {
            let known: Vec<&str> = self.attacks.keys().copied().collect();
            return Err(format!(
                "no attack named '{name}' for {} (its attacks.toml has: {})",
                self.kind.name(),
                if known.is_empty() { "none".to_string() } else { known.join(", ") }
            ));
        };
        if self.token_pool.is_some() && self.token.is_none() {
            return Ok(false);
        }
        self.clip = (def.clip, 0.0, false);
        self.clip_speed = def.speed;
        self.attack = Some(ActiveAttack::new(def));
        if let Some(s) = def.telegraph {
            self.events.push(EnemyEvent::Sound(s));
        }
        self.token_idle = 0.0;
        Ok(true)
    }

    /// Attacking now: an attack running, not yet done.
    pub fn attacking(&self) -> bool {
        self.attack.as_ref().is_some_and(|a| !a.done())
    }

    pub fn set_cooldown(&mut self, name: &str, seconds: f32) {
        if seconds.is_finite() {
            self.cooldowns.insert(name.to_string(), seconds.max(0.0));
        }
    }

    /// `set_cooldown` for a script: the names are bounded (MAX_COOLDOWNS of at most
    /// MAX_NAME_BYTES each), since every enemy keeps them and ticks walk them.
    pub fn try_set_cooldown(&mut self, name: &str, seconds: f32) -> Result<(), String> {
        if name.len() > MAX_NAME_BYTES {
            return Err(format!("cooldown name of {} bytes (the most is {MAX_NAME_BYTES})", name.len()));
        }
        if !self.cooldowns.contains_key(name) && self.cooldowns.len() >= MAX_COOLDOWNS {
            return Err(format!("more than {MAX_COOLDOWNS} cooldown names on one enemy"));
        }
        self.set_cooldown(name, seconds);
        Ok(())
    }

    /// Starts (or restarts) the timer `name`: `on_event(name)` runs when it has run for
    /// `seconds`. Bounded: MAX_TIMERS names of at most MAX_NAME_BYTES.
    pub fn start_timer(&mut self, name: &str, seconds: f32) -> Result<(), String> {
        if name.is_empty() || name.len() > MAX_NAME_BYTES {
            return Err(format!("a timer needs a name of 1 to {MAX_NAME_BYTES} bytes"));
        }
        if !(seconds.is_finite() && seconds >= 0.0) {
            return Err(format!("timer '{name}': seconds must be a finite number >= 0, got {seconds}"));
        }
        if let Some(t) = self.timers.iter_mut().find(|t| t.0 == name) {
            t.1 = seconds;
            return Ok(());
        }
        if self.timers.len() >= MAX_TIMERS {
            return Err(format!("more than {MAX_TIMERS} timers on one enemy"));
        }
        self.timers.push((name.to_string(), seconds));
        Ok(())
    }

    pub fn cancel_timer(&mut self, name: &str) {
        self.timers.retain(|t| t.0 != name);
    }

    /// Leaps to `target` (the boss's jump): airborne for `flight` seconds from now.
    pub fn leap_to(&mut self, target: Vec3, flight: f32, height: f32) {
        if target.is_finite() && flight > 0.0 {
            self.leap = Some((self.feet, target, flight, height));
        }
    }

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

/// What decides an enemy's behaviour: the built-in brains below, or the Lua state scripts
/// (`script/`). The engine calls `update` every tick, `event` for what the state hears of,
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
        super::tokens::shipped()
    }
    /// Brings `tokens` to these brains' budgets (every tick: a hot reload may change them).
    fn follow_token_budgets(&self, tokens: &mut super::tokens::Tokens) {
        tokens.follow_budgets(&super::tokens::shipped());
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
            if t < 0.3 {
                e.turn_toward(s.hero_feet, 5.0, dt);
            }
            if e.attack.as_ref().is_none_or(|a| a.done()) {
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
            if t < aim {
                e.turn_toward(s.hero_feet, 5.0, dt);
            }
            if e.attack.as_ref().is_none_or(|a| a.done()) {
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
            if t < 0.4 {
                e.turn_toward(s.hero_feet, 3.0, dt);
            }
            if e.attack.as_ref().is_none_or(|a| a.done()) {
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
            if e.attack.as_ref().is_none_or(|a| a.done()) {
                e.set_cooldown("jump", if boss_enraged(e) { 5.0 } else { 7.0 });
                e.set_state("idle");
            }
        }
        (Kind::Boss, "slam_attack") => {
            if e.attack.as_ref().is_none_or(|a| a.done()) {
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
