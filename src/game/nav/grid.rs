//! The navigation grid: a height field of 0.5 m cells flooded outwards from the spawn points
//! over the floor a body of the grid's radius can stand on, the cells each gate covers, and
//! what the rest of the game asks of it (a cell's floor, whether one can stand somewhere,
//! the standable cell nearest a point).

use glam::{Vec2, Vec3};
use rapier3d::parry::query::{intersection_test, Ray, RayCast};
use rapier3d::prelude::{Capsule, Pose};

use super::{LevelShape, CELL, MAX_STEP};

/// Head height the clearance test keeps free (the soldier is 1.84 m; a little crouch is fine).
const CLEARANCE: f32 = 1.8;
/// A floor steeper than this is a wall (the controller climbs 50 degrees).
const MAX_SLOPE_COS: f32 = 0.64;
/// Cells one grid may hold (the fortress's reachable floor is about 9 600).
pub const MAX_CELLS: usize = 1 << 20;
/// How far from a point the nearest standable cell is looked for (metres).
const SNAP_RADIUS: f32 = 2.0;

/// The navigation grid for characters up to `radius`.
pub struct NavGrid {
    pub radius: f32,
    /// The grid's corner (x, z of cell 0's lower corner), and its size in cells.
    pub(super) origin: Vec2,
    pub(super) width: u32,
    pub(super) depth: u32,
    /// Per cell: the floor's height, NaN where no one stands.
    pub(super) floor: Vec<f32>,
    /// Per cell: 1 + the gate covering it, 0 for none.
    pub(super) gate: Vec<u8>,
    /// Cells that are standable.
    pub standable: usize,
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

    pub(super) fn cell_xz(&self, p: Vec3) -> Option<(i64, i64)> {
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
    pub(super) fn open(&self, c: usize, gates_closed: &[bool]) -> bool {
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
    pub(super) fn step_ok(&self, a: usize, b: usize, gates_closed: &[bool]) -> bool {
        self.open(b, gates_closed) && (self.floor[a] - self.floor[b]).abs() <= MAX_STEP
    }

    /// The standable cell nearest `p` (its own when standable), within SNAP_RADIUS, preferring
    /// floors near `p`'s height.
    pub(super) fn snap(&self, p: Vec3, gates_closed: &[bool]) -> Option<usize> {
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
}
