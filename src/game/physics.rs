//! The game's physics on `rapier3d`: static colliders from the level's collision-tagged
//! draws, gates that open and close, sensor volumes (triggers, hurt boxes), and a kinematic
//! character controller for the hero and the enemies. Nothing is dynamic: a scene without
//! characters steps nothing but its (empty) broad phase.

use std::ops::Range;

use glam::{Quat, Vec3};
use rapier3d::control::{CharacterAutostep, CharacterLength, KinematicCharacterController};
use rapier3d::parry::query::ShapeCastOptions;
use rapier3d::prelude::*;

use crate::scene::Scene;

/// User data of sensors: hurt boxes carry their entity's index, triggers this bit plus theirs.
const TRIGGER_BIT: u128 = 1 << 64;

#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    #[error("the level has no collision geometry (no draw is tagged \"collision\")")]
    NoCollision,
    #[error("the level's collision mesh is unusable: {0}")]
    BadMesh(String),
}

/// A character's capsule in the world: its body, its solid capsule and its hurt box.
#[derive(Clone, Copy, Debug)]
pub struct CharacterBody {
    body: RigidBodyHandle,
    solid: ColliderHandle,
    hurt: ColliderHandle,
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
        Ok(Physics { world, level_mesh, controller, gates: Vec::new(), triggers: Vec::new() })
    }

    /// The level's static triangles, once (navigation builds from them).
    pub fn take_level_mesh(&mut self) -> Option<(Vec<Vec3>, Vec<[u32; 3]>)> {
        self.level_mesh.take()
    }

    /// Removes a character's body and colliders (a despawned enemy).
    pub fn remove_character(&mut self, c: &CharacterBody) {
        self.world.remove_body(c.body);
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

    /// A character standing at `feet`: a kinematic body with a solid capsule and a slightly
    /// larger hurt-box sensor tagged with `entity`.
    pub fn add_character(&mut self, feet: Vec3, radius: f32, height: f32, entity: u32) -> CharacterBody {
        let half_height = (height * 0.5 - radius).max(0.05);
        let centre = feet + Vec3::Y * (half_height + radius);
        let body = self.world.insert_body(RigidBodyBuilder::kinematic_position_based().translation(centre).build());
        let solid = self.world.insert_collider(ColliderBuilder::capsule_y(half_height, radius).build(), Some(body));
        let hurt = self.world.insert_collider(
            ColliderBuilder::capsule_y(half_height + 0.05, radius + 0.1).sensor(true).user_data(entity as u128).build(),
            Some(body),
        );
        CharacterBody { body, solid, hurt, radius, half_height }
    }

    /// A dead character: it no longer blocks anyone nor can be hit.
    pub fn disable_character(&mut self, c: &CharacterBody) {
        for h in [c.solid, c.hurt] {
            if let Some(col) = self.world.colliders.get_mut(h) {
                col.set_enabled(false);
            }
        }
    }

    /// Moves `c` from `feet` by `desired` (metres) against the level, gates and the other
    /// characters, sliding along walls and stepping up stairs. Shape casts, so no speed
    /// tunnels through a wall.
    pub fn move_character(&self, c: &CharacterBody, feet: Vec3, desired: Vec3, dt: f32) -> Moved {
        let desired = if desired.is_finite() { desired } else { Vec3::ZERO };
        let filter = QueryFilter::default().exclude_sensors().exclude_rigid_body(c.body);
        let queries = self.world.query_pipeline_with_filter(filter);
        let shape = Capsule::new_y(c.half_height, c.radius);
        let pose = Pose::from_translation(feet + Vec3::Y * c.centre_offset());
        let m = self.controller.move_shape(dt, &queries, &shape, &pose, desired, |_| {});
        let t = if m.translation.is_finite() { m.translation } else { Vec3::ZERO };
        Moved { feet: feet + t, grounded: m.grounded }
    }

    /// Where `c` will stand after the next `step`.
    pub fn place_character(&mut self, c: &CharacterBody, feet: Vec3) {
        if let Some(b) = self.world.bodies.get_mut(c.body) {
            b.set_next_kinematic_translation(feet + Vec3::Y * c.centre_offset());
        }
    }

    /// Applies the characters' new places (bodies, colliders, broad phase).
    pub fn step(&mut self) {
        self.world.step();
    }

    /// Entities whose hurt boxes a ball at `centre` touches, `attacker`'s own excluded.
    pub fn hurt_boxes_in_ball(&self, centre: Vec3, radius: f32, attacker: &CharacterBody) -> Vec<u32> {
        let filter = QueryFilter::default().exclude_solids().exclude_rigid_body(attacker.body);
        let ball = Ball::new(radius);
        let mut hit: Vec<u32> = self
            .world
            .intersect_shape(Pose::from_translation(centre), &ball, filter)
            .filter(|(_, col)| col.user_data & TRIGGER_BIT == 0)
            .map(|(_, col)| col.user_data as u32)
            .collect();
        hit.sort_unstable();
        hit.dedup();
        hit
    }

    /// The triggers `c`'s capsule is inside (by name).
    pub fn triggers_touching(&self, c: &CharacterBody, feet: Vec3) -> Vec<&str> {
        let filter = QueryFilter::default().exclude_solids().exclude_rigid_body(c.body);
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
