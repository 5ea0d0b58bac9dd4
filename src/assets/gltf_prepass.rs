//! Valid glTF that the `gltf` crate's parser refuses, rewritten into an equivalent document it
//! accepts, before it sees it:
//! - accessors without a `bufferView` (all zeros, or a base for sparse values) get a buffer
//!   view of an extra buffer without a uri, which the loader fills with zeros (`gltf_io.rs`,
//!   within the budget `gltf_checks::check_budgets` has checked);
//! - integers written as floats (`1.0` where an index is due) become integers (the loader
//!   does this first, so that its checks and the parser see the same indices);
//! - animation channels without a target node (allowed for extensions) are dropped;
//! - scenes without `nodes` get an empty list;
//! - values outside an enumeration that the schema leaves open (the validator only warns)
//!   get what this program can draw: unknown sampler filters and wraps, and buffer view
//!   targets, are dropped (defaults); an unknown interpolation is LINEAR, alpha mode
//!   OPAQUE, accessor type SCALAR and component type FLOAT (such an accessor is valid only
//!   where nothing uses it), light a dark point light; channels of an unknown path, and
//!   primitives without POSITION, are dropped. Each is reported (`normalize` returns the
//!   notes, which the loader logs as warnings);
//! - KHR_mesh_quantization (read by `accessor.rs`), KHR_texture_transform (read by
//!   `gltf_texture_ext.rs`) and EXT_mesh_gpu_instancing (read by `gltf_scene/`) are taken
//!   off `extensionsRequired`.
//!
//! Buffers are not read by the parser's own import (it would follow any path a URI names):
//! `gltf_io.rs` reads them. Also here: a small base64 codec shared with the URI checks.

use serde_json::{json, Value};

/// Extensions read by this program's own code (`accessor.rs` dequantizes,
/// `gltf_texture_ext.rs` reads texture transforms, `gltf_scene/nodes.rs` instances), which the
/// parser would refuse when required.
const OWN_EXTENSIONS: &[&str] = &["KHR_mesh_quantization", "KHR_texture_transform", "EXT_mesh_gpu_instancing"];

/// Name of the buffer views the pre-pass makes for accessors without one: readers can tell
/// that the data is the spec's zeros rather than the file's.
pub const ZERO_VIEW_NAME: &str = "zeros for an accessor without a bufferView";

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Decodes standard base64 with or without padding; None on any other character.
pub fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(text.len() * 3 / 4);
    let (mut acc, mut bits) = (0u32, 0u32);
    let body = text.trim_end_matches('=');
    if text.len() - body.len() > 2 {
        return None;
    }
    for c in body.bytes() {
        let v = B64.iter().position(|b| *b == c)? as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    // A single leftover character (6 bits) cannot encode a byte.
    (bits < 6).then_some(out)
}

pub fn base64_encode(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(B64[(n >> (18 - 6 * k)) as usize & 63] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

/// A data URI's media type and payload: `data:<mime>[;base64],<data>`.
pub fn parse_data_uri(uri: &str) -> Option<(&str, Result<Vec<u8>, ()>)> {
    let rest = uri.strip_prefix("data:")?;
    let Some((head, data)) = rest.split_once(',') else { return Some(("", Err(()))) };
    match head.strip_suffix(";base64") {
        Some(mime) => Some((mime, base64_decode(data).ok_or(()))),
        None => Some((head, Ok(data.as_bytes().to_vec()))),
    }
}

fn element_size(accessor: &Value) -> Option<u64> {
    let comps = match accessor.get("type")?.as_str()? {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    };
    let size = match accessor.get("componentType")?.as_u64()? {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        5125 | 5126 => 4,
        _ => return None,
    };
    // Columns of 1- and 2-byte matrices are padded to 4 bytes.
    let padded = match (comps, size) {
        (4, 1) if accessor["type"] == "MAT2" => 8,
        (9, 1) => 12,
        (9, 2) => 24,
        _ => comps * size,
    };
    Some(padded)
}

/// `1.0` becomes `1` wherever it appears (indices, counts, offsets: all integers in glTF).
pub fn integral_floats_to_integers(v: &mut Value) {
    match v {
        Value::Number(n) if n.is_f64() => {
            if let Some(f) = n.as_f64() {
                if f.fract() == 0.0 && f.abs() < 9.0e15 {
                    *v = if f < 0.0 { json!(f as i64) } else { json!(f as u64) };
                }
            }
        }
        Value::Array(a) => a.iter_mut().for_each(integral_floats_to_integers),
        Value::Object(o) => o.values_mut().for_each(integral_floats_to_integers),
        _ => {}
    }
}

/// Rewrites `doc` as described above (in place: a copy to compare with would double the
/// memory a large document takes).
pub fn normalize(doc: &mut Value) -> Vec<String> {
    integral_floats_to_integers(doc);
    let notes = open_enumerations(doc);
    let Some(root) = doc.as_object_mut() else { return notes };

    // Accessors without a buffer view: zeros from a buffer of their own.
    let mut zero_views: Vec<(usize, u64)> = Vec::new();
    if let Some(accessors) = root.get("accessors").and_then(Value::as_array) {
        for (i, a) in accessors.iter().enumerate() {
            if a.get("bufferView").is_none() {
                if let (Some(size), Some(count)) = (element_size(a), a.get("count").and_then(Value::as_u64)) {
                    zero_views.push((i, size * count));
                }
            }
        }
    }
    if !zero_views.is_empty() {
        let total: u64 = zero_views.iter().map(|(_, n)| n.div_ceil(4) * 4).sum();
        let buffers = root.entry("buffers").or_insert_with(|| json!([]));
        let buffer_index = buffers.as_array().map_or(0, Vec::len);
        if let Some(b) = buffers.as_array_mut() {
            // No uri: the loader gives a buffer without one zeros (never the GLB chunk: that
            // is only for a buffer 0 the file itself left without a uri).
            b.push(json!({ "byteLength": total.max(1), "name": ZERO_VIEW_NAME }));
        }
        let views = root.entry("bufferViews").or_insert_with(|| json!([]));
        let first_view = views.as_array().map_or(0, Vec::len);
        let mut offset = 0;
        if let Some(v) = views.as_array_mut() {
            for (_, n) in &zero_views {
                v.push(json!({
                    "buffer": buffer_index, "byteOffset": offset, "byteLength": (*n).max(1), "name": ZERO_VIEW_NAME
                }));
                offset += n.div_ceil(4) * 4;
            }
        }
        if let Some(accessors) = root.get_mut("accessors").and_then(Value::as_array_mut) {
            for (k, (i, _)) in zero_views.iter().enumerate() {
                accessors[*i]["bufferView"] = json!(first_view + k);
            }
        }
    }

    if let Some(animations) = root.get_mut("animations").and_then(Value::as_array_mut) {
        for a in animations.iter_mut() {
            if let Some(channels) = a.get_mut("channels").and_then(Value::as_array_mut) {
                channels.retain(|c| c.get("target").and_then(|t| t.get("node")).is_some());
            }
        }
    }
    // Required extensions this program reads itself but the parser does not know.
    if let Some(required) = root.get_mut("extensionsRequired").and_then(Value::as_array_mut) {
        required.retain(|e| !OWN_EXTENSIONS.contains(&e.as_str().unwrap_or_default()));
        if required.is_empty() {
            root.remove("extensionsRequired");
        }
    }
    if let Some(scenes) = root.get_mut("scenes").and_then(Value::as_array_mut) {
        for s in scenes.iter_mut().filter_map(Value::as_object_mut) {
            s.entry("nodes").or_insert_with(|| json!([]));
        }
    }
    notes
}

/// The objects of a top-level array (or of `extensions.KHR_lights_punctual.lights`), each
/// with its path.
fn objects_mut<'a>(doc: &'a mut Value, pointer: &str) -> Vec<(String, &'a mut serde_json::Map<String, Value>)> {
    let name = pointer.trim_start_matches('/').replace('/', ".");
    match doc.pointer_mut(pointer).and_then(Value::as_array_mut) {
        Some(a) => {
            a.iter_mut().enumerate().filter_map(|(i, v)| Some((format!("{name}[{i}]"), v.as_object_mut()?))).collect()
        }
        None => Vec::new(),
    }
}

/// Values outside the enumerations the schema leaves open, replaced as the module says.
fn open_enumerations(doc: &mut Value) -> Vec<String> {
    let mut notes = Vec::new();
    let known = |v: &Value, list: &[Value]| list.contains(v);
    let fix = |notes: &mut Vec<String>,
               o: &mut serde_json::Map<String, Value>,
               at: &str,
               key: &str,
               list: &[Value],
               to: Option<Value>| {
        let Some(v) = o.get(key) else { return };
        // Only a value of the enumeration's JSON type (an integer for a number): another type
        // is an error, which the parser refuses.
        let same_type =
            list.first().is_none_or(|l| if l.is_string() { v.is_string() } else { v.is_i64() || v.is_u64() });
        if known(v, list) || !same_type {
            return;
        }
        notes.push(format!(
            "{at}.{key} {v} is not one glTF defines; {}",
            match &to {
                Some(t) => format!("read as {t}"),
                None => "ignored".to_string(),
            }
        ));
        match to {
            Some(t) => o.insert(key.into(), t),
            None => o.remove(key),
        };
    };
    for (at, o) in objects_mut(doc, "/accessors") {
        let types = ["SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"].map(|t| json!(t));
        fix(&mut notes, o, &at, "type", &types, Some(json!("SCALAR")));
        let components = [5120, 5121, 5122, 5123, 5125, 5126].map(|c| json!(c));
        fix(&mut notes, o, &at, "componentType", &components, Some(json!(5126)));
    }
    for (at, o) in objects_mut(doc, "/bufferViews") {
        fix(&mut notes, o, &at, "target", &[json!(34962), json!(34963)], None);
    }
    for (at, o) in objects_mut(doc, "/samplers") {
        fix(&mut notes, o, &at, "magFilter", &[json!(9728), json!(9729)], None);
        let min = [9728, 9729, 9984, 9985, 9986, 9987].map(|f| json!(f));
        fix(&mut notes, o, &at, "minFilter", &min, None);
        for key in ["wrapS", "wrapT"] {
            fix(&mut notes, o, &at, key, &[json!(33071), json!(33648), json!(10497)], None);
        }
    }
    for (at, o) in objects_mut(doc, "/materials") {
        fix(&mut notes, o, &at, "alphaMode", &["OPAQUE", "MASK", "BLEND"].map(|m| json!(m)), Some(json!("OPAQUE")));
    }
    for (m, mesh) in objects_mut(doc, "/meshes") {
        let Some(primitives) = mesh.get_mut("primitives").and_then(Value::as_array_mut) else { continue };
        // Valid (the validator warns), but the parser needs a POSITION, and nothing is drawn.
        let before = primitives.len();
        primitives.retain(|p| p.pointer("/attributes/POSITION").is_some());
        if primitives.len() < before {
            notes.push(format!("{m}: {} primitive(s) without POSITION not drawn", before - primitives.len()));
        }
    }
    for (a, anim) in objects_mut(doc, "/animations") {
        if let Some(samplers) = anim.get_mut("samplers").and_then(Value::as_array_mut) {
            for (s, sampler) in samplers.iter_mut().enumerate().filter_map(|(s, v)| Some((s, v.as_object_mut()?))) {
                let kinds = ["LINEAR", "STEP", "CUBICSPLINE"].map(|k| json!(k));
                fix(&mut notes, sampler, &format!("{a}.samplers[{s}]"), "interpolation", &kinds, Some(json!("LINEAR")));
            }
        }
        if let Some(channels) = anim.get_mut("channels").and_then(Value::as_array_mut) {
            let paths = ["translation", "rotation", "scale", "weights"].map(|p| json!(p));
            let before = channels.len();
            channels.retain(|c| c.pointer("/target/path").is_none_or(|p| paths.contains(p)));
            if channels.len() < before {
                notes.push(format!(
                    "{a}: {} channel(s) of a target path glTF does not define ignored",
                    before - channels.len()
                ));
            }
        }
    }
    for (at, o) in objects_mut(doc, "/cameras") {
        if o.get("type").is_some_and(|t| t != "perspective" && t != "orthographic") {
            let kind = if o.contains_key("orthographic") { "orthographic" } else { "perspective" };
            fix(&mut notes, o, &at, "type", &[], Some(json!(kind)));
            if !o.contains_key(kind) {
                o.insert(kind.into(), json!({"yfov": 1.0, "znear": 0.1}));
            }
        }
    }
    for (at, o) in objects_mut(doc, "/extensions/KHR_lights_punctual/lights") {
        let kinds = ["directional", "point", "spot"].map(|k| json!(k));
        if o.get("type").is_some_and(|t| !kinds.contains(t)) {
            fix(&mut notes, o, &at, "type", &kinds, Some(json!("point")));
            o.insert("intensity".into(), json!(0.0));
        }
    }
    notes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips_with_and_without_padding() {
        for n in 0..10 {
            let bytes: Vec<u8> = (0..n as u8).map(|x| x.wrapping_mul(37)).collect();
            let s = base64_encode(&bytes);
            assert_eq!(base64_decode(&s).unwrap(), bytes);
            assert_eq!(base64_decode(s.trim_end_matches('=')).unwrap(), bytes);
        }
        assert!(base64_decode("A").is_none(), "a lone 6-bit group is not a byte");
        assert!(base64_decode("AA`A").is_none());
    }

    #[test]
    fn bufferless_accessors_get_zero_views() {
        let mut doc = json!({
            "asset": {"version": "2.0"},
            "accessors": [{"componentType": 5126, "count": 3, "type": "VEC3"}],
            "scenes": [{}],
            "animations": [{"channels": [{"sampler": 0, "target": {"path": "rotation"}}], "samplers": []}],
        });
        normalize(&mut doc);
        assert_eq!(doc["accessors"][0]["bufferView"], 0);
        assert_eq!(doc["bufferViews"][0]["byteLength"], 36);
        assert_eq!(doc["scenes"][0]["nodes"], json!([]));
        assert_eq!(doc["animations"][0]["channels"], json!([]));
    }
}
