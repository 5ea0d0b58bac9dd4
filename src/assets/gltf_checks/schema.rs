//! Value ranges and non-empty arrays of the glTF 2.0 JSON schema that the `gltf` crate's
//! parser does not check (it checks types, and refuses negative indices and unknown enums
//! itself), and floats beyond single precision, which glTF's floats are.

use super::json::array;
use serde_json::Value;

/// A number's allowed range: (lowest, exclusive?), (highest, exclusive?).
type Range = ((f64, bool), (f64, bool));

const UNIT: Range = ((0.0, false), (1.0, false));
const POSITIVE: Range = ((0.0, true), (f64::INFINITY, false));
const NON_NEGATIVE: Range = ((0.0, false), (f64::INFINITY, false));

/// Paths below the root (`*` for any array index or key) and their ranges.
const RANGES: &[(&[&str], Range)] = &[
    (&["materials", "*", "pbrMetallicRoughness", "baseColorFactor", "*"], UNIT),
    (&["materials", "*", "pbrMetallicRoughness", "metallicFactor"], UNIT),
    (&["materials", "*", "pbrMetallicRoughness", "roughnessFactor"], UNIT),
    (&["materials", "*", "emissiveFactor", "*"], UNIT),
    (&["materials", "*", "occlusionTexture", "strength"], UNIT),
    (&["materials", "*", "alphaCutoff"], NON_NEGATIVE),
    (&["nodes", "*", "rotation", "*"], ((-1.0, false), (1.0, false))),
    (&["meshes", "*", "primitives", "*", "mode"], ((0.0, false), (6.0, false))),
    (&["cameras", "*", "perspective", "znear"], POSITIVE),
    (&["cameras", "*", "perspective", "zfar"], POSITIVE),
    (&["cameras", "*", "perspective", "yfov"], POSITIVE),
    (&["cameras", "*", "perspective", "aspectRatio"], POSITIVE),
    (&["cameras", "*", "orthographic", "znear"], NON_NEGATIVE),
    (&["cameras", "*", "orthographic", "zfar"], POSITIVE),
];

/// Arrays the schema wants non-empty where present (those `check` in `mod.rs` does not
/// already cover), as (top-level array, path inside each element).
const NON_EMPTY: &[(&str, &[&str])] = &[
    ("meshes", &["primitives"]),
    ("meshes", &["weights"]),
    ("nodes", &["weights"]),
    ("animations", &["channels"]),
    ("animations", &["samplers"]),
];

pub fn check(root: &Value) -> Result<(), String> {
    for (path, range) in RANGES {
        let mut at = String::new();
        in_range(root, path, *range, &mut at)?;
    }
    for (top, inner) in NON_EMPTY {
        for (i, item) in array(root, top).iter().enumerate() {
            let v = inner.iter().try_fold(item, |v, k| v.get(*k));
            if v.and_then(Value::as_array).is_some_and(Vec::is_empty) {
                return Err(format!("{top}[{i}].{} is empty", inner.join(".")));
            }
        }
    }
    for (m, mesh) in array(root, "meshes").iter().enumerate() {
        for (p, prim) in array(mesh, "primitives").iter().enumerate() {
            let at = format!("meshes[{m}].primitives[{p}]");
            if prim.get("attributes").and_then(Value::as_object).is_some_and(|a| a.is_empty()) {
                return Err(format!("{at}.attributes is empty"));
            }
            if prim.get("targets").and_then(Value::as_array).is_some_and(Vec::is_empty) {
                return Err(format!("{at}.targets is empty"));
            }
            if let Some(attributes) = prim.get("attributes").and_then(Value::as_object) {
                attribute_names(attributes.keys().map(String::as_str)).map_err(|m| format!("{at}.attributes: {m}"))?;
            }
        }
    }
    for (i, image) in array(root, "images").iter().enumerate() {
        if image.get("uri").is_some() && image.get("bufferView").is_some() {
            return Err(format!("images[{i}] has both a uri and a bufferView"));
        }
    }
    single_precision(root)
}

/// Attribute names are the spec's semantics (sets numbered from 0 without gaps) or
/// application-specific ones starting with an underscore.
fn attribute_names<'a>(names: impl Iterator<Item = &'a str>) -> Result<(), String> {
    let mut sets: std::collections::HashMap<&str, Vec<u64>> = std::collections::HashMap::new();
    for name in names {
        if name.starts_with('_') || matches!(name, "POSITION" | "NORMAL" | "TANGENT") {
            continue;
        }
        let set = name.split_once('_').and_then(|(semantic, n)| {
            let numbered = matches!(semantic, "TEXCOORD" | "COLOR" | "JOINTS" | "WEIGHTS");
            let n = n.parse::<u64>().ok().filter(|_| numbered && (n == "0" || !n.starts_with('0')))?;
            Some((semantic, n))
        });
        let Some((semantic, n)) = set else { return Err(format!("{name} is not an attribute name glTF defines")) };
        sets.entry(semantic).or_default().push(n);
    }
    for (semantic, mut numbers) in sets {
        numbers.sort_unstable();
        if numbers.iter().enumerate().any(|(i, n)| *n != i as u64) {
            return Err(format!("the {semantic}_n sets are not numbered 0, 1, 2... without gaps"));
        }
    }
    Ok(())
}

fn in_range(v: &Value, path: &[&str], range: Range, at: &mut String) -> Result<(), String> {
    let Some((first, rest)) = path.split_first() else {
        let Some(x) = v.as_f64() else { return Ok(()) };
        let ((lo, lo_open), (hi, hi_open)) = range;
        let low = if lo_open { x <= lo } else { x < lo };
        let high = if hi_open { x >= hi } else { x > hi };
        if low || high {
            let (l, h) = (if lo_open { "(" } else { "[" }, if hi_open { ")" } else { "]" });
            return Err(format!("{at} is {x}, outside {l}{lo}, {hi}{h}"));
        }
        return Ok(());
    };
    let len = at.len();
    match (v, *first) {
        (Value::Array(a), "*") => {
            for (i, c) in a.iter().enumerate() {
                at.push_str(&format!("[{i}]"));
                in_range(c, rest, range, at)?;
                at.truncate(len);
            }
        }
        (Value::Object(o), key) => {
            if let Some(c) = o.get(key) {
                if !at.is_empty() {
                    at.push('.');
                }
                at.push_str(key);
                in_range(c, rest, range, at)?;
                at.truncate(len);
            }
        }
        _ => {}
    }
    Ok(())
}

/// Non-integer numbers (floats; integers are indices and counts, checked by the parser) fit
/// single precision. Extras are the application's own. The path is built only for the
/// number found (the walk covers the whole document).
fn single_precision(v: &Value) -> Result<(), String> {
    fn find(v: &Value, path: &mut Vec<String>) -> Option<String> {
        match v {
            Value::Number(n) if n.is_f64() => n.as_f64().filter(|x| x.abs() > f32::MAX as f64).map(|_| n.to_string()),
            Value::Array(a) => a.iter().enumerate().find_map(|(i, c)| {
                let found = find(c, path)?;
                path.push(format!("[{i}]"));
                Some(found)
            }),
            Value::Object(o) => o.iter().filter(|(k, _)| *k != "extras").find_map(|(k, c)| {
                let found = find(c, path)?;
                path.push(format!(".{k}"));
                Some(found)
            }),
            _ => None,
        }
    }
    let mut path = Vec::new();
    match find(v, &mut path) {
        None => Ok(()),
        Some(n) => {
            let at: String = path.iter().rev().map(String::as_str).collect();
            Err(format!("{} is {n}, beyond single precision, which glTF's floats are", at.trim_start_matches('.')))
        }
    }
}
