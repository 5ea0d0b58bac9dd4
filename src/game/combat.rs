//! Attacks as data: which clip, when the blade can hit (a window of the clip's time), how
//! hard and where. The hero's combo and the enemies' attacks all come from this table, so a
//! hit window follows its animation and a modder's script names an attack, not numbers.

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttackDef {
    pub name: &'static str,
    /// The clip it plays, and for how long (the clip's length).
    pub clip: &'static str,
    pub duration: f32,
    /// Seconds into the attack when the hit box is live.
    pub window: (f32, f32),
    pub damage: f32,
    /// The hit box: a ball this far in front of the attacker, this high, of this radius.
    pub reach: f32,
    pub height: f32,
    pub radius: f32,
    /// Forward speed (m/s) while the attack runs: a lunge.
    pub lunge: f32,
    pub stamina: f32,
    /// An area attack (a landing) hits around the attacker instead of in front.
    pub around: bool,
}

const fn attack(name: &'static str, clip: &'static str, duration: f32, window: (f32, f32), damage: f32) -> AttackDef {
    AttackDef {
        name,
        clip,
        duration,
        window,
        damage,
        reach: 1.1,
        height: 1.1,
        radius: 0.8,
        lunge: 1.2,
        stamina: 0.0,
        around: false,
    }
}

/// The hero's three-step combo: overhead, horizontal, heavy.
pub const HERO_COMBO: [AttackDef; 3] = [
    AttackDef { stamina: 12.0, ..attack("combo1", "attack1", 0.55, (0.16, 0.32), 20.0) },
    AttackDef { stamina: 12.0, ..attack("combo2", "attack2", 0.55, (0.14, 0.30), 20.0) },
    AttackDef { stamina: 18.0, lunge: 2.4, radius: 0.95, ..attack("combo3", "attack3", 0.75, (0.34, 0.50), 38.0) },
];

pub const ENEMY_ATTACKS: &[AttackDef] = &[
    AttackDef { lunge: 1.5, ..attack("slash", "attack", 0.9, (0.45, 0.62), 15.0) },
    AttackDef {
        reach: 2.4,
        height: 1.6,
        radius: 1.9,
        lunge: 1.0,
        ..attack("swipe", "swipe_attack", 1.2, (0.50, 0.74), 25.0)
    },
    // The leap: the boss flies to where the hero stood and lands at 1.3 s, hitting around it.
    AttackDef {
        reach: 0.0,
        height: 0.6,
        radius: 3.6,
        lunge: 0.0,
        around: true,
        ..attack("jump", "jump_attack", 2.0, (1.28, 1.42), 30.0)
    },
];

pub fn enemy_attack(name: &str) -> Option<&'static AttackDef> {
    ENEMY_ATTACKS.iter().find(|a| a.name == name)
}

/// A running attack: its definition, its time, and whom it has hit (once each).
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveAttack {
    pub def: AttackDef,
    pub t: f32,
    pub hit: Vec<u32>,
}

impl ActiveAttack {
    pub fn new(def: AttackDef) -> ActiveAttack {
        ActiveAttack { def, t: 0.0, hit: Vec::new() }
    }

    pub fn live(&self) -> bool {
        self.t >= self.def.window.0 && self.t <= self.def.window.1
    }

    pub fn done(&self) -> bool {
        self.t >= self.def.duration
    }

    /// The hit box's centre for an attacker at `feet` facing `facing` (unit, XZ).
    pub fn hit_centre(&self, feet: Vec3, facing: Vec3) -> Vec3 {
        let forward = if self.def.around { Vec3::ZERO } else { facing * self.def.reach };
        feet + forward + Vec3::Y * self.def.height
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_fit_inside_their_attacks() {
        for a in HERO_COMBO.iter().chain(ENEMY_ATTACKS) {
            assert!(0.0 < a.window.0 && a.window.0 < a.window.1 && a.window.1 < a.duration, "{}", a.name);
            assert!(a.damage > 0.0 && a.radius > 0.0, "{}", a.name);
        }
        assert!(enemy_attack("swipe").is_some() && enemy_attack("nope").is_none());
    }
}
