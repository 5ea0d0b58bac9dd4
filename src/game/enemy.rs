//! Enemies: the engine's side (state, timers, attacks, animation, movement requests) and the
//! built-in fallback behaviour of the soldier and the boss. The fallback uses only the
//! methods a state script can call (see the Lua issue), so scripts replace it one for one.
//!
//! The engine owns transitions: a brain asks for a state with `set_state`, and the change
//! happens after its update, with the state timer reset and the new state's `enter` run.

use std::collections::BTreeMap;

use glam::Vec3;

use super::combat::{enemy_attack, ActiveAttack};
use super::hero::{facing, turn_towards, yaw_of};
use super::physics::CharacterBody;
use super::rng::Rng;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    Soldier,
    Boss,
    /// A kind a mod adds: a folder of state scripts with a `kind.toml` (script/kinds.rs).
    Custom(&'static KindDef),
}

/// What a modded kind is: its name (the folder and the scene's spawn name), hit points,
/// capsule, figure model, first state, and whether hits stagger it.
#[derive(Clone, Debug, PartialEq)]
pub struct KindDef {
    pub name: &'static str,
    pub hp: f32,
    pub radius: f32,
    pub height: f32,
    pub figure: &'static str,
    pub first_state: &'static str,
    pub staggers: bool,
}

/// The kinds mods registered (`register_kind`), looked up by spawn name.
fn custom_kinds() -> &'static std::sync::Mutex<Vec<&'static KindDef>> {
    static KINDS: std::sync::OnceLock<std::sync::Mutex<Vec<&'static KindDef>>> = std::sync::OnceLock::new();
    KINDS.get_or_init(|| std::sync::Mutex::new(Vec::new()))
}

/// Makes `def` a kind scenes can spawn (a later registration of the same name replaces it).
pub fn register_kind(def: KindDef) -> Kind {
    let mut kinds = custom_kinds().lock().unwrap_or_else(|p| p.into_inner());
    if let Some(k) = kinds.iter().find(|k| **k == &def) {
        return Kind::Custom(k);
    }
    let leaked: &'static KindDef = Box::leak(Box::new(def));
    kinds.retain(|k| k.name != leaked.name);
    kinds.push(leaked);
    Kind::Custom(leaked)
}

impl Kind {
    /// The kind a scene's spawn name means, if any.
    pub fn from_spawn(name: &str) -> Option<Kind> {
        match name {
            "soldier" => Some(Kind::Soldier),
            "boss" => Some(Kind::Boss),
            _ => {
                let kinds = custom_kinds().lock().unwrap_or_else(|p| p.into_inner());
                kinds.iter().find(|k| k.name == name).map(|k| Kind::Custom(k))
            }
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Kind::Soldier => "soldier",
            Kind::Boss => "boss",
            Kind::Custom(d) => d.name,
        }
    }
    pub fn max_hp(self) -> f32 {
        match self {
            Kind::Soldier => 60.0,
            Kind::Boss => 420.0,
            Kind::Custom(d) => d.hp,
        }
    }
    /// Capsule (radius, height).
    pub fn capsule(self) -> (f32, f32) {
        match self {
            Kind::Soldier => (0.38, 1.84),
            Kind::Boss => (0.95, 4.6),
            Kind::Custom(d) => (d.radius, d.height),
        }
    }
    pub fn first_state(self) -> &'static str {
        match self {
            Kind::Soldier => "idle",
            Kind::Boss => "start",
            Kind::Custom(d) => d.first_state,
        }
    }
    /// The figure model (in assets/models).
    pub fn figure(self) -> &'static str {
        match self {
            Kind::Soldier => "soldier.glb",
            Kind::Boss => "boss.glb",
            Kind::Custom(d) => d.figure,
        }
    }
    /// A hit interrupts it (the `damage` state).
    pub fn staggers(self) -> bool {
        match self {
            Kind::Soldier => true,
            Kind::Boss => false,
            Kind::Custom(d) => d.staggers,
        }
    }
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
    pub kind: Kind,
    pub feet: Vec3,
    pub yaw: f32,
    pub home: Vec3,
    pub home_yaw: f32,
    pub hp: f32,
    pub state: String,
    pub state_time: f32,
    pending: Option<String>,
    /// Clip, its time, looping.
    pub clip: (&'static str, f32, bool),
    pub attack: Option<ActiveAttack>,
    pub cooldowns: BTreeMap<String, f32>,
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
    pub events: Vec<EnemyEvent>,
}

impl Enemy {
    pub fn new(kind: Kind, feet: Vec3, yaw: f32, body: CharacterBody) -> Enemy {
        Enemy {
            kind,
            feet,
            yaw,
            home: feet,
            home_yaw: yaw,
            hp: kind.max_hp(),
            state: kind.first_state().to_string(),
            state_time: 0.0,
            pending: None,
            clip: ("idle", 0.0, true),
            attack: None,
            cooldowns: BTreeMap::new(),
            body,
            velocity: Vec3::ZERO,
            vertical: 0.0,
            grounded: false,
            leap: None,
            lift: 0.0,
            active: kind != Kind::Boss,
            events: Vec::new(),
        }
    }

    pub fn alive(&self) -> bool {
        self.state != "death"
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
        }
    }

    /// Starts the named attack (hit box, damage and clip from `combat.rs`).
    pub fn start_attack(&mut self, name: &str) -> Result<(), String> {
        let def = *enemy_attack(name).ok_or_else(|| format!("no attack named '{name}'"))?;
        self.clip = (def.clip, 0.0, false);
        self.attack = Some(ActiveAttack::new(def));
        self.events.push(EnemyEvent::Sound(if self.kind == Kind::Boss { "boss_swing" } else { "swing" }));
        Ok(())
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

    /// Leaps to `target` (the boss's jump): airborne for `flight` seconds from now.
    pub fn leap_to(&mut self, target: Vec3, flight: f32, height: f32) {
        if target.is_finite() && flight > 0.0 {
            self.leap = Some((self.feet, target, flight, height));
        }
    }

    /// Applies a requested state change after the brain's update; returns the new state.
    pub fn take_transition(&mut self) -> Option<String> {
        let next = self.pending.take()?;
        if next == self.state {
            return None;
        }
        self.state = next.clone();
        self.state_time = 0.0;
        self.attack = None;
        Some(next)
    }

    /// Takes a hit; a soldier staggers, the boss does not. Returns whether it landed.
    pub fn take_hit(&mut self, damage: f32) -> bool {
        if !self.alive() || !self.active || !damage.is_finite() {
            return false;
        }
        self.hp = (self.hp - damage.max(0.0)).max(0.0);
        self.events.push(EnemyEvent::Sparks);
        self.events.push(EnemyEvent::Sound("hit"));
        if self.hp <= 0.0 {
            self.pending = Some("death".into());
        } else if self.kind.staggers() {
            self.pending = Some("damage".into());
        }
        true
    }
}

/// What decides an enemy's behaviour: the built-in brains below, or the Lua state scripts
/// (`script/`). The engine calls `enter` after every transition and `update` every tick.
pub trait Brains {
    fn enter(&mut self, e: &mut Enemy, s: &Senses, rng: &mut Rng);
    fn update(&mut self, e: &mut Enemy, s: &Senses, rng: &mut Rng, durations: &ClipLengths, dt: f32);
}

/// The built-in behaviour, in Rust.
pub struct BuiltIn;

impl Brains for BuiltIn {
    fn enter(&mut self, e: &mut Enemy, _s: &Senses, rng: &mut Rng) {
        fallback_enter(e, rng);
    }
    fn update(&mut self, e: &mut Enemy, s: &Senses, rng: &mut Rng, durations: &ClipLengths, dt: f32) {
        fallback_update(e, s, rng, durations, dt);
    }
}

/// The built-in behaviour: each state's `enter`.
pub fn fallback_enter(e: &mut Enemy, rng: &mut Rng) {
    match (e.kind, e.state.as_str()) {
        (_, "idle") => e.play("idle", true),
        (_, "move") => e.play("run", true),
        (_, "back") => e.play("walk", true),
        (_, "damage") => e.play("hit", false),
        (_, "death") => {
            e.play("death", false);
            e.events.push(EnemyEvent::Sound(if e.kind == Kind::Boss { "boss_roar" } else { "death" }));
        }
        (Kind::Soldier, "attack") => {
            let _ = e.start_attack("slash");
        }
        (Kind::Soldier, "attack_break") => {
            e.play("idle", true);
            let pause = rng.range(0.5, 1.0);
            e.set_cooldown("break", pause);
        }
        (Kind::Boss, "start") | (Kind::Boss, "scream") => {
            e.play("scream", false);
            e.events.push(EnemyEvent::Sound("boss_roar"));
            e.events.push(EnemyEvent::Shake(0.35));
        }
        (Kind::Boss, "swipe_attack") => {
            let _ = e.start_attack("swipe");
        }
        (Kind::Boss, "jump_attack") => {
            let _ = e.start_attack("jump");
        }
        _ => {}
    }
}

/// The built-in behaviour: each state's `update`.
// One arm per state, as a state script reads; guards in the patterns would hide the list.
#[allow(clippy::collapsible_match)]
pub fn fallback_update(e: &mut Enemy, s: &Senses, rng: &mut Rng, durations: &BTreeMap<String, f32>, dt: f32) {
    let d = e.distance_to(s.hero_feet);
    let t = e.state_time;
    match (e.kind, e.state.as_str()) {
        (Kind::Soldier, "idle") => {
            if s.hero_alive && d < 9.0 {
                e.set_state("move");
            }
        }
        (Kind::Soldier, "move") => {
            if !s.hero_alive || e.distance_to(e.home) > 14.0 || d > 13.0 {
                e.set_state("back");
            } else if d < 1.9 && e.cooldown_ready("slash") {
                e.set_state("attack");
            } else if d > 1.5 {
                e.move_toward(s.hero_feet, 3.2, dt);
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
            if s.hero_alive && d < 6.0 {
                e.set_state("move");
            } else if e.distance_to(e.home) < 0.4 {
                e.turn_toward(e.home + facing(e.home_yaw), 4.0, dt);
                if t > 0.5 {
                    e.set_state("idle");
                }
            } else {
                e.move_toward(e.home, 2.4, dt);
            }
        }
        (Kind::Soldier, "damage") => {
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
            if !s.hero_alive {
                e.set_state("idle");
            } else if d < 3.8 && e.cooldown_ready("swipe") {
                e.set_state("swipe_attack");
            } else if (6.0..16.0).contains(&d) && e.cooldown_ready("jump") && rng.chance(0.02) {
                e.set_state("jump_attack");
            } else if t > 3.0 && e.cooldown_ready("scream") && rng.chance(0.004) {
                e.set_state("scream");
            } else if d > 3.0 {
                e.move_toward(s.hero_feet, if d > 10.0 { 4.6 } else { 3.0 }, dt);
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
                e.set_cooldown("swipe", 1.4);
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
                e.set_cooldown("jump", 7.0);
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
