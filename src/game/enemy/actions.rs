//! What a brain makes an enemy do during its turn: ask for a state, move and turn, play a
//! clip, start an attack, set cooldowns and timers, leap.

use glam::Vec3;

use super::{Enemy, EnemyEvent, MAX_COOLDOWNS, MAX_NAME_BYTES, MAX_TIMERS};
use crate::game::combat::ActiveAttack;
use crate::game::hero::{turn_towards, yaw_of};

impl Enemy {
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
}
