//! Extensions: where their objects may be, and the values of those this program reads.
//!
//! The policy (docs/robustness.md): an error in anything the loader reads — the core and the
//! extensions of `IMPLEMENTED` — refuses the file; an extension the loader does not implement
//! is ignored with a warning naming it (`unimplemented`), unless the file requires it, which
//! refuses it (`gltf_scene/parse.rs`). Misplaced or undeclared extension objects are refused for
//! every extension the official validator knows, implemented or not: they are structure, not
//! the extension's contents.

use super::json::{array, as_uint, item, uint};
use serde_json::Value;
use std::collections::HashSet;

/// Extensions whose contents the loader reads (and so checks here).
pub const IMPLEMENTED: &[&str] = &[
    "EXT_mesh_gpu_instancing",
    "EXT_texture_webp",
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
    "KHR_materials_unlit",
    "KHR_mesh_quantization",
    "KHR_texture_transform",
];

/// What kind of object holds an `extensions` object, by its JSON path.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Holder {
    Root,
    Node,
    Material,
    Texture,
    TextureInfo,
    Primitive,
    ChannelTarget,
    Other,
}

/// One step of a JSON path: a key or an array index.
#[derive(Clone, Copy)]
enum Step<'a> {
    Key(&'a str),
    Index(usize),
}

fn holder(path: &[Step<'_>]) -> Holder {
    use Step::{Index as I, Key as K};
    match path {
        [] => Holder::Root,
        [K("nodes"), I(_)] => Holder::Node,
        [K("materials"), I(_)] => Holder::Material,
        [K("textures"), I(_)] => Holder::Texture,
        [K("meshes"), I(_), K("primitives"), I(_)] => Holder::Primitive,
        [K("animations"), I(_), K("channels"), I(_), K("target")] => Holder::ChannelTarget,
        [K("materials"), I(_), .., K(last)] if last.ends_with("Texture") => Holder::TextureInfo,
        _ => Holder::Other,
    }
}

/// A path as messages write it: `materials[0].extensions.KHR_texture_transform`.
fn show(path: &[Step<'_>]) -> String {
    let mut s = String::new();
    for step in path {
        match step {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    if s.is_empty() {
        "the root".into()
    } else {
        s
    }
}

/// Where the extensions the official validator knows may be placed; None for one it does
/// not know (placed anywhere: nothing checks it).
fn allowed(name: &str) -> Option<&'static [Holder]> {
    use Holder::*;
    Some(match name {
        "EXT_texture_webp" => &[Texture],
        "KHR_animation_pointer" => &[ChannelTarget],
        "KHR_lights_punctual" => &[Root, Node],
        "KHR_materials_variants" => &[Root, Primitive],
        "KHR_mesh_quantization" => &[],
        "KHR_texture_transform" => &[TextureInfo],
        "KHR_materials_anisotropy"
        | "KHR_materials_clearcoat"
        | "KHR_materials_dispersion"
        | "KHR_materials_emissive_strength"
        | "KHR_materials_ior"
        | "KHR_materials_iridescence"
        | "KHR_materials_pbrSpecularGlossiness"
        | "KHR_materials_sheen"
        | "KHR_materials_specular"
        | "KHR_materials_transmission"
        | "KHR_materials_unlit"
        | "KHR_materials_volume" => &[Material],
        _ => return None,
    })
}

/// Extensions the file uses (declares) that the loader does not implement: each is worth a
/// warning naming it (a required one refuses the file).
pub fn unimplemented(root: &Value) -> Vec<String> {
    array(root, "extensionsUsed")
        .iter()
        .filter_map(Value::as_str)
        .filter(|e| !IMPLEMENTED.contains(e))
        .map(str::to_string)
        .collect()
}

/// Declarations, placement, and the values of the implemented extensions.
pub fn check(root: &Value) -> Result<(), String> {
    let used: HashSet<&str> = array(root, "extensionsUsed").iter().filter_map(Value::as_str).collect();
    let required: HashSet<&str> = array(root, "extensionsRequired").iter().filter_map(Value::as_str).collect();
    if let Some(e) = required.iter().find(|e| !used.contains(*e)) {
        return Err(format!("extensionsRequired lists {e}, which extensionsUsed does not"));
    }
    // Files that need it to be read right cannot leave it optional.
    if used.contains("KHR_mesh_quantization") && !required.contains("KHR_mesh_quantization") {
        return Err("KHR_mesh_quantization is in extensionsUsed but not extensionsRequired, where it must be".into());
    }
    walk(root, &mut Vec::new(), &used)?;
    check_lights(root)?;
    check_materials(root)?;
    check_textures(root, used.contains("EXT_texture_webp"))?;
    Ok(())
}

/// Every `extensions` object holds objects, of declared extensions, each where it may be.
/// Walks into the contents of extensions the validator knows (which hold texture infos with
/// extensions of their own), not into unknown ones or extras, which nothing reads.
fn walk<'a>(v: &'a Value, path: &mut Vec<Step<'a>>, used: &HashSet<&str>) -> Result<(), String> {
    match v {
        Value::Object(o) => {
            for (k, child) in o {
                if k == "extras" {
                    continue;
                }
                if k != "extensions" {
                    path.push(Step::Key(k));
                    walk(child, path, used)?;
                    path.pop();
                    continue;
                }
                let here = holder(path);
                path.push(Step::Key("extensions"));
                let Some(exts) = child.as_object() else {
                    return Err(format!("{} is not an object", show(path)));
                };
                for (name, e) in exts {
                    path.push(Step::Key(name));
                    let at = show(path);
                    if !used.contains(name.as_str()) {
                        return Err(format!("{at}: {name} is not declared in extensionsUsed"));
                    }
                    // One the validator does not know may hold anything (nothing reads it).
                    if let Some(places) = allowed(name) {
                        if !e.is_object() {
                            return Err(format!("{at} is not an object"));
                        }
                        if !places.contains(&here) {
                            return Err(format!("{at}: {name} has no place on this object"));
                        }
                        walk(e, path, used)?;
                    }
                    path.pop();
                }
                path.pop();
            }
        }
        Value::Array(a) => {
            for (i, child) in a.iter().enumerate() {
                path.push(Step::Index(i));
                walk(child, path, used)?;
                path.pop();
            }
        }
        _ => {}
    }
    Ok(())
}

fn number(v: &Value, key: &str, path: &str) -> Result<Option<f64>, String> {
    match v.get(key) {
        None => Ok(None),
        Some(x) => x.as_f64().map(Some).ok_or_else(|| format!("{path}.{key} is not a number")),
    }
}

/// An array of `n` numbers, or absent.
fn numbers(v: &Value, key: &str, n: usize, path: &str) -> Result<Option<Vec<f64>>, String> {
    let Some(x) = v.get(key) else { return Ok(None) };
    let list: Option<Vec<f64>> =
        x.as_array().filter(|a| a.len() == n).map(|a| a.iter().filter_map(Value::as_f64).collect());
    match list {
        Some(l) if l.len() == n => Ok(Some(l)),
        _ => Err(format!("{path}.{key} is not an array of {n} numbers")),
    }
}

/// KHR_lights_punctual: lights of a known type, colour in [0, 1], intensity >= 0, range > 0,
/// spot cones with 0 <= inner < outer <= pi/2; nodes name lights that exist.
fn check_lights(root: &Value) -> Result<(), String> {
    let ext = root.pointer("/extensions/KHR_lights_punctual");
    if let Some(ext) = ext {
        let Some(lights) = ext.get("lights").and_then(Value::as_array).filter(|l| !l.is_empty()) else {
            return Err("extensions.KHR_lights_punctual.lights is missing or empty".into());
        };
        for (i, light) in lights.iter().enumerate() {
            let path = format!("extensions.KHR_lights_punctual.lights[{i}]");
            // An unknown type is valid (the validator warns): the pre-pass makes it a dark
            // point light.
            let kind = light.get("type").and_then(Value::as_str);
            if kind.is_none() {
                return Err(format!("{path}.type is missing"));
            }
            if let Some(c) = numbers(light, "color", 3, &path)? {
                if let Some(x) = c.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                    return Err(format!("{path}.color holds {x}, outside [0, 1]"));
                }
            }
            if let Some(x) = number(light, "intensity", &path)?.filter(|x| *x < 0.0) {
                return Err(format!("{path}.intensity is {x}, below 0"));
            }
            if let Some(x) = number(light, "range", &path)?.filter(|x| *x <= 0.0) {
                return Err(format!("{path}.range is {x}, not above 0"));
            }
            let spot = light.get("spot");
            if kind == Some("spot") && spot.is_none() {
                return Err(format!("{path} is a spot light without `spot`"));
            }
            if let Some(spot) = spot {
                let at = format!("{path}.spot");
                let half_pi = std::f64::consts::FRAC_PI_2;
                let inner = number(spot, "innerConeAngle", &at)?;
                let outer = number(spot, "outerConeAngle", &at)?;
                if let Some(x) = inner.filter(|x| !(0.0..half_pi).contains(x)) {
                    return Err(format!("{at}.innerConeAngle is {x}, outside [0, pi/2)"));
                }
                if let Some(x) = outer.filter(|x| *x <= 0.0 || *x > half_pi) {
                    return Err(format!("{at}.outerConeAngle is {x}, outside (0, pi/2]"));
                }
                let (inner, outer) = (inner.unwrap_or(0.0), outer.unwrap_or(std::f64::consts::FRAC_PI_4));
                if outer <= inner {
                    return Err(format!("{at}: outerConeAngle {outer} is not above innerConeAngle {inner}"));
                }
            }
        }
    }
    let count = ext.map_or(0, |e| array(e, "lights").len() as u64);
    for (n, node) in array(root, "nodes").iter().enumerate() {
        let Some(e) = node.pointer("/extensions/KHR_lights_punctual") else { continue };
        match uint(e, "light") {
            Some(l) if l < count => {}
            _ => return Err(format!("nodes[{n}].extensions.KHR_lights_punctual.light names no light of the file")),
        }
    }
    Ok(())
}

/// KHR_materials_emissive_strength: emissiveStrength >= 0; KHR_texture_transform on any
/// texture reference: offset and scale of two numbers, rotation a number, texCoord an index.
fn check_materials(root: &Value) -> Result<(), String> {
    for (m, material) in array(root, "materials").iter().enumerate() {
        if let Some(e) = material.pointer("/extensions/KHR_materials_emissive_strength") {
            let path = format!("materials[{m}].extensions.KHR_materials_emissive_strength");
            if let Some(x) = number(e, "emissiveStrength", &path)?.filter(|x| *x < 0.0) {
                return Err(format!("{path}.emissiveStrength is {x}, below 0"));
            }
        }
        texture_transforms(material, &mut format!("materials[{m}]"))?;
    }
    Ok(())
}

fn texture_transforms(v: &Value, path: &mut String) -> Result<(), String> {
    let Some(o) = v.as_object() else { return Ok(()) };
    for (key, child) in o.iter().filter(|(k, _)| *k != "extras") {
        let len = path.len();
        path.push('.');
        path.push_str(key);
        if key.ends_with("Texture") {
            if let Some(t) = child.pointer("/extensions/KHR_texture_transform") {
                let at = format!("{path}.extensions.KHR_texture_transform");
                numbers(t, "offset", 2, &at)?;
                numbers(t, "scale", 2, &at)?;
                number(t, "rotation", &at)?;
                if t.get("texCoord").is_some_and(|c| as_uint(c).is_none()) {
                    return Err(format!("{at}.texCoord is not a non-negative integer"));
                }
            }
        } else if child.is_object() {
            texture_transforms(child, path)?;
        }
        path.truncate(len);
    }
    Ok(())
}

/// What an image is declared or named as: its mimeType, else a data URI's media type, else
/// a URI's file extension.
fn image_type(image: &Value) -> Option<String> {
    if let Some(m) = image.get("mimeType").and_then(Value::as_str) {
        return Some(m.to_string());
    }
    let uri = image.get("uri").and_then(Value::as_str)?;
    if let Some(rest) = uri.strip_prefix("data:") {
        return rest.split([';', ',']).next().map(str::to_string);
    }
    let lower = uri.to_ascii_lowercase();
    [(".png", "image/png"), (".jpg", "image/jpeg"), (".jpeg", "image/jpeg"), (".webp", "image/webp")]
        .iter()
        .find(|(e, _)| lower.ends_with(e))
        .map(|(_, m)| m.to_string())
}

/// Textures: a core `source` is PNG or JPEG; EXT_texture_webp's is a WebP image; WebP images
/// only where EXT_texture_webp is declared.
fn check_textures(root: &Value, webp_declared: bool) -> Result<(), String> {
    for (i, image) in array(root, "images").iter().enumerate() {
        if image.get("mimeType").and_then(Value::as_str) == Some("image/webp") && !webp_declared {
            return Err(format!("images[{i}].mimeType is image/webp, which needs EXT_texture_webp"));
        }
    }
    for (t, texture) in array(root, "textures").iter().enumerate() {
        if let Some(s) = uint(texture, "source") {
            if let Some(kind) = item(root, "images", Some(s)).and_then(image_type) {
                if kind != "image/png" && kind != "image/jpeg" {
                    return Err(format!("textures[{t}].source: images[{s}] is {kind}, not image/png or image/jpeg"));
                }
            }
        }
        let Some(e) = texture.pointer("/extensions/EXT_texture_webp") else { continue };
        let at = format!("textures[{t}].extensions.EXT_texture_webp.source");
        let Some(s) = uint(e, "source") else { return Err(format!("{at} is missing")) };
        let Some(image) = item(root, "images", Some(s)) else {
            return Err(format!("{at}: images[{s}] does not exist"));
        };
        if let Some(kind) = image_type(image).filter(|k| k != "image/webp") {
            return Err(format!("{at}: images[{s}] is {kind}, not image/webp"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn base(extra: Value) -> Value {
        let mut doc = json!({"asset": {"version": "2.0"}});
        if let (Some(d), Some(e)) = (doc.as_object_mut(), extra.as_object()) {
            d.extend(e.clone());
        }
        doc
    }

    #[test]
    fn misplaced_and_undeclared_extension_objects_are_refused() {
        let on_material = base(json!({
            "extensionsUsed": ["KHR_lights_punctual"],
            "materials": [{"extensions": {"KHR_lights_punctual": {}}}]
        }));
        assert!(check(&on_material).unwrap_err().contains("materials[0].extensions.KHR_lights_punctual"));
        let undeclared = base(json!({"materials": [{"extensions": {"KHR_materials_unlit": {}}}]}));
        assert!(check(&undeclared).unwrap_err().contains("not declared"));
        // Unknown to the validator: placed anywhere, its contents unread.
        let unknown = base(json!({
            "extensionsUsed": ["EXT_someone_elses"],
            "nodes": [{"extensions": {"EXT_someone_elses": {"extensions": {"KHR_undeclared": {}}}}}]
        }));
        assert_eq!(check(&unknown), Ok(()));
        assert_eq!(unimplemented(&unknown), vec!["EXT_someone_elses".to_string()]);
    }

    #[test]
    fn implemented_extension_values_are_checked() {
        let light = |l: Value| {
            base(
                json!({"extensionsUsed": ["KHR_lights_punctual"], "extensions": {"KHR_lights_punctual": {"lights": [l]}}}),
            )
        };
        assert_eq!(check(&light(json!({"type": "point", "color": [1, 0.5, 0], "range": 2}))), Ok(()));
        assert!(check(&light(json!({"type": "point", "color": [1.5, 0, 0]}))).unwrap_err().contains("color"));
        assert!(check(&light(json!({"type": "point", "intensity": -1}))).unwrap_err().contains("intensity"));
        assert!(check(&light(json!({"type": "point", "range": 0}))).unwrap_err().contains("range"));
        let cone = json!({"type": "spot", "spot": {"innerConeAngle": 0.5, "outerConeAngle": 0.4}});
        assert!(check(&light(cone)).unwrap_err().contains("outerConeAngle"));
        let strength = base(json!({
            "extensionsUsed": ["KHR_materials_emissive_strength"],
            "materials": [{"extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": -2}}}]
        }));
        assert!(check(&strength).unwrap_err().contains("emissiveStrength"));
        let transform = base(json!({
            "extensionsUsed": ["KHR_texture_transform"],
            "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0,
                "extensions": {"KHR_texture_transform": {"offset": [1, 2, 3]}}}}}]
        }));
        assert!(check(&transform).unwrap_err().contains("baseColorTexture.extensions.KHR_texture_transform.offset"));
        let webp = base(json!({
            "extensionsUsed": ["EXT_texture_webp"],
            "images": [{"uri": "a.png"}],
            "textures": [{"extensions": {"EXT_texture_webp": {"source": 0}}}]
        }));
        assert!(check(&webp).unwrap_err().contains("not image/webp"));
        let quantized = base(json!({"extensionsUsed": ["KHR_mesh_quantization"]}));
        assert!(check(&quantized).unwrap_err().contains("extensionsRequired"));
    }
}
