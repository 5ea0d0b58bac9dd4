//! Building the world from a scene: the gates and their colliders, the potions, the hero and
//! the enemies at their spawns, the arena's gate shut while a gatekeeper stands, and the
//! level's navigation (sight and paths).

use std::collections::BTreeMap;
use std::ops::Range;
use std::sync::Arc;

use glam::Vec3;

use super::{enemy_kind, GameError, Gate, GateRole, Phase, Potion, World};
use crate::game::camera::OrbitCamera;
use crate::game::enemy::{Brains, BuiltIn, ClipLengths, Enemy, Role};
use crate::game::hero::Hero;
use crate::game::input::InputFrame;
use crate::game::nav::{Navigation, GRID_RADII};
use crate::game::physics::Physics;
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;
use crate::game::tokens::Tokens;
use crate::scene::Scene;

/// The box (world space, lowest and highest corner) around the meshes of `draws` as placed.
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
