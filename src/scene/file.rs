//! Scene files (`assets/scenes/*.toml`): what a level is. Its glTF models and where they
//! stand, the sun, the camera, spawn points, extra lights, and the effects it needs: the
//! renderer creates passes only for the effects listed here. Unknown keys, wrong types and
//! missing files are errors naming the scene file and line. Each model file is read, decoded
//! and uploaded once however many times the scene places it.
//!
//! ```toml
//! name = "courtyard"
//! effects = ["sky"]
//!
//! [sun]
//! direction = [-0.5, 0.7, 0.4]   # towards the sun; normalised on load
//! color = [0.8, 0.85, 1.0]
//! ambient = 1.0
//!
//! [camera]
//! position = [0.0, 2.0, 8.0]
//! target = [0.0, 1.0, 0.0]
//! fov_y_degrees = 60.0
//!
//! [[model]]
//! file = "../models/pillar.glb"  # relative to this file
//! translation = [2.0, 0.0, 0.0]
//! rotation_y_degrees = 90.0
//! scale = [1.0, 2.0, 1.0]
//!
//! [[light]]                      # point lights (drawn once tiled lighting lands)
//! position = [0.0, 3.0, 0.0]
//! color = [1.0, 0.6, 0.3]
//! intensity = 20.0
//! radius = 8.0
//!
//! [[spawn]]                      # where the game puts things; yaw 0 faces +Z
//! name = "player"
//! position = [0.0, 0.0, 5.0]
//! rotation_y_degrees = 180.0
//!
//! [[trigger]]                    # a named box the game watches
//! name = "boss_arena"
//! center = [0.0, 5.0, -72.0]
//! half_extents = [6.0, 2.5, 4.0]
//! ```
//!
//! Lights in a model's glTF (KHR_lights_punctual) come with it, placed with the model;
//! animated models become one rig per placement.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use glam::{Mat4, Quat, Vec3};
use serde::Deserialize;
use toml::Spanned;

use super::{CameraStart, Effect, PointLight, Scene, SpawnPoint, Sun, Trigger};
use crate::assets::AssetError;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: Option<String>,
    #[serde(default)]
    effects: Vec<Spanned<String>>,
    sun: Option<SunFile>,
    camera: Option<CameraFile>,
    #[serde(default)]
    model: Vec<ModelFile>,
    #[serde(default)]
    light: Vec<LightFile>,
    #[serde(default)]
    spawn: Vec<SpawnFile>,
    #[serde(default)]
    trigger: Vec<TriggerFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TriggerFile {
    name: String,
    center: [f32; 3],
    half_extents: Spanned<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SunFile {
    direction: Spanned<[f32; 3]>,
    #[serde(default = "one3")]
    color: [f32; 3],
    #[serde(default = "one")]
    ambient: f32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    position: [f32; 3],
    target: [f32; 3],
    #[serde(default = "sixty")]
    fov_y_degrees: f32,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    file: Spanned<String>,
    #[serde(default)]
    translation: [f32; 3],
    #[serde(default)]
    rotation_y_degrees: f32,
    #[serde(default)]
    scale: Option<Scale>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum Scale {
    Uniform(f32),
    Axes([f32; 3]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightFile {
    position: [f32; 3],
    #[serde(default = "one3")]
    color: [f32; 3],
    intensity: f32,
    radius: Spanned<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpawnFile {
    name: String,
    position: [f32; 3],
    #[serde(default)]
    rotation_y_degrees: f32,
}

fn one() -> f32 {
    1.0
}
fn one3() -> [f32; 3] {
    [1.0; 3]
}
fn sixty() -> f32 {
    60.0
}

/// 1-based line of a byte offset, for messages.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].bytes().filter(|b| *b == b'\n').count() + 1
}

/// Loads a scene file and every model it names.
pub fn load(path: &Path) -> Result<Scene, AssetError> {
    let text = std::fs::read_to_string(path).map_err(|e| AssetError::new(path, format!("cannot read: {e}")))?;
    let at = |span: std::ops::Range<usize>, m: String| {
        AssetError::new(path, format!("line {}: {m}", line_of(&text, span.start)))
    };
    let file: SceneFile = toml::from_str(&text).map_err(|e| match e.span() {
        Some(span) => at(span, e.message().to_string()),
        None => AssetError::new(path, e.message().to_string()),
    })?;

    let mut effects = std::collections::BTreeSet::new();
    for e in &file.effects {
        let effect = Effect::parse(e.get_ref()).ok_or_else(|| {
            let known: Vec<_> = Effect::ALL.iter().map(|e| e.name()).collect();
            at(e.span(), format!("unknown effect '{}' (known: {})", e.get_ref(), known.join(", ")))
        })?;
        effects.insert(effect);
    }

    let name = file
        .name
        .clone()
        .unwrap_or_else(|| path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default());
    let mut scene = Scene {
        name,
        meshes: Vec::new(),
        draws: Vec::new(),
        images: Vec::new(),
        sun: Sun { direction: Vec3::new(-0.5, 0.75, 0.45).normalize(), color: Vec3::ONE, ambient: 1.0 },
        camera: CameraStart { position: Vec3::new(0.0, 2.0, 8.0), target: Vec3::ZERO, fov_y_degrees: 60.0 },
        effects,
        lights: Vec::new(),
        spawns: Vec::new(),
        collision_draws: Vec::new(),
        triggers: Vec::new(),
        models: Vec::new(),
        rigs: Vec::new(),
    };
    if let Some(sun) = &file.sun {
        let d = Vec3::from(*sun.direction.get_ref());
        if !(d.is_finite() && d.length() > 1e-6) {
            return Err(at(sun.direction.span(), "sun direction must be a non-zero vector".into()));
        }
        scene.sun = Sun { direction: d.normalize(), color: Vec3::from(sun.color), ambient: sun.ambient };
    }

    // Each distinct file once: read, decoded (and later uploaded) a single time.
    let base = path.parent().unwrap_or(Path::new("."));
    let mut cache: HashMap<PathBuf, Scene> = HashMap::new();
    let mut placed: HashMap<PathBuf, (usize, usize)> = HashMap::new();
    let mut framing = None;
    for m in &file.model {
        let rel = Path::new(m.file.get_ref());
        let model_path = base.join(rel);
        let key = std::fs::canonicalize(&model_path)
            .map_err(|e| at(m.file.span(), format!("model '{}': {e}", model_path.display())))?;
        if !cache.contains_key(&key) {
            let model = crate::assets::gltf_scene::load(&model_path).map_err(|e| at(m.file.span(), e.to_string()))?;
            cache.insert(key.clone(), model);
        }
        let model = &cache[&key];
        let scale = match m.scale {
            None => Vec3::ONE,
            Some(Scale::Uniform(s)) => Vec3::splat(s),
            Some(Scale::Axes(a)) => Vec3::from(a),
        };
        let placement = Mat4::from_scale_rotation_translation(
            scale,
            Quat::from_rotation_y(m.rotation_y_degrees.to_radians()),
            Vec3::from(m.translation),
        );
        if !placement.is_finite() {
            return Err(at(m.file.span(), "model placement is not finite".into()));
        }
        framing.get_or_insert(model.camera);
        let (draws, rigs) = (scene.draws.len(), scene.rigs.len());
        let offsets = append(&mut scene, model, placement, placed.get(&key).copied());
        let file_name = rel.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        scene.models.push(crate::scene::PlacedModel {
            file: file_name,
            placement,
            draws: draws..scene.draws.len(),
            rigs: rigs..scene.rigs.len(),
            mesh_base: offsets.0,
            image_base: offsets.1,
        });
        placed.insert(key, offsets);
    }
    scene.camera = match (&file.camera, framing) {
        (Some(c), _) => CameraStart {
            position: Vec3::from(c.position),
            target: Vec3::from(c.target),
            fov_y_degrees: c.fov_y_degrees,
        },
        (None, Some(f)) => f,
        (None, None) => scene.camera,
    };
    for l in &file.light {
        let radius = *l.radius.get_ref();
        // Also refuses NaN.
        if radius.is_nan() || radius <= 0.0 {
            return Err(at(l.radius.span(), "light radius must be greater than 0".into()));
        }
        scene.lights.push(PointLight {
            position: Vec3::from(l.position),
            color: Vec3::from(l.color),
            intensity: l.intensity,
            radius,
            spot: None,
        });
    }
    for s in &file.spawn {
        scene.spawns.push(SpawnPoint {
            name: s.name.clone(),
            position: Vec3::from(s.position),
            yaw_degrees: s.rotation_y_degrees,
        });
    }
    for t in &file.trigger {
        let h = Vec3::from(*t.half_extents.get_ref());
        if !(h.is_finite() && h.min_element() > 0.0 && Vec3::from(t.center).is_finite()) {
            return Err(at(
                t.half_extents.span(),
                format!("trigger '{}' needs a finite centre and half extents > 0", t.name),
            ));
        }
        scene.triggers.push(Trigger { name: t.name.clone(), center: Vec3::from(t.center), half_extents: h });
    }
    Ok(scene)
}

/// Adds `model`'s draws to `scene`, placed by `placement`. Its meshes and images are added
/// on the file's first placement only (`offsets` is None then); later placements reuse them.
/// Returns where they start in `scene`.
pub(crate) fn append(
    scene: &mut Scene,
    model: &Scene,
    placement: Mat4,
    offsets: Option<(usize, usize)>,
) -> (usize, usize) {
    let (mesh_base, image_base) = offsets.unwrap_or_else(|| {
        let o = (scene.meshes.len(), scene.images.len());
        scene.meshes.extend(model.meshes.iter().cloned());
        scene.images.extend(model.images.iter().cloned());
        o
    });
    let first_draw = scene.draws.len();
    // Every placement of an animated file is a rig of its own (it moves independently).
    let rig_base = scene.rigs.len();
    for r in &model.rigs {
        let mut r = r.clone();
        r.placement = placement * r.placement;
        scene.rigs.push(r);
    }
    scene.collision_draws.extend(model.collision_draws.iter().map(|i| i + first_draw));
    for l in &model.lights {
        let mut l = *l;
        l.position = placement.transform_point3(l.position);
        // Ranges scale with the model (by its largest axis, a bound for non-uniform scale).
        let s = placement.to_scale_rotation_translation().0.abs().max_element();
        l.radius *= s;
        l.intensity *= s * s;
        if let Some((dir, inner, outer)) = l.spot {
            l.spot = Some((placement.transform_vector3(dir).normalize_or(dir), inner, outer));
        }
        scene.lights.push(l);
    }
    for d in &model.draws {
        let mut d = d.clone();
        d.mesh += mesh_base;
        if let Some(a) = &mut d.anim {
            a.rig += rig_base;
        }
        d.transform = placement * d.transform;
        for t in d.material.textures_mut().into_iter().flatten() {
            t.image += image_base;
        }
        scene.draws.push(d);
    }
    (mesh_base, image_base)
}
