//! The game world on the fixed tick: the hero, the enemies, gates, potions, the boss arena's
//! trigger, the camera, and what happened (events for sound, effects and the HUD). Given
//! the same seed and the same inputs it plays out identically: no clocks, no OS randomness,
//! ordered containers only.
//!
//! The tick itself (`step`) and the types the rest of the game reads are here; the rest is in
//! one module per concern: building the world from a scene (`build`), the enemies' turns and
//! what the engine does around them (`enemy_turns`), moving the characters (`movement`),
//! blows landing (`blows`), the lock-on (`lock_on`), and the level's progress: gates,
//! pickups, the arena, checkpoints and the outcome (`progress`).

mod blows;
mod build;
mod enemy_turns;
mod lock_on;
mod movement;
mod progress;

use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::Arc;

use glam::Vec3;

use super::camera::OrbitCamera;
use super::enemy::{Brains, ClipLengths, Enemy, EnemyEvent, Kind, Role, Senses, StateEvent};
use super::hero::Hero;
use super::input::{self, InputFrame, TICK};
use super::nav::{Navigation, PathBudget};
use super::physics::{CharacterBody, Physics, PhysicsError};
use super::rng::Rng;
use super::surroundings::{Neighbour, Surroundings, PATH_EXPANSIONS_PER_TICK};
use enemy_turns::{advance_clocks, despawn, transition};
pub use lock_on::{LOCK_BREAK, LOCK_RANGE};

/// Where a death in the boss fight starts the fight again: inside the arena's gate, with the
/// potions the hero had when it first came through.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checkpoint {
    pub feet: Vec3,
    pub yaw: f32,
    pub potions: u32,
}

/// A dangerous blow winding up, as the game shows it: a ring on the floor where it will land
/// (a leap's landing, a stamp's shock wave, an unblockable swipe), and how far the wind-up
/// has come (0 to 1: it lands at 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Telegraph {
    pub centre: Vec3,
    pub radius: f32,
    pub progress: f32,
    pub unblockable: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GateRole {
    /// Between the first hall and the corridor: opens when the hall's soldiers are down.
    Hall,
    /// The arena's door: shut while a gatekeeper (the sentinel) stands, then open; it drops
    /// behind the hero when the fight starts.
    Arena,
}

#[derive(Clone, Debug)]
pub struct Gate {
    pub role: GateRole,
    pub draws: Range<usize>,
    pub collider: usize,
    pub closed: bool,
    /// 0: shut, 1: fully raised.
    pub raised: f32,
    /// Metres it rises when open.
    pub lift: f32,
}

impl Gate {
    /// Whether the gate stands in the way now (sight, paths): as its collider does, solid as
    /// soon as it starts to fall and until it has risen halfway.
    pub fn blocks(&self) -> bool {
        self.closed || self.raised < 0.5
    }
}

#[derive(Clone, Debug)]
pub struct Potion {
    pub position: Vec3,
    pub draws: Option<Range<usize>>,
    pub taken: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Exploring,
    BossFight,
    Victory,
    Death,
}

#[derive(Clone, Debug, PartialEq)]
pub enum GameEvent {
    Sound {
        name: &'static str,
        at: Vec3,
    },
    Sparks(Vec3),
    BossFightStarted,
    GateMoved(GateRole),
    PotionTaken,
    HeroHit,
    /// The shield met a blow (where), turned it in the parry window, or gave way.
    Blocked(Vec3),
    Parried(Vec3),
    GuardBroken,
    /// A gatekeeper (by id) noticed the hero: its name and bar come up.
    GatekeeperEngaged(u32),
    /// The hero fell in the boss fight (the fight starts again from the checkpoint), and
    /// the fight started again.
    HeroFell,
    RestartedAtCheckpoint,
    /// Locked on an enemy (by id), or let go.
    Locked(Option<u32>),
    Outcome(Phase),
}

#[derive(Debug, thiserror::Error)]
pub enum GameError {
    #[error("the scene has no 'player' spawn point")]
    NoPlayer,
    #[error(transparent)]
    Physics(#[from] PhysicsError),
}

pub struct World {
    pub tick: u64,
    pub rng: Rng,
    pub physics: Physics,
    pub hero: Hero,
    hero_body: CharacterBody,
    pub enemies: Vec<Enemy>,
    pub gates: Vec<Gate>,
    pub potions: Vec<Potion>,
    pub camera: OrbitCamera,
    pub phase: Phase,
    /// The tick the outcome became final.
    pub ended_tick: Option<u64>,
    /// Seconds since the hero or the boss died (for the outcome's delay).
    ending: f32,
    pub events: Vec<GameEvent>,
    last_input: InputFrame,
    /// Clip lengths by figure ("hero", "soldier", "boss") and clip name.
    pub durations: BTreeMap<String, ClipLengths>,
    /// What drives the enemies: the built-in brains, or state scripts.
    brains: Box<dyn Brains>,
    /// The level's line of sight and paths (None when it could not be built: enemies then
    /// see through walls and walk straight, as before it existed).
    pub nav: Option<Arc<Navigation>>,
    /// What enemies see of the world during their turns (kept between ticks: the attack
    /// tokens and the search buffers).
    pub surroundings: Surroundings,
    /// How many enemies of each kind scripts may have spawned at once (the brains say).
    spawn_slots: BTreeMap<String, u32>,
    /// The enemy the hero is locked on (by id), and the look stick's last sideways push (a
    /// flick switches targets).
    pub lock: Option<u32>,
    last_look_x: f32,
    /// Set when the boss fight first starts; a death in the fight goes back to it.
    pub checkpoint: Option<Checkpoint>,
    /// Deaths in the boss fight (each restarted it).
    pub deaths: u32,
    /// Gatekeepers that have noticed the hero (their bars show).
    pub engaged: Vec<u32>,
}

/// The spawn names that are characters, in the order figures are placed and entities made
/// (entity 0 is the hero, then every enemy spawn in file order).
pub fn enemy_kind(spawn: &str) -> Option<Kind> {
    Kind::from_spawn(spawn)
}

impl World {
    /// Drives the enemies with `brains` from now on (state scripts); each enemy's current
    /// state is entered again under them.
    pub fn set_brains(&mut self, mut brains: Box<dyn Brains>) {
        self.spawn_slots = brains.spawn_slots();
        self.look_around();
        self.surroundings.tokens.set_budgets(brains.token_budgets());
        for e in self.enemies.iter_mut().filter(|e| e.active) {
            brains.enter(e, &mut self.surroundings, &mut self.rng);
        }
        self.brains = brains;
    }

    /// What the enemies know of the hero now.
    pub fn senses(&self) -> Senses {
        Senses {
            hero_feet: self.hero.feet,
            hero_alive: self.hero.alive(),
            hero_rolling: self.hero.rolling(),
            hero_attacking: self.hero.attacking(),
            hero_hp: self.hero.hp,
            hero_state: self.hero.state_name(),
        }
    }

    /// Brings `surroundings` up to now: the hero, the gates, every active enemy as it stands,
    /// the spawn slots free (the tokens and the tick's path budget carry over).
    fn look_around(&mut self) {
        let hero = self.senses();
        let w = &mut self.surroundings;
        w.hero = hero;
        w.tick = self.tick;
        w.gates_closed.clear();
        w.gates_closed.extend(self.gates.iter().map(Gate::blocks));
        w.spawn_room.clone_from(&self.spawn_slots);
        // Slots taken: by spawned enemies in the game, and by spawns asked for and not made
        // yet (those asked for outside the turns, made after the next ones).
        let taken = self.enemies.iter().filter(|e| e.spawn_slot.is_some() && !e.despawned).map(|e| e.kind);
        for kind in taken.chain(w.spawns.iter().map(|r| r.kind)) {
            if let Some(room) = w.spawn_room.get_mut(kind.name()) {
                *room = room.saturating_sub(1);
            }
        }
        // Last tick's list lends its state names where they have not changed (no copy of
        // each enemy's state name every tick).
        let before = std::mem::take(&mut w.others);
        for e in self.enemies.iter().filter(|e| e.active && !e.despawned) {
            // The list keeps its order from tick to tick: the same place, the same enemy.
            let state = match before.get(w.others.len()) {
                Some(n) if n.id == e.id && *n.state == *e.state => n.state.clone(),
                _ => Arc::from(e.state.as_str()),
            };
            w.others.push(Neighbour {
                id: e.id,
                kind: e.kind,
                feet: e.feet,
                state,
                tags: e.tags.clone(),
                hp: e.hp,
                alive: e.alive(),
                token: e.token.is_some(),
            });
        }
    }

    /// Puts the hero (and its body) at `feet`.
    pub fn place_hero(&mut self, feet: Vec3) {
        self.hero.feet = feet;
        self.hero.last_ground = feet;
        self.physics.place_character(&self.hero_body, feet);
    }

    /// The level's boss: the first enemy whose kind has the boss's role.
    pub fn boss(&self) -> Option<&Enemy> {
        self.enemies.iter().find(|e| e.kind.role() == Role::Boss)
    }

    /// True once the outcome is final (victory or death).
    pub fn over(&self) -> bool {
        matches!(self.phase, Phase::Victory | Phase::Death)
    }

    pub fn seconds(&self) -> f32 {
        self.tick as f32 * TICK
    }

    /// One fixed tick with `input`.
    pub fn step(&mut self, input: InputFrame) {
        let _tick = crate::profiling::span!("tick");
        let mut phase = crate::profiling::span!("tick.hero");
        let dt = TICK;
        let input = input.sanitized();
        let pressed = input::pressed(&input, &self.last_input);
        self.last_input = input;
        self.tick += 1;

        // The lock-on follows the buttons and the look stick's flicks, then the hero decides.
        self.follow_lock(&input, pressed);
        let lock_at = self.locked().map(|e| e.feet);
        let intent = self.hero.update(dt, &input, pressed, self.camera.yaw, lock_at);
        for s in intent.sounds {
            self.events.push(GameEvent::Sound { name: s, at: self.hero.feet });
        }

        // The enemies decide (the built-in brains or the state scripts), one after another
        // in spawn order: each hears its events, runs its state's update, then changes state
        // if it asked to (docs/modding.md, "The order of a tick").
        crate::profiling::phase!(phase, "tick.enemies_and_scripts");
        self.look_around();
        self.surroundings.paths = PathBudget::new(PATH_EXPANSIONS_PER_TICK);
        self.surroundings.cost = Default::default();
        // A hot reload may have changed the pools' budgets (a map of a pool or two).
        self.brains.follow_token_budgets(&mut self.surroundings.tokens);
        let w = &mut self.surroundings;
        for e in &mut self.enemies {
            e.velocity = Vec3::ZERO;
            e.script_us = 0.0;
            if !e.active || e.despawned {
                continue;
            }
            if e.hitstop > 0 {
                // A blow's weight: its clocks stand still and it takes no turn.
                e.hitstop -= 1;
                continue;
            }
            e.recover_poise(dt);
            let durations = self.durations.get(e.kind.name()).cloned().unwrap_or_default();
            let heard = advance_clocks(e, &durations, dt);
            for ev in &heard {
                self.brains.event(e, w, &mut self.rng, ev);
            }
            self.brains.update(e, w, &mut self.rng, &durations, dt);
            transition(self.brains.as_mut(), &mut self.physics, e, w, &mut self.rng);
            if e.despawn_requested && !e.despawned {
                despawn(&mut self.physics, e, w);
            }
            // A knockback adds to whatever it asked for.
            if e.push != Vec3::ZERO {
                let push = e.take_push(dt);
                e.velocity += push;
            }
            if e.kind.role() == Role::Gatekeeper
                && e.alive()
                && e.state != e.kind.first_state()
                && !self.engaged.contains(&e.id)
            {
                self.engaged.push(e.id);
                self.events.push(GameEvent::GatekeeperEngaged(e.id));
            }
        }
        self.make_spawned();
        self.keep_tokens(dt);
        self.deliver_messages();

        crate::profiling::phase!(phase, "tick.physics");
        let physics_from = std::time::Instant::now();
        self.move_characters(intent.velocity, dt);
        self.physics.step();
        self.surroundings.cost.physics_us = physics_from.elapsed().as_secs_f32() * 1e6;
        crate::profiling::phase!(phase, "tick.combat_and_world");
        // Hits land, each enemy hit hears of it (`on_hit`), and the engine's transitions
        // (death at 0 HP, a stagger's `damage`) happen now, before any script runs again.
        let (hits, parried) = self.resolve_attacks();
        if !hits.is_empty() || !parried.is_empty() {
            self.look_around();
        }
        let w = &mut self.surroundings;
        for (i, damage) in hits {
            let e = &mut self.enemies[i];
            self.brains.event(e, w, &mut self.rng, &StateEvent::Hit { attacker: "hero", damage });
            transition(self.brains.as_mut(), &mut self.physics, e, w, &mut self.rng);
        }
        for i in parried {
            transition(self.brains.as_mut(), &mut self.physics, &mut self.enemies[i], w, &mut self.rng);
        }
        self.update_world(dt);
        let focus = self.locked().map(|e| e.feet + Vec3::Y * e.body.centre_offset());
        self.camera.update_framing(dt, input.look, self.hero.feet, focus, Some(&self.physics));
        for e in &mut self.enemies {
            for ev in e.events.drain(..) {
                match ev {
                    EnemyEvent::Sound(name) => self.events.push(GameEvent::Sound { name, at: e.feet }),
                    EnemyEvent::Shake(a) => self.camera.shake(a),
                    EnemyEvent::Sparks => self.events.push(GameEvent::Sparks(e.feet + Vec3::Y * 1.2)),
                }
            }
        }
    }
}
