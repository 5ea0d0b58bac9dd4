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
//!
//! The level's shape and its navigation are here; the grid and how it is built are in `grid`,
//! the searches and straight runs over it in `path`.

mod grid;
mod path;
#[cfg(test)]
pub(crate) mod test_shapes;

use std::sync::{Arc, Mutex, OnceLock};

use glam::Vec3;
use rapier3d::parry::bounding_volume::Aabb;
use rapier3d::parry::query::{Ray, RayCast};
use rapier3d::parry::shape::TriMesh;

pub use grid::{NavGrid, MAX_CELLS};
pub use path::{Path, PathBudget, PathError, Scratch, MAX_EXPANSIONS_PER_SEARCH, MAX_PATH_POINTS};

/// A grid cell's side in metres.
pub const CELL: f32 = 0.5;
/// The highest step between neighbouring cells (the controller's autostep climbs 0.4 m).
pub const MAX_STEP: f32 = 0.45;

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
            use crate::game::hash::{content_hash, fnv1a};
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
    use super::test_shapes::room;
    use glam::Vec3;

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
}
