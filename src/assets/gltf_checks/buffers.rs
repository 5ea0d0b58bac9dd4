//! Buffers, buffer views and accessors: lengths, strides, alignment, elements inside their
//! views, sparse parts, and each view holding one kind of data.

use serde_json::Value;

use super::json::{array, as_uint, element_layout, format, item, shape, uint, view_of};

/// In a GLB file, buffer 0 without a uri is the binary chunk, which must then be there.
pub fn check_glb_buffers(root: &Value, has_bin_chunk: bool) -> Result<(), String> {
    let first = array(root, "buffers").first();
    if first.is_some_and(|b| b.get("uri").is_none()) && !has_bin_chunk {
        return Err("buffers[0] has no uri, so it is the GLB binary chunk, which the file lacks".into());
    }
    Ok(())
}

/// Buffers have a byteLength of at least 1.
pub(super) fn check_buffers(root: &Value) -> Result<(), String> {
    for (i, b) in array(root, "buffers").iter().enumerate() {
        match uint(b, "byteLength") {
            None if b.get("byteLength").is_none() => return Err(format!("buffers[{i}] has no byteLength")),
            Some(0) => return Err(format!("buffers[{i}].byteLength is 0 (it must be at least 1)")),
            _ => {}
        }
    }
    Ok(())
}

pub(super) fn check_buffer_views(obj: &serde_json::Map<String, Value>) -> Result<(), String> {
    let buffers = obj.get("buffers").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    let views = obj.get("bufferViews").and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    const ELEMENT_ARRAY_BUFFER: u64 = 34963;
    for (i, v) in views.iter().enumerate() {
        let u = |k: &str| v.get(k).and_then(Value::as_u64);
        if u("byteLength") == Some(0) {
            return Err(format!("bufferViews[{i}].byteLength is 0 (it must be at least 1)"));
        }
        if let Some(stride) = u("byteStride") {
            if !stride.is_multiple_of(4) || !(4..=252).contains(&stride) {
                return Err(format!("bufferViews[{i}].byteStride {stride} must be a multiple of 4 in 4..=252"));
            }
            if u("target") == Some(ELEMENT_ARRAY_BUFFER) {
                return Err(format!("bufferViews[{i}] holds indices, which take no byteStride"));
            }
        }
        if let (Some(stride), Some(len)) = (u("byteStride"), u("byteLength")) {
            if stride > len {
                return Err(format!("bufferViews[{i}].byteStride {stride} is greater than its byteLength {len}"));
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

/// Accessors: byteOffset only with a bufferView; normalized only for (u)byte and (u)short;
/// offsets aligned to the component size (matrices to 4 bytes); the view's byteStride at least
/// one element; all elements inside the view; sparse parts in range and inside their views.
pub(super) fn check_accessors(root: &Value) -> Result<(), String> {
    for (i, a) in array(root, "accessors").iter().enumerate() {
        if uint(a, "count") == Some(0) {
            return Err(format!("accessors[{i}].count is 0 (it must be at least 1)"));
        }
        if a.get("bufferView").is_none() && a.get("byteOffset").is_some() {
            return Err(format!("accessors[{i}]: byteOffset without a bufferView"));
        }
        let (kind, component_type, normalized) = format(a);
        if let Some((columns, rows)) = shape(kind) {
            for key in ["min", "max"] {
                let n = a.get(key).and_then(Value::as_array).map(Vec::len);
                if n.is_some_and(|n| n as u64 != columns * rows) {
                    return Err(format!(
                        "accessors[{i}].{key} has {} values, a {kind} has {} components",
                        n.unwrap_or(0),
                        columns * rows
                    ));
                }
            }
        }
        if normalized && matches!(component_type, 5125 | 5126) {
            return Err(format!("accessors[{i}]: only (unsigned) byte and short accessors can be normalized"));
        }
        let Some((component, length, packed)) = element_layout(a) else { continue };
        let offset = uint(a, "byteOffset").unwrap_or(0);
        let count = uint(a, "count").unwrap_or(0);
        if let Some(view) = view_of(root, a) {
            let view_index = uint(a, "bufferView").unwrap_or(0);
            check_offset(offset, component, view).map_err(|m| format!("accessors[{i}]: {m}"))?;
            if kind.starts_with("MAT") && !offset.is_multiple_of(4) {
                return Err(format!("accessors[{i}]: matrix byteOffset {offset} is not a multiple of 4"));
            }
            let stride = uint(view, "byteStride");
            if let Some(s) = stride.filter(|s| *s < length) {
                return Err(format!(
                    "accessors[{i}]: bufferViews[{view_index}].byteStride {s} is less than its element length {length}"
                ));
            }
            let needed = offset
                .saturating_add(stride.unwrap_or(packed).saturating_mul(count.saturating_sub(1)))
                .saturating_add(length);
            if let Some(view_length) = uint(view, "byteLength").filter(|l| count > 0 && needed > *l) {
                return Err(format!(
                    "accessors[{i}] needs {needed} bytes of bufferViews[{view_index}], which has {view_length}"
                ));
            }
        }
        if let Some(sparse) = a.get("sparse") {
            let sparse_count = uint(sparse, "count").unwrap_or(0);
            if sparse_count > count {
                return Err(format!(
                    "accessors[{i}].sparse.count {sparse_count} is more than the accessor's count {count}"
                ));
            }
            let indices = sparse.get("indices").unwrap_or(&Value::Null);
            let index_size: u64 = match uint(indices, "componentType") {
                Some(5121) => 1,
                Some(5123) => 2,
                Some(5125) => 4,
                _ => {
                    return Err(format!(
                        "accessors[{i}].sparse.indices.componentType is not an unsigned byte, short or int"
                    ))
                }
            };
            let components = shape(kind).map_or(1, |(c, r)| c * r);
            let values = sparse.get("values").unwrap_or(&Value::Null);
            let index_bytes = index_size.saturating_mul(sparse_count);
            let value_bytes = (component * components).saturating_mul(sparse_count);
            for (part, v, size, bytes) in
                [("indices", indices, index_size, index_bytes), ("values", values, component, value_bytes)]
            {
                let Some(view) = view_of(root, v) else { continue };
                if view.get("byteStride").is_some() {
                    return Err(format!("accessors[{i}].sparse.{part}: its bufferView has a byteStride, which sparse data takes none of"));
                }
                let offset = uint(v, "byteOffset").unwrap_or(0);
                check_offset(offset, size, view).map_err(|m| format!("accessors[{i}].sparse.{part}: {m}"))?;
                if uint(view, "byteLength").is_some_and(|l| offset.saturating_add(bytes) > l) {
                    return Err(format!("accessors[{i}].sparse.{part} runs past the end of its bufferView"));
                }
            }
        }
    }
    Ok(())
}

/// The offset of data in a buffer view, and in its buffer, is a multiple of its component size.
fn check_offset(offset: u64, component: u64, view: &Value) -> Result<(), String> {
    if !offset.is_multiple_of(component) {
        return Err(format!("byteOffset {offset} is not a multiple of the component size {component}"));
    }
    let total = offset.saturating_add(uint(view, "byteOffset").unwrap_or(0));
    if !total.is_multiple_of(component) {
        return Err(format!("its offset in the buffer, {total}, is not a multiple of the component size {component}"));
    }
    Ok(())
}

#[derive(Clone, Copy, PartialEq)]
enum ViewUse {
    Vertices,
    Indices,
    Other,
}

impl ViewUse {
    fn describe(self) -> &'static str {
        match self {
            ViewUse::Vertices => "vertex attributes",
            ViewUse::Indices => "indices",
            ViewUse::Other => "non-vertex data",
        }
    }
}

/// A buffer view holds one kind of data: vertex attributes, indices, or other data (sparse
/// parts, animation keyframes, inverse bind matrices, images); its `target` says which first.
pub(super) fn check_buffer_view_usage(root: &Value) -> Result<(), String> {
    let views = array(root, "bufferViews");
    let mut uses: Vec<Option<ViewUse>> = views
        .iter()
        .map(|v| match uint(v, "target") {
            Some(34962) => Some(ViewUse::Vertices),
            Some(34963) => Some(ViewUse::Indices),
            _ => None,
        })
        .collect();
    let mut claim = |view: Option<u64>, what: ViewUse, path: String| -> Result<(), String> {
        let Some(slot) = view.and_then(|v| uses.get_mut(v as usize)) else { return Ok(()) };
        match slot {
            Some(earlier) if *earlier != what => Err(format!(
                "{path} uses bufferViews[{}] for {}, which its target or an earlier use gives to {}",
                view.unwrap_or(0),
                what.describe(),
                earlier.describe()
            )),
            _ => {
                *slot = Some(what);
                Ok(())
            }
        }
    };
    let accessor_view = |a: Option<u64>| item(root, "accessors", a).and_then(|a| uint(a, "bufferView"));
    for (i, a) in array(root, "accessors").iter().enumerate() {
        if let Some(sparse) = a.get("sparse") {
            for part in ["indices", "values"] {
                let view = sparse.get(part).and_then(|p| uint(p, "bufferView"));
                claim(view, ViewUse::Other, format!("accessors[{i}].sparse.{part}"))?;
            }
        }
    }
    for (m, mesh) in array(root, "meshes").iter().enumerate() {
        for (p, prim) in array(mesh, "primitives").iter().enumerate() {
            let path = format!("meshes[{m}].primitives[{p}]");
            let targets = array(prim, "targets").iter().enumerate().map(|(t, v)| (format!("targets[{t}]"), v));
            let sets = std::iter::once(("attributes".to_string(), prim.get("attributes").unwrap_or(&Value::Null)));
            for (set_name, attributes) in sets.chain(targets) {
                for (semantic, a) in attributes.as_object().into_iter().flatten() {
                    claim(accessor_view(as_uint(a)), ViewUse::Vertices, format!("{path}.{set_name}.{semantic}"))?;
                }
            }
            claim(accessor_view(uint(prim, "indices")), ViewUse::Indices, format!("{path}.indices"))?;
        }
    }
    for (n, anim) in array(root, "animations").iter().enumerate() {
        for (s, sampler) in array(anim, "samplers").iter().enumerate() {
            for key in ["input", "output"] {
                claim(
                    accessor_view(uint(sampler, key)),
                    ViewUse::Other,
                    format!("animations[{n}].samplers[{s}].{key}"),
                )?;
            }
        }
    }
    for (s, skin) in array(root, "skins").iter().enumerate() {
        claim(
            accessor_view(uint(skin, "inverseBindMatrices")),
            ViewUse::Other,
            format!("skins[{s}].inverseBindMatrices"),
        )?;
    }
    for (i, img) in array(root, "images").iter().enumerate() {
        claim(uint(img, "bufferView"), ViewUse::Other, format!("images[{i}]"))?;
    }
    Ok(())
}
