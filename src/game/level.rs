//! A level ready to play: the scene file's level, with the hero and every enemy placed as
//! figures (each a rig the game moves), and the figures' clip lengths.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use glam::{Mat4, Quat, Vec3};

use super::world::enemy_kind;
use crate::scene::Scene;

/// Where a spare figure waits (it is hidden too; this only keeps it out of every light's
/// and shadow's way should a frame draw it before it is hidden).
pub const SPARE_PLACE: Vec3 = Vec3::new(0.0, -500.0, 0.0);

pub struct Level {
    /// The level and its figures: what the renderer draws.
    pub scene: Scene,
    /// Per entity (0 the hero, then the enemies in spawn order): its model in `scene.models`.
    pub figures: Vec<usize>,
    /// Hidden figures kept for enemies scripts spawn: per kind, one model per spawn slot
    /// (`spawn_slots` in its kind.toml).
    pub spares: BTreeMap<String, Vec<usize>>,
    pub durations: BTreeMap<String, super::enemy::ClipLengths>,
}

/// The built-in level (`assets/scenes/fortress.toml`), from the working directory when the
/// game runs packaged, else from the source tree.
pub fn default_scene() -> PathBuf {
    let local = Path::new("assets/scenes/fortress.toml");
    if local.exists() {
        local.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/fortress.toml")
    }
}

/// The figures' models (`assets/models`), as `default_scene` finds the level.
pub fn models_dir() -> PathBuf {
    default_scene().parent().unwrap_or(Path::new(".")).join("../models")
}

pub fn figure_file(kind: &str) -> &'static str {
    match super::enemy::Kind::from_spawn(kind) {
        Some(k) => k.figure(),
        None => "hero.glb",
    }
}

impl Level {
    /// Loads `path` (a scene file with a `player` spawn) and places the figures; the figures'
    /// models are found in `../models/` next to the scene file.
    pub fn load(path: &Path) -> Result<Level> {
        Level::load_with_spares(path, &BTreeMap::new())
    }

    /// `load`, with `spares[kind]` hidden figures of each kind for enemies scripts spawn
    /// (`script::kinds::register_kinds_and_slots`).
    pub fn load_with_spares(path: &Path, spares: &BTreeMap<String, u32>) -> Result<Level> {
        let mut scene = crate::assets::scene_file::load(path)?;
        let models = path.parent().unwrap_or(Path::new(".")).join("../models");
        let mut loaded: BTreeMap<&str, Scene> = BTreeMap::new();
        let mut durations = BTreeMap::new();
        let mut figures = Vec::new();
        let mut entities: Vec<(&'static str, Vec3, f32)> = Vec::new();
        if let Some(p) = scene.spawns.iter().find(|s| s.name == "player") {
            entities.push(("hero", p.position, p.yaw_degrees));
        }
        for s in &scene.spawns {
            if let Some(k) = enemy_kind(&s.name) {
                entities.push((k.name(), s.position, s.yaw_degrees));
            }
        }
        // Loads `file` once, and records `kind`'s clip lengths (two kinds may share a figure).
        let mut figure_for = |kind: &str, file: &'static str, loaded: &mut BTreeMap<&str, Scene>| -> Result<()> {
            if !loaded.contains_key(file) {
                let p = models.join(file);
                let model = crate::assets::gltf_scene::load(&p).with_context(|| format!("loading {}", p.display()))?;
                loaded.insert(file, model);
            }
            let clips: BTreeMap<String, f32> =
                loaded[file].rigs.iter().flat_map(|r| r.clips.iter()).map(|c| (c.name.clone(), c.duration)).collect();
            durations.insert(kind.to_string(), std::sync::Arc::new(clips));
            Ok(())
        };
        for (kind, at, yaw) in entities {
            let file = figure_file(kind);
            figure_for(kind, file, &mut loaded)?;
            let placement = Mat4::from_rotation_translation(Quat::from_rotation_y(yaw.to_radians()), at);
            scene.place(file, &loaded[file], placement);
            figures.push(scene.models.len() - 1);
        }
        // Figures for spawning, out of sight until an enemy takes one.
        let mut kept = BTreeMap::new();
        for (kind, &slots) in spares {
            let Some(k) = super::enemy::Kind::from_spawn(kind) else { continue };
            let file = k.figure();
            figure_for(kind, file, &mut loaded)?;
            let mut models_of_kind = Vec::new();
            for _ in 0..slots {
                scene.place(file, &loaded[file], Mat4::from_translation(SPARE_PLACE));
                models_of_kind.push(scene.models.len() - 1);
            }
            kept.insert(kind.clone(), models_of_kind);
        }
        Ok(Level { scene, figures, spares: kept, durations })
    }
}
