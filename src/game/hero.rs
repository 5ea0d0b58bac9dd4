//! The hero: moves relative to the camera and turns smoothly, dashes (draining stamina),
//! rolls (invulnerable for part of it), attacks in a three-step combo, raises its shield
//! (a block that costs stamina and lets some damage through, and a parry in the first
//! moment of raising it), drinks potions, is hit, dies. Every action but walking costs
//! stamina, and none starts at zero. Locked on an enemy it faces it and strafes. Pure logic
//! on the fixed tick; `world.rs` moves its capsule and decides what a blow does
//! (`receive`).

use glam::{Vec2, Vec3};

use super::combat::{ActiveAttack, HERO_COMBO};
use super::input::{self, InputFrame};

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

/// What the hero wants to do this tick: a horizontal velocity, and sounds to make.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeroIntent {
    pub velocity: Vec3,
    pub sounds: Vec<&'static str>,
}

pub fn facing(yaw: f32) -> Vec3 {
    Vec3::new(yaw.sin(), 0.0, yaw.cos())
}

pub fn yaw_of(dir: Vec3) -> f32 {
    dir.x.atan2(dir.z)
}

/// Turns `from` towards `to` by at most `max` radians, the short way round.
pub fn turn_towards(from: f32, to: f32, max: f32) -> f32 {
    let mut d = (to - from) % std::f32::consts::TAU;
    if d > std::f32::consts::PI {
        d -= std::f32::consts::TAU;
    } else if d < -std::f32::consts::PI {
        d += std::f32::consts::TAU;
    }
    let r = from + d.clamp(-max, max);
    if r.is_finite() {
        r % std::f32::consts::TAU
    } else {
        0.0
    }
}

/// The camera's forward and right on the ground for its yaw: it looks along -(sin, 0, cos),
/// and right is 90 degrees clockwise from that.
pub fn camera_basis(camera_yaw: f32) -> (Vec3, Vec3) {
    let forward = -Vec3::new(camera_yaw.sin(), 0.0, camera_yaw.cos());
    let right = Vec3::new(camera_yaw.cos(), 0.0, -camera_yaw.sin());
    (forward, right)
}

/// The camera-relative stick as a world direction (XZ) and its strength in [0, 1].
pub fn world_direction(stick: Vec2, camera_yaw: f32) -> (Vec3, f32) {
    let (forward, right) = camera_basis(camera_yaw);
    let v = right * stick.x + forward * stick.y;
    let len = v.length();
    if len < 0.15 {
        (Vec3::ZERO, 0.0)
    } else {
        (v / len, len.min(1.0))
    }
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

    /// Takes a hit of `damage`; returns whether it landed.
    pub fn take_hit(&mut self, damage: f32) -> bool {
        self.take_blow(damage, true, Vec3::ZERO)
    }

    pub fn blocking(&self) -> bool {
        matches!(self.state, HeroState::Block { .. })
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
        let HeroState::Block { t, parry } = self.state else {
            return if self.take_blow(blow.damage, blow.stagger, blow.push) { Received::Hit } else { Received::Missed };
        };
        if blow.unblockable || !faces {
            return if self.take_blow(blow.damage, blow.stagger, blow.push) { Received::Hit } else { Received::Missed };
        }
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

    /// One tick of the hero's logic for `input` (with `pressed` edges), the camera's yaw,
    /// and where the enemy it is locked on stands (it faces it, and strafes round it).
    pub fn update(
        &mut self,
        dt: f32,
        input: &InputFrame,
        pressed: u16,
        camera_yaw: f32,
        lock: Option<Vec3>,
    ) -> HeroIntent {
        let mut out = HeroIntent::default();
        if self.hitstop > 0 {
            // A blow's weight: the hero's clocks stand still; presses wait for the end.
            self.hitstop -= 1;
            self.buffered |= pressed;
            self.speed = 0.0;
            return out;
        }
        let pressed = pressed | std::mem::take(&mut self.buffered);
        self.grace = (self.grace - dt).max(0.0);
        self.since_spent += dt;
        let (dir, strength) = world_direction(input.movement, camera_yaw);
        let towards_lock = lock.map(|p| Vec3::new(p.x - self.feet.x, 0.0, p.z - self.feet.z).normalize_or_zero());
        let towards_lock = towards_lock.filter(|d| *d != Vec3::ZERO);
        let mut velocity = Vec3::ZERO;
        self.dashing = false;
        let blocking_before = self.blocking();
        let state = std::mem::replace(&mut self.state, HeroState::Free);
        self.state = match state {
            HeroState::Dead { t } => HeroState::Dead { t: t + dt },
            HeroState::Hit { t, length } => {
                if t + dt >= length {
                    HeroState::Free
                } else {
                    HeroState::Hit { t: t + dt, length }
                }
            }
            HeroState::Drink { t } => {
                velocity = dir * strength * 1.2;
                if t + dt >= POTION_TIME {
                    self.hp = (self.hp + POTION_HEAL).min(MAX_HP);
                    HeroState::Free
                } else {
                    HeroState::Drink { t: t + dt }
                }
            }
            HeroState::Roll { t, dir: roll_dir } => {
                let t = t + dt;
                // Full speed, then easing to a stop over the last third.
                let k = if t < ROLL_TIME * 0.66 { 1.0 } else { ((ROLL_TIME - t) / (ROLL_TIME * 0.34)).max(0.0) };
                velocity = roll_dir * ROLL_SPEED * k;
                if t >= ROLL_TIME {
                    HeroState::Free
                } else {
                    HeroState::Roll { t, dir: roll_dir }
                }
            }
            HeroState::Block { t, parry } => {
                if !input.held(input::BLOCK) {
                    HeroState::Free
                } else if pressed & input::ROLL != 0 && self.stamina > 0.0 {
                    self.start_roll(dir, &mut out)
                } else {
                    velocity = dir * strength * BLOCK_WALK;
                    let face = towards_lock.or((strength > 0.0).then_some(dir));
                    if let Some(f) = face {
                        self.yaw = turn_towards(self.yaw, yaw_of(f), TURN_RATE * 0.6 * dt);
                    }
                    HeroState::Block { t: t + dt, parry }
                }
            }
            HeroState::Attack { step, mut attack, mut queued } => {
                attack.t += dt;
                // Early in a swing the hero can still aim it (at the enemy it is locked on).
                if attack.t < attack.def.window.0 {
                    if let Some(f) = towards_lock {
                        self.yaw = turn_towards(self.yaw, yaw_of(f), 10.0 * dt);
                    } else if strength > 0.0 {
                        self.yaw = turn_towards(self.yaw, yaw_of(dir), 6.0 * dt);
                    }
                }
                if attack.t < attack.def.window.1 {
                    velocity = facing(self.yaw) * attack.def.lunge;
                }
                if pressed & input::ATTACK != 0 && attack.t >= attack.def.window.0 * 0.5 {
                    queued = true;
                }
                let recovering = attack.t > attack.def.window.1;
                if recovering && pressed & input::ROLL != 0 && self.stamina > 0.0 {
                    self.start_roll(dir, &mut out)
                } else if recovering && input.held(input::BLOCK) && !queued && self.stamina > 0.0 {
                    self.raise_shield()
                } else if attack.done() {
                    if queued && step + 1 < HERO_COMBO.len() && self.stamina > 0.0 {
                        let next = HERO_COMBO[step + 1];
                        self.spend(next.stamina);
                        out.sounds.push("swing");
                        HeroState::Attack { step: step + 1, attack: ActiveAttack::new(next), queued: false }
                    } else {
                        HeroState::Free
                    }
                } else {
                    HeroState::Attack { step, attack, queued }
                }
            }
            HeroState::Free => {
                if pressed & input::ROLL != 0 && self.stamina > 0.0 {
                    self.start_roll(dir, &mut out)
                } else if pressed & input::ATTACK != 0 && self.stamina > 0.0 {
                    let first = HERO_COMBO[0];
                    self.spend(first.stamina);
                    out.sounds.push("swing");
                    if let Some(f) = towards_lock {
                        self.yaw = yaw_of(f);
                    } else if strength > 0.0 {
                        self.yaw = yaw_of(dir);
                    }
                    HeroState::Attack { step: 0, attack: ActiveAttack::new(first), queued: false }
                } else if input.held(input::BLOCK) && self.stamina > 0.0 {
                    self.raise_shield()
                } else if pressed & input::POTION != 0 && self.potions > 0 && self.hp < MAX_HP {
                    self.potions -= 1;
                    out.sounds.push("potion");
                    HeroState::Drink { t: 0.0 }
                } else {
                    if strength > 0.0 {
                        let dash = input.held(input::DASH) && self.stamina > 0.0;
                        let speed = if dash { DASH_SPEED } else { RUN_SPEED * strength };
                        if dash {
                            self.dashing = true;
                            self.spend(DASH_DRAIN * dt);
                        }
                        velocity = dir * speed;
                        // Locked on, it keeps facing the enemy and strafes (a dash breaks off).
                        let face = if dash { dir } else { towards_lock.unwrap_or(dir) };
                        self.yaw = turn_towards(self.yaw, yaw_of(face), TURN_RATE * dt);
                    } else if let Some(f) = towards_lock {
                        self.yaw = turn_towards(self.yaw, yaw_of(f), TURN_RATE * 0.5 * dt);
                    }
                    HeroState::Free
                }
            }
        };
        if blocking_before && !self.blocking() {
            self.since_block = 0.0;
        } else if !self.blocking() {
            self.since_block += dt;
        }
        if self.since_spent >= STAMINA_DELAY {
            let rate = if self.blocking() { STAMINA_REGEN * BLOCK_REGEN } else { STAMINA_REGEN };
            self.stamina = (self.stamina + rate * dt).min(MAX_STAMINA);
        }
        self.speed = Vec2::new(velocity.x, velocity.z).length();
        out.velocity = velocity;
        out
    }

    /// The shield goes up: a parry for its first moment if it has been down long enough.
    fn raise_shield(&mut self) -> HeroState {
        HeroState::Block { t: 0.0, parry: self.since_block >= PARRY_REARM }
    }

    fn start_roll(&mut self, dir: Vec3, out: &mut HeroIntent) -> HeroState {
        let dir = if dir == Vec3::ZERO { facing(self.yaw) } else { dir };
        self.yaw = yaw_of(dir);
        self.spend(ROLL_COST);
        out.sounds.push("roll");
        HeroState::Roll { t: 0.0, dir }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::input::{ATTACK, DASH, ROLL};

    fn press(b: u16) -> InputFrame {
        InputFrame { buttons: b, ..Default::default() }
    }

    #[test]
    fn turning_takes_the_short_way_and_is_rate_limited() {
        let y = turn_towards(3.0, -3.0, 0.1);
        assert!(y > 3.0, "from 3 to -3 rad goes through pi: {y}");
        assert!((turn_towards(0.0, 1.0, 0.25) - 0.25).abs() < 1e-6);
        assert_eq!(turn_towards(0.0, f32::NAN, 0.1), 0.0);
    }

    #[test]
    fn stick_forward_moves_away_from_the_camera() {
        // A camera at yaw 0 sits on +Z of the hero and looks towards -Z.
        let (d, s) = world_direction(Vec2::new(0.0, 1.0), 0.0);
        assert!((d - Vec3::NEG_Z).length() < 1e-6 && s == 1.0);
        let (d, _) = world_direction(Vec2::new(1.0, 0.0), 0.0);
        assert!((d - Vec3::X).length() < 1e-6);
        assert_eq!(world_direction(Vec2::new(0.05, 0.05), 1.0).1, 0.0, "dead zone");
    }

    #[test]
    fn dash_drains_stamina_and_a_roll_costs_it_then_regenerates() {
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        let dash = InputFrame { movement: Vec2::new(0.0, 1.0), buttons: DASH, ..Default::default() };
        for _ in 0..60 {
            h.update(1.0 / 60.0, &dash, 0, 0.0, None);
        }
        assert!((h.stamina - (MAX_STAMINA - DASH_DRAIN)).abs() < 0.5, "{}", h.stamina);
        assert!(h.speed > RUN_SPEED);
        h.update(1.0 / 60.0, &press(ROLL), ROLL, 0.0, None);
        assert!(h.rolling());
        for _ in 0..120 {
            h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0, None);
        }
        assert!(!h.rolling() && h.stamina > 60.0, "{}", h.stamina);
    }

    #[test]
    fn combo_chains_only_when_pressed_again_and_hits_wait_for_their_window() {
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        let dt = 1.0 / 60.0;
        h.update(dt, &press(ATTACK), ATTACK, 0.0, None);
        let mut steps = vec![];
        for k in 0..200 {
            // Press again every 15 ticks through the three swings (1.85 s), then stop.
            let p = if k % 15 == 0 && k < 100 { ATTACK } else { 0 };
            h.update(dt, &press(p), p, 0.0, None);
            if let HeroState::Attack { step, .. } = &h.state {
                if steps.last() != Some(step) {
                    steps.push(*step);
                }
            }
        }
        assert_eq!(steps, vec![0, 1, 2]);
        assert_eq!(h.state, HeroState::Free);
        // Without a second press the combo stops after the first swing.
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        h.update(dt, &press(ATTACK), ATTACK, 0.0, None);
        for _ in 0..60 {
            h.update(dt, &InputFrame::default(), 0, 0.0, None);
        }
        assert_eq!(h.state, HeroState::Free);
    }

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

    #[test]
    fn no_action_starts_at_zero_stamina_and_the_parry_rearms_only_after_a_pause() {
        let dt = 1.0 / 60.0;
        for b in [ROLL, input::ATTACK, input::BLOCK] {
            let mut h = Hero::new(Vec3::ZERO, 0.0);
            h.stamina = 0.0;
            h.since_spent = 0.0;
            h.update(dt, &press(b), b, 0.0, None);
            assert_eq!(h.state, HeroState::Free, "button {b} at zero stamina");
        }
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        h.update(dt, &press(input::BLOCK), input::BLOCK, 0.0, None);
        assert!(matches!(h.state, HeroState::Block { parry: true, .. }));
        h.update(dt, &InputFrame::default(), 0, 0.0, None);
        h.update(dt, &press(input::BLOCK), input::BLOCK, 0.0, None);
        assert!(matches!(h.state, HeroState::Block { parry: false, .. }), "tapped again at once: no parry");
    }
}
