//! The game's physics on `rapier3d`: static colliders from the level's collision-tagged
//! draws, gates that open and close, trigger volumes, and a kinematic character controller
//! for the hero (and for an enemy off the navigation grid). The characters' bodies are not
//! rapier colliders: they live in `crowd/` (one table of upright capsules), which keeps
//! them apart, answers the hurt-box queries, and walks the enemies over the navigation grid
//! (`move_on_grid`), so a hundred enemies cost no broad phase and no shape casts. Nothing is
//! dynamic: rapier steps only the gates' and triggers' broad phase.

use std::ops::Range;

use glam::{Quat, Vec2, Vec3};
use rapier3d::control::{CharacterAutostep, CharacterLength, KinematicCharacterController};
use rapier3d::parry::query::ShapeCastOptions;
use rapier3d::prelude::*;

use super::crowd::{self, Crowd, Footing, Ground};
use super::nav::Navigation;
use crate::scene::Scene;

/// User data of trigger sensors: this bit plus the trigger's index.
const TRIGGER_BIT: u128 = 1 << 64;
/// A body on the grid this near over its floor after a move stands on it (as the
/// controller's snap to the ground).
const SNAP: f32 = 0.3;
/// How far a body off the navigation grid but beside it moves back onto it a tick (metres).
const BACK_ONTO_GRID: f32 = 0.05;

#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    #[error("the level has no collision geometry (no draw is tagged \"collision\")")]
    NoCollision,
    #[error("the level's collision mesh is unusable: {0}")]
    BadMesh(String),
}

/// A character's capsule in the world (its slot in the crowd's table): its solid body, and
/// its hurt box (the body grown by `crowd::HURT_MARGIN`).
#[derive(Clone, Copy, Debug)]
pub struct CharacterBody {
    slot: u32,
    pub radius: f32,
    pub half_height: f32,
}

impl CharacterBody {
    /// From the feet to the capsule's centre.
    pub fn centre_offset(&self) -> f32 {
        self.half_height + self.radius
    }
}

pub struct Physics {
    world: PhysicsWorld,
    /// The level's static triangles (world space), until navigation takes them.
    level_mesh: Option<(Vec<Vec3>, Vec<[u32; 3]>)>,
    controller: KinematicCharacterController,
    gates: Vec<ColliderHandle>,
    triggers: Vec<(String, ColliderHandle)>,
    /// Every character's body.
    crowd: Crowd,
    /// What enemies stand on, per navigation grid (found as they walk).
    footings: Vec<Footing>,
}

/// Where a character ended up after a move.
#[derive(Clone, Copy, Debug)]
pub struct Moved {
    pub feet: Vec3,
    pub grounded: bool,
}

impl Physics {
    /// The level's static collider: every collision-tagged draw's triangles in world space,
    /// except those in `movable` (gates, which get colliders of their own).
    pub fn new(scene: &Scene, movable: &[Range<usize>]) -> Result<Physics, PhysicsError> {
        let mut vertices = Vec::new();
        let mut indices = Vec::new();
        for &d in &scene.collision_draws {
            if movable.iter().any(|r| r.contains(&d)) {
                continue;
            }
            let draw = &scene.draws[d];
            let Some(mesh) = scene.meshes.get(draw.mesh) else { continue };
            let base = vertices.len() as u32;
            vertices.extend(mesh.vertices.iter().map(|v| {
                let p = draw.transform.transform_point3(Vec3::from(v.position));
                if p.is_finite() {
                    p
                } else {
                    Vec3::ZERO
                }
            }));
            for t in mesh.indices.chunks_exact(3) {
                let tri = [base + t[0], base + t[1], base + t[2]];
                let (a, b, c) = (vertices[tri[0] as usize], vertices[tri[1] as usize], vertices[tri[2] as usize]);
                // Degenerate triangles only confuse contact normals.
                if (b - a).cross(c - a).length_squared() > 1e-12 {
                    indices.push(tri);
                }
            }
        }
        if indices.is_empty() {
            return Err(PhysicsError::NoCollision);
        }
        let mut world = PhysicsWorld::new();
        world.gravity = Vec3::ZERO;
        let level_mesh = Some((vertices.clone(), indices.clone()));
        let level = ColliderBuilder::trimesh(vertices, indices).map_err(|e| PhysicsError::BadMesh(format!("{e:?}")))?;
        world.insert_collider(level.build(), None);
        let controller = KinematicCharacterController {
            offset: CharacterLength::Absolute(0.02),
            // Stairs are 0.25 m; kerbs and thresholds lower.
            autostep: Some(CharacterAutostep {
                max_height: CharacterLength::Absolute(0.4),
                min_width: CharacterLength::Absolute(0.15),
                include_dynamic_bodies: false,
            }),
            max_slope_climb_angle: 50f32.to_radians(),
            min_slope_slide_angle: 55f32.to_radians(),
            snap_to_ground: Some(CharacterLength::Absolute(0.3)),
            ..KinematicCharacterController::default()
        };
        Ok(Physics {
            world,
            level_mesh,
            controller,
            gates: Vec::new(),
            triggers: Vec::new(),
            crowd: Crowd::default(),
            footings: Vec::new(),
        })
    }

    /// The level's static triangles, once (navigation builds from them).
    pub fn take_level_mesh(&mut self) -> Option<(Vec<Vec3>, Vec<[u32; 3]>)> {
        self.level_mesh.take()
    }

    /// Removes a character's body (a despawned enemy).
    pub fn remove_character(&mut self, c: &CharacterBody) {
        self.crowd.remove(c.slot);
    }

    /// A gate's collider: a box, closed (solid) or open (disabled). Returns its index.
    pub fn add_gate(&mut self, centre: Vec3, half_extents: Vec3, closed: bool) -> usize {
        let mut c = ColliderBuilder::cuboid(half_extents.x, half_extents.y, half_extents.z).translation(centre).build();
        c.set_enabled(closed);
        self.gates.push(self.world.insert_collider(c, None));
        self.gates.len() - 1
    }

    pub fn set_gate_closed(&mut self, gate: usize, closed: bool) {
        if let Some(c) = self.gates.get(gate).and_then(|h| self.world.colliders.get_mut(*h)) {
            c.set_enabled(closed);
        }
    }

    /// A named sensor box (`[[trigger]]` in a scene file).
    pub fn add_trigger(&mut self, name: &str, centre: Vec3, half_extents: Vec3) {
        let index = self.triggers.len() as u128;
        let c = ColliderBuilder::cuboid(half_extents.x, half_extents.y, half_extents.z)
            .translation(centre)
            .sensor(true)
            .user_data(TRIGGER_BIT | index)
            .build();
        let h = self.world.insert_collider(c, None);
        self.triggers.push((name.to_string(), h));
    }

    /// A character standing at `feet`, its entity `entity` (what its hurt box answers): a
    /// capsule `height` tall in the crowd's table.
    pub fn add_character(&mut self, feet: Vec3, radius: f32, height: f32, entity: u32) -> CharacterBody {
        let half_height = (height * 0.5 - radius).max(0.05);
        let slot = self.crowd.add(feet, radius, half_height, entity);
        CharacterBody { slot, radius, half_height }
    }

    /// A dead character: it no longer blocks anyone nor can be hit.
    pub fn disable_character(&mut self, c: &CharacterBody) {
        self.crowd.set_enabled(c.slot, false);
    }

    /// Moves `c` from `feet` by `desired` (metres) against the level, gates and the other
    /// characters, sliding along walls and stepping up stairs: kept off the other bodies
    /// (`Crowd::keep_apart`), then rapier's character controller against the level and the
    /// gates. Shape casts, so no speed tunnels through a wall.
    pub fn move_character(&mut self, c: &CharacterBody, feet: Vec3, desired: Vec3, dt: f32) -> Moved {
        let desired = if desired.is_finite() { desired } else { Vec3::ZERO };
        let to = self.crowd.keep_apart(c.slot, feet, Vec2::new(feet.x + desired.x, feet.z + desired.z));
        let desired = Vec3::new(to.x - feet.x, desired.y, to.y - feet.z);
        let filter = QueryFilter::default().exclude_sensors();
        let queries = self.world.query_pipeline_with_filter(filter);
        let shape = Capsule::new_y(c.half_height, c.radius);
        let pose = Pose::from_translation(feet + Vec3::Y * c.centre_offset());
        let m = self.controller.move_shape(dt, &queries, &shape, &pose, desired, |_| {});
        let t = if m.translation.is_finite() { m.translation } else { Vec3::ZERO };
        Moved { feet: feet + t, grounded: m.grounded }
    }

    /// Moves `c` from `feet` by `desired` (metres) over `nav`'s grid for its size
    /// (`crowd::walk`: sliding along walls, ledges and closed gates, up steps the grid
    /// climbs), kept off the other bodies; its feet on the ground there, or falling towards
    /// it by `desired.y`. None when `feet` is off the grid (then `move_character`).
    pub fn move_on_grid(
        &mut self,
        c: &CharacterBody,
        feet: Vec3,
        desired: Vec3,
        nav: &Navigation,
        gates_closed: &[bool],
    ) -> Option<Moved> {
        let grid = nav.grid_for(c.radius)?;
        let desired = if desired.is_finite() { desired } else { Vec3::ZERO };
        let to = self.crowd.keep_apart(c.slot, feet, Vec2::new(feet.x + desired.x, feet.z + desired.z));
        let k = match self.footings.iter().position(|f| f.is_for(grid)) {
            Some(k) => k,
            None => {
                self.footings.push(Footing::new(grid));
                self.footings.len() - 1
            }
        };
        let mut ground = Ground { grid, shape: &nav.shape, gates_closed, footing: &mut self.footings[k] };
        let Some(mut at) = crowd::walk(&mut ground, feet, to) else {
            // Off the grid but beside it (a spawn in a wall, a corner a body was pushed into):
            // straight back to the nearest cell one can stand in (through the wall it is in).
            // Else (in the air, or nothing near) the controller's.
            let cell = crowd::nearest_standable(grid, feet)?;
            let step = Vec2::new(cell.x - feet.x, cell.z - feet.z).clamp_length_max(BACK_ONTO_GRID);
            let to = self.crowd.keep_apart(c.slot, feet, Vec2::new(feet.x + step.x, feet.z + step.y));
            return Some(Moved { feet: Vec3::new(to.x, cell.y, to.y), grounded: true });
        };
        let xz = |p: Vec3| Vec2::new(p.x, p.z);
        if xz(at).distance(to) > 1e-5 && self.crowd.deeper(c.slot, feet, xz(at)) {
            // A wall turned the move (it slid) into another body: half of it, a quarter, or
            // none.
            let from = xz(feet);
            at = crowd::walk(&mut ground, feet, from)?;
            for k in [0.5, 0.25] {
                let part = crowd::walk(&mut ground, feet, from + (to - from) * k)?;
                if !self.crowd.deeper(c.slot, feet, xz(part)) {
                    at = part;
                    break;
                }
            }
        }
        let fall = feet.y + desired.y.min(0.0);
        Some(if fall <= at.y + SNAP {
            Moved { feet: at, grounded: true }
        } else {
            Moved { feet: Vec3::new(at.x, fall, at.z), grounded: false }
        })
    }

    /// Where `c` stands now (for the others' moves and the hurt boxes).
    pub fn place_character(&mut self, c: &CharacterBody, feet: Vec3) {
        self.crowd.place(c.slot, feet);
    }

    /// Applies the gates' changes (rapier's broad phase; the characters are placed already).
    pub fn step(&mut self) {
        self.world.step();
    }

    /// Entities whose hurt boxes a ball at `centre` touches, `attacker`'s own excluded.
    pub fn hurt_boxes_in_ball(&self, centre: Vec3, radius: f32, attacker: &CharacterBody) -> Vec<u32> {
        self.crowd.hurt_in_ball(centre, radius, attacker.slot)
    }

    /// The triggers `c`'s capsule is inside (by name).
    pub fn triggers_touching(&self, c: &CharacterBody, feet: Vec3) -> Vec<&str> {
        let filter = QueryFilter::default().exclude_solids();
        let shape = Capsule::new_y(c.half_height, c.radius);
        let pose = Pose::from_translation(feet + Vec3::Y * c.centre_offset());
        let mut names: Vec<&str> = self
            .world
            .intersect_shape(pose, &shape, filter)
            .filter(|(_, col)| col.user_data & TRIGGER_BIT != 0)
            .filter_map(|(_, col)| self.triggers.get((col.user_data & !TRIGGER_BIT) as usize))
            .map(|(n, _)| n.as_str())
            .collect();
        names.sort_unstable();
        names.dedup();
        names
    }

    /// How far (0..=1 of the way) a ball of `radius` gets from `from` to `to` before it meets
    /// the level or a gate (characters and sensors are ignored): the camera's pull-in.
    pub fn clear_fraction(&self, from: Vec3, to: Vec3, radius: f32) -> f32 {
        let d = to - from;
        if !d.is_finite() || d.length_squared() < 1e-8 {
            return 1.0;
        }
        let filter = QueryFilter::exclude_kinematic().exclude_sensors();
        let ball = Ball::new(radius);
        let hit = self.world.cast_shape(
            &Pose::from_parts(from, Quat::IDENTITY),
            d,
            &ball,
            ShapeCastOptions::with_max_time_of_impact(1.0),
            filter,
        );
        hit.map_or(1.0, |(_, h)| h.time_of_impact.clamp(0.0, 1.0))
    }
}

/// What the game's flow asks of the physics (the checkpoint: a body brought back, where the
/// arena's trigger and gate are).
impl Physics {
    /// A disabled character's body back (a boss whole again at a restart).
    pub fn enable_character(&mut self, c: &CharacterBody) {
        self.crowd.set_enabled(c.slot, true);
    }

    /// The named trigger's box: centre and half extents.
    pub fn trigger_box(&self, name: &str) -> Option<(Vec3, Vec3)> {
        let (_, h) = self.triggers.iter().find(|(n, _)| n == name)?;
        let c = self.world.colliders.get(*h)?;
        let half = c.shape().as_cuboid()?.half_extents;
        Some((c.translation(), Vec3::new(half.x, half.y, half.z)))
    }

    /// Gate `gate`'s box centre.
    pub fn gate_centre(&self, gate: usize) -> Vec3 {
        self.gates.get(gate).and_then(|h| self.world.colliders.get(*h)).map_or(Vec3::ZERO, |c| c.translation())
    }
}
