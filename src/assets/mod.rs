//! Loading content from files: glTF models (`gltf_scene`, with the checks and budgets that
//! make files from strangers safe to read) and scene files (`scene_file`), into the types of
//! `scene` and `anim`. Every failure names the file and what is wrong with it.

pub mod accessor;
pub mod gltf_checks;
pub mod gltf_io;
pub mod gltf_prepass;
pub mod gltf_scene;
pub mod gltf_texture_ext;
pub mod scene_file;

use std::path::{Path, PathBuf};

use crate::scene::Scene;

/// A file that could not be loaded, and why.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct AssetError {
    pub path: PathBuf,
    pub message: String,
}

impl AssetError {
    pub fn new(path: &Path, message: impl Into<String>) -> Self {
        AssetError { path: path.to_path_buf(), message: message.into() }
    }
}

// Defined here, beside the loaders it calls, so that `scene` reads no file.
impl Scene {
    /// Looks a scene up by what `--scene` gives: a built-in name (`demo`), a scene file
    /// (`.toml`, see `scene_file.rs`), or a `.gltf`/`.glb` file shown framed by a camera with
    /// default lights and sky.
    pub fn load(name: Option<&str>) -> anyhow::Result<Scene> {
        match name {
            None | Some("demo") => Ok(crate::scene::demo::demo()),
            Some(other) => {
                let path = std::path::Path::new(other);
                let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
                if let Err(e) = std::fs::metadata(path) {
                    anyhow::bail!("cannot read scene '{other}': {e} (built-in scenes: demo)");
                }
                match ext.as_deref() {
                    Some("gltf" | "glb") => Ok(gltf_scene::load(path)?),
                    Some("toml") => Ok(scene_file::load(path)?),
                    _ => anyhow::bail!(
                        "cannot load scene '{other}': expected a scene file (.toml), a .gltf or .glb \
                         file, or the built-in scene 'demo'"
                    ),
                }
            }
        }
    }
}
