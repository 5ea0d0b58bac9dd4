//! The hero: moves relative to the camera and turns smoothly, dashes (draining stamina),
//! rolls (invulnerable for part of it), attacks in a three-step combo, raises its shield
//! (a block that costs stamina and lets some damage through, and a parry in the first
//! moment of raising it), drinks potions, is hit, dies. Every action but walking costs
//! stamina, and none starts at zero. Locked on an enemy it faces it and strafes. Pure logic
//! on the fixed tick; `world/` moves its capsule and decides what a blow does
//! (`receive`).
//!
//! The hero, its state and what others read of it are here; its tick (`actions`), what
//! blows do to it (`blows`) and the directions it moves and faces by (`bearing`) have modules
//! of their own.

mod actions;
mod bearing;
mod blows;

use glam::Vec3;

use super::combat::ActiveAttack;
#[cfg(test)]
use super::input::InputFrame;

pub use bearing::{camera_basis, facing, turn_towards, world_direction, yaw_of};
pub use blows::{Blow, Received, KNOCKBACK_TIME};

pub const MAX_HP: f32 = 100.0;
pub const MAX_STAMINA: f32 = 100.0;
pub const RUN_SPEED: f32 = 4.2;
pub const DASH_SPEED: f32 = 7.5;
/// Stamina per second while dashing.
pub const DASH_DRAIN: f32 = 26.0;
pub const ROLL_COST: f32 = 28.0;
pub const ROLL_TIME: f32 = 0.8;
pub const ROLL_SPEED: f32 = 6.5;
/// Seconds of the roll during which nothing hurts the hero: a third of a second, so a roll
/// is timed, not mashed.
pub const ROLL_INVULNERABLE: (f32, f32) = (0.06, 0.4);
pub const STAMINA_REGEN: f32 = 35.0;
/// Behind a raised shield stamina comes back at this fraction of the rate.
pub const BLOCK_REGEN: f32 = 0.3;
/// Walking speed behind the shield (m/s).
pub const BLOCK_WALK: f32 = 1.8;
/// Stamina a blocked blow costs per point of its damage, and the share of its damage that
/// still gets through (chip damage).
pub const BLOCK_STAMINA_PER_DAMAGE: f32 = 2.2;
pub const BLOCK_CHIP: f32 = 0.15;
/// Blows from within this angle of the hero's facing (either side) meet the shield.
pub const BLOCK_ARC_COS: f32 = 0.34;
/// The first seconds of raising the shield are a parry: the blow is turned, costs nothing,
/// and staggers the attacker. It re-arms only after the shield has been down this long (no
/// parry by tapping).
pub const PARRY_WINDOW: f32 = 0.2;
pub const PARRY_REARM: f32 = 0.5;
/// Seconds the hero reels when a blocked blow costs more stamina than it has.
pub const GUARD_BREAK_TIME: f32 = 1.0;
/// Seconds after spending stamina before it regenerates.
pub const STAMINA_DELAY: f32 = 0.6;
pub const HIT_TIME: f32 = 0.4;
/// After a hit the hero cannot be hit again for this long (no stun-lock).
pub const HIT_GRACE: f32 = 0.8;
pub const POTION_TIME: f32 = 0.9;
pub const POTION_HEAL: f32 = 45.0;
/// Radians per second the hero turns towards where it moves.
pub const TURN_RATE: f32 = 14.0;

#[derive(Clone, Debug, PartialEq)]
pub enum HeroState {
    Free,
    Roll {
        t: f32,
        dir: Vec3,
    },
    Attack {
        step: usize,
        attack: ActiveAttack,
        queued: bool,
    },
    /// The shield raised `t` seconds ago (a parry while `parry` and `t < PARRY_WINDOW`).
    Block {
        t: f32,
        parry: bool,
    },
    /// Reeling from a hit (`length` seconds: a guard break lasts longer).
    Hit {
        t: f32,
        length: f32,
    },
    Drink {
        t: f32,
    },
    Dead {
        t: f32,
    },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Hero {
    pub feet: Vec3,
    /// Facing: 0 looks along +Z (the figures' front), increasing anticlockwise from above.
    pub yaw: f32,
    pub hp: f32,
    pub stamina: f32,
    pub potions: u32,
    pub state: HeroState,
    /// Seconds since stamina was last spent.
    pub since_spent: f32,
    /// Seconds left during which hits are ignored (after a hit).
    pub grace: f32,
    /// Horizontal speed this tick (m/s), for the walk/run blend.
    pub speed: f32,
    pub dashing: bool,
    /// Vertical speed (m/s): gravity while airborne.
    pub vertical: f32,
    /// The last place the hero stood on ground, for the (never expected) fall out of the level.
    pub last_ground: Vec3,
    /// A knockback's velocity (m/s, horizontal), decaying to nothing in KNOCKBACK_TIME.
    pub push: Vec3,
    /// Ticks of hit-stop left: the hero's clocks stand still (a blow's weight). Presses made
    /// meanwhile wait in `buffered`.
    pub hitstop: u32,
    pub buffered: u16,
    /// Seconds since the shield was last lowered (a parry needs PARRY_REARM).
    pub since_block: f32,
}

/// What the hero wants to do this tick: a horizontal velocity, and sounds to make.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeroIntent {
    pub velocity: Vec3,
    pub sounds: Vec<&'static str>,
}

impl Hero {
    pub fn new(feet: Vec3, yaw: f32) -> Hero {
        Hero {
            feet,
            yaw,
            hp: MAX_HP,
            stamina: MAX_STAMINA,
            potions: 0,
            state: HeroState::Free,
            since_spent: 10.0,
            grace: 0.0,
            speed: 0.0,
            dashing: false,
            vertical: 0.0,
            last_ground: feet,
            push: Vec3::ZERO,
            hitstop: 0,
            buffered: 0,
            since_block: 10.0,
        }
    }

    pub fn alive(&self) -> bool {
        !matches!(self.state, HeroState::Dead { .. })
    }

    pub fn rolling(&self) -> bool {
        matches!(self.state, HeroState::Roll { .. })
    }

    /// The state's name as enemies' scripts read it (`game.hero_state()`).
    pub fn state_name(&self) -> &'static str {
        match self.state {
            HeroState::Free => "free",
            HeroState::Roll { .. } => "roll",
            HeroState::Attack { .. } => "attack",
            HeroState::Hit { .. } => "hit",
            HeroState::Block { .. } => "block",
            HeroState::Drink { .. } => "drink",
            HeroState::Dead { .. } => "dead",
        }
    }

    pub fn attacking(&self) -> bool {
        matches!(self.state, HeroState::Attack { .. })
    }

    /// Hits pass through: rolling in its window, just hit, or dead.
    pub fn invulnerable(&self) -> bool {
        match &self.state {
            HeroState::Roll { t, .. } => *t >= ROLL_INVULNERABLE.0 && *t <= ROLL_INVULNERABLE.1,
            HeroState::Dead { .. } => true,
            _ => self.grace > 0.0,
        }
    }

    fn spend(&mut self, amount: f32) {
        self.stamina = (self.stamina - amount).max(0.0);
        self.since_spent = 0.0;
    }

    pub fn blocking(&self) -> bool {
        matches!(self.state, HeroState::Block { .. })
    }

    /// The clip the hero's figure plays and its time, looping or not.
    pub fn clip(&self) -> (&'static str, f32, bool) {
        match &self.state {
            HeroState::Free if self.speed > 5.0 => ("run", 0.0, true),
            HeroState::Free if self.speed > 0.3 => ("walk", 0.0, true),
            HeroState::Free => ("idle", 0.0, true),
            HeroState::Drink { t } => ("idle", *t, true),
            HeroState::Roll { t, .. } => ("roll", *t, false),
            HeroState::Attack { attack, .. } => (attack.def.clip, attack.t, false),
            HeroState::Hit { t, .. } => ("hit", *t, false),
            HeroState::Block { t, .. } => ("block", *t, true),
            HeroState::Dead { t } => ("death", *t, false),
        }
    }
}

/// A frame with only `buttons` held (for the tests).
#[cfg(test)]
fn press(buttons: u16) -> InputFrame {
    InputFrame { buttons, ..Default::default() }
}
