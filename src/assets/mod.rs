//! Loading content from files. Every failure names the file and what is wrong with it.

pub mod accessor;
pub mod animation;
pub mod gltf_checks;
pub mod gltf_io;
pub mod gltf_prepass;
pub mod gltf_scene;
pub mod gltf_texture_ext;

use std::path::{Path, PathBuf};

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
