//! The game world on the fixed tick: the hero, the enemies, gates, potions, the boss arena's
//! trigger, the camera, and what happened (events for sound, effects and the HUD). Given
//! the same seed and the same inputs it plays out identically: no clocks, no OS randomness,
//! ordered containers only.

use std::collections::BTreeMap;
use std::ops::Range;

use glam::{Mat4, Vec3};

use super::camera::OrbitCamera;
use std::sync::Arc;

use super::combat::{hitstop_ticks, PARRY_HITSTOP};
use super::enemy::{
    Brains, BuiltIn, ClipLengths, Enemy, EnemyEvent, Kind, Recipients, Role, Senses, StateEvent, MAX_INBOX,
};
use super::hero::{facing, Blow, Hero, HeroState, Received};
use super::input::{self, InputFrame, TICK};
use super::nav::{Navigation, PathBudget, GRID_RADII};
use super::physics::{CharacterBody, Physics, PhysicsError};
use super::rng::Rng;
use super::surroundings::{Neighbour, Surroundings, PATH_EXPANSIONS_PER_TICK};
use super::tokens::{Tokens, IDLE_RELEASE};
use crate::scene::Scene;

const GRAVITY: f32 = 20.0;
/// Below this the hero is put back where it last stood (the level is closed; this is a net).
const FALL_LIMIT: f32 = -8.0;
const PICKUP_RADIUS: f32 = 1.0;
/// Seconds a gate takes to rise or fall.
const GATE_TIME: f32 = 1.6;
/// Seconds after death (the hero's or the boss's) before the outcome is final.
const OUTCOME_DELAY: f32 = 2.5;
pub const BOSS_NAME: &str = "Yamidama, the Gate Warden";
/// Lock-on: the farthest enemy it takes (in view, in sight), and the distance it lets go.
pub const LOCK_RANGE: f32 = 15.0;
pub const LOCK_BREAK: f32 = 20.0;
/// How hard the look stick must be pushed, locked on, to switch to the next enemy that way.
const SWITCH_FLICK: f32 = 0.7;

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

fn draw_bounds(scene: &Scene, draws: &Range<usize>) -> Option<(Vec3, Vec3)> {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for d in draws.clone() {
        let draw = &scene.draws[d];
        let Some((a, b)) = scene.meshes.get(draw.mesh).and_then(|m| m.bounds()) else { continue };
        for k in 0..8 {
            let c = Vec3::new(
                if k & 1 == 0 { a.x } else { b.x },
                if k & 2 == 0 { a.y } else { b.y },
                if k & 4 == 0 { a.z } else { b.z },
            );
            let p = draw.transform.transform_point3(c);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

impl World {
    /// The world of `scene` (a level with spawns; figures need not be placed in it), with
    /// the figures' clip lengths and the seed of everything random.
    pub fn new(scene: &Scene, durations: BTreeMap<String, ClipLengths>, seed: u64) -> Result<World, GameError> {
        let gate_models: Vec<_> = scene.models.iter().filter(|m| m.file == "gate.glb").collect();
        let movable: Vec<Range<usize>> = gate_models.iter().map(|m| m.draws.clone()).collect();
        let mut physics = Physics::new(scene, &movable)?;
        let arena_marks: Vec<Vec3> =
            scene.spawns.iter().filter(|s| s.name == "arena_gate").map(|s| s.position).collect();
        let mut gates = Vec::new();
        for m in gate_models {
            let Some((lo, hi)) = draw_bounds(scene, &m.draws) else { continue };
            let at = m.placement.w_axis.truncate();
            let role = if arena_marks.iter().any(|p| p.distance(at) < 1.5) { GateRole::Arena } else { GateRole::Hall };
            let closed = role == GateRole::Hall;
            let collider = physics.add_gate((lo + hi) * 0.5, (hi - lo) * 0.5 + Vec3::new(0.0, 0.0, 0.1), closed);
            let lift = (hi.y - lo.y) + 0.2;
            gates.push(Gate {
                role,
                draws: m.draws.clone(),
                collider,
                closed,
                raised: if closed { 0.0 } else { 1.0 },
                lift,
            });
        }
        for t in &scene.triggers {
            physics.add_trigger(&t.name, t.center, t.half_extents);
        }
        let potion_models: Vec<_> = scene.models.iter().filter(|m| m.file == "potion.glb").collect();
        let potions = scene
            .spawns
            .iter()
            .filter(|s| s.name == "potion")
            .map(|s| Potion {
                position: s.position,
                draws: potion_models
                    .iter()
                    .find(|m| m.placement.w_axis.truncate().distance(s.position) < 0.2)
                    .map(|m| m.draws.clone()),
                taken: false,
            })
            .collect();
        let player = scene.spawns.iter().find(|s| s.name == "player").ok_or(GameError::NoPlayer)?;
        let hero_yaw = player.yaw_degrees.to_radians();
        let hero = Hero::new(player.position, hero_yaw);
        let hero_body = physics.add_character(player.position, 0.35, 1.8, 0);
        let mut enemies = Vec::new();
        for s in &scene.spawns {
            let Some(kind) = enemy_kind(&s.name) else { continue };
            let (radius, height) = kind.capsule();
            let id = enemies.len() as u32 + 1;
            let body = physics.add_character(s.position, radius, height, id);
            enemies.push(Enemy::new(id, kind, s.position, s.yaw_degrees.to_radians(), body));
        }
        // The arena's way stays shut while a gatekeeper stands.
        if enemies.iter().any(|e| e.kind.role() == Role::Gatekeeper) {
            for g in gates.iter_mut().filter(|g| g.role == GateRole::Arena) {
                g.closed = true;
                g.raised = 0.0;
                physics.set_gate_closed(g.collider, true);
            }
        }
        physics.step();
        let nav = build_navigation(&mut physics, scene, &gates, &enemies, player.position);
        let mut rng = Rng::new(seed);
        let mut brains: Box<dyn Brains> = Box::new(BuiltIn);
        let mut surroundings = Surroundings {
            nav: nav.clone(),
            gates_closed: gates.iter().map(Gate::blocks).collect(),
            tokens: Tokens::new(brains.token_budgets()),
            ..Surroundings::default()
        };
        surroundings.hero.hero_feet = hero.feet;
        surroundings.next_id = enemies.len() as u32 + 1;
        // The boss waits unseen until the fight (it enters its first state then).
        for e in enemies.iter_mut().filter(|e| e.active) {
            brains.enter(e, &mut surroundings, &mut rng);
        }
        // The camera starts behind the hero (opposite its facing).
        let camera = OrbitCamera::new(player.position, hero_yaw + std::f32::consts::PI, seed);
        Ok(World {
            tick: 0,
            rng,
            physics,
            hero,
            hero_body,
            enemies,
            gates,
            potions,
            camera,
            phase: Phase::Exploring,
            ended_tick: None,
            ending: 0.0,
            events: Vec::new(),
            last_input: InputFrame::default(),
            durations,
            brains,
            nav,
            surroundings,
            spawn_slots: BTreeMap::new(),
            lock: None,
            last_look_x: 0.0,
            checkpoint: None,
            deaths: 0,
            engaged: Vec::new(),
        })
    }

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

        self.move_characters(intent.velocity, dt);
        self.physics.step();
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

    /// Hands every message sent this tick to the active enemies it is for (never back to its
    /// sender), for their next turn; an inbox holds MAX_INBOX, and messages beyond are lost.
    fn deliver_messages(&mut self) {
        let mut sent = Vec::new();
        for e in self.enemies.iter_mut() {
            for m in e.outbox.drain(..) {
                sent.push((e.id, e.feet, m));
            }
        }
        for (from, at, m) in sent {
            for e in self.enemies.iter_mut() {
                let meant = match m.to {
                    Recipients::Nearby(radius) => e.distance_to(at) <= radius,
                    Recipients::One(id) => e.id == id,
                    Recipients::Kind(kind) => e.kind == kind,
                };
                if meant && e.id != from && e.active && !e.despawned && e.inbox.len() < MAX_INBOX {
                    e.inbox.push(StateEvent::Event { name: m.name.clone(), data: m.data.clone(), from: Some(from) });
                }
            }
        }
    }

    /// Makes the enemies scripts asked to spawn this tick: each takes its kind's lowest free
    /// spawn slot (and the figure kept for it) and the place of a despawned spawned enemy
    /// in the list when there is one (so the list stays bounded), then enters its first
    /// state; it takes its first turn next tick.
    fn make_spawned(&mut self) {
        let requests = std::mem::take(&mut self.surroundings.spawns);
        for r in requests {
            let limit = self.spawn_slots.get(r.kind.name()).copied().unwrap_or(0);
            let used: Vec<u32> =
                self.enemies.iter().filter(|e| e.kind == r.kind && !e.despawned).filter_map(|e| e.spawn_slot).collect();
            let Some(slot) = (0..limit).find(|s| !used.contains(s)) else {
                // `request_spawn` counts the slots: a bug if this happens.
                log::error!("spawn {} of {} refused after it was granted: no slot free", r.id, r.kind.name());
                continue;
            };
            let index = self.enemies.iter().position(|e| e.despawned && e.spawn_slot.is_some());
            let i = index.unwrap_or(self.enemies.len());
            let (radius, height) = r.kind.capsule();
            let body = self.physics.add_character(r.at, radius, height, i as u32 + 1);
            let mut e = Enemy::new(r.id, r.kind, r.at, r.yaw, body);
            e.spawn_slot = Some(slot);
            e.active = true;
            self.brains.enter(&mut e, &mut self.surroundings, &mut self.rng);
            match index {
                Some(i) => self.enemies[i] = e,
                None => self.enemies.push(e),
            }
        }
    }

    /// Attack tokens go back from holders that have not attacked for IDLE_RELEASE seconds,
    /// are dead, or are gone; enemies' kinds may have left their pool (a hot reload).
    fn keep_tokens(&mut self, dt: f32) {
        let tokens = &mut self.surroundings.tokens;
        for e in &mut self.enemies {
            let Some(pool) = e.token else { continue };
            let attacking = e.attacking();
            // A release asked for mid-swing (`release_token`) waits for the swing's end.
            e.token_idle = if attacking && e.token_idle <= IDLE_RELEASE { 0.0 } else { e.token_idle + dt };
            let idle = !attacking && (e.token_idle > IDLE_RELEASE || e.token_pool != Some(pool));
            if idle || !e.alive() || !e.active {
                tokens.give_back(pool, e.id);
                e.token = None;
            }
        }
        // A holder the world no longer has (a despawned or replaced enemy) frees its token.
        let live: Vec<u32> = self.enemies.iter().filter(|e| e.token.is_some()).map(|e| e.id).collect();
        for held in tokens.held.values_mut() {
            held.retain(|id| live.contains(id));
        }
    }

    fn move_characters(&mut self, hero_velocity: Vec3, dt: f32) {
        // The hero: horizontal intent plus gravity.
        let h = &mut self.hero;
        // On the ground the controller's snap keeps it there (down stairs too); gravity acts
        // only in the air, so a standing character does not cast into the floor every tick.
        let grounded = h.last_ground == h.feet;
        h.vertical = if grounded { 0.0 } else { (h.vertical - GRAVITY * dt).max(-30.0) };
        let walk = if h.push == Vec3::ZERO { hero_velocity } else { hero_velocity + h.take_push(dt) };
        let desired = walk * dt + Vec3::Y * h.vertical * dt;
        let moved = self.physics.move_character(&self.hero_body, h.feet, desired, dt);
        h.feet = moved.feet;
        if moved.grounded {
            h.vertical = 0.0;
            h.last_ground = h.feet;
        }
        if h.feet.y < FALL_LIMIT || !h.feet.is_finite() {
            h.feet = h.last_ground;
            h.vertical = 0.0;
        }
        self.physics.place_character(&self.hero_body, self.hero.feet);

        // The enemies walk on the navigation grid for their size, kept apart from each other
        // and the hero (crowd.rs); the character controller only where there is no grid or
        // an enemy is off it (docs/perf.md, "The crowd's movement").
        let gates_closed: Vec<bool> = self.gates.iter().map(Gate::blocks).collect();
        for e in &mut self.enemies {
            if !e.active || !e.alive() {
                continue;
            }
            if e.despawned {
                continue;
            }
            let mut desired = e.velocity * dt;
            e.lift = 0.0;
            if let (Some((from, to, flight, height)), Some(a)) = (e.leap, &e.attack) {
                // The leap: straight over the ground (walls still stop it), with a parabolic
                // lift drawn on top.
                let start = a.def.window.0 - flight;
                let s = ((a.t - start) / flight).clamp(0.0, 1.0);
                let goal = from + (to - from) * s;
                desired = Vec3::new(goal.x - e.feet.x, 0.0, goal.z - e.feet.z);
                e.lift = 4.0 * height * s * (1.0 - s);
                if s >= 1.0 {
                    e.leap = None;
                    e.events.push(EnemyEvent::Shake(0.85));
                    e.events.push(EnemyEvent::Sound("land"));
                }
            } else if e.attack.is_none() {
                e.leap = None;
            }
            if e.grounded && desired.length_squared() < 1e-12 {
                // Standing still on the ground: nothing to resolve (idle soldiers cost nothing).
                continue;
            }
            e.vertical = if e.grounded { 0.0 } else { (e.vertical - GRAVITY * dt).max(-30.0) };
            desired.y += e.vertical * dt;
            let nav = self.nav.as_deref();
            let on_grid = nav.and_then(|n| self.physics.move_on_grid(&e.body, e.feet, desired, n, &gates_closed));
            let moved = on_grid.unwrap_or_else(|| self.physics.move_character(&e.body, e.feet, desired, dt));
            e.grounded = moved.grounded;
            if moved.feet.is_finite() && moved.feet.y > FALL_LIMIT {
                e.feet = moved.feet;
            }
            if moved.grounded {
                e.vertical = 0.0;
            }
            self.physics.place_character(&e.body, e.feet);
        }
    }

    /// Live hit boxes against hurt boxes: each swing hits each target once. The hero's blows
    /// wear poise and shove; enemies' blows meet the hero's shield or not (`Hero::receive`);
    /// a landed blow stops both for a moment (hit-stop). Returns the enemies the hero's swing
    /// hit (index, damage), for their `on_hit` and transitions, and those whose blow was
    /// parried (they reel).
    fn resolve_attacks(&mut self) -> (Vec<(usize, f32)>, Vec<usize>) {
        let mut landed = Vec::new();
        let mut parried = Vec::new();
        if let HeroState::Attack { attack, .. } = &mut self.hero.state {
            if attack.live() {
                let centre = attack.hit_centre(self.hero.feet, facing(self.hero.yaw));
                for id in self.physics.hurt_boxes_in_ball(centre, attack.def.radius, &self.hero_body) {
                    if id == 0 || attack.hit.contains(&id) {
                        continue;
                    }
                    attack.hit.push(id);
                    let i = id as usize - 1;
                    let Some(e) = self.enemies.get_mut(i) else { continue };
                    if e.take_blow(attack.def.damage, attack.def.poise) {
                        landed.push((i, attack.def.damage));
                        // A heavy body moves less (the soldier's girth is the measure).
                        let away = e.direction_to(self.hero.feet) * -1.0;
                        let heft = (e.body.radius / 0.38).max(1.0);
                        e.push = away * attack.def.knockback / (heft * heft);
                        let stop = hitstop_ticks(attack.def.damage);
                        e.hitstop = e.hitstop.max(stop);
                        self.hero.hitstop = self.hero.hitstop.max(stop);
                        if stop > 3 {
                            self.events.push(GameEvent::Sound { name: "impact", at: e.feet });
                        }
                    }
                }
            }
        }
        for (i, e) in self.enemies.iter_mut().enumerate() {
            let alive = e.alive();
            let Some(a) = &mut e.attack else { continue };
            if !a.live() || !alive || a.hit.contains(&0) {
                continue;
            }
            let centre = a.hit_centre(e.feet, facing(e.yaw));
            if !self.physics.hurt_boxes_in_ball(centre, a.def.radius, &e.body).contains(&0) {
                continue;
            }
            a.hit.push(0);
            let away = Vec3::new(self.hero.feet.x - e.feet.x, 0.0, self.hero.feet.z - e.feet.z).normalize_or_zero();
            let blow = Blow {
                from: e.feet,
                damage: a.def.damage,
                stagger: a.def.stagger,
                push: away * a.def.knockback,
                unblockable: a.def.unblockable,
            };
            let shield = self.hero.feet + facing(self.hero.yaw) * 0.45 + Vec3::Y * 1.2;
            let stop = match self.hero.receive(blow) {
                Received::Missed => 0,
                Received::Hit => {
                    self.events.push(GameEvent::HeroHit);
                    self.events.push(GameEvent::Sound { name: "hit", at: self.hero.feet });
                    self.events.push(GameEvent::Sparks(self.hero.feet + Vec3::Y * 1.2));
                    if a.def.damage >= 30.0 {
                        self.events.push(GameEvent::Sound { name: "impact", at: self.hero.feet });
                    }
                    hitstop_ticks(a.def.damage)
                }
                Received::Blocked => {
                    self.events.push(GameEvent::Blocked(shield));
                    self.events.push(GameEvent::Sound { name: "block", at: shield });
                    self.events.push(GameEvent::Sparks(shield));
                    3
                }
                Received::GuardBroken => {
                    self.events.push(GameEvent::GuardBroken);
                    self.events.push(GameEvent::Sound { name: "guard_break", at: shield });
                    self.events.push(GameEvent::Sparks(shield));
                    6
                }
                Received::Parried => {
                    self.events.push(GameEvent::Parried(shield));
                    self.events.push(GameEvent::Sound { name: "parry", at: shield });
                    self.events.push(GameEvent::Sparks(shield));
                    self.events.push(GameEvent::Sparks(shield + Vec3::Y * 0.2));
                    let reel = if self.brains.has_state(e.kind, "stagger") { "stagger" } else { "damage" };
                    if self.brains.has_state(e.kind, reel) {
                        e.parried(reel);
                        parried.push(i);
                    }
                    PARRY_HITSTOP
                }
            };
            e.hitstop = e.hitstop.max(stop);
            self.hero.hitstop = self.hero.hitstop.max(stop);
        }
        (landed, parried)
    }

    /// The enemy the hero is locked on, while it is a target.
    pub fn locked(&self) -> Option<&Enemy> {
        let id = self.lock?;
        self.enemies.iter().find(|e| e.id == id && e.alive() && e.active)
    }

    /// Enemies the hero can lock on: awake, alive, within LOCK_RANGE, in front of the camera
    /// (or close), and in sight. With each, its distance and its bearing from the camera's
    /// forward (radians, positive to the right).
    fn lock_candidates(&self) -> Vec<(u32, f32, f32)> {
        let (forward, right) = super::hero::camera_basis(self.camera.yaw);
        let eye = self.hero.feet + Vec3::Y * 1.5;
        self.enemies
            .iter()
            .filter(|e| e.alive() && e.active && !e.despawned)
            .filter_map(|e| {
                let d = e.feet - self.hero.feet;
                let flat = Vec3::new(d.x, 0.0, d.z);
                let dist = flat.length();
                let dir = flat.normalize_or_zero();
                let in_view = dir.dot(forward) > 0.1 || dist < 4.0;
                let chest = e.feet + Vec3::Y * e.body.centre_offset();
                let seen =
                    self.nav.as_ref().is_none_or(|n| n.shape.clear_line(eye, chest, &self.surroundings.gates_closed));
                (dist <= LOCK_RANGE && in_view && seen).then(|| (e.id, dist, dir.dot(right).atan2(dir.dot(forward))))
            })
            .collect()
    }

    /// LOCK takes the nearest enemy in view (or lets go); SWITCH, or a flick of the look
    /// stick, moves to the next one to the right (a flick left: to the left). A target that
    /// dies, goes or gets too far is let go.
    fn follow_lock(&mut self, input: &InputFrame, pressed: u16) {
        if self.lock.is_some() {
            let keep = self.locked().is_some_and(|e| e.distance_to(self.hero.feet) <= LOCK_BREAK);
            if !keep || pressed & input::LOCK != 0 {
                self.lock = None;
                self.events.push(GameEvent::Locked(None));
                return;
            }
            let before = self.last_look_x;
            let flick = if input.look.x > SWITCH_FLICK && before <= SWITCH_FLICK {
                1.0
            } else if input.look.x < -SWITCH_FLICK && before >= -SWITCH_FLICK {
                -1.0
            } else if pressed & input::SWITCH != 0 {
                1.0
            } else {
                0.0
            };
            self.last_look_x = input.look.x;
            if flick != 0.0 {
                let candidates = self.lock_candidates();
                let now = candidates.iter().find(|c| Some(c.0) == self.lock).map_or(0.0, |c| c.2);
                // The nearest bearing past the current one that way, else wrap round.
                let ahead = |c: &&(u32, f32, f32)| (c.2 - now) * flick;
                let next = candidates
                    .iter()
                    .filter(|c| Some(c.0) != self.lock && ahead(c) > 0.0)
                    .min_by(|a, b| ahead(a).total_cmp(&ahead(b)))
                    .or_else(|| {
                        candidates
                            .iter()
                            .filter(|c| Some(c.0) != self.lock)
                            .min_by(|a, b| ahead(a).total_cmp(&ahead(b)))
                    });
                if let Some(n) = next {
                    self.lock = Some(n.0);
                    self.events.push(GameEvent::Locked(self.lock));
                }
            }
        } else if pressed & input::LOCK != 0 {
            // The nearest, weighted towards the middle of the view.
            let best = self
                .lock_candidates()
                .into_iter()
                .min_by(|a, b| (a.1 * (1.0 + a.2.abs())).total_cmp(&(b.1 * (1.0 + b.2.abs()))));
            self.lock = best.map(|c| c.0);
            self.last_look_x = input.look.x;
            self.events.push(GameEvent::Locked(self.lock));
        }
    }

    /// The dangerous blows winding up now (what the HUD marks on the floor).
    pub fn telegraphs(&self) -> Vec<Telegraph> {
        let mut out = Vec::new();
        for e in self.enemies.iter().filter(|e| e.alive() && e.active && !e.despawned) {
            let Some(a) = &e.attack else { continue };
            if a.t >= a.def.window.0 || !(a.def.around || a.def.unblockable) {
                continue;
            }
            let centre = match e.leap {
                Some((_, to, _, _)) => to,
                None => {
                    Vec3::new(e.feet.x, e.feet.y, e.feet.z)
                        + if a.def.around { Vec3::ZERO } else { facing(e.yaw) * a.def.reach }
                }
            };
            out.push(Telegraph {
                centre,
                radius: a.def.radius,
                progress: (a.t / a.def.window.0.max(1e-3)).clamp(0.0, 1.0),
                unblockable: a.def.unblockable,
            });
        }
        out
    }

    fn update_world(&mut self, dt: f32) {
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
        let yaw = super::hero::yaw_of(inward);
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

/// Advances `e`'s clocks by a tick: its state's time, its clip (at the clip's speed), its
/// cooldowns, its timers, its attack (with a lunge, and the attack's sound as its window
/// opens). Returns what it hears this turn, in order: its one-shot clip ending, timers that
/// ran out (in the order they were started), then its inbox.
fn advance_clocks(e: &mut Enemy, durations: &ClipLengths, dt: f32) -> Vec<StateEvent> {
    let mut heard = Vec::new();
    e.state_time += dt;
    let clip_before = e.clip.1;
    e.clip.1 += dt * e.clip_speed;
    if !e.clip.2 {
        let length = durations.get(e.clip.0).copied().unwrap_or(1.0);
        if clip_before < length && e.clip.1 >= length {
            heard.push(StateEvent::AnimationEnd { clip: e.clip.0 });
        }
    }
    for c in e.cooldowns.values_mut() {
        *c -= dt;
    }
    for t in &mut e.timers {
        t.1 -= dt;
    }
    while let Some(i) = e.timers.iter().position(|t| t.1 <= 0.0) {
        let (name, _) = e.timers.remove(i);
        heard.push(StateEvent::Event { name, data: None, from: None });
    }
    heard.append(&mut e.inbox);
    if let Some(a) = &mut e.attack {
        let before = a.t;
        a.advance(dt);
        if before < a.def.window.0 && a.t >= a.def.window.0 {
            if let Some(s) = a.def.sound {
                e.events.push(EnemyEvent::Sound(s));
            }
        }
        if a.t < a.def.window.1 && a.def.lunge > 0.0 {
            e.velocity = facing(e.yaw) * a.def.lunge;
        }
    }
    heard
}

/// `e`'s transition after its turn or a hit, if it has one (`Enemy::next_state`): `exit`
/// in the old state, then the new state and its `enter`. A dead enemy leaves the physics.
fn transition(brains: &mut dyn Brains, physics: &mut Physics, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng) {
    let Some(next) = e.next_state() else { return };
    brains.exit(e, w, rng);
    e.clear_requests();
    e.enter_state(next);
    if e.state == "death" {
        physics.disable_character(&e.body);
        w.release_token(e);
    }
    brains.enter(e, w, rng);
}

/// Takes `e` out of the game: its body leaves the physics, its token goes back, and the
/// world no longer runs, moves or draws it.
fn despawn(physics: &mut Physics, e: &mut Enemy, w: &mut Surroundings) {
    physics.remove_character(&e.body);
    w.release_token(e);
    e.despawned = true;
    e.active = false;
    e.velocity = Vec3::ZERO;
    e.attack = None;
    e.path.clear();
    e.inbox.clear();
    e.timers.clear();
}

/// The level's navigation, from the physics' static triangles, the gates' boxes and the
/// spawn points; grids for the body sizes the level's kinds need. None (with a log line)
/// when it cannot be built.
fn build_navigation(
    physics: &mut Physics,
    scene: &Scene,
    gates: &[Gate],
    enemies: &[Enemy],
    player: Vec3,
) -> Option<Arc<Navigation>> {
    let (vertices, triangles) = physics.take_level_mesh()?;
    let boxes: Vec<(Vec3, Vec3)> = gates
        .iter()
        .filter_map(|g| draw_bounds(scene, &g.draws))
        .map(|(lo, hi)| ((lo + hi) * 0.5, (hi - lo) * 0.5 + Vec3::new(0.0, 0.0, 0.1)))
        .collect();
    let mut seeds = vec![player];
    seeds.extend(enemies.iter().map(|e| e.feet));
    seeds.extend(scene.spawns.iter().map(|s| s.position));
    let radii: Vec<f32> = GRID_RADII
        .iter()
        .copied()
        .filter(|r| {
            // The smallest grid always; a larger one only for a kind that needs it.
            *r == GRID_RADII[0] || enemies.iter().any(|e| e.body.radius > GRID_RADII[0] + 1e-3)
        })
        .collect();
    match Navigation::for_level(vertices, triangles, boxes, &seeds, &radii) {
        Ok(n) => {
            let cells: Vec<String> = n.grids.iter().map(|g| format!("{} m: {} cells", g.radius, g.standable)).collect();
            log::info!("navigation: {} in {:.2} s", cells.join(", "), n.build_seconds);
            Some(n)
        }
        Err(e) => {
            log::error!("no navigation for this level ({e}): enemies walk straight and see through walls");
            None
        }
    }
}
