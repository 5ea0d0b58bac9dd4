//! The texture extensions the `gltf` crate's parser does not give us, read from the file's
//! JSON before it is parsed:
//! - KHR_texture_transform on each texture reference a material's slots hold (the parser
//!   reads it, behind a feature, on three of the five only);
//! - EXT_texture_webp's `source` on textures (the parser only tolerates the extension).
//!
//! Their values are checked by `gltf_checks/extensions.rs`; this reader still refuses, with
//! the JSON path, anything it could not turn into a finite transform or an image index, so
//! that no NaN reaches the GPU whatever the checks let through.

use std::collections::HashMap;

use serde_json::Value;

use crate::scene::UvTransform;

/// The material texture slots, in set 2's binding order (`Material::textures`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    BaseColor,
    MetallicRoughness,
    Emissive,
    Normal,
    Occlusion,
}

impl Slot {
    pub const ALL: [Slot; 5] =
        [Slot::BaseColor, Slot::MetallicRoughness, Slot::Emissive, Slot::Normal, Slot::Occlusion];

    /// Where the slot's textureInfo sits in a material object.
    fn json_path(self) -> &'static [&'static str] {
        match self {
            Slot::BaseColor => &["pbrMetallicRoughness", "baseColorTexture"],
            Slot::MetallicRoughness => &["pbrMetallicRoughness", "metallicRoughnessTexture"],
            Slot::Emissive => &["emissiveTexture"],
            Slot::Normal => &["normalTexture"],
            Slot::Occlusion => &["occlusionTexture"],
        }
    }
}

/// One texture reference's KHR_texture_transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotTransform {
    pub transform: UvTransform,
    /// The extension's `texCoord`, which replaces the textureInfo's.
    pub tex_coord: Option<u64>,
}

/// What the extensions say, by material slot and by texture.
#[derive(Debug, Default)]
pub struct TextureExtensions {
    transforms: HashMap<(usize, Slot), SlotTransform>,
    /// Per texture: EXT_texture_webp's image, if the texture has the extension.
    webp: Vec<Option<usize>>,
}

impl TextureExtensions {
    pub fn transform(&self, material: usize, slot: Slot) -> Option<SlotTransform> {
        self.transforms.get(&(material, slot)).copied()
    }

    /// The image EXT_texture_webp names for a texture.
    pub fn webp_source(&self, texture: usize) -> Option<usize> {
        self.webp.get(texture).copied().flatten()
    }
}

/// Reads both extensions from the root of a glTF document. An error is one line naming the
/// JSON path.
pub fn read(root: &Value) -> Result<TextureExtensions, String> {
    let list = |key: &str| root.get(key).and_then(Value::as_array).map(Vec::as_slice).unwrap_or_default();
    let mut out = TextureExtensions::default();
    for (m, material) in list("materials").iter().enumerate() {
        for slot in Slot::ALL {
            let info = slot.json_path().iter().try_fold(material, |v, key| v.get(key));
            let Some(ext) = info.and_then(|i| i.get("extensions")).and_then(|e| e.get("KHR_texture_transform")) else {
                continue;
            };
            let path = format!("materials[{m}].{}.extensions.KHR_texture_transform", slot.json_path().join("."));
            out.transforms.insert((m, slot), transform(ext, &path)?);
        }
    }
    let images = list("images").len();
    for (t, texture) in list("textures").iter().enumerate() {
        let Some(ext) = texture.get("extensions").and_then(|e| e.get("EXT_texture_webp")) else {
            out.webp.push(None);
            continue;
        };
        let path = format!("textures[{t}].extensions.EXT_texture_webp.source");
        let source = match ext.get("source") {
            None => None,
            Some(v) => match v.as_u64() {
                Some(i) if (i as usize) < images && i <= usize::MAX as u64 => Some(i as usize),
                _ => return Err(format!("{path}: {v} is not the index of one of the file's {images} images")),
            },
        };
        out.webp.push(source);
    }
    Ok(out)
}

/// One KHR_texture_transform object: defaults for what it leaves out (offset 0, rotation 0,
/// scale 1), every value a finite number.
fn transform(ext: &Value, path: &str) -> Result<SlotTransform, String> {
    if !ext.is_object() {
        return Err(format!("{path}: is not an object"));
    }
    let number = |v: &Value, what: &str| -> Result<f64, String> {
        v.as_f64()
            .filter(|x| x.is_finite() && (*x as f32).is_finite())
            .ok_or_else(|| format!("{path}.{what}: {v} is not a finite number"))
    };
    let pair = |key: &str, default: [f64; 2]| -> Result<[f64; 2], String> {
        let Some(v) = ext.get(key) else { return Ok(default) };
        match v.as_array().map(Vec::as_slice) {
            Some([a, b]) => Ok([number(a, &format!("{key}[0]"))?, number(b, &format!("{key}[1]"))?]),
            _ => Err(format!("{path}.{key}: {v} is not an array of two numbers")),
        }
    };
    let offset = pair("offset", [0.0, 0.0])?;
    let scale = pair("scale", [1.0, 1.0])?;
    let rotation = ext.get("rotation").map(|r| number(r, "rotation")).transpose()?.unwrap_or(0.0);
    let tex_coord = match ext.get("texCoord") {
        None => None,
        Some(v) => Some(v.as_u64().ok_or_else(|| format!("{path}.texCoord: {v} is not a non-negative integer"))?),
    };
    // (Finite f32 inputs keep every entry finite: |cos|, |sin| <= 1. Checked all the same.)
    let transform = UvTransform::from_offset_rotation_scale(offset, rotation, scale)
        .ok_or_else(|| format!("{path}: offset {offset:?}, rotation {rotation} and scale {scale:?} overflow"))?;
    Ok(SlotTransform { transform, tex_coord })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn material_with(ext: Value) -> Value {
        json!({"images": [{"uri": "a.png"}], "materials": [{"normalTexture": {"index": 0, "extensions": {"KHR_texture_transform": ext}}}]})
    }

    #[test]
    fn defaults_fill_what_a_transform_leaves_out() {
        let read = read(&material_with(json!({"texCoord": 1}))).unwrap();
        let t = read.transform(0, Slot::Normal).unwrap();
        assert_eq!(t, SlotTransform { transform: UvTransform::IDENTITY, tex_coord: Some(1) });
        assert!(read.transform(0, Slot::BaseColor).is_none());
        let t = read_ok(json!({"offset": [0.5, -0.25], "scale": [2, 3]}));
        assert_eq!(t.rows, [[2.0, 0.0, 0.5], [0.0, 3.0, -0.25]]);
    }

    fn read_ok(ext: Value) -> UvTransform {
        read(&material_with(ext)).unwrap().transform(0, Slot::Normal).unwrap().transform
    }

    /// A quarter turn maps u to -v: the point (1, 0) goes to (0, -1), "up" in UV space
    /// (v points down), counter-clockwise as the UV map is seen.
    #[test]
    fn rotation_turns_uvs_counter_clockwise_in_uv_space() {
        let t = read_ok(json!({"rotation": std::f64::consts::FRAC_PI_2}));
        let apply = |u: f32, v: f32| t.rows.map(|r| r[0] * u + r[1] * v + r[2]);
        let [u, v] = apply(1.0, 0.0);
        assert!(u.abs() < 1e-6 && (v + 1.0).abs() < 1e-6, "(1, 0) -> ({u}, {v})");
    }

    #[test]
    fn values_that_are_not_finite_numbers_are_refused_with_their_path() {
        for (ext, field) in [
            (json!({"rotation": "1"}), "rotation"),
            (json!({"offset": [0, 1e39]}), "offset[1]"),
            (json!({"scale": [1]}), "scale"),
            (json!({"texCoord": -1}), "texCoord"),
            (json!(5), ""),
        ] {
            let e = read(&material_with(ext.clone())).expect_err(&ext.to_string());
            let at = format!(
                "materials[0].normalTexture.extensions.KHR_texture_transform{}",
                if field.is_empty() { String::new() } else { format!(".{field}") }
            );
            assert!(e.starts_with(&at), "{ext}: {e}");
        }
    }

    #[test]
    fn webp_sources_must_name_an_image() {
        let root = json!({"images": [{"uri": "a.webp"}], "textures": [{"source": 0}, {"extensions": {"EXT_texture_webp": {"source": 0}}}]});
        let read = read(&root).unwrap();
        assert_eq!((read.webp_source(0), read.webp_source(1), read.webp_source(2)), (None, Some(0), None));
        let bad =
            json!({"images": [{"uri": "a.webp"}], "textures": [{"extensions": {"EXT_texture_webp": {"source": 1}}}]});
        let e = super::read(&bad).unwrap_err();
        assert!(e.starts_with("textures[0].extensions.EXT_texture_webp.source: 1 is not"), "{e}");
    }
}
