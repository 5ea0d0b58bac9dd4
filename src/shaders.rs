//! The binary's shaders: SPIR-V compiled from `shaders_glsl/` by build.rs and embedded, and the
//! replacements shader hot reload makes while the game runs (`app/shader_watch.rs`). Pipelines
//! take their code from `spirv_bytes`, so a replacement is picked up by every pipeline made
//! after it; the embedded table never changes. Replacements are process-wide, like the table:
//! every renderer of the process draws with the shaders last saved.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, RwLock};

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The constants header build.rs generates from `src/render/shared_constants.rs`, which a
/// recompiled shader includes as the build did (its Rust side cannot change at run time).
pub const GENERATED_CONSTANTS: &str = include_str!(concat!(env!("OUT_DIR"), "/include/shared_constants.glsl"));

/// The SPIR-V bytes build.rs embedded for a shader, by its path under `shaders_glsl/`.
pub fn get(name: &str) -> Option<&'static [u8]> {
    SHADERS.iter().find(|(n, _)| *n == name).map(|(_, b)| *b)
}

/// Every compiled shader's name.
pub fn names() -> impl Iterator<Item = &'static str> {
    SHADERS.iter().map(|(n, _)| *n)
}

static REPLACED: RwLock<BTreeMap<String, Arc<Vec<u32>>>> = RwLock::new(BTreeMap::new());

/// The shader's code as pipelines are made from it now: the last replacement, else the
/// embedded SPIR-V (as bytes; None for an unknown name).
pub fn current(name: &str) -> Option<Code> {
    let replaced = REPLACED.read().unwrap_or_else(|p| p.into_inner()).get(name).cloned();
    match replaced {
        Some(words) => Some(Code::Replaced(words)),
        None => get(name).map(Code::Embedded),
    }
}

/// A shader's code, embedded or replaced.
pub enum Code {
    Embedded(&'static [u8]),
    Replaced(Arc<Vec<u32>>),
}

/// Replaces a shader's code for the pipelines made from now on; returns what it replaced
/// (None: the embedded code), for `restore` when the new code could not be used.
pub fn replace(name: &str, spirv: Vec<u32>) -> Option<Arc<Vec<u32>>> {
    REPLACED.write().unwrap_or_else(|p| p.into_inner()).insert(name.to_string(), Arc::new(spirv))
}

/// Puts back what `replace` returned.
pub fn restore(name: &str, previous: Option<Arc<Vec<u32>>>) {
    let mut map = REPLACED.write().unwrap_or_else(|p| p.into_inner());
    match previous {
        Some(code) => map.insert(name.to_string(), code),
        None => map.remove(name),
    };
}

/// The shaders replaced since the process started.
pub fn replaced_names() -> Vec<String> {
    REPLACED.read().unwrap_or_else(|p| p.into_inner()).keys().cloned().collect()
}

/// The source folder hot reload watches when no `shader_dir` is set: the one this binary was
/// built from, where a developer edits.
pub fn default_source_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("shaders_glsl")
}
