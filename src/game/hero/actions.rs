//! The hero's tick: walking and dashing relative to the camera, rolling, the three-step
//! combo, the shield raised and lowered, drinking a potion, reeling, and stamina spent and
//! regained; facing the enemy it is locked on.

use glam::{Vec2, Vec3};

use super::{facing, turn_towards, world_direction, yaw_of, Hero, HeroIntent, HeroState};
use super::{
    BLOCK_REGEN, BLOCK_WALK, DASH_DRAIN, DASH_SPEED, MAX_HP, MAX_STAMINA, PARRY_REARM, POTION_HEAL, POTION_TIME,
    ROLL_COST, ROLL_SPEED, ROLL_TIME, RUN_SPEED, STAMINA_DELAY, STAMINA_REGEN, TURN_RATE,
};
use crate::game::combat::{ActiveAttack, HERO_COMBO};
use crate::game::input::{self, InputFrame};

impl Hero {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::hero::press;
    use crate::game::input::{ATTACK, DASH, ROLL};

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
