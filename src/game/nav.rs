//! What enemies know of the level's shape: line of sight (a ray through the level's collision
//! mesh and the closed gates) and a navigation grid built from the same mesh when the level
//! loads, with A* paths around pillars and walls, smoothed to straight runs.
//!
//! The grid is a 2.5D height field: 0.5 m cells, each with the height of the floor a
//! character of the grid's radius can stand on there, found by flooding outwards from the
//! level's spawn points (so only floor someone can reach is ever probed). A cell is standable
//! when a ray finds a floor (not steeper than the character controller climbs) and a capsule of
//! the grid's radius from a step above that floor to head height meets no wall: walls are
//! thereby grown by the radius, and a path through cell centres keeps a body clear of them.
//! Neighbours connect when their floors differ by at most a step (stairs climb, benches do
//! not). Gates are not baked in: each gate covers a set of cells that are closed while it is.
//! One floor per column: a level with a walkway over a hall would need layers (the fortress
//! has none).
//!
//! Why a grid and not a navigation mesh: the level is made of boxes, cylinders and stairs on
//! flat floors; a grid is built from the collision mesh with nothing but ray and shape
//! queries (no voxelizer), its cost is bounded by the floor area, and search and line checks
//! on it are simple enough to bound exactly (`PathBudget`). No crate on crates.io builds a
//! navigation mesh from a rapier mesh without a C++ dependency (recast's bindings) or a
//! hand-authored polygon set.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::sync::{Arc, Mutex, OnceLock};

use glam::{Vec2, Vec3};
use rapier3d::parry::bounding_volume::Aabb;
use rapier3d::parry::query::{intersection_test, Ray, RayCast};
use rapier3d::parry::shape::TriMesh;
use rapier3d::prelude::{Capsule, Pose};

/// A grid cell's side in metres.
pub const CELL: f32 = 0.5;
/// The highest step between neighbouring cells (the controller's autostep climbs 0.4 m).
pub const MAX_STEP: f32 = 0.45;
/// Head height the clearance test keeps free (the soldier is 1.84 m; a little crouch is fine).
const CLEARANCE: f32 = 1.8;
/// A floor steeper than this is a wall (the controller climbs 50 degrees).
const MAX_SLOPE_COS: f32 = 0.64;
/// Cells one grid may hold (the fortress's reachable floor is about 9 600).
pub const MAX_CELLS: usize = 1 << 20;
/// Node expansions one search may make; a longer search gives up (`PathError::TooFar`).
pub const MAX_EXPANSIONS_PER_SEARCH: u32 = 6000;
/// Corners one path keeps (a longer one is cut: the enemy searches again at its last corner).
pub const MAX_PATH_POINTS: usize = 64;
/// Cells ahead of a corner the smoothing tries to reach in a straight line.
const SMOOTH_AHEAD: usize = 32;
/// How far from a point the nearest standable cell is looked for (metres).
const SNAP_RADIUS: f32 = 2.0;

/// The level's static collision, for line of sight: the same triangles the physics uses.
pub struct LevelShape {
    mesh: TriMesh,
    /// Each gate's box (centre, half extents), in the order the world lists its gates.
    gates: Vec<Aabb>,
}

impl LevelShape {
    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>, gates: Vec<(Vec3, Vec3)>) -> Result<LevelShape, String> {
        let mesh = TriMesh::new(vertices, triangles).map_err(|e| format!("{e:?}"))?;
        let gates = gates.into_iter().map(|(c, h)| Aabb::new(c - h, c + h)).collect();
        Ok(LevelShape { mesh, gates })
    }

    /// The height of the first surface of the level straight below `from`, within `max`
    /// metres (the crowd's footing: a plinth a body half stands on).
    pub fn surface_below(&self, from: Vec3, max: f32) -> Option<f32> {
        let ray = Ray::new(from, Vec3::NEG_Y);
        self.mesh.cast_local_ray(&ray, max, true).map(|t| from.y - t)
    }

    /// Whether the straight line from `from` to `to` meets no wall, floor or closed gate.
    /// Characters never block sight (a soldier sees past another).
    pub fn clear_line(&self, from: Vec3, to: Vec3, gates_closed: &[bool]) -> bool {
        let d = to - from;
        let len = d.length();
        if !(len.is_finite() && from.is_finite()) {
            return false;
        }
        if len < 1e-4 {
            return true;
        }
        let ray = Ray::new(from, d / len);
        // Stop a hair short: a target standing against a wall is still seen.
        let max = (len - 0.05).max(0.0);
        if self.mesh.cast_local_ray(&ray, max, true).is_some() {
            return false;
        }
        self.gates.iter().zip(gates_closed).all(|(g, closed)| !closed || g.cast_local_ray(&ray, max, true).is_none())
    }
}

/// Why a path could not be had.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathError {
    /// The start or the goal is not near any standable floor.
    OffGrid,
    /// No way there (walled off, or behind a closed gate): the path given goes as near as
    /// the search got.
    Unreachable,
    /// The search would cost more than one search may.
    TooFar,
    /// The tick's budget of searching is spent: ask again next tick.
    Budget,
}

/// A path: the corners from the start's cell to the goal (the goal itself last when it was
/// reached), each a point on the floor.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Path {
    pub points: Vec<Vec3>,
    /// It ends at the goal (else as near as the search got: `PathError::Unreachable`).
    pub complete: bool,
    /// Node expansions the search made.
    pub expansions: u32,
}

/// What searching may still cost this tick: node expansions, all enemies together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathBudget {
    pub left: u32,
    pub searches: u32,
    pub spent: u32,
}

impl PathBudget {
    pub fn new(per_tick: u32) -> PathBudget {
        PathBudget { left: per_tick, searches: 0, spent: 0 }
    }
}

/// The navigation grid for characters up to `radius`.
pub struct NavGrid {
    pub radius: f32,
    /// The grid's corner (x, z of cell 0's lower corner), and its size in cells.
    origin: Vec2,
    width: u32,
    depth: u32,
    /// Per cell: the floor's height, NaN where no one stands.
    floor: Vec<f32>,
    /// Per cell: 1 + the gate covering it, 0 for none.
    gate: Vec<u8>,
    /// Cells that are standable.
    pub standable: usize,
}

/// Reused search buffers (one per world; searches run one at a time).
#[derive(Default)]
pub struct Scratch {
    /// Per cell: the search's generation it was touched in, cost so far, where it came from.
    stamp: Vec<u32>,
    cost: Vec<u32>,
    parent: Vec<u32>,
    generation: u32,
    open: BinaryHeap<Reverse<(u32, u32, u32)>>,
}

impl NavGrid {
    /// Floods the grid outwards from `seeds` (feet positions) over `shape`'s floors, for
    /// characters of `radius`. Bounded by MAX_CELLS.
    pub fn build(shape: &LevelShape, seeds: &[Vec3], radius: f32) -> NavGrid {
        let aabb = shape.mesh.local_aabb();
        let (lo, hi) = (aabb.mins, aabb.maxs);
        let origin = Vec2::new(lo.x, lo.z);
        let width = (((hi.x - lo.x) / CELL).ceil() as u32).clamp(1, 4096);
        let depth = (((hi.z - lo.z) / CELL).ceil() as u32).clamp(1, 4096);
        let n = (width as usize * depth as usize).min(MAX_CELLS);
        let depth = (n / width as usize) as u32;
        let mut grid =
            NavGrid { radius, origin, width, depth, floor: vec![f32::NAN; n], gate: vec![0; n], standable: 0 };
        let mut visited = vec![false; n];
        let mut queue = std::collections::VecDeque::new();
        for s in seeds.iter().filter(|s| s.is_finite()) {
            let Some(c) = grid.cell_of(*s) else { continue };
            if visited[c] {
                continue;
            }
            if let Some(y) = grid.probe(shape, c, s.y) {
                visited[c] = true;
                grid.floor[c] = y;
                queue.push_back(c);
            }
        }
        while let Some(c) = queue.pop_front() {
            let y = grid.floor[c];
            for nb in grid.neighbours4(c) {
                if visited[nb] {
                    continue;
                }
                if let Some(ny) = grid.probe(shape, nb, y) {
                    if (ny - y).abs() <= MAX_STEP {
                        visited[nb] = true;
                        grid.floor[nb] = ny;
                        queue.push_back(nb);
                    }
                }
            }
        }
        grid.standable = grid.floor.iter().filter(|f| !f.is_nan()).count();
        // Gates: the cells a closed gate (grown by the radius) stands on.
        for (g, aabb) in shape.gates.iter().enumerate().take(254) {
            for c in 0..n {
                let y = grid.floor[c];
                if y.is_nan() {
                    continue;
                }
                let p = grid.centre(c);
                let inside = p.x >= aabb.mins.x - radius
                    && p.x <= aabb.maxs.x + radius
                    && p.z >= aabb.mins.z - radius
                    && p.z <= aabb.maxs.z + radius
                    && y + CLEARANCE >= aabb.mins.y
                    && y <= aabb.maxs.y;
                if inside {
                    grid.gate[c] = g as u8 + 1;
                }
            }
        }
        grid
    }

    /// The floor a character of this grid's radius stands on in cell `c`, looked for from a
    /// step above `near` down to a metre below it.
    fn probe(&self, shape: &LevelShape, c: usize, near: f32) -> Option<f32> {
        let p = self.centre(c);
        let top = near + MAX_STEP + 0.15;
        let ray = Ray::new(Vec3::new(p.x, top, p.z), Vec3::NEG_Y);
        let hit = shape.mesh.cast_local_ray_and_get_normal(&ray, MAX_STEP + 1.15, true)?;
        if hit.normal.y.abs() < MAX_SLOPE_COS {
            return None;
        }
        let floor = top - hit.time_of_impact;
        // The body: from just above a step to head height, as wide as the radius.
        let r = self.radius;
        let bottom = floor + MAX_STEP + 0.02 + r;
        let head = (floor + CLEARANCE - r).max(bottom);
        let capsule = Capsule::new(Vec3::new(0.0, bottom, 0.0), Vec3::new(0.0, head, 0.0), r);
        let at = Pose::from_translation(Vec3::new(p.x, 0.0, p.z));
        let blocked = intersection_test(&at, &capsule, &Pose::IDENTITY, &shape.mesh).map_or(true, |i| i.intersecting);
        (!blocked).then_some(floor)
    }

    fn cell_xz(&self, p: Vec3) -> Option<(i64, i64)> {
        if !p.is_finite() {
            return None;
        }
        let x = ((p.x - self.origin.x) / CELL).floor() as i64;
        let z = ((p.z - self.origin.y) / CELL).floor() as i64;
        (x >= 0 && z >= 0 && x < self.width as i64 && z < self.depth as i64).then_some((x, z))
    }

    fn cell_of(&self, p: Vec3) -> Option<usize> {
        self.cell_xz(p).map(|(x, z)| z as usize * self.width as usize + x as usize)
    }

    /// A cell's centre on its floor (y NaN where there is none).
    pub fn centre(&self, c: usize) -> Vec3 {
        let (x, z) = (c % self.width as usize, c / self.width as usize);
        Vec3::new(
            self.origin.x + (x as f32 + 0.5) * CELL,
            self.floor.get(c).copied().unwrap_or(f32::NAN),
            self.origin.y + (z as f32 + 0.5) * CELL,
        )
    }

    fn neighbours4(&self, c: usize) -> impl Iterator<Item = usize> {
        let w = self.width as usize;
        let (x, z) = (c % w, c / w);
        let (wi, di) = (self.width as usize, self.depth as usize);
        [(x > 0).then(|| c - 1), (x + 1 < wi).then(|| c + 1), (z > 0).then(|| c - w), (z + 1 < di).then(|| c + w)]
            .into_iter()
            .flatten()
    }

    /// Whether a body of the grid's radius can stand at `p` now (a standable cell there,
    /// its floor within a step of `p`, no closed gate on it).
    pub fn standable_at(&self, p: Vec3, gates_closed: &[bool]) -> bool {
        self.cell_of(p).is_some_and(|c| self.open(c, gates_closed) && (self.floor[c] - p.y).abs() <= MAX_STEP + 0.3)
    }

    /// The floor of the standable cell nearest `p` (gates taken as open), if one is near.
    pub fn floor_near(&self, p: Vec3) -> Option<Vec3> {
        self.snap(p, &[]).map(|c| self.centre(c))
    }

    /// The grid's size in cells (columns, rows).
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.depth)
    }

    /// The cell (column, row) over `p`, when `p` is over the grid (the crowd's walking).
    pub fn cell_at(&self, p: Vec3) -> Option<(i64, i64)> {
        self.cell_xz(p)
    }

    /// The centre (x, z) of cell (column, row).
    pub fn cell_centre(&self, x: i64, z: i64) -> Vec2 {
        Vec2::new(self.origin.x + (x as f32 + 0.5) * CELL, self.origin.y + (z as f32 + 0.5) * CELL)
    }

    /// The floor a body of the grid's radius stands on in cell (column, row); None where none
    /// stands (no floor, outside the grid) and, given `gates_closed`, where a closed gate is.
    pub fn floor_of(&self, x: i64, z: i64, gates_closed: Option<&[bool]>) -> Option<f32> {
        if x < 0 || z < 0 || x >= self.width as i64 || z >= self.depth as i64 {
            return None;
        }
        let c = z as usize * self.width as usize + x as usize;
        let y = *self.floor.get(c)?;
        match gates_closed {
            Some(g) if !self.open(c, g) => None,
            _ => (!y.is_nan()).then_some(y),
        }
    }

    /// Someone can stand in `c` now (its floor exists and no closed gate covers it).
    fn open(&self, c: usize, gates_closed: &[bool]) -> bool {
        let Some(&y) = self.floor.get(c) else { return false };
        if y.is_nan() {
            return false;
        }
        match self.gate[c] {
            0 => true,
            g => !gates_closed.get(g as usize - 1).copied().unwrap_or(false),
        }
    }

    /// Whether one can walk from cell `a` into its neighbour `b`.
    fn step_ok(&self, a: usize, b: usize, gates_closed: &[bool]) -> bool {
        self.open(b, gates_closed) && (self.floor[a] - self.floor[b]).abs() <= MAX_STEP
    }

    /// The standable cell nearest `p` (its own when standable), within SNAP_RADIUS, preferring
    /// floors near `p`'s height.
    fn snap(&self, p: Vec3, gates_closed: &[bool]) -> Option<usize> {
        let (cx, cz) = self.cell_xz(p)?;
        let near = |c: usize| self.open(c, gates_closed) && (self.floor[c] - p.y).abs() <= 1.5;
        let own = cz as usize * self.width as usize + cx as usize;
        if near(own) {
            return Some(own);
        }
        let reach = (SNAP_RADIUS / CELL).ceil() as i64;
        let mut best: Option<(f32, usize)> = None;
        for dz in -reach..=reach {
            for dx in -reach..=reach {
                let (x, z) = (cx + dx, cz + dz);
                if x < 0 || z < 0 || x >= self.width as i64 || z >= self.depth as i64 {
                    continue;
                }
                let c = z as usize * self.width as usize + x as usize;
                if !near(c) {
                    continue;
                }
                let d = self.centre(c).distance_squared(Vec3::new(p.x, self.floor[c], p.z));
                if d <= SNAP_RADIUS * SNAP_RADIUS && best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, c));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    /// Whether the straight run from `a` to `b` crosses only cells one can walk through in a
    /// row (every cell the segment touches, in order: Amanatides and Woo's traversal).
    pub fn walkable_line(&self, a: Vec3, b: Vec3, gates_closed: &[bool]) -> bool {
        let (Some(start), Some(end)) = (self.cell_xz(a), self.cell_xz(b)) else { return false };
        let w = self.width as usize;
        let index = |(x, z): (i64, i64)| z as usize * w + x as usize;
        let mut cell = start;
        let mut here = index(cell);
        if !self.open(here, gates_closed) {
            return false;
        }
        let d = Vec2::new(b.x - a.x, b.z - a.z);
        let step = (d.x.signum() as i64, d.y.signum() as i64);
        let local = Vec2::new(a.x - self.origin.x, a.z - self.origin.y) / CELL;
        let next_boundary =
            |pos: f32, cell: i64, dir: i64| if dir > 0 { (cell + 1) as f32 - pos } else { pos - cell as f32 };
        let dn = d / CELL;
        let mut t_max = Vec2::new(
            if step.0 != 0 { next_boundary(local.x, cell.0, step.0) / dn.x.abs() } else { f32::INFINITY },
            if step.1 != 0 { next_boundary(local.y, cell.1, step.1) / dn.y.abs() } else { f32::INFINITY },
        );
        let t_delta = Vec2::new(
            if step.0 != 0 { 1.0 / dn.x.abs() } else { f32::INFINITY },
            if step.1 != 0 { 1.0 / dn.y.abs() } else { f32::INFINITY },
        );
        // Cells the segment can cross, with room for rounding at the ends.
        let limit = (end.0 - start.0).abs() + (end.1 - start.1).abs() + 4;
        for _ in 0..limit {
            // The segment ends inside this cell (or exactly on its edge).
            if t_max.x.min(t_max.y) >= 1.0 {
                return true;
            }
            let next = if t_max.x < t_max.y {
                t_max.x += t_delta.x;
                (cell.0 + step.0, cell.1)
            } else if t_max.y < t_max.x {
                t_max.y += t_delta.y;
                (cell.0, cell.1 + step.1)
            } else {
                // Exactly through a corner: both side cells must be open (no squeezing past).
                let side_a = index((cell.0 + step.0, cell.1));
                let side_b = index((cell.0, cell.1 + step.1));
                if !self.step_ok(here, side_a, gates_closed) || !self.step_ok(here, side_b, gates_closed) {
                    return false;
                }
                t_max += t_delta;
                (cell.0 + step.0, cell.1 + step.1)
            };
            if next.0 < 0 || next.1 < 0 || next.0 >= self.width as i64 || next.1 >= self.depth as i64 {
                return false;
            }
            let n = index(next);
            if !self.step_ok(here, n, gates_closed) {
                return false;
            }
            cell = next;
            here = n;
        }
        false
    }

    /// A path from `from` to `to`, searching at most `max_expansions` cells (and at most what
    /// `budget` has left, which it spends).
    pub fn find_path(
        &self,
        from: Vec3,
        to: Vec3,
        gates_closed: &[bool],
        max_expansions: u32,
        budget: &mut PathBudget,
        scratch: &mut Scratch,
    ) -> Result<Path, (PathError, Path)> {
        let start = self.snap(from, gates_closed).ok_or((PathError::OffGrid, Path::default()))?;
        let goal = self.snap(to, gates_closed).ok_or((PathError::OffGrid, Path::default()))?;
        let goal_point = Vec3::new(to.x, self.floor[goal], to.z);
        // Straight there: no search (most of a chase in the open).
        if self.walkable_line(self.centre(start), goal_point, gates_closed)
            && self.walkable_line(from, goal_point, gates_closed)
        {
            return Ok(Path { points: vec![goal_point], complete: true, expansions: 0 });
        }
        if budget.left == 0 {
            return Err((PathError::Budget, Path::default()));
        }
        let own_cap = max_expansions.min(MAX_EXPANSIONS_PER_SEARCH);
        let cap = own_cap.min(budget.left);
        let (reached, expansions, exhausted) = self.astar(start, goal, gates_closed, cap, scratch);
        budget.left -= expansions.min(budget.left);
        budget.spent += expansions;
        budget.searches += 1;
        let mut cells = vec![reached];
        while let Some(&c) = cells.last() {
            let p = scratch.parent[c];
            if p == u32::MAX || cells.len() > self.floor.len() {
                break;
            }
            cells.push(p as usize);
        }
        cells.reverse();
        let complete = reached == goal;
        let mut points: Vec<Vec3> = cells.iter().map(|&c| self.centre(c)).collect();
        if complete {
            if let Some(last) = points.last_mut() {
                *last = goal_point;
            }
        }
        let path = Path { points: self.smooth(from, &points, gates_closed), complete, expansions };
        if complete {
            Ok(path)
        } else if exhausted {
            Err((PathError::Unreachable, path))
        } else if cap < own_cap {
            // Cut short by what the tick had left, not by its own bound: ask again next tick.
            Err((PathError::Budget, path))
        } else {
            Err((PathError::TooFar, path))
        }
    }

    /// A* from `start` to `goal` over 8 neighbours (no corner cutting), integer costs (10 a
    /// side, 14 a diagonal, plus the climb) so that ties break the same everywhere. Returns
    /// the cell reached (the goal, or the one nearest it seen), the expansions made, and
    /// whether the open set ran dry (no way there) rather than the cap running out.
    fn astar(&self, start: usize, goal: usize, gates_closed: &[bool], cap: u32, s: &mut Scratch) -> (usize, u32, bool) {
        let n = self.floor.len();
        if s.stamp.len() != n {
            s.stamp = vec![0; n];
            s.cost = vec![0; n];
            s.parent = vec![u32::MAX; n];
            s.generation = 0;
        }
        s.generation = s.generation.wrapping_add(1);
        if s.generation == 0 {
            s.stamp.iter_mut().for_each(|v| *v = 0);
            s.generation = 1;
        }
        let generation = s.generation;
        let w = self.width as i64;
        let (gx, gz) = ((goal as i64) % w, (goal as i64) / w);
        let h = |c: usize| {
            let (x, z) = ((c as i64) % w, (c as i64) / w);
            let (dx, dz) = ((x - gx).unsigned_abs() as u32, (z - gz).unsigned_abs() as u32);
            10 * dx.max(dz) + 4 * dx.min(dz)
        };
        s.open.clear();
        s.stamp[start] = generation;
        s.cost[start] = 0;
        s.parent[start] = u32::MAX;
        s.open.push(Reverse((h(start), 0, start as u32)));
        let mut expansions = 0;
        let mut nearest = (h(start), start);
        while let Some(Reverse((f, g, c))) = s.open.pop() {
            let c = c as usize;
            if g > s.cost[c] || f < g {
                continue;
            }
            if c == goal {
                return (goal, expansions, false);
            }
            if expansions >= cap {
                return (nearest.1, expansions, false);
            }
            expansions += 1;
            let hc = h(c);
            if hc < nearest.0 {
                nearest = (hc, c);
            }
            let (x, z) = ((c as i64) % w, (c as i64) / w);
            for (dx, dz) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                let (nx, nz) = (x + dx, z + dz);
                if nx < 0 || nz < 0 || nx >= w || nz >= self.depth as i64 {
                    continue;
                }
                let nb = (nz * w + nx) as usize;
                if !self.step_ok(c, nb, gates_closed) {
                    continue;
                }
                let diagonal = dx != 0 && dz != 0;
                if diagonal {
                    let (a, b) = ((z * w + nx) as usize, (nz * w + x) as usize);
                    if !self.step_ok(c, a, gates_closed) || !self.step_ok(c, b, gates_closed) {
                        continue;
                    }
                }
                let climb = ((self.floor[nb] - self.floor[c]).abs() * 20.0) as u32;
                let ng = g + if diagonal { 14 } else { 10 } + climb;
                if s.stamp[nb] != generation || ng < s.cost[nb] {
                    s.stamp[nb] = generation;
                    s.cost[nb] = ng;
                    s.parent[nb] = c as u32;
                    s.open.push(Reverse((ng + h(nb), ng, nb as u32)));
                }
            }
        }
        (nearest.1, expansions, true)
    }

    /// The cell path as straight runs: from each corner, the farthest later point reachable in
    /// a straight walkable line (string pulling). The start cell itself is dropped: the
    /// character stands in or next to it.
    fn smooth(&self, from: Vec3, points: &[Vec3], gates_closed: &[bool]) -> Vec<Vec3> {
        let mut out = Vec::new();
        let mut at = from;
        let mut i = 0;
        while i + 1 < points.len() && out.len() < MAX_PATH_POINTS {
            // Looking at most SMOOTH_AHEAD cells ahead bounds the line walks a path costs.
            let mut j = (points.len() - 1).min(i + SMOOTH_AHEAD);
            while j > i + 1 && !self.walkable_line(at, points[j], gates_closed) {
                j -= 1;
            }
            out.push(points[j]);
            at = points[j];
            i = j;
        }
        if out.is_empty() {
            if let Some(&p) = points.last() {
                out.push(p);
            }
        }
        out
    }
}

/// Line of sight and navigation for one level: its shape and its grids (one per body size).
pub struct Navigation {
    pub shape: LevelShape,
    pub grids: Vec<NavGrid>,
    /// Seconds the build took (for the log and the docs).
    pub build_seconds: f64,
}

/// A level's navigation built this run, by the hash of what it was built from.
type Built = (u64, Arc<Navigation>);

/// Radii the grids are built for: a kind uses the smallest that fits it (the largest when
/// none does).
pub const GRID_RADII: [f32; 2] = [0.4, 1.0];

impl Navigation {
    /// The grid for a body of `radius`.
    pub fn grid_for(&self, radius: f32) -> Option<&NavGrid> {
        self.grids.iter().find(|g| g.radius + 1e-3 >= radius).or(self.grids.last())
    }

    /// Builds (or finds, for a level built before in this run) the navigation of a level
    /// with these triangles, gates and spawn points, with grids for the `radii` needed.
    pub fn for_level(
        vertices: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        gates: Vec<(Vec3, Vec3)>,
        seeds: &[Vec3],
        radii: &[f32],
    ) -> Result<Arc<Navigation>, String> {
        let key = {
            use crate::script::fingerprint::{content_hash, fnv1a};
            let mut bytes: Vec<u8> = Vec::with_capacity(vertices.len() * 12 + triangles.len() * 12);
            let floats = vertices.iter().chain(gates.iter().flat_map(|(c, e)| [c, e])).chain(seeds);
            for v in floats {
                for x in [v.x, v.y, v.z] {
                    bytes.extend_from_slice(&x.to_bits().to_le_bytes());
                }
            }
            for t in &triangles {
                t.iter().for_each(|i| bytes.extend_from_slice(&i.to_le_bytes()));
            }
            radii.iter().fold(content_hash(&bytes), |h, r| fnv1a(h, &r.to_bits().to_le_bytes()))
        };
        // A new game, or a test's tenth world, on the same level reuses the build.
        static BUILT: OnceLock<Mutex<Vec<Built>>> = OnceLock::new();
        let built = BUILT.get_or_init(|| Mutex::new(Vec::new()));
        if let Some((_, n)) = built.lock().unwrap_or_else(|p| p.into_inner()).iter().find(|(k, _)| *k == key) {
            return Ok(n.clone());
        }
        let t0 = std::time::Instant::now();
        let shape = LevelShape::new(vertices, triangles, gates)?;
        let grids = radii.iter().map(|&r| NavGrid::build(&shape, seeds, r)).collect();
        let nav = Arc::new(Navigation { shape, grids, build_seconds: t0.elapsed().as_secs_f64() });
        let mut b = built.lock().unwrap_or_else(|p| p.into_inner());
        // A handful of levels per run at most; keep the last few.
        if b.len() >= 4 {
            b.remove(0);
        }
        b.push((key, nav.clone()));
        Ok(nav)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 20 x 20 m floor with a pillar (1.2 m square) at the origin and a wall across z = 6
    /// with a gap at x in [6, 8].
    fn room() -> LevelShape {
        let mut v = Vec::new();
        let mut t = Vec::new();
        let mut cuboid = |lo: Vec3, hi: Vec3| {
            let b = v.len() as u32;
            for k in 0..8 {
                v.push(Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                ));
            }
            for f in [
                [0, 2, 1],
                [1, 2, 3],
                [4, 5, 6],
                [5, 7, 6],
                [0, 1, 4],
                [1, 5, 4],
                [2, 6, 3],
                [3, 6, 7],
                [0, 4, 2],
                [2, 4, 6],
                [1, 3, 5],
                [3, 7, 5],
            ] {
                t.push([b + f[0], b + f[1], b + f[2]]);
            }
        };
        cuboid(Vec3::new(-10.0, -0.5, -10.0), Vec3::new(10.0, 0.0, 10.0));
        cuboid(Vec3::new(-0.6, 0.0, -0.6), Vec3::new(0.6, 4.0, 0.6));
        cuboid(Vec3::new(-10.0, 0.0, 5.5), Vec3::new(6.0, 4.0, 6.5));
        cuboid(Vec3::new(8.0, 0.0, 5.5), Vec3::new(10.0, 4.0, 6.5));
        LevelShape::new(v, t, vec![(Vec3::new(7.0, 1.5, 6.0), Vec3::new(1.0, 1.5, 0.5))]).unwrap()
    }

    #[test]
    fn a_path_goes_around_a_pillar_and_through_the_gap() {
        let shape = room();
        let grid = NavGrid::build(&shape, &[Vec3::new(-5.0, 0.0, -5.0)], 0.4);
        assert!(grid.standable > 500, "{}", grid.standable);
        let mut s = Scratch::default();
        let mut budget = PathBudget::new(100_000);
        // Straight through the pillar is blocked: the path bends around it.
        let (a, b) = (Vec3::new(0.0, 0.0, -4.0), Vec3::new(0.0, 0.0, 4.0));
        assert!(!grid.walkable_line(a, b, &[false]));
        let p = grid.find_path(a, b, &[false], 10_000, &mut budget, &mut s).unwrap();
        assert!(p.complete && p.points.len() >= 2, "{p:?}");
        let mut at = a;
        for q in &p.points {
            assert!(grid.walkable_line(at, *q, &[false]), "{at} -> {q}");
            // No corner inside the pillar grown by the radius.
            assert!(q.x.abs() > 0.9 || q.z.abs() > 0.9, "{q}");
            at = *q;
        }
        assert_eq!(*p.points.last().unwrap(), Vec3::new(0.0, 0.0, 4.0));
        // Past the wall only through its gap; with the gate there closed, not at all.
        let beyond = Vec3::new(0.0, 0.0, 8.0);
        let p = grid.find_path(a, beyond, &[false], 10_000, &mut budget, &mut s).unwrap();
        assert!(p.points.iter().any(|q| q.x > 6.0 && q.z > 4.5 && q.z < 7.5), "{p:?}");
        let (e, partial) = grid.find_path(a, beyond, &[true], 10_000, &mut budget, &mut s).unwrap_err();
        assert_eq!(e, PathError::Unreachable);
        assert!(partial.points.last().is_some_and(|q| q.z < 5.5));
        // Bounds: a search stops at its own cap (too far), or at what the tick has left (ask
        // again next tick), and a spent tick searches no more.
        let mut plenty = PathBudget::new(100_000);
        let (e, _) = grid.find_path(a, beyond, &[false], 20, &mut plenty, &mut s).unwrap_err();
        assert_eq!((e, plenty.spent), (PathError::TooFar, 20));
        let mut small = PathBudget::new(20);
        let (e, _) = grid.find_path(a, beyond, &[false], 10_000, &mut small, &mut s).unwrap_err();
        assert_eq!((e, small.left, small.spent), (PathError::Budget, 0, 20));
        let (e, _) = grid.find_path(a, beyond, &[false], 10_000, &mut small, &mut s).unwrap_err();
        assert_eq!(e, PathError::Budget);
    }

    #[test]
    fn sight_stops_at_walls_and_closed_gates_only() {
        let shape = room();
        let eye = Vec3::new(-5.0, 1.6, 0.0);
        assert!(!shape.clear_line(eye, Vec3::new(5.0, 1.4, 0.0), &[false]), "the pillar is in the way");
        assert!(shape.clear_line(eye, Vec3::new(5.0, 1.4, -3.0), &[false]));
        assert!(!shape.clear_line(eye, Vec3::new(-5.0, 1.4, 8.0), &[false]));
        let through_gap = (Vec3::new(7.0, 1.6, 3.0), Vec3::new(7.0, 1.4, 9.0));
        assert!(shape.clear_line(through_gap.0, through_gap.1, &[false]));
        assert!(!shape.clear_line(through_gap.0, through_gap.1, &[true]));
        assert!(!shape.clear_line(Vec3::NAN, Vec3::ZERO, &[false]));
    }

    #[test]
    fn hostile_points_never_panic() {
        let shape = room();
        let grid = NavGrid::build(&shape, &[Vec3::new(-5.0, 0.0, -5.0), Vec3::NAN, Vec3::splat(1e30)], 0.4);
        let mut s = Scratch::default();
        let mut budget = PathBudget::new(100_000);
        for p in [Vec3::NAN, Vec3::INFINITY, Vec3::splat(-1e30), Vec3::new(100.0, 0.0, 0.0)] {
            assert_eq!(grid.find_path(p, Vec3::ZERO, &[], 100, &mut budget, &mut s).unwrap_err().0, PathError::OffGrid);
            assert!(!grid.walkable_line(p, Vec3::ZERO, &[]));
        }
    }
}
