//! What an enemy may ask of the world during its turn, beyond itself: the hero (`Senses`),
//! line of sight and paths (`nav/`), the others as they stood when the tick began, the
//! attack tokens, and the tick's budgets. The built-in brains and the state scripts ask the
//! same questions through the same functions here, so they cannot drift apart.
//!
//! Steering (paths, circling, strafing, keeping away) sets the enemy's velocity for this
//! tick; the world moves it afterwards over the navigation grid (`crowd/`), which still
//! stops it at walls, closed gates and other bodies.

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::Vec3;

use super::enemy::{Enemy, Kind, Senses};
use super::hero::{turn_towards, yaw_of};
use super::nav::{Navigation, PathBudget, PathError, Scratch, MAX_EXPANSIONS_PER_SEARCH};
use super::tokens::Tokens;

/// Node expansions all path searches of one tick may make together (a search across the
/// whole fortress costs about 2 000; a chase in the open costs none).
pub const PATH_EXPANSIONS_PER_TICK: u32 = 8000;
/// A path is searched again when its goal has moved this far since (metres) ...
const REPLAN_DISTANCE: f32 = 1.0;
/// ... or when it is this old (seconds) and the goal has moved at all.
const REPLAN_SECONDS: f32 = 0.75;
/// A corner counts as reached this close (metres).
const CORNER_REACHED: f32 = 0.35;
/// Enemies `nearby` lists at most.
pub const MAX_NEARBY: usize = 16;
/// How far `nearby` looks at most (metres).
pub const MAX_NEARBY_RADIUS: f32 = 50.0;

/// Another enemy as the one deciding sees it: where and what it was when the tick began.
#[derive(Clone, Debug)]
pub struct Neighbour {
    pub id: u32,
    pub kind: Kind,
    pub feet: Vec3,
    pub state: Arc<str>,
    pub tags: Arc<[&'static str]>,
    pub hp: f32,
    pub alive: bool,
    pub token: bool,
}

/// The world as the enemies see it this tick.
pub struct Surroundings {
    pub hero: Senses,
    pub tick: u64,
    /// The level's shape and grids (None: a level built without navigation, as some tests).
    pub nav: Option<Arc<Navigation>>,
    /// Per gate (the world's order): closed now.
    pub gates_closed: Vec<bool>,
    /// Every active enemy at the start of the tick.
    pub others: Vec<Neighbour>,
    pub tokens: Tokens,
    pub paths: PathBudget,
    pub scratch: Scratch,
    /// Enemies scripts asked to spawn this tick (the world makes them after the turns),
    /// each kind's spawn slots still free, and the id the next spawned enemy gets.
    pub spawns: Vec<SpawnRequest>,
    pub spawn_room: BTreeMap<String, u32>,
    pub next_id: u32,
    /// What sight and steering cost this tick (for `yamidama replay`'s figures and the
    /// overlay): rays cast, and microseconds in sight and in paths and steering.
    pub cost: Cost,
}

/// This tick's sensing and steering, counted and timed, and its physics timed (the window's
/// frame profiler).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Cost {
    pub rays: u32,
    pub sight_us: f32,
    pub steering_us: f32,
    /// Moving the characters and stepping the physics world.
    pub physics_us: f32,
}

/// Microseconds since `t0`, added to `into`.
fn charge(into: &mut f32, t0: std::time::Instant) {
    *into += t0.elapsed().as_secs_f32() * 1e6;
}

/// Spawns one tick may ask for, all enemies together.
pub const MAX_SPAWNS_PER_TICK: usize = 4;

/// An enemy to make after this tick's turns.
#[derive(Clone, Debug, PartialEq)]
pub struct SpawnRequest {
    pub id: u32,
    pub kind: Kind,
    pub at: Vec3,
    pub yaw: f32,
}

impl Default for Surroundings {
    fn default() -> Surroundings {
        Surroundings {
            hero: Senses::default(),
            tick: 0,
            nav: None,
            gates_closed: Vec::new(),
            others: Vec::new(),
            tokens: Tokens::default(),
            paths: PathBudget::new(PATH_EXPANSIONS_PER_TICK),
            scratch: Scratch::default(),
            spawns: Vec::new(),
            spawn_room: BTreeMap::new(),
            next_id: 1,
            cost: Cost::default(),
        }
    }
}

/// How a move along a path went this tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MoveStatus {
    /// On its way (along a path, or straight where there is nothing in between).
    Moving,
    /// Within the given distance of the goal.
    Arrived,
    /// No way to the goal: it goes as near as it can.
    Unreachable,
    /// The tick's path budget is spent: it keeps to its old path (or goes straight) and
    /// searches again next tick.
    Waiting,
}

impl MoveStatus {
    pub fn name(self) -> &'static str {
        match self {
            MoveStatus::Moving => "moving",
            MoveStatus::Arrived => "arrived",
            MoveStatus::Unreachable => "unreachable",
            MoveStatus::Waiting => "waiting",
        }
    }
}

/// An enemy's eyes: near the top of its capsule.
fn eyes(e: &Enemy) -> Vec3 {
    e.feet + Vec3::Y * (e.body.centre_offset() * 2.0 * 0.9)
}

impl Surroundings {
    /// Whether `e` sees the hero: a clear line from its eyes to the hero's chest or head
    /// through the level's collision and the closed gates (other characters do not hide
    /// it). Asked once per enemy and tick; a second ask is free.
    pub fn sees_hero(&mut self, e: &mut Enemy) -> bool {
        if let Some((tick, seen)) = e.sight {
            if tick == self.tick {
                return seen;
            }
        }
        let t0 = std::time::Instant::now();
        self.cost.rays += 1;
        let seen = match &self.nav {
            Some(nav) => {
                let from = eyes(e);
                let chest = self.hero.hero_feet + Vec3::Y * 1.3;
                let head = self.hero.hero_feet + Vec3::Y * 1.7;
                nav.shape.clear_line(from, chest, &self.gates_closed) || {
                    self.cost.rays += 1;
                    nav.shape.clear_line(from, head, &self.gates_closed)
                }
            }
            None => true,
        };
        e.sight = Some((self.tick, seen));
        if seen {
            e.saw_hero = Some(self.tick);
        }
        charge(&mut self.cost.sight_us, t0);
        seen
    }

    /// Seconds since `e` last saw the hero, looking now (0 when it sees it; infinite when it
    /// never has).
    pub fn unseen_for(&mut self, e: &mut Enemy) -> f32 {
        self.sees_hero(e);
        e.saw_hero.map_or(f32::INFINITY, |t| self.tick.saturating_sub(t) as f32 * super::input::TICK)
    }

    /// Whether `e` could see the point `p` from its eyes.
    pub fn sees_point(&mut self, e: &Enemy, p: Vec3) -> bool {
        let t0 = std::time::Instant::now();
        self.cost.rays += 1;
        let seen = self.nav.as_ref().is_none_or(|nav| nav.shape.clear_line(eyes(e), p, &self.gates_closed));
        charge(&mut self.cost.sight_us, t0);
        seen
    }

    /// The other live enemies within `radius` of `e`, nearest first (at most MAX_NEARBY).
    pub fn nearby(&self, e: &Enemy, radius: f32) -> Vec<(&Neighbour, f32)> {
        let r = radius.clamp(0.0, MAX_NEARBY_RADIUS);
        let mut out: Vec<(&Neighbour, f32)> = self
            .others
            .iter()
            .filter(|n| n.id != e.id && n.alive)
            .map(|n| (n, e.distance_to(n.feet)))
            .filter(|(_, d)| *d <= r)
            .collect();
        out.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.id.cmp(&b.0.id)));
        out.truncate(MAX_NEARBY);
        out
    }

    /// Steers `e` towards `goal` at `speed` along a path around what is in the way; `arrive`
    /// is how near counts as there. Paths are searched again as the goal moves, within the
    /// tick's budget.
    pub fn move_to(&mut self, e: &mut Enemy, goal: Vec3, speed: f32, arrive: f32, dt: f32) -> MoveStatus {
        let t0 = std::time::Instant::now();
        let status = self.move_along_path(e, goal, speed, arrive, dt);
        charge(&mut self.cost.steering_us, t0);
        status
    }

    fn move_along_path(&mut self, e: &mut Enemy, goal: Vec3, speed: f32, arrive: f32, dt: f32) -> MoveStatus {
        if !(goal.is_finite() && speed.is_finite()) {
            return MoveStatus::Unreachable;
        }
        if e.distance_to(goal) <= arrive.max(0.05) {
            e.path.clear();
            return MoveStatus::Arrived;
        }
        let mut status = MoveStatus::Moving;
        let grid = self.nav.as_ref().and_then(|n| n.grid_for(e.body.radius).map(|_| n.clone()));
        if let Some(nav) = grid {
            let grid = nav.grid_for(e.body.radius).expect("checked above");
            e.path_age += dt;
            let moved = e.path_goal.distance(goal);
            // At the last corner of a path that does not end at the goal (cut at
            // MAX_PATH_POINTS, or as near as a search got).
            let at_end = e.path.len() == 1
                && e.distance_to(e.path[0]) < CORNER_REACHED
                && e.path[0].distance(goal) > arrive.max(CORNER_REACHED);
            let fell_short = matches!(e.path_error, Some(PathError::Unreachable | PathError::TooFar));
            let stale = e.path.is_empty()
                || moved > REPLAN_DISTANCE
                || (e.path_age > REPLAN_SECONDS && (moved > 0.05 || fell_short || at_end))
                || e.path_error == Some(PathError::Budget);
            // One search an enemy a tick: a script asking for many goals cannot take the
            // tick's whole budget from the others.
            let searched_now = e.searched == Some(self.tick);
            if stale && searched_now {
                status = MoveStatus::Waiting;
            } else if stale {
                e.searched = Some(self.tick);
                let found = grid.find_path(
                    e.feet,
                    goal,
                    &self.gates_closed,
                    MAX_EXPANSIONS_PER_SEARCH,
                    &mut self.paths,
                    &mut self.scratch,
                );
                match found {
                    Ok(p) => {
                        e.path = p.points;
                        e.path_error = None;
                    }
                    Err((PathError::Budget, partial)) => {
                        if e.path.is_empty() && !partial.points.is_empty() {
                            e.path = partial.points;
                        }
                        e.path_error = Some(PathError::Budget);
                        status = MoveStatus::Waiting;
                    }
                    Err((PathError::OffGrid, _)) => {
                        // Off the grid (pushed onto a ledge, or a goal off the floor):
                        // straight at it, and the controller does what it can.
                        e.path = vec![goal];
                        e.path_error = Some(PathError::OffGrid);
                    }
                    Err((err, partial)) => {
                        e.path = partial.points;
                        e.path_error = Some(err);
                    }
                }
                if status != MoveStatus::Waiting {
                    e.path_goal = goal;
                    e.path_age = 0.0;
                }
            }
            if matches!(e.path_error, Some(PathError::Unreachable | PathError::TooFar)) {
                status = MoveStatus::Unreachable;
            }
        } else {
            e.path = vec![goal];
        }
        // The corners reached drop off the front.
        while e.path.len() > 1 && e.distance_to(e.path[0]) < CORNER_REACHED {
            e.path.remove(0);
        }
        let target = e.path.first().copied().unwrap_or(goal);
        if e.path.len() == 1 && e.distance_to(target) < CORNER_REACHED && status == MoveStatus::Unreachable {
            // As near as it gets.
            e.velocity = Vec3::ZERO;
            return status;
        }
        e.move_toward(target, speed, dt);
        status
    }

    /// Whether a body of `e`'s size can stand at `p` (on the grid; true without one).
    pub fn standable(&self, e: &Enemy, p: Vec3) -> bool {
        match self.nav.as_ref().and_then(|n| n.grid_for(e.body.radius)) {
            Some(g) => g.standable_at(p, &self.gates_closed),
            None => true,
        }
    }

    /// Moves `e` sideways around the hero (`direction` > 0 anticlockwise seen from above)
    /// at `speed`, facing the hero. Returns false when the way is blocked (a wall or the
    /// grid's edge a step ahead): then it stands.
    pub fn strafe(&mut self, e: &mut Enemy, direction: f32, speed: f32, dt: f32) -> bool {
        if direction == 0.0 {
            return false;
        }
        let to_hero = e.direction_to(self.hero.hero_feet);
        let side = Vec3::new(-to_hero.z, 0.0, to_hero.x) * direction.signum();
        self.steer(e, side, speed, dt)
    }

    /// Circles the hero at `radius` at `speed`, facing it: sideways, drifting in or out to
    /// the radius, and around the other way when a wall is in the way. Keeps a little apart
    /// from other enemies.
    pub fn circle_hero(&mut self, e: &mut Enemy, radius: f32, speed: f32, dt: f32) -> bool {
        let to_hero = e.direction_to(self.hero.hero_feet);
        if to_hero == Vec3::ZERO {
            return false;
        }
        let d = e.distance_to(self.hero.hero_feet);
        let side = Vec3::new(-to_hero.z, 0.0, to_hero.x) * e.circle_direction;
        let radial = to_hero * ((d - radius.max(0.0)) * 0.8).clamp(-1.0, 1.0);
        let mut apart = Vec3::ZERO;
        for n in self.others.iter().filter(|n| n.id != e.id && n.alive) {
            let off = e.feet - n.feet;
            let dist = (off.x * off.x + off.z * off.z).sqrt();
            if dist > 1e-3 && dist < 1.6 {
                apart += Vec3::new(off.x, 0.0, off.z) / dist * (1.6 - dist);
            }
        }
        let want = (side + radial + apart).normalize_or_zero();
        if self.steer(e, want, speed, dt) {
            return true;
        }
        // Blocked: the other way round.
        e.circle_direction = -e.circle_direction;
        let side = -side;
        self.steer(e, (side + radial + apart).normalize_or_zero(), speed, dt)
    }

    /// Backs `e` away from the hero to at least `distance`, facing it, around walls. Returns
    /// true once it is that far.
    pub fn keep_away(&mut self, e: &mut Enemy, distance: f32, speed: f32, dt: f32) -> bool {
        let d = e.distance_to(self.hero.hero_feet);
        if d >= distance {
            e.turn_toward(self.hero.hero_feet, 6.0, dt);
            return true;
        }
        let away = -e.direction_to(self.hero.hero_feet);
        let away = if away == Vec3::ZERO { super::hero::facing(e.yaw + std::f32::consts::PI) } else { away };
        for turn in [0.0f32, 0.6, -0.6, 1.2, -1.2, 1.8, -1.8] {
            let (s, c) = turn.sin_cos();
            let dir = Vec3::new(away.x * c + away.z * s, 0.0, -away.x * s + away.z * c);
            if self.steer(e, dir, speed, dt) {
                return false;
            }
        }
        false
    }

    /// Moves along `dir` (horizontal, unit or zero) at `speed` if a body can stand a step
    /// ahead, turning to face the hero. Returns whether it moved.
    fn steer(&mut self, e: &mut Enemy, dir: Vec3, speed: f32, dt: f32) -> bool {
        if dir == Vec3::ZERO || !speed.is_finite() {
            return false;
        }
        let t0 = std::time::Instant::now();
        let ahead = e.feet + dir * (e.body.radius + 0.5);
        let free = self.standable(e, ahead);
        charge(&mut self.cost.steering_us, t0);
        if !free {
            e.velocity = Vec3::ZERO;
            return false;
        }
        e.velocity = dir * speed.clamp(0.0, 20.0);
        let face = e.direction_to(self.hero.hero_feet);
        if face != Vec3::ZERO {
            e.yaw = turn_towards(e.yaw, yaw_of(face), 8.0 * dt);
        }
        e.path.clear();
        true
    }

    /// Asks for an enemy of `kind` standing at `at` facing `yaw`, made after this tick's
    /// turns: Ok(Ok(id)). Refused for now, Ok(Err(why)): no free spawn slot, a point no body
    /// of that kind can stand on, or past MAX_SPAWNS_PER_TICK. A mistake, Err(why): an
    /// unknown kind or a point that is not finite.
    pub fn request_spawn(&mut self, kind_name: &str, at: Vec3, yaw: f32) -> Result<Result<u32, String>, String> {
        let Some(kind) = Kind::from_spawn(kind_name) else { return Err(format!("no enemy kind '{kind_name}'")) };
        if !(at.is_finite() && yaw.is_finite()) {
            return Err("the point and the facing must be finite numbers".into());
        }
        Ok(self.try_spawn(kind, at, yaw))
    }

    fn try_spawn(&mut self, kind: Kind, at: Vec3, yaw: f32) -> Result<u32, String> {
        let room = self.spawn_room.get(kind.name()).copied();
        match room {
            None => {
                return Err(format!(
                    "{} has no spawn slots (spawn_slots in its kind.toml says how many may be spawned at once)",
                    kind.name()
                ))
            }
            Some(0) => {
                return Err(format!(
                    "all of {}'s spawn slots are in use (spawned enemies keep theirs until despawned, dead or not)",
                    kind.name()
                ))
            }
            Some(_) => {}
        }
        if self.spawns.len() >= MAX_SPAWNS_PER_TICK {
            return Err(format!("more than {MAX_SPAWNS_PER_TICK} spawns in one tick"));
        }
        let (radius, _) = kind.capsule();
        if let Some(grid) = self.nav.as_ref().and_then(|n| n.grid_for(radius)) {
            if !grid.standable_at(at, &self.gates_closed) {
                return Err(format!(
                    "({:.2}, {:.2}, {:.2}) is no floor a {} can stand on",
                    at.x,
                    at.y,
                    at.z,
                    kind.name()
                ));
            }
        }
        if let Some(r) = self.spawn_room.get_mut(kind.name()) {
            *r -= 1;
        }
        let id = self.next_id;
        self.next_id = self.next_id.saturating_add(1);
        self.spawns.push(SpawnRequest { id, kind, at, yaw });
        Ok(id)
    }

    /// Gives `e` a token of its kind's pool if one is free (or it holds one already); a kind
    /// in no pool always may.
    pub fn take_token(&mut self, e: &mut Enemy) -> bool {
        let Some(pool) = e.token_pool else { return true };
        if e.token.is_some() {
            return true;
        }
        if self.tokens.take(pool, e.id) {
            e.token = Some(pool);
            e.token_idle = 0.0;
            true
        } else {
            false
        }
    }

    /// Gives `e`'s token back; while its attack runs the token stays until the attack ends
    /// (`World::keep_tokens`), so giving it back mid-swing cannot let another attacker in.
    pub fn release_token(&mut self, e: &mut Enemy) {
        if e.attacking() {
            e.token_idle = super::tokens::IDLE_RELEASE + 1.0;
            return;
        }
        if let Some(pool) = e.token.take() {
            self.tokens.give_back(pool, e.id);
        }
    }
}
