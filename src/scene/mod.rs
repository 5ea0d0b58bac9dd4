//! What a scene is to the renderer: meshes, draws with materials, a sun, a starting camera,
//! and the effects it asks for. Scene files and glTF arrive later; the built-in demo is here.

pub mod demo;
pub mod meshgen;

use std::collections::BTreeSet;

use glam::{Mat4, Vec3};

/// Effects a scene can ask for. The renderer creates passes and targets only for those the
/// scene lists; the passes every frame needs (G-buffer, lighting, tonemap) are not effects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Effect {
    /// The sky gradient behind geometry (without it, empty pixels are black).
    Sky,
}

impl Effect {
    pub const ALL: &'static [Effect] = &[Effect::Sky];

    pub fn name(self) -> &'static str {
        match self {
            Effect::Sky => "sky",
        }
    }

    pub fn parse(s: &str) -> Option<Effect> {
        Effect::ALL.iter().copied().find(|e| e.name() == s)
    }
}

pub type Effects = BTreeSet<Effect>;

/// One vertex as the G-buffer pass reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
}

#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Linear RGB.
    pub base_color: Vec3,
    pub metallic: f32,
    pub roughness: f32,
    pub occlusion: f32,
}

impl Material {
    pub fn dielectric(base_color: Vec3, roughness: f32) -> Material {
        Material { base_color, metallic: 0.0, roughness, occlusion: 1.0 }
    }
    pub fn metal(base_color: Vec3, roughness: f32) -> Material {
        Material { base_color, metallic: 1.0, roughness, occlusion: 1.0 }
    }
}

#[derive(Clone, Debug)]
pub struct Draw {
    pub mesh: usize,
    pub transform: Mat4,
    pub material: Material,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sun {
    /// Unit vector pointing towards the sun (or moon).
    pub direction: Vec3,
    pub color: Vec3,
    pub ambient: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraStart {
    pub position: Vec3,
    pub target: Vec3,
    pub fov_y_degrees: f32,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub meshes: Vec<Mesh>,
    pub draws: Vec<Draw>,
    pub sun: Sun,
    pub camera: CameraStart,
    pub effects: Effects,
}

impl Scene {
    /// Looks a scene up by what `--scene` gives: a built-in name (`demo`) or a `.gltf`/`.glb`
    /// file, shown framed by a camera with default lights and sky. Scene files come later.
    pub fn load(name: Option<&str>) -> anyhow::Result<Scene> {
        match name {
            None | Some("demo") => Ok(demo::demo()),
            Some(other) => {
                let path = std::path::Path::new(other);
                let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
                if let Err(e) = std::fs::metadata(path) {
                    anyhow::bail!("cannot read scene '{other}': {e} (built-in scenes: demo)");
                }
                match ext.as_deref() {
                    Some("gltf" | "glb") => Ok(crate::assets::gltf_scene::load(path)?),
                    _ => anyhow::bail!(
                        "cannot load scene '{other}': expected a .gltf or .glb file or the built-in \
                         scene 'demo' (scene files are not read yet)"
                    ),
                }
            }
        }
    }
}
