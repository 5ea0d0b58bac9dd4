//! Playing recorded input back (`yamidama replay`), and the autopilot: a scripted player
//! that reads the world and steers, fights and dodges like a person would, used to record
//! the demo replays and by the game tests.

use glam::{Vec2, Vec3};

use super::enemy::Role;
use super::hero::{facing, HeroState};
use super::input::{self, InputFrame, Replay};
use super::world::{Phase, World};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub result: &'static str,
    pub seconds: f32,
    pub hp: f32,
    /// Deaths in the boss fight (each started it again from the checkpoint).
    pub deaths: u32,
}

impl std::fmt::Display for Outcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "outcome: {} time={:.2}s hp={:.0} deaths={}", self.result, self.seconds, self.hp, self.deaths)
    }
}

pub fn outcome(world: &World) -> Outcome {
    let result = match world.phase {
        Phase::Victory => "victory",
        Phase::Death => "death",
        _ => "timeout",
    };
    let tick = world.ended_tick.unwrap_or(world.tick);
    Outcome { result, seconds: tick as f32 * super::input::TICK, hp: world.hero.hp, deaths: world.deaths }
}

/// Steps `world` through `replay` until the game ends or the replay does (from the
/// checkpoint, when the replay starts there: `prepare` must have been called).
pub fn play(world: &mut World, replay: &Replay, mut each_tick: impl FnMut(&World)) -> Outcome {
    while world.tick < replay.end && !world.over() {
        world.step(replay.input_at(world.tick));
        each_tick(world);
        world.events.clear();
    }
    outcome(world)
}

/// Readies a new `world` for `replay`: a replay that starts at the checkpoint starts there.
pub fn prepare(world: &mut World, replay: &Replay) -> Result<(), String> {
    if replay.at_checkpoint && world.tick == 0 {
        world.start_at_checkpoint()?;
    }
    Ok(())
}

/// The stick that moves the hero along world direction `dir` (XZ) with the camera at `yaw`:
/// the inverse of `hero::world_direction`.
pub fn stick_for(dir: Vec3, camera_yaw: f32) -> Vec2 {
    let (forward, right) = super::hero::camera_basis(camera_yaw);
    let v = Vec2::new(dir.dot(right), dir.dot(forward));
    if v.length() > 1.0 {
        v.normalize()
    } else {
        v
    }
}

/// The route from the courtyard to the boss arena, through the hall, the gate, the corridor
/// and up the stairs (the fortress's layout, docs/content.md).
pub const ROUTE: [Vec3; 6] = [
    Vec3::new(0.0, 0.0, 6.0),
    Vec3::new(0.0, 0.0, -26.0),
    Vec3::new(0.0, 0.0, -38.0),
    Vec3::new(0.0, 0.0, -50.0),
    Vec3::new(0.0, 3.0, -61.0),
    Vec3::new(0.0, 3.0, -72.0),
];

/// A scripted player.
#[derive(Clone, Debug, Default)]
pub struct Autopilot {
    waypoint: usize,
    /// Where it goes (None: the fortress's `ROUTE`) and how long it stands at each point
    /// (seconds), and whether it walks (never dashes).
    route: Option<Vec<(Vec3, f32)>>,
    walk: bool,
    /// Ticks it has stood at the current point.
    waited: u32,
    /// Fight the enemies on the way (off: only walk the route).
    pub fight: bool,
    /// Dodge-roll away from enemy swings.
    pub dodge: bool,
    /// Meet blows it can with the shield: a parry when the shield has re-armed, else a
    /// block when stamina pays for it (it rolls from the others when `dodge`).
    pub guard: bool,
    /// Lock on to what it fights.
    pub lock_on: bool,
    /// Only hold the shield up towards the nearest enemy: no swings, no rolls.
    pub turtle: bool,
    tick: u64,
}

/// A blow on its way to the hero: seconds until its window opens, whether the shield can
/// meet it, and what it costs to block.
struct Threat {
    lead: f32,
    from: Vec3,
    blockable: bool,
    cost: f32,
}

impl Autopilot {
    pub fn new(fight: bool, dodge: bool) -> Autopilot {
        Autopilot { fight, dodge, ..Default::default() }
    }

    /// The player the game is tuned for: it fights, locks on, parries and blocks what it
    /// can and rolls from the rest.
    pub fn skilled() -> Autopilot {
        Autopilot { fight: true, dodge: true, guard: true, lock_on: true, ..Default::default() }
    }

    /// The autopilots by the names `yamidama replay --pilot` takes.
    pub fn by_name(name: &str) -> Option<Autopilot> {
        match name {
            "skilled" => Some(Autopilot::skilled()),
            "fighter" => Some(Autopilot::new(true, true)),
            "reckless" => Some(Autopilot::new(true, false)),
            "turtle" => Some(Autopilot::turtle()),
            _ => None,
        }
    }

    /// A player who only holds the shield up.
    pub fn turtle() -> Autopilot {
        Autopilot { fight: true, turtle: true, guard: true, ..Default::default() }
    }

    /// Walks `route` (points on the floor, each with the seconds it stands there) without
    /// fighting or dodging, then stands.
    pub fn walking(route: Vec<(Vec3, f32)>) -> Autopilot {
        Autopilot { route: Some(route), walk: true, ..Default::default() }
    }

    /// The blow landing soonest near the hero (one about to land within `horizon` s).
    fn threat(w: &World, horizon: f32) -> Option<Threat> {
        let h = &w.hero;
        w.enemies
            .iter()
            .filter(|e| e.alive() && e.active)
            .filter_map(|e| {
                let a = e.attack.as_ref()?;
                let lead = (a.def.window.0 - a.t) / a.def.speed;
                let reach = a.def.reach + a.def.radius + 0.8;
                let close = e.distance_to(h.feet) < reach || a.def.around;
                (close && (-0.05..horizon).contains(&lead)).then_some(Threat {
                    lead,
                    from: e.feet,
                    blockable: !a.def.unblockable,
                    cost: a.def.damage * super::hero::BLOCK_STAMINA_PER_DAMAGE,
                })
            })
            .min_by(|a, b| a.lead.total_cmp(&b.lead))
    }

    pub fn next(&mut self, w: &World) -> InputFrame {
        self.tick += 1;
        let h = &w.hero;
        let mut buttons = 0u16;
        let mut dir = Vec3::ZERO;
        // Someone to fight: the nearest living, awake enemy, soldiers and gatekeepers first,
        // the boss in its fight.
        let target = w
            .enemies
            .iter()
            .filter(|e| e.alive() && e.active && self.fight)
            .filter(|e| matches!(e.kind.role(), Role::Guard | Role::Gatekeeper) || w.phase == Phase::BossFight)
            // Awake ones, or ones close by: the route leads to the others (no path finding).
            .filter(|e| !matches!(e.state.as_str(), "idle" | "back") || e.distance_to(h.feet) < 6.0)
            .min_by(|a, b| a.distance_to(h.feet).total_cmp(&b.distance_to(h.feet)));
        if self.lock_on && self.tick.is_multiple_of(2) {
            // Tap LOCK to take the target, or to let go of one it no longer fights.
            let wants = target.filter(|e| e.distance_to(h.feet) < 12.0).map(|e| e.id);
            if (w.lock.is_none() && wants.is_some()) || (w.lock.is_some() && wants.is_none()) {
                buttons |= input::LOCK;
            }
        }
        let threat = Self::threat(w, 0.6);
        let free = matches!(h.state, HeroState::Free | HeroState::Block { .. });
        let parry_ready = h.since_block >= super::hero::PARRY_REARM || h.blocking();
        let shield = |t: &Threat| self.guard && t.blockable && (parry_ready || h.stamina >= t.cost);
        if self.turtle {
            // Face the nearest enemy behind the shield, whatever comes.
            if let Some(e) = target {
                let to = -e.direction_to(h.feet);
                if to.dot(facing(h.yaw)) < 0.95 {
                    dir = to * 0.2;
                }
            }
            buttons |= input::BLOCK;
        } else if let Some(t) = threat.as_ref().filter(|t| shield(t)) {
            // Raise the shield just before the blow (a parry's window is 0.2 s from raising
            // it), keep it up through the blow.
            let to = Vec3::new(t.from.x - h.feet.x, 0.0, t.from.z - h.feet.z).normalize_or_zero();
            if to.dot(facing(h.yaw)) < 0.9 {
                dir = to * 0.2;
            }
            if t.lead < 0.12 {
                buttons |= input::BLOCK;
            }
        } else if let (true, Some(t)) = (self.dodge, threat.as_ref().filter(|t| t.lead < 0.22)) {
            // Roll away, a little sideways.
            let away = Vec3::new(h.feet.x - t.from.x, 0.0, h.feet.z - t.from.z).normalize_or_zero();
            let side = Vec3::new(-away.z, 0.0, away.x);
            dir = (away + side * 0.6).normalize_or_zero();
            if self.tick.is_multiple_of(2) {
                buttons |= input::ROLL;
            }
        } else if h.hp < 45.0 && h.potions > 0 && free && threat.is_none() {
            if self.tick.is_multiple_of(2) {
                buttons |= input::POTION;
            }
        } else if let Some(e) = target {
            let d = e.distance_to(h.feet);
            let range = match e.kind.role() {
                Role::Boss => 2.6,
                Role::Gatekeeper => 2.0,
                _ => 1.5,
            };
            if d > range {
                dir = e.direction_to(h.feet) * -1.0;
                if d > 6.0 {
                    buttons |= input::DASH;
                }
            } else {
                // Face it and swing (not into a blow about to land); presses need a release
                // between them.
                let to = -e.direction_to(h.feet);
                if to.dot(facing(h.yaw)) < 0.9 {
                    dir = to * 0.2;
                }
                let reserve = if self.guard { 35.0 } else { 20.0 };
                let busy = threat.as_ref().is_some_and(|t| t.lead < 0.45);
                if self.tick % 6 < 3 && h.stamina > reserve && !busy {
                    buttons |= input::ATTACK;
                }
            }
        } else if let Some((goal, wait)) = match &self.route {
            Some(r) => r.get(self.waypoint).copied(),
            None => ROUTE.get(self.waypoint).map(|p| (*p, 0.0)),
        } {
            let to = Vec3::new(goal.x - h.feet.x, 0.0, goal.z - h.feet.z);
            let close = if self.walk { 0.25 } else { 1.2 };
            if to.length() < close {
                self.waited += 1;
                if self.waited as f32 * input::TICK >= wait {
                    self.waypoint += 1;
                    self.waited = 0;
                }
            }
            // Walking, it slows into the last metre so it stops on its mark.
            dir = if self.walk { to.clamp_length_max(1.0) * 0.6 } else { to.normalize_or_zero() };
            if h.stamina > 40.0 && !self.walk {
                buttons |= input::DASH;
            }
        }
        InputFrame { movement: stick_for(dir, w.camera.yaw), look: Vec2::ZERO, buttons }
    }
}

/// Plays the autopilot for at most `max_ticks`, recording its input as a replay.
pub fn record(world: &mut World, pilot: &mut Autopilot, seed: u64, max_ticks: u64) -> (Replay, Outcome) {
    let mut replay = Replay { seed, ..Default::default() };
    while world.tick < max_ticks && !world.over() {
        let input = pilot.next(world);
        replay.record(world.tick, input);
        world.step(input);
        world.events.clear();
    }
    replay.end = world.tick.max(replay.end);
    (replay, outcome(world))
}
