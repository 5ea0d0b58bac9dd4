//! Reading the glTF JSON as the checks need it: arrays that may be absent, integer fields
//! however they are spelled, items by index, and accessor formats and element layouts.

use serde_json::Value;

/// The array `key` of `v`, or an empty one.
pub(super) fn array<'a>(v: &'a Value, key: &str) -> &'a [Value] {
    v.get(key).and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[])
}

/// A non-negative integer field (also written as an integral float, `4.0`, which is valid JSON
/// for a glTF integer).
pub(super) fn uint(v: &Value, key: &str) -> Option<u64> {
    as_uint(v.get(key)?)
}

pub(super) fn as_uint(n: &Value) -> Option<u64> {
    n.as_u64().or_else(|| n.as_f64().filter(|f| *f >= 0.0 && f.fract() == 0.0 && *f < 9.0e15).map(|f| f as u64))
}

/// The element `index` of the top-level array `key`.
pub(super) fn item<'a>(root: &'a Value, key: &str, index: Option<u64>) -> Option<&'a Value> {
    array(root, key).get(usize::try_from(index?).ok()?)
}

/// The buffer view an accessor, sparse part or image names.
pub(super) fn view_of<'a>(root: &'a Value, v: &Value) -> Option<&'a Value> {
    item(root, "bufferViews", uint(v, "bufferView"))
}

/// The columns and rows of an accessor type.
pub(super) fn shape(kind: &str) -> Option<(u64, u64)> {
    Some(match kind {
        "SCALAR" => (1, 1),
        "VEC2" => (1, 2),
        "VEC3" => (1, 3),
        "VEC4" => (1, 4),
        "MAT2" => (2, 2),
        "MAT3" => (3, 3),
        "MAT4" => (4, 4),
        _ => return None,
    })
}

/// An accessor's component size and its element's length in bytes, and the stride of
/// tightly packed elements: matrix columns start on 4-byte boundaries, and the padding after
/// the last column is not part of the element.
pub(super) fn element_layout(a: &Value) -> Option<(u64, u64, u64)> {
    let component = match uint(a, "componentType")? {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        5125 | 5126 => 4,
        _ => return None,
    };
    let (columns, rows) = shape(a.get("type")?.as_str()?)?;
    let column = rows * component;
    if columns == 1 {
        return Some((component, column, column));
    }
    let padded = column.div_ceil(4) * 4;
    Some((component, padded * (columns - 1) + column, padded * columns))
}

/// An accessor's format as the spec's tables write it: type, component type, normalized.
pub(super) fn format(a: &Value) -> (&str, u64, bool) {
    (
        a.get("type").and_then(Value::as_str).unwrap_or_default(),
        uint(a, "componentType").unwrap_or(0),
        a.get("normalized").and_then(Value::as_bool).unwrap_or(false),
    )
}
