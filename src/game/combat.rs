//! Attacks: which clip, when the blade can hit (a window of the attack's time), how hard and
//! where. The hero's combo is this table's; the enemies' attacks are data in each kind's
//! folder (`scripts/ai/<kind>/attacks.toml`, read by `attacks.rs`), so a hit window follows
//! its animation and a modder retunes an attack without a rebuild.

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttackDef {
    pub name: &'static str,
    /// The clip it plays, and for how long (the clip's length), in the clip's own seconds.
    pub clip: &'static str,
    pub duration: f32,
    /// Playback speed: the clip and every time of the attack run this much faster.
    pub speed: f32,
    /// Seconds into the attack (clip seconds) when the hit box is live; before it is the
    /// wind-up.
    pub window: (f32, f32),
    pub damage: f32,
    /// The hit box: a ball this far in front of the attacker, this high, of this radius.
    pub reach: f32,
    pub height: f32,
    pub radius: f32,
    /// Forward speed (m/s) while the attack runs, until the window closes: a lunge.
    pub lunge: f32,
    pub stamina: f32,
    /// An area attack (a landing) hits around the attacker instead of in front.
    pub around: bool,
    /// Speed (m/s) a hit pushes its target away with, decaying over a quarter second.
    pub knockback: f32,
    /// A hit interrupts what its target was doing (the hero's hit reaction).
    pub stagger: bool,
    /// Only a roll avoids it: the shield does not stop it and it cannot be parried (the
    /// boss's heavy attacks).
    pub unblockable: bool,
    /// How much it wears down its target's poise (an enemy reels when its poise runs out).
    pub poise: f32,
    /// A sound when the attack starts (the wind-up's warning), and one when its window opens.
    pub telegraph: Option<&'static str>,
    pub sound: Option<&'static str>,
}

const fn attack(name: &'static str, clip: &'static str, duration: f32, window: (f32, f32), damage: f32) -> AttackDef {
    AttackDef {
        name,
        clip,
        duration,
        speed: 1.0,
        window,
        damage,
        reach: 1.1,
        height: 1.1,
        radius: 0.8,
        lunge: 1.2,
        stamina: 0.0,
        around: false,
        knockback: 0.0,
        stagger: true,
        unblockable: false,
        poise: damage,
        telegraph: None,
        sound: None,
    }
}

/// The hero's three-step combo: overhead, horizontal, heavy. The light swings wear a
/// soldier's poise down (two of them make it reel); the heavy one breaks it and shoves.
pub const HERO_COMBO: [AttackDef; 3] = [
    AttackDef { stamina: 16.0, knockback: 1.2, ..attack("combo1", "attack1", 0.55, (0.16, 0.32), 20.0) },
    AttackDef { stamina: 16.0, knockback: 1.2, ..attack("combo2", "attack2", 0.55, (0.14, 0.30), 20.0) },
    AttackDef {
        stamina: 24.0,
        lunge: 2.4,
        radius: 0.95,
        knockback: 4.0,
        poise: 57.0,
        ..attack("combo3", "attack3", 0.75, (0.34, 0.50), 38.0)
    },
];

/// Ticks of hit-stop a blow of `damage` gives attacker and target (a heavy blow's weight).
pub fn hitstop_ticks(damage: f32) -> u32 {
    if damage >= 30.0 {
        6
    } else if damage > 0.0 {
        3
    } else {
        0
    }
}

/// Hit-stop of a parry: the moment the blade is turned.
pub const PARRY_HITSTOP: u32 = 8;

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

    /// Advances the attack by `dt` seconds of game time (its own time runs `speed` times
    /// faster).
    pub fn advance(&mut self, dt: f32) {
        self.t += dt * self.def.speed;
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
        for a in HERO_COMBO.iter() {
            assert!(0.0 < a.window.0 && a.window.0 < a.window.1 && a.window.1 < a.duration, "{}", a.name);
            assert!(a.damage > 0.0 && a.radius > 0.0, "{}", a.name);
        }
    }
}
