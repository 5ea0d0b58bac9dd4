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
//! [[light]]                      # point lights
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

use super::AssetError;
use crate::scene::{CameraStart, Effect, PointLight, Scene, SpawnPoint, Sun, Trigger};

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
    name: Spanned<String>,
    center: Spanned<[f32; 3]>,
    half_extents: Spanned<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SunFile {
    direction: Spanned<[f32; 3]>,
    #[serde(default = "one3")]
    color: Spanned<[f32; 3]>,
    #[serde(default = "one")]
    ambient: Spanned<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    position: Spanned<[f32; 3]>,
    target: Spanned<[f32; 3]>,
    #[serde(default = "sixty")]
    fov_y_degrees: Spanned<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModelFile {
    file: Spanned<String>,
    #[serde(default = "zero3")]
    translation: Spanned<[f32; 3]>,
    #[serde(default = "zero")]
    rotation_y_degrees: Spanned<f32>,
    #[serde(default)]
    scale: Option<Spanned<Scale>>,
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
    position: Spanned<[f32; 3]>,
    #[serde(default = "one3")]
    color: Spanned<[f32; 3]>,
    intensity: Spanned<f32>,
    radius: Spanned<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpawnFile {
    name: Spanned<String>,
    position: Spanned<[f32; 3]>,
    #[serde(default = "zero")]
    rotation_y_degrees: Spanned<f32>,
}

fn zero() -> Spanned<f32> {
    Spanned::new(0..0, 0.0)
}
fn zero3() -> Spanned<[f32; 3]> {
    Spanned::new(0..0, [0.0; 3])
}
fn one() -> Spanned<f32> {
    Spanned::new(0..0, 1.0)
}
fn one3() -> Spanned<[f32; 3]> {
    Spanned::new(0..0, [1.0; 3])
}
fn sixty() -> Spanned<f32> {
    Spanned::new(0..0, 60.0)
}

/// What a scene file may hold. Every number is checked against these before it is used, so a
/// scene from anyone renders or is refused with its line; each is far beyond what a real level
/// needs (the fortress's file is 2 KiB and places six models within 100 m of the origin).
pub mod limits {
    /// The file itself.
    pub const FILE_BYTES: u64 = 4 << 20;
    /// Metres from the origin anything may stand: f32 positions there still resolve 8 mm.
    pub const COORDINATE: f32 = 100_000.0;
    /// Degrees of a yaw (any turn is a few multiples of 360; larger values lose precision).
    pub const ANGLE_DEGREES: f32 = 36_000.0;
    /// Vertical field of view in degrees, inclusive (0 and 180 have no projection).
    pub const FOV_DEGREES: (f32, f32) = (1.0, 170.0);
    /// A model's scale per axis, in magnitude.
    pub const SCALE: (f32, f32) = (1e-4, 1e4);
    /// Colour components (linear, may exceed 1 for emitters).
    pub const COLOR: f32 = 1_000.0;
    /// The sun's ambient factor.
    pub const AMBIENT: f32 = 100.0;
    /// A light's intensity.
    pub const INTENSITY: f32 = 1e6;
    /// A light's radius in metres.
    pub const RADIUS: f32 = 10_000.0;
    /// Entries of each list (models, lights, spawns, triggers, effects).
    pub const ENTRIES: usize = 65_536;
    /// Bytes of a name.
    pub const NAME_BYTES: usize = 256;
    /// Point lights in all, the file's and its models' (as `--set lights` allows).
    pub const LIGHTS: usize = 65_536;
}

/// 1-based line of a byte offset, for messages.
fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())].bytes().filter(|b| *b == b'\n').count() + 1
}

/// Loads a scene file and every model it names.
pub fn load(path: &Path) -> Result<Scene, AssetError> {
    let text = crate::bounded_read::read_text(path, limits::FILE_BYTES).map_err(|e| AssetError::new(path, e))?;
    let at = |span: std::ops::Range<usize>, m: String| {
        AssetError::new(path, format!("line {}: {m}", line_of(&text, span.start)))
    };
    let file: SceneFile = toml::from_str(&text).map_err(|e| match e.span() {
        Some(span) => at(span, e.message().to_string()),
        None => AssetError::new(path, e.message().to_string()),
    })?;
    check_numbers(&file).map_err(|(span, m)| at(span, m))?;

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
    let mut scene = Scene::empty(
        name,
        Sun { direction: Vec3::new(-0.5, 0.75, 0.45).normalize(), color: Vec3::ONE, ambient: 1.0 },
        CameraStart { position: Vec3::new(0.0, 2.0, 8.0), target: Vec3::ZERO, fov_y_degrees: 60.0 },
        effects,
    );
    if let Some(sun) = &file.sun {
        let d = Vec3::from(*sun.direction.get_ref());
        scene.sun =
            Sun { direction: d.normalize(), color: Vec3::from(*sun.color.get_ref()), ambient: *sun.ambient.get_ref() };
    }

    // Each distinct file once: read, decoded (and later uploaded) a single time.
    let base = path.parent().unwrap_or(Path::new("."));
    let mut cache: HashMap<PathBuf, Scene> = HashMap::new();
    let mut placed: HashMap<PathBuf, (usize, usize)> = HashMap::new();
    let mut framing = None;
    // Every placement draws its model again: the per-file budgets hold for the whole scene.
    let mut totals = Totals { lights: file.light.len(), ..Totals::default() };
    for m in &file.model {
        let rel = Path::new(m.file.get_ref());
        let model_path = base.join(rel);
        let key = std::fs::canonicalize(&model_path)
            .map_err(|e| at(m.file.span(), format!("model '{}': {e}", model_path.display())))?;
        if !cache.contains_key(&key) {
            let model = super::gltf_scene::load(&model_path).map_err(|e| at(m.file.span(), e.to_string()))?;
            cache.insert(key.clone(), model);
        }
        let model = &cache[&key];
        let scale = m.scale.as_ref().map_or(Vec3::ONE, |s| s.get_ref().axes());
        let placement = Mat4::from_scale_rotation_translation(
            scale,
            Quat::from_rotation_y(m.rotation_y_degrees.get_ref().to_radians()),
            Vec3::from(*m.translation.get_ref()),
        );
        if !placement.is_finite() {
            return Err(at(m.file.span(), "model placement is not finite".into()));
        }
        totals.add(model).map_err(|e| at(m.file.span(), format!("model '{}': {e}", rel.display())))?;
        framing.get_or_insert(model.camera);
        let file_name = rel.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let p = scene.place_sharing(&file_name, model, placement, placed.get(&key).copied());
        let offsets = (p.mesh_base, p.image_base);
        placed.insert(key, offsets);
    }
    scene.camera = match (&file.camera, framing) {
        (Some(c), _) => CameraStart {
            position: Vec3::from(*c.position.get_ref()),
            target: Vec3::from(*c.target.get_ref()),
            fov_y_degrees: *c.fov_y_degrees.get_ref(),
        },
        (None, Some(f)) => f,
        (None, None) => scene.camera,
    };
    for l in &file.light {
        scene.lights.push(PointLight {
            position: Vec3::from(*l.position.get_ref()),
            color: Vec3::from(*l.color.get_ref()),
            intensity: *l.intensity.get_ref(),
            radius: *l.radius.get_ref(),
            spot: None,
        });
    }
    for s in &file.spawn {
        scene.spawns.push(SpawnPoint {
            name: s.name.get_ref().clone(),
            position: Vec3::from(*s.position.get_ref()),
            yaw_degrees: *s.rotation_y_degrees.get_ref(),
        });
    }
    for t in &file.trigger {
        scene.triggers.push(Trigger {
            name: t.name.get_ref().clone(),
            center: Vec3::from(*t.center.get_ref()),
            half_extents: Vec3::from(*t.half_extents.get_ref()),
        });
    }
    Ok(scene)
}

impl Scale {
    fn axes(&self) -> Vec3 {
        match self {
            Scale::Uniform(s) => Vec3::splat(*s),
            Scale::Axes(a) => Vec3::from(*a),
        }
    }
}

type Refusal = (std::ops::Range<usize>, String);

/// Every number of the file finite and in its range (`limits`), every list and name bounded,
/// before anything is placed: what a field says is refused with its line, never rendered.
fn check_numbers(file: &SceneFile) -> Result<(), Refusal> {
    use limits::*;
    let scalar = |v: &Spanned<f32>, what: &str, lo: f32, hi: f32| -> Result<(), Refusal> {
        let x = *v.get_ref();
        // Written so that NaN fails too.
        if x >= lo && x <= hi {
            Ok(())
        } else {
            Err((v.span(), format!("{what} is {x}: it must be a number in [{lo}, {hi}]")))
        }
    };
    let vector = |v: &Spanned<[f32; 3]>, what: &str, lo: f32, hi: f32| -> Result<(), Refusal> {
        match v.get_ref().iter().find(|x| !(**x >= lo && **x <= hi)) {
            None => Ok(()),
            Some(x) => Err((v.span(), format!("{what} has {x}: each component must be a number in [{lo}, {hi}]"))),
        }
    };
    let position = |v: &Spanned<[f32; 3]>, what: &str| vector(v, what, -COORDINATE, COORDINATE);
    let name = |v: &Spanned<String>, what: &str| -> Result<(), Refusal> {
        if v.get_ref().len() <= NAME_BYTES {
            Ok(())
        } else {
            Err((v.span(), format!("{what} is {} bytes long (at most {NAME_BYTES})", v.get_ref().len())))
        }
    };
    let lists = [
        ("effects", file.effects.len()),
        ("[[model]]", file.model.len()),
        ("[[light]]", file.light.len()),
        ("[[spawn]]", file.spawn.len()),
        ("[[trigger]]", file.trigger.len()),
    ];
    if let Some((what, n)) = lists.iter().find(|(_, n)| *n > ENTRIES) {
        return Err((0..0, format!("{n} {what} entries (at most {ENTRIES})")));
    }
    if file.name.as_ref().is_some_and(|n| n.len() > NAME_BYTES) {
        return Err((0..0, format!("name is longer than {NAME_BYTES} bytes")));
    }
    if let Some(sun) = &file.sun {
        vector(&sun.direction, "sun direction", -COORDINATE, COORDINATE)?;
        if Vec3::from(*sun.direction.get_ref()).length() <= 1e-6 {
            return Err((sun.direction.span(), "sun direction must be a non-zero vector".into()));
        }
        vector(&sun.color, "sun color", 0.0, COLOR)?;
        scalar(&sun.ambient, "sun ambient", 0.0, AMBIENT)?;
    }
    if let Some(c) = &file.camera {
        position(&c.position, "camera position")?;
        position(&c.target, "camera target")?;
        let (lo, hi) = FOV_DEGREES;
        scalar(&c.fov_y_degrees, "camera fov_y_degrees", lo, hi)?;
        if Vec3::from(*c.position.get_ref()).distance(Vec3::from(*c.target.get_ref())) < 1e-3 {
            return Err((c.target.span(), "camera target is where the camera stands: it looks nowhere".into()));
        }
    }
    for m in &file.model {
        position(&m.translation, "model translation")?;
        scalar(&m.rotation_y_degrees, "model rotation_y_degrees", -ANGLE_DEGREES, ANGLE_DEGREES)?;
        if let Some(s) = &m.scale {
            let (lo, hi) = SCALE;
            if let Some(x) = s.get_ref().axes().to_array().into_iter().find(|x| !(x.abs() >= lo && x.abs() <= hi)) {
                return Err((s.span(), format!("model scale has {x}: each axis's magnitude must be in [{lo}, {hi}]")));
            }
        }
    }
    for l in &file.light {
        position(&l.position, "light position")?;
        vector(&l.color, "light color", 0.0, COLOR)?;
        scalar(&l.intensity, "light intensity", 0.0, INTENSITY)?;
        scalar(&l.radius, "light radius", 0.0, RADIUS)?;
        if *l.radius.get_ref() == 0.0 {
            return Err((l.radius.span(), "light radius must be greater than 0".into()));
        }
    }
    for s in &file.spawn {
        name(&s.name, "spawn name")?;
        position(&s.position, &format!("spawn '{}' position", s.name.get_ref()))?;
        scalar(&s.rotation_y_degrees, "spawn rotation_y_degrees", -ANGLE_DEGREES, ANGLE_DEGREES)?;
    }
    for t in &file.trigger {
        name(&t.name, "trigger name")?;
        position(&t.center, &format!("trigger '{}' center", t.name.get_ref()))?;
        vector(&t.half_extents, &format!("trigger '{}' half_extents", t.name.get_ref()), 0.0, COORDINATE)?;
        if t.half_extents.get_ref().iter().any(|h| *h <= 0.0) {
            return Err((
                t.half_extents.span(),
                format!("trigger '{}' needs a finite centre and half extents > 0", t.name.get_ref()),
            ));
        }
    }
    Ok(())
}

/// What a scene's placements draw together, against the budgets a single glTF file gets
/// (`gltf_io`): placing a file N times costs N times what it does once.
#[derive(Default)]
struct Totals {
    draws: usize,
    vertices: u64,
    indices: u64,
    joints: usize,
    /// Point lights: the file's own and every placement's (a model's lights come with each).
    lights: usize,
}

impl Totals {
    /// Counts one more placement of `model`, or says which budget it would pass (before any
    /// of it is appended).
    fn add(&mut self, model: &Scene) -> Result<(), String> {
        use super::gltf_io::{MAX_DRAWN_INDICES, MAX_DRAWN_VERTICES, MAX_DRAWS, MAX_JOINTS};
        let mesh = |d: &crate::scene::Draw| model.meshes.get(d.mesh);
        let vertices: u64 = model.draws.iter().filter_map(mesh).map(|m| m.vertices.len() as u64).sum();
        let indices: u64 = model.draws.iter().filter_map(mesh).map(|m| m.indices.len() as u64).sum();
        let joints: usize = model.rigs.iter().flat_map(|r| &r.skins).map(|s| s.joints.len()).sum();
        let draws = self.draws.saturating_add(model.draws.len());
        let (vertices, indices) = (self.vertices.saturating_add(vertices), self.indices.saturating_add(indices));
        let joints = self.joints.saturating_add(joints);
        let lights = self.lights.saturating_add(model.lights.len());
        if lights > limits::LIGHTS {
            return Err(format!("its {} lights take the scene's lights above {}", model.lights.len(), limits::LIGHTS));
        }
        if draws > MAX_DRAWS {
            return Err(format!("its {} draws take the scene's placements above {MAX_DRAWS} draws", model.draws.len()));
        }
        if vertices > MAX_DRAWN_VERTICES {
            return Err(format!("placing it takes the scene above {MAX_DRAWN_VERTICES} drawn vertices"));
        }
        if indices > MAX_DRAWN_INDICES {
            return Err(format!("placing it takes the scene above {MAX_DRAWN_INDICES} drawn indices"));
        }
        if joints > MAX_JOINTS {
            return Err(format!("placing it takes the scene's rigs above {MAX_JOINTS} joints"));
        }
        *self = Totals { draws, vertices, indices, joints, lights };
        Ok(())
    }
}
