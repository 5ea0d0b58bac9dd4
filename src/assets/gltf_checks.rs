//! Checks from the glTF 2.0 specification that the `gltf` crate does not make, run on the
//! JSON before it is parsed. Each returns the first problem as a sentence with a JSON path.

use serde_json::Value;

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
    check_nodes(nodes)?;
    check_scenes(obj.get("scenes"), nodes)?;
    check_cameras(obj.get("cameras"))?;
    check_buffer_views(obj)?;
    if let Some(skins) = obj.get("skins").and_then(Value::as_array) {
        for (i, s) in skins.iter().enumerate() {
            if s.get("joints").and_then(Value::as_array).is_some_and(|j| j.is_empty()) {
                return Err(format!("skins[{i}].joints is empty"));
            }
        }
    }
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

fn check_nodes(nodes: &[Value]) -> Result<(), String> {
    let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        let has = |k: &str| n.get(k).is_some();
        if has("matrix") && (has("translation") || has("rotation") || has("scale")) {
            return Err(format!("nodes[{i}] has both a matrix and translation/rotation/scale"));
        }
        if let Some(q) = n.get("rotation").and_then(Value::as_array) {
            let len2: f64 = q.iter().filter_map(Value::as_f64).map(|x| x * x).sum();
            if (len2.sqrt() - 1.0).abs() > 1e-3 {
                return Err(format!("nodes[{i}].rotation is not a unit quaternion"));
            }
        }
        if has("skin") && !has("mesh") {
            return Err(format!("nodes[{i}] has a skin but no mesh"));
        }
        if has("weights") && !has("mesh") {
            return Err(format!("nodes[{i}] has morph weights but no mesh"));
        }
        if let Some(children) = n.get("children").and_then(Value::as_array) {
            if children.is_empty() {
                return Err(format!("nodes[{i}].children is empty"));
            }
            for c in children.iter().filter_map(Value::as_u64).map(|c| c as usize) {
                if c == i || c >= nodes.len() {
                    return Err(format!("nodes[{i}].children names node {c}, which it cannot be"));
                }
                if parent[c].replace(i).is_some() {
                    return Err(format!("nodes[{c}] has more than one parent"));
                }
            }
        }
    }
    // With at most one parent each, a cycle is a walk up that never ends.
    for start in 0..nodes.len() {
        let (mut n, mut steps) = (start, 0);
        while let Some(p) = parent[n] {
            n = p;
            steps += 1;
            if steps > nodes.len() {
                return Err(format!("nodes[{start}] is part of a cycle"));
            }
        }
    }
    Ok(())
}

fn check_scenes(scenes: Option<&Value>, nodes: &[Value]) -> Result<(), String> {
    let is_child: std::collections::HashSet<u64> = nodes
        .iter()
        .filter_map(|n| n.get("children").and_then(Value::as_array))
        .flatten()
        .filter_map(Value::as_u64)
        .collect();
    for (i, s) in scenes.and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]).iter().enumerate() {
        if let Some(list) = s.get("nodes").and_then(Value::as_array) {
            if list.is_empty() {
                return Err(format!("scenes[{i}].nodes is empty"));
            }
            if let Some(n) = list.iter().filter_map(Value::as_u64).find(|n| is_child.contains(n)) {
                return Err(format!("scenes[{i}] lists node {n}, which is not a root node"));
            }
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
        if let Some(o) = c.get("orthographic") {
            if f(o, "xmag") == Some(0.0) || f(o, "ymag") == Some(0.0) {
                return Err(format!("cameras[{i}].orthographic has a zero xmag or ymag"));
            }
            if let (Some(n), Some(far)) = (f(o, "znear"), f(o, "zfar")) {
                if far <= n {
                    return Err(format!("cameras[{i}].orthographic.zfar is not beyond znear"));
                }
            }
        }
        if let Some(p) = c.get("perspective") {
            if let (Some(n), Some(far)) = (f(p, "znear"), f(p, "zfar")) {
                if far <= n {
                    return Err(format!("cameras[{i}].perspective.zfar is not beyond znear"));
                }
            }
        }
    }
    Ok(())
}

fn check_buffer_views(obj: &serde_json::Map<String, Value>) -> Result<(), String> {
    let buffers = obj.get("buffers").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    let views = obj.get("bufferViews").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    const ELEMENT_ARRAY_BUFFER: u64 = 34963;
    for (i, v) in views.iter().enumerate() {
        let u = |k: &str| v.get(k).and_then(Value::as_u64);
        if let Some(stride) = u("byteStride") {
            if stride % 4 != 0 || !(4..=252).contains(&stride) {
                return Err(format!("bufferViews[{i}].byteStride {stride} must be a multiple of 4 in 4..=252"));
            }
            if u("target") == Some(ELEMENT_ARRAY_BUFFER) {
                return Err(format!("bufferViews[{i}] holds indices, which take no byteStride"));
            }
        }
        let buffer_len =
            u("buffer").and_then(|b| buffers.get(b as usize)).and_then(|b| b.get("byteLength")).and_then(Value::as_u64);
        if let (Some(len), Some(total)) = (u("byteLength"), buffer_len) {
            if u("byteOffset").unwrap_or(0).saturating_add(len) > total {
                return Err(format!("bufferViews[{i}] runs past the end of its buffer"));
            }
        }
    }
    Ok(())
}
