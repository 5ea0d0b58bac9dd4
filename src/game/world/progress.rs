//! The level's progress: the gates opening and closing as guards and gatekeepers fall,
//! potions picked up, the arena's trigger starting the boss fight, the checkpoint a death in
//! it goes back to, and the outcome (victory or death) after its delay.

use glam::{Mat4, Vec3};

use super::enemy_turns::despawn;
use super::{Checkpoint, GameEvent, GateRole, Phase, World};
use crate::game::camera::OrbitCamera;
use crate::game::enemy::{Enemy, Role};
use crate::game::hero::Hero;

/// How near the hero's feet come to a potion to pick it up (metres).
const PICKUP_RADIUS: f32 = 1.0;
/// Seconds a gate takes to rise or fall.
const GATE_TIME: f32 = 1.6;
/// Seconds after death (the hero's or the boss's) before the outcome is final.
const OUTCOME_DELAY: f32 = 2.5;

impl World {
    /// Gates, pickups, the arena's trigger, a restart at the checkpoint, and the outcome, after
    /// the tick's moves and blows.
    pub(super) fn update_world(&mut self, dt: f32) {
        // The hall gate opens once every guard (the soldiers, and modded kinds of that role)
        // is down.
        // Spawned guards do not count: reinforcements in the arena do not shut the hall.
        let soldiers_down =
            self.enemies.iter().filter(|e| e.kind.role() == Role::Guard && e.spawn_slot.is_none()).all(|e| !e.alive());
        let fight = self.phase == Phase::BossFight;
        // The arena's way opens once every gatekeeper is down (a level without one: open).
        let keepers_down = self
            .enemies
            .iter()
            .filter(|e| e.kind.role() == Role::Gatekeeper && e.spawn_slot.is_none())
            .all(|e| !e.alive());
        for gate in self.gates.iter_mut() {
            let want_closed = match gate.role {
                GateRole::Hall => !soldiers_down,
                GateRole::Arena => fight || !keepers_down,
            };
            if want_closed != gate.closed {
                gate.closed = want_closed;
                // Solid as soon as it starts to fall (nobody slips under it), open once up.
                if want_closed {
                    self.physics.set_gate_closed(gate.collider, true);
                }
                self.events.push(GameEvent::GateMoved(gate.role));
                self.events.push(GameEvent::Sound { name: "gate", at: self.hero.feet });
            }
            let target = if gate.closed { 0.0 } else { 1.0 };
            let step = dt / GATE_TIME;
            gate.raised =
                if gate.raised < target { (gate.raised + step).min(1.0) } else { (gate.raised - step).max(0.0) };
            if !gate.closed && gate.raised >= 0.5 {
                self.physics.set_gate_closed(gate.collider, false);
            }
        }
        // Pickups.
        for p in &mut self.potions {
            if !p.taken && p.position.distance(self.hero.feet) < PICKUP_RADIUS && self.hero.alive() {
                p.taken = true;
                self.hero.potions += 1;
                self.events.push(GameEvent::PotionTaken);
                self.events.push(GameEvent::Sound { name: "pickup", at: p.position });
            }
        }
        // The arena.
        if self.phase == Phase::Exploring
            && self.physics.triggers_touching(&self.hero_body, self.hero.feet).contains(&"boss_arena")
        {
            if self.checkpoint.is_none() {
                self.checkpoint =
                    Some(Checkpoint { feet: self.hero.feet, yaw: self.hero.yaw, potions: self.hero.potions });
            }
            self.start_boss_fight();
        }
        // A death in the boss fight starts the fight again from the checkpoint.
        if self.phase == Phase::BossFight && !self.hero.alive() && self.checkpoint.is_some() {
            if self.ending == 0.0 {
                self.events.push(GameEvent::HeroFell);
            }
            self.ending += dt;
            if self.ending >= OUTCOME_DELAY {
                self.restart_at_checkpoint();
            }
            return;
        }
        // Outcomes.
        // Victory once every enemy of the boss's role is down (a level may have several).
        let mut bosses = self.enemies.iter().filter(|e| e.kind.role() == Role::Boss).peekable();
        let boss_dead = bosses.peek().is_some() && bosses.all(|b| !b.alive());
        if !self.over() && (!self.hero.alive() || boss_dead) {
            self.ending += dt;
            if self.ending >= OUTCOME_DELAY {
                self.phase = if self.hero.alive() { Phase::Victory } else { Phase::Death };
                self.ended_tick = Some(self.tick);
                self.events.push(GameEvent::Outcome(self.phase));
            }
        }
    }

    /// The boss fight begins (again): the bosses wake and enter their first state.
    fn start_boss_fight(&mut self) {
        self.phase = Phase::BossFight;
        self.events.push(GameEvent::BossFightStarted);
        self.look_around();
        for e in self.enemies.iter_mut().filter(|e| e.kind.role() == Role::Boss && !e.despawned) {
            e.active = true;
            e.state_time = 0.0;
            self.brains.enter(e, &mut self.surroundings, &mut self.rng);
        }
    }

    /// After a death in the boss fight: the hero stands at the checkpoint whole, with the
    /// potions it had there; the bosses are as they were before the fight (whole, at home,
    /// asleep), enemies spawned since are gone; then the fight starts again.
    fn restart_at_checkpoint(&mut self) {
        let Some(c) = self.checkpoint else { return };
        self.deaths += 1;
        self.ending = 0.0;
        let mut hero = Hero::new(c.feet, c.yaw);
        hero.potions = c.potions;
        self.hero = hero;
        self.physics.place_character(&self.hero_body, c.feet);
        self.lock = None;
        for e in &mut self.enemies {
            if e.spawn_slot.is_some() && !e.despawned {
                despawn(&mut self.physics, e, &mut self.surroundings);
            } else if e.kind.role() == Role::Boss && !e.despawned {
                self.surroundings.release_token(e);
                let fresh = Enemy::new(e.id, e.kind, e.home, e.home_yaw, e.body);
                *e = fresh;
                e.grounded = true;
                self.physics.enable_character(&e.body);
                self.physics.place_character(&e.body, e.feet);
            }
        }
        self.camera = OrbitCamera::new(c.feet, c.yaw + std::f32::consts::PI, self.tick);
        self.events.push(GameEvent::RestartedAtCheckpoint);
        self.start_boss_fight();
    }

    /// Starts the game at the arena's checkpoint (a replay that begins there): the hall's
    /// guards and the gatekeepers are gone, the gates open, the potions before the arena in
    /// the hero's bag, the hero just inside the arena's gate.
    pub fn start_at_checkpoint(&mut self) -> Result<(), String> {
        let gate = self.gates.iter().find(|g| g.role == GateRole::Arena).ok_or("this level has no arena gate")?;
        let Some(arena) = self.physics.trigger_box("boss_arena") else {
            return Err("this level has no boss_arena trigger".into());
        };
        let gate_at = self.physics.gate_centre(gate.collider);
        // Just inside the arena's trigger, at the point of it nearest the gate.
        let (lo, hi) = (arena.0 - arena.1, arena.0 + arena.1);
        let edge = Vec3::new(gate_at.x.clamp(lo.x, hi.x), lo.y, gate_at.z.clamp(lo.z, hi.z));
        let inward = Vec3::new(arena.0.x - edge.x, 0.0, arena.0.z - edge.z).normalize_or_zero();
        let floor = self.nav.as_ref().and_then(|n| n.grids.first()).and_then(|g| g.floor_near(edge + inward * 0.6));
        let feet = floor.ok_or("no floor inside the arena's gate for the checkpoint")?;
        for e in &mut self.enemies {
            if matches!(e.kind.role(), Role::Guard | Role::Gatekeeper) && !e.despawned {
                despawn(&mut self.physics, e, &mut self.surroundings);
            }
        }
        let potions = self.potions.iter().filter(|p| !p.taken).count() as u32;
        for p in &mut self.potions {
            p.taken = true;
        }
        let yaw = crate::game::hero::yaw_of(inward);
        self.hero = Hero::new(feet, yaw);
        self.hero.potions = potions;
        self.physics.place_character(&self.hero_body, feet);
        for g in &mut self.gates {
            if g.role == GateRole::Hall || g.role == GateRole::Arena {
                g.closed = false;
                g.raised = 1.0;
                self.physics.set_gate_closed(g.collider, false);
            }
        }
        self.camera = OrbitCamera::new(feet, yaw + std::f32::consts::PI, self.tick);
        self.checkpoint = Some(Checkpoint { feet, yaw, potions });
        Ok(())
    }

    /// Where gate `g`'s draws are this tick: its placement raised by how open it is.
    pub fn gate_offset(&self, g: usize) -> Mat4 {
        let gate = &self.gates[g];
        let s = gate.raised * gate.raised * (3.0 - 2.0 * gate.raised);
        Mat4::from_translation(Vec3::Y * gate.lift * s)
    }
}
