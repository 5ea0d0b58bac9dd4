//! What a blow does to the hero: rolled through, parried, blocked (chip damage and stamina),
//! a broken guard, or a hit (its reaction, the grace after it, and the knockback).

use glam::Vec3;

use super::{facing, Hero, HeroState};
use super::{BLOCK_ARC_COS, BLOCK_CHIP, BLOCK_STAMINA_PER_DAMAGE, GUARD_BREAK_TIME, HIT_GRACE, HIT_TIME, PARRY_WINDOW};

/// A blow coming at the hero: from where, how hard, and what it can be met with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Blow {
    pub from: Vec3,
    pub damage: f32,
    pub stagger: bool,
    pub push: Vec3,
    /// Only a roll avoids it (the boss's heavy attacks).
    pub unblockable: bool,
}

/// What a blow did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Received {
    /// Nothing: rolling through it, just hit, or dead.
    Missed,
    Hit,
    /// Met by the shield: chip damage and stamina.
    Blocked,
    /// Turned in the parry window: no damage; the attacker reels.
    Parried,
    /// The shield could not pay for it: the hero reels, open.
    GuardBroken,
}

/// Seconds a knockback takes to die away.
pub const KNOCKBACK_TIME: f32 = 0.25;

impl Hero {
    /// Takes a hit of `damage`; returns whether it landed.
    pub fn take_hit(&mut self, damage: f32) -> bool {
        self.take_blow(damage, true, Vec3::ZERO)
    }

    /// Meets `blow`: rolled through, parried or blocked when the shield is up and faces it
    /// (a parry in the window, else a block that costs stamina and lets chip damage
    /// through, or breaks the guard when stamina cannot pay), else a hit.
    pub fn receive(&mut self, blow: Blow) -> Received {
        if self.invulnerable() || !blow.damage.is_finite() || !blow.from.is_finite() {
            return Received::Missed;
        }
        let to = Vec3::new(blow.from.x - self.feet.x, 0.0, blow.from.z - self.feet.z).normalize_or_zero();
        let faces = to == Vec3::ZERO || to.dot(facing(self.yaw)) >= BLOCK_ARC_COS;
        // The shield meets it only when it is up, faces the blow, and the blow can be blocked.
        let (t, parry) = match self.state {
            HeroState::Block { t, parry } if !blow.unblockable && faces => (t, parry),
            _ => {
                let landed = self.take_blow(blow.damage, blow.stagger, blow.push);
                return if landed { Received::Hit } else { Received::Missed };
            }
        };
        let damage = blow.damage.max(0.0);
        if parry && t < PARRY_WINDOW {
            return Received::Parried;
        }
        let cost = damage * BLOCK_STAMINA_PER_DAMAGE;
        let push = if blow.push.is_finite() { blow.push * 0.5 } else { Vec3::ZERO };
        self.push = Vec3::new(push.x, 0.0, push.z);
        self.hp = (self.hp - damage * BLOCK_CHIP).max(0.0);
        self.since_spent = 0.0;
        if self.hp <= 0.0 {
            self.state = HeroState::Dead { t: 0.0 };
            return Received::Hit;
        }
        if cost > self.stamina {
            self.stamina = 0.0;
            self.since_block = 0.0;
            self.grace = 0.3;
            self.state = HeroState::Hit { t: 0.0, length: GUARD_BREAK_TIME };
            return Received::GuardBroken;
        }
        self.stamina -= cost;
        Received::Blocked
    }

    /// Takes a hit of `damage` that interrupts the hero (`stagger`: its hit reaction) or not,
    /// and pushes it at `push` m/s (a knockback); returns whether it landed.
    pub fn take_blow(&mut self, damage: f32, stagger: bool, push: Vec3) -> bool {
        if self.invulnerable() || !damage.is_finite() {
            return false;
        }
        self.hp = (self.hp - damage.max(0.0)).max(0.0);
        self.grace = HIT_GRACE;
        if self.hp <= 0.0 {
            self.state = HeroState::Dead { t: 0.0 };
        } else if stagger {
            if self.blocking() {
                self.since_block = 0.0;
            }
            self.state = HeroState::Hit { t: 0.0, length: HIT_TIME };
        }
        if push.is_finite() {
            self.push = Vec3::new(push.x, 0.0, push.z);
        }
        true
    }

    /// This tick's share of the knockback (m/s), which then decays.
    pub fn take_push(&mut self, dt: f32) -> Vec3 {
        let now = self.push;
        let fade = (1.0 - dt / KNOCKBACK_TIME).max(0.0);
        self.push = if now.length_squared() * fade * fade < 1e-4 { Vec3::ZERO } else { now * fade };
        now
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::hero::{press, MAX_HP, MAX_STAMINA};
    use crate::game::input::{InputFrame, ROLL};

    #[test]
    fn rolling_is_invulnerable_only_in_its_window() {
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        h.update(1.0 / 60.0, &press(ROLL), ROLL, 0.0, None);
        for _ in 0..6 {
            h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0, None);
        }
        assert!(!h.take_hit(30.0) && h.hp == MAX_HP);
        for _ in 0..34 {
            h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0, None);
        }
        assert!(h.take_hit(30.0) && h.hp == 70.0);
        assert!(!h.take_hit(30.0), "grace after a hit");
        assert!(!h.take_hit(f32::NAN));
    }

    fn blow(from: Vec3, damage: f32, unblockable: bool) -> Blow {
        Blow { from, damage, stagger: true, push: Vec3::ZERO, unblockable }
    }

    fn raised(parry: bool) -> Hero {
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        h.state = HeroState::Block { t: if parry { 0.05 } else { 1.0 }, parry };
        h
    }

    #[test]
    fn the_shield_meets_blows_from_the_front_only_and_never_the_unblockable() {
        // The hero faces +Z: a blow from +Z meets the shield, from -Z (behind) it lands.
        let ahead = Vec3::new(0.0, 0.0, 2.0);
        let mut h = raised(false);
        assert_eq!(h.receive(blow(ahead, 20.0, false)), Received::Blocked);
        assert!((h.hp - (MAX_HP - 20.0 * BLOCK_CHIP)).abs() < 1e-4);
        assert!((h.stamina - (MAX_STAMINA - 20.0 * BLOCK_STAMINA_PER_DAMAGE)).abs() < 1e-4);
        assert!(h.blocking(), "a block does not interrupt the guard");
        let mut h = raised(false);
        assert_eq!(h.receive(blow(-ahead, 20.0, false)), Received::Hit, "from behind");
        let mut h = raised(false);
        assert_eq!(h.receive(blow(ahead, 20.0, true)), Received::Hit, "unblockable");
        assert_eq!(h.hp, MAX_HP - 20.0);
        let mut h = raised(true);
        assert_eq!(h.receive(blow(ahead, 20.0, true)), Received::Hit, "an unblockable blow cannot be parried");
        let mut h = raised(true);
        assert_eq!(h.receive(blow(ahead, 20.0, false)), Received::Parried);
        assert_eq!((h.hp, h.stamina), (MAX_HP, MAX_STAMINA), "a parry costs nothing");
        // A blow the stamina cannot pay for breaks the guard: the hero reels, open.
        let mut h = raised(false);
        h.stamina = 10.0;
        assert_eq!(h.receive(blow(ahead, 20.0, false)), Received::GuardBroken);
        assert!(matches!(h.state, HeroState::Hit { length, .. } if length == GUARD_BREAK_TIME) && h.stamina == 0.0);
        let mut h = raised(false);
        assert_eq!(h.receive(blow(ahead, f32::NAN, false)), Received::Missed);
        assert_eq!(h.receive(blow(Vec3::NAN, 5.0, false)), Received::Missed);
    }
}
