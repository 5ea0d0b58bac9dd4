//! Checks from the glTF 2.0 specification that the `gltf` crate does not make, run on the
//! JSON before it is parsed (`data` runs on the accessors' data once the buffers are read).
//! Each returns the first problem as a sentence with a JSON path.
//!
//! By concern: `json.rs` (reading the JSON), `budgets.rs` (what a file may ask for without
//! holding it), `buffers.rs` (buffers, views, accessors), `hierarchy.rs` (nodes, scenes),
//! `meshes.rs`, `skins.rs`, `animations.rs`, `uris.rs`, `schema.rs` (value ranges),
//! `extensions.rs` (extension placement and values), `data.rs` (what accessors hold).

mod animations;
mod budgets;
mod buffers;
pub mod data;
pub mod extensions;
mod hierarchy;
mod json;
mod meshes;
mod schema;
mod skins;
mod uris;

use serde_json::Value;

pub use budgets::check_budgets;
pub use buffers::check_glb_buffers;
use json::{array, view_of};

const TOP_LEVEL_ARRAYS: &[&str] = &[
    "accessors",
    "animations",
    "buffers",
    "bufferViews",
    "cameras",
    "images",
    "materials",
    "meshes",
    "nodes",
    "samplers",
    "scenes",
    "skins",
    "textures",
];

pub fn check(root: &Value) -> Result<(), String> {
    let Some(obj) = root.as_object() else { return Err("the JSON root is not an object".into()) };
    // "arrays ... must have at least one element" when present.
    for key in TOP_LEVEL_ARRAYS.iter().chain(&["extensionsUsed", "extensionsRequired"]) {
        if obj.get(*key).and_then(Value::as_array).is_some_and(|a| a.is_empty()) {
            return Err(format!("`{key}` is an empty array (omit it instead)"));
        }
    }
    check_asset(obj.get("asset"))?;
    schema::check(root)?;
    extensions::check(root)?;
    for key in ["extensionsUsed", "extensionsRequired"] {
        if let Some(list) = obj.get(key).and_then(Value::as_array) {
            let mut seen = std::collections::HashSet::new();
            for e in list {
                if !seen.insert(e.as_str().unwrap_or_default()) {
                    return Err(format!("`{key}` lists {e} twice"));
                }
            }
        }
    }
    let nodes = obj.get("nodes").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    hierarchy::check_nodes(nodes)?;
    let forest = hierarchy::Forest::new(nodes);
    hierarchy::check_scenes(obj.get("scenes"), nodes)?;
    check_cameras(obj.get("cameras"))?;
    buffers::check_buffers(root)?;
    buffers::check_buffer_views(obj)?;
    buffers::check_accessors(root)?;
    buffers::check_buffer_view_usage(root)?;
    meshes::check_meshes(root)?;
    meshes::check_node_meshes(root)?;
    animations::check_animations(root)?;
    skins::check(root, &forest)?;
    for (i, img) in array(root, "images").iter().enumerate() {
        if view_of(root, img).is_some_and(|v| v.get("byteStride").is_some()) {
            return Err(format!("images[{i}]: its bufferView has a byteStride, which image data takes none of"));
        }
    }
    skins::check_skins_in_scenes(root, nodes, &forest)?;
    uris::check_uris(obj)?;
    Ok(())
}

fn check_asset(asset: Option<&Value>) -> Result<(), String> {
    let version = |v: &str| -> Option<(u32, u32)> {
        let (major, minor) = v.split_once('.')?;
        Some((major.parse().ok()?, minor.parse().ok()?))
    };
    let Some(asset) = asset else { return Err("`asset` is missing".into()) };
    let v = asset.get("version").and_then(Value::as_str).unwrap_or_default();
    let Some(parsed) = version(v) else { return Err(format!("asset.version \"{v}\" is not MAJOR.MINOR")) };
    if parsed.0 != 2 {
        return Err(format!("asset.version {v}: only glTF 2.x is supported"));
    }
    if let Some(min) = asset.get("minVersion").and_then(Value::as_str) {
        match version(min) {
            Some(m) if m <= parsed => {}
            _ => return Err(format!("asset.minVersion \"{min}\" is invalid or above the version {v}")),
        }
    }
    Ok(())
}

fn check_cameras(cameras: Option<&Value>) -> Result<(), String> {
    for (i, c) in cameras.and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]).iter().enumerate() {
        let f = |o: &Value, k: &str| o.get(k).and_then(Value::as_f64);
        if c.get("perspective").is_some() && c.get("orthographic").is_some() {
            return Err(format!("cameras[{i}] is both perspective and orthographic"));
        }
        for kind in ["orthographic", "perspective"] {
            let Some(o) = c.get(kind) else { continue };
            if kind == "orthographic" && (f(o, "xmag") == Some(0.0) || f(o, "ymag") == Some(0.0)) {
                return Err(format!("cameras[{i}].orthographic has a zero xmag or ymag"));
            }
            if let (Some(n), Some(far)) = (f(o, "znear"), f(o, "zfar")) {
                if far <= n {
                    return Err(format!("cameras[{i}].{kind}.zfar is not beyond znear"));
                }
            }
        }
    }
    Ok(())
}
