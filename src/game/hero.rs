//! The hero: moves relative to the camera and turns smoothly, dashes (draining stamina),
//! rolls (invulnerable for part of it), attacks in a three-step combo, drinks potions, is
//! hit, dies. Pure logic on the fixed tick; `world.rs` moves its capsule.

use glam::{Vec2, Vec3};

use super::combat::{ActiveAttack, HERO_COMBO};
use super::input::{self, InputFrame};

pub const MAX_HP: f32 = 100.0;
pub const MAX_STAMINA: f32 = 100.0;
pub const RUN_SPEED: f32 = 4.2;
pub const DASH_SPEED: f32 = 7.5;
/// Stamina per second while dashing.
pub const DASH_DRAIN: f32 = 22.0;
pub const ROLL_COST: f32 = 22.0;
pub const ROLL_TIME: f32 = 0.8;
pub const ROLL_SPEED: f32 = 6.5;
/// Seconds of the roll during which nothing hurts the hero.
pub const ROLL_INVULNERABLE: (f32, f32) = (0.04, 0.5);
pub const STAMINA_REGEN: f32 = 35.0;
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
    Roll { t: f32, dir: Vec3 },
    Attack { step: usize, attack: ActiveAttack, queued: bool },
    Hit { t: f32 },
    Drink { t: f32 },
    Dead { t: f32 },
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
            self.state = HeroState::Hit { t: 0.0 };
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

    /// One tick of the hero's logic for `input` (with `pressed` edges), the camera's yaw.
    pub fn update(&mut self, dt: f32, input: &InputFrame, pressed: u8, camera_yaw: f32) -> HeroIntent {
        let mut out = HeroIntent::default();
        self.grace = (self.grace - dt).max(0.0);
        self.since_spent += dt;
        let (dir, strength) = world_direction(input.movement, camera_yaw);
        let mut velocity = Vec3::ZERO;
        self.dashing = false;
        let state = std::mem::replace(&mut self.state, HeroState::Free);
        self.state = match state {
            HeroState::Dead { t } => HeroState::Dead { t: t + dt },
            HeroState::Hit { t } => {
                if t + dt >= HIT_TIME {
                    HeroState::Free
                } else {
                    HeroState::Hit { t: t + dt }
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
            HeroState::Attack { step, mut attack, mut queued } => {
                attack.t += dt;
                // Early in a swing the hero can still aim it.
                if strength > 0.0 && attack.t < attack.def.window.0 {
                    self.yaw = turn_towards(self.yaw, yaw_of(dir), 6.0 * dt);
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
                    if strength > 0.0 {
                        self.yaw = yaw_of(dir);
                    }
                    HeroState::Attack { step: 0, attack: ActiveAttack::new(first), queued: false }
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
                        self.yaw = turn_towards(self.yaw, yaw_of(dir), TURN_RATE * dt);
                    }
                    HeroState::Free
                }
            }
        };
        if self.since_spent >= STAMINA_DELAY {
            self.stamina = (self.stamina + STAMINA_REGEN * dt).min(MAX_STAMINA);
        }
        self.speed = Vec2::new(velocity.x, velocity.z).length();
        out.velocity = velocity;
        out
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
            HeroState::Hit { t } => ("hit", *t, false),
            HeroState::Dead { t } => ("death", *t, false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::input::{ATTACK, DASH, ROLL};

    fn press(b: u8) -> InputFrame {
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
            h.update(1.0 / 60.0, &dash, 0, 0.0);
        }
        assert!((h.stamina - (MAX_STAMINA - DASH_DRAIN)).abs() < 0.5, "{}", h.stamina);
        assert!(h.speed > RUN_SPEED);
        h.update(1.0 / 60.0, &press(ROLL), ROLL, 0.0);
        assert!(h.rolling());
        for _ in 0..120 {
            h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0);
        }
        assert!(!h.rolling() && h.stamina > 60.0, "{}", h.stamina);
    }

    #[test]
    fn combo_chains_only_when_pressed_again_and_hits_wait_for_their_window() {
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        let dt = 1.0 / 60.0;
        h.update(dt, &press(ATTACK), ATTACK, 0.0);
        let mut steps = vec![];
        for k in 0..200 {
            // Press again every 15 ticks through the three swings (1.85 s), then stop.
            let p = if k % 15 == 0 && k < 100 { ATTACK } else { 0 };
            h.update(dt, &press(p), p, 0.0);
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
        h.update(dt, &press(ATTACK), ATTACK, 0.0);
        for _ in 0..60 {
            h.update(dt, &InputFrame::default(), 0, 0.0);
        }
        assert_eq!(h.state, HeroState::Free);
    }

    #[test]
    fn rolling_is_invulnerable_only_in_its_window() {
        let mut h = Hero::new(Vec3::ZERO, 0.0);
        h.update(1.0 / 60.0, &press(ROLL), ROLL, 0.0);
        for _ in 0..6 {
            h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0);
        }
        assert!(!h.take_hit(30.0) && h.hp == MAX_HP);
        for _ in 0..34 {
            h.update(1.0 / 60.0, &InputFrame::default(), 0, 0.0);
        }
        assert!(h.take_hit(30.0) && h.hp == 70.0);
        assert!(!h.take_hit(30.0), "grace after a hit");
        assert!(!h.take_hit(f32::NAN));
    }
}
