//! Paths over the navigation grid: A* between cells (bounded per search and per tick), the
//! cell path pulled into straight runs, and the walkable straight line those runs use.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::{Vec2, Vec3};

use super::{NavGrid, CELL};

/// Node expansions one search may make; a longer search gives up (`PathError::TooFar`).
pub const MAX_EXPANSIONS_PER_SEARCH: u32 = 6000;
/// Corners one path keeps (a longer one is cut: the enemy searches again at its last corner).
pub const MAX_PATH_POINTS: usize = 64;
/// Cells ahead of a corner the smoothing tries to reach in a straight line.
const SMOOTH_AHEAD: usize = 32;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::nav::test_shapes::room;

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
