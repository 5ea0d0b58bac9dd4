//! Checks of what accessors hold, run once the buffers are read (the official validator
//! decodes accessor data too, and refuses what these refuse): no NaN or infinite floats,
//! declared `min`/`max` equal to the data's, sparse indices increasing and in range, vertex
//! indices below the vertex count and never the primitive-restart value, unit normals and
//! tangents (tangent w of ±1), COLOR_0 floats in [0, 1], animation times non-negative and
//! increasing, unit rotation keys, affine inverse bind matrices, joints within their skin and
//! not repeated in a vertex, and weights that are non-negative and sum to 1.
//!
//! Tolerances are the validator's (glTF-Validator 2.0.0-dev.3.10), so that a file it passes
//! is not refused here. Every accessor is read at most a few times (once per kind of use,
//! uses deduplicated), so the cost is linear in the data, which `gltf_io.rs` budgets.

use super::json::{array, as_uint, element_layout, format, item, shape, uint, view_of};
use serde_json::Value;
use std::collections::{HashMap, HashSet};

/// |length - 1| above this: not a unit vector (normals, tangents).
const UNIT_VECTOR_TOLERANCE: f64 = 0.00674;
/// |length - 1| above this: not a unit quaternion (node rotations, rotation keys).
pub(super) const UNIT_QUATERNION_TOLERANCE: f64 = 0.00769;
/// The weights of a vertex may miss 1 by this much per non-zero weight (they are summed in
/// single precision).
const WEIGHT_SUM_TOLERANCE_PER_WEIGHT: f64 = 2e-7;

/// Runs every data check on the JSON as the pre-pass left it; `buffers` are its buffers as
/// read, by index; `glb_bin` says whether buffer 0 is a GLB binary chunk. Buffers without
/// data (no uri, outside the chunk) and accessors without a buffer view hold the spec's
/// zeros, which the validator does not check: neither is checked here.
pub fn check(root: &Value, buffers: &[&[u8]], glb_bin: bool) -> Result<(), String> {
    let dataless: Vec<bool> = array(root, "buffers")
        .iter()
        .enumerate()
        .map(|(i, b)| b.get("uri").is_none() && !(i == 0 && glb_bin))
        .collect();
    let mut reader = Reader { root, buffers, dataless, cache: HashMap::new() };
    for i in 0..array(root, "accessors").len() {
        if let Some(data) = reader.data(i)? {
            check_values(i, &array(root, "accessors")[i], &data)?;
        }
    }
    check_indices(&mut reader)?;
    check_attributes(&mut reader)?;
    check_animations(&mut reader)?;
    check_skins(&mut reader)?;
    Ok(())
}

/// One accessor's bytes and layout.
struct Data<'a> {
    /// From the first element to the end of its buffer view.
    bytes: &'a [u8],
    count: usize,
    stride: usize,
    component_type: u64,
    normalized: bool,
    size: usize,
    columns: usize,
    rows: usize,
    /// Bytes from one matrix column to the next (columns start on 4-byte boundaries).
    column_stride: usize,
    /// Sparse substitutions: sorted element indices, and their tightly packed values.
    sparse: Option<(Vec<u32>, &'a [u8], usize)>,
}

impl Data<'_> {
    fn components(&self) -> usize {
        self.columns * self.rows
    }

    /// Element `i`'s components as stored (integers as integers), column after column; None
    /// where the bytes are not there (which the structure checks refuse first).
    fn element(&self, i: usize, out: &mut [f64; 16]) -> Option<()> {
        let (bytes, start) = match &self.sparse {
            Some((indices, values, packed)) => match indices.binary_search(&(i as u32)) {
                Ok(k) => (*values, k * packed),
                Err(_) => (self.bytes, i * self.stride),
            },
            None => (self.bytes, i * self.stride),
        };
        for c in 0..self.columns {
            for r in 0..self.rows {
                let at = start + c * self.column_stride + r * self.size;
                let b = bytes.get(at..at + self.size)?;
                out[c * self.rows + r] = match self.component_type {
                    5120 => b[0] as i8 as f64,
                    5121 => b[0] as f64,
                    5122 => i16::from_le_bytes([b[0], b[1]]) as f64,
                    5123 => u16::from_le_bytes([b[0], b[1]]) as f64,
                    5125 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    _ => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                };
            }
        }
        Some(())
    }

    /// A stored component as the value it stands for (glTF's rules for normalized integers).
    fn value(&self, raw: f64) -> f64 {
        if !self.normalized {
            return raw;
        }
        match self.component_type {
            5120 => (raw / 127.0).max(-1.0),
            5121 => raw / 255.0,
            5122 => (raw / 32767.0).max(-1.0),
            5123 => raw / 65535.0,
            _ => raw,
        }
    }

    /// Calls `f` with each element in order; stops at the first error.
    fn each(&self, mut f: impl FnMut(usize, &[f64]) -> Result<(), String>) -> Result<(), String> {
        let mut e = [0f64; 16];
        let n = self.components();
        for i in 0..self.count {
            if self.element(i, &mut e).is_none() {
                return Ok(());
            }
            f(i, &e[..n])?;
        }
        Ok(())
    }
}

/// Accessors' data by index, each laid out once.
struct Reader<'a> {
    root: &'a Value,
    buffers: &'a [&'a [u8]],
    dataless: Vec<bool>,
    cache: HashMap<usize, std::rc::Rc<Data<'a>>>,
}

impl<'a> Reader<'a> {
    /// Accessor `i`'s data; None where it has none to check (or an unknown layout, which
    /// the parser refuses). Sparse indices that are not increasing, or past the accessor's
    /// count, are errors.
    fn data(&mut self, i: usize) -> Result<Option<std::rc::Rc<Data<'a>>>, String> {
        if let Some(d) = self.cache.get(&i) {
            return Ok(Some(d.clone()));
        }
        let (root, buffers, dataless) = (self.root, self.buffers, &self.dataless);
        let Some(a) = array(root, "accessors").get(i) else { return Ok(None) };
        let Some((size, length, packed)) = element_layout(a) else { return Ok(None) };
        let Some((columns, rows)) = shape(format(a).0) else { return Ok(None) };
        let count = uint(a, "count").unwrap_or(0) as usize;
        let view_bytes = |v: &Value, offset: u64| -> Option<&'a [u8]> {
            let view = view_of(root, v)?;
            let b = uint(view, "buffer")? as usize;
            if dataless.get(b).copied().unwrap_or(true) {
                return None;
            }
            let buffer = buffers.get(b)?;
            let start = uint(view, "byteOffset").unwrap_or(0);
            let end = start.checked_add(uint(view, "byteLength")?)?;
            buffer.get(start.checked_add(offset)? as usize..end as usize)
        };
        let Some(bytes) = view_bytes(a, uint(a, "byteOffset").unwrap_or(0)) else { return Ok(None) };
        let stride = view_of(root, a).and_then(|v| uint(v, "byteStride")).unwrap_or(packed) as usize;
        let mut sparse = None;
        if let Some(s) = a.get("sparse") {
            let n = uint(s, "count").unwrap_or(0) as usize;
            let ind = s.get("indices").unwrap_or(&Value::Null);
            let isize = match uint(ind, "componentType") {
                Some(5121) => 1,
                Some(5123) => 2,
                _ => 4,
            };
            let ib = view_bytes(ind, uint(ind, "byteOffset").unwrap_or(0));
            let vb = s.get("values").and_then(|v| view_bytes(v, uint(v, "byteOffset").unwrap_or(0)));
            let (Some(ib), Some(vb)) = (ib, vb) else { return Ok(None) };
            let mut indices = Vec::with_capacity(n.min(ib.len() / isize));
            for k in 0..n {
                let Some(b) = ib.get(k * isize..(k + 1) * isize) else { return Ok(None) };
                let v = match isize {
                    1 => b[0] as u32,
                    2 => u16::from_le_bytes([b[0], b[1]]) as u32,
                    _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                };
                if let Some(prev) = indices.last().filter(|p| v <= **p) {
                    return Err(format!(
                        "accessors[{i}].sparse.indices: element {k} is {v}, not above the previous {prev}"
                    ));
                }
                if v as usize >= count {
                    return Err(format!(
                        "accessors[{i}].sparse.indices: element {k} is {v}, past the accessor's {count} elements"
                    ));
                }
                indices.push(v);
            }
            sparse = Some((indices, vb, packed as usize));
        }
        let column_stride = if columns == 1 { length } else { (rows * size).div_ceil(4) * 4 } as usize;
        let data = std::rc::Rc::new(Data {
            bytes,
            count,
            stride,
            component_type: uint(a, "componentType").unwrap_or(0),
            normalized: format(a).2,
            size: size as usize,
            columns: columns as usize,
            rows: rows as usize,
            column_stride,
            sparse,
        });
        self.cache.insert(i, data.clone());
        Ok(Some(data))
    }

    /// The data of the accessor that `index` (a JSON index value) names.
    fn named(&mut self, index: Option<u64>) -> Result<Option<(usize, std::rc::Rc<Data<'a>>)>, String> {
        let Some(i) = index.map(|i| i as usize) else { return Ok(None) };
        Ok(self.data(i)?.map(|d| (i, d)))
    }
}

/// Floats are finite; `min` and `max`, where given, have one value per component and equal
/// the data's (floats compared in single precision, as the spec asks).
fn check_values(i: usize, a: &Value, data: &Data<'_>) -> Result<(), String> {
    let n = data.components();
    let float = data.component_type == 5126;
    let declared = |key: &str| -> Result<Option<Vec<f64>>, String> {
        let Some(list) = a.get(key).and_then(Value::as_array) else { return Ok(None) };
        if list.len() != n {
            return Err(format!("accessors[{i}].{key} has {} values for {n} components", list.len()));
        }
        list.iter()
            .enumerate()
            .map(|(k, v)| v.as_f64().ok_or_else(|| format!("accessors[{i}].{key}[{k}] is not a number")))
            .collect::<Result<Vec<_>, _>>()
            .map(Some)
    };
    let (min, max) = (declared("min")?, declared("max")?);
    if !float && min.is_none() && max.is_none() {
        return Ok(());
    }
    let mut lo = vec![f64::INFINITY; n];
    let mut hi = vec![f64::NEG_INFINITY; n];
    data.each(|e, v| {
        for (c, x) in v.iter().enumerate() {
            if !x.is_finite() {
                return Err(format!("accessors[{i}]: element {e} holds {x}, which glTF forbids"));
            }
            lo[c] = lo[c].min(*x);
            hi[c] = hi[c].max(*x);
        }
        Ok(())
    })?;
    if data.count == 0 {
        return Ok(());
    }
    let same = |declared: f64, actual: f64| if float { declared as f32 as f64 == actual } else { declared == actual };
    for (key, list, actual, what) in [("min", &min, &lo, "smallest"), ("max", &max, &hi, "largest")] {
        for (c, d) in list.iter().flatten().enumerate() {
            if !same(*d, actual[c]) {
                return Err(format!(
                    "accessors[{i}].{key}[{c}] is {d}, but the {what} value in the data is {}",
                    actual[c]
                ));
            }
        }
    }
    Ok(())
}

/// The primitives of every mesh, with a path and the number of vertices (the count of their
/// first attribute).
fn primitives(root: &Value) -> impl Iterator<Item = (String, &Value, u64)> {
    array(root, "meshes").iter().enumerate().flat_map(move |(m, mesh)| {
        array(mesh, "primitives").iter().enumerate().map(move |(p, prim)| {
            let first = prim.get("attributes").and_then(Value::as_object).and_then(|a| a.values().next());
            let vertices = item(root, "accessors", first.and_then(as_uint)).and_then(|a| uint(a, "count")).unwrap_or(0);
            (format!("meshes[{m}].primitives[{p}]"), prim, vertices)
        })
    })
}

/// Vertex indices stay below the primitive's vertex count and are never the restart value
/// (the largest value of their type). Each index accessor is read once: its largest value
/// and its first restart value, whatever the number of primitives sharing it.
fn check_indices(reader: &mut Reader<'_>) -> Result<(), String> {
    let root = reader.root;
    let mut seen: HashMap<usize, f64> = HashMap::new();
    for (path, prim, vertices) in primitives(root) {
        let Some((a, data)) = reader.named(uint(prim, "indices"))? else { continue };
        let at = format!("{path}.indices (accessors[{a}])");
        let restart = match data.component_type {
            5121 => 255.0,
            5123 => 65535.0,
            _ => u32::MAX as f64,
        };
        let largest = match seen.get(&a) {
            Some(l) => *l,
            None => {
                let mut largest = 0f64;
                data.each(|e, v| {
                    if v[0] == restart {
                        return Err(format!(
                            "{at}: element {e} is {restart}, the primitive restart value, which glTF forbids"
                        ));
                    }
                    largest = largest.max(v[0]);
                    Ok(())
                })?;
                *seen.entry(a).or_insert(largest)
            }
        };
        if largest >= vertices as f64 {
            let mut first = (0, 0.0);
            data.each(|e, v| {
                if v[0] >= vertices as f64 {
                    first = (e, v[0]);
                    return Err(String::new());
                }
                Ok(())
            })
            .ok();
            return Err(format!("{at}: element {} is {}, past the primitive's {vertices} vertices", first.0, first.1));
        }
    }
    Ok(())
}

/// Unit NORMALs, unit TANGENT directions with a w of ±1, COLOR_0 floats in [0, 1].
fn check_attributes(reader: &mut Reader<'_>) -> Result<(), String> {
    let root = reader.root;
    let mut seen = HashSet::new();
    for (path, prim, _) in primitives(root) {
        let Some(attributes) = prim.get("attributes").and_then(Value::as_object) else { continue };
        for (semantic, index) in attributes {
            if !matches!(semantic.as_str(), "NORMAL" | "TANGENT" | "COLOR_0")
                || !seen.insert((semantic, as_uint(index)))
            {
                continue;
            }
            let Some((a, data)) = reader.named(as_uint(index))? else { continue };
            let at = format!("{path}.attributes.{semantic} (accessors[{a}])");
            match (semantic.as_str(), data.components()) {
                ("NORMAL", 3) | ("TANGENT", 4) => data.each(|e, v| {
                    let len = v[..3].iter().map(|x| data.value(*x).powi(2)).sum::<f64>().sqrt();
                    if (len - 1.0).abs() > UNIT_VECTOR_TOLERANCE {
                        return Err(format!("{at}: element {e} has length {len}, not 1"));
                    }
                    if let Some(w) = v.get(3).map(|w| data.value(*w)).filter(|w| w.abs() != 1.0) {
                        return Err(format!("{at}: element {e} has w {w}, which must be 1 or -1"));
                    }
                    Ok(())
                })?,
                ("COLOR_0", _) if data.component_type == 5126 => {
                    data.each(|e, v| match v.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                        Some(x) => Err(format!("{at}: element {e} holds {x}, outside [0, 1]")),
                        None => Ok(()),
                    })?
                }
                _ => {}
            }
        }
    }
    Ok(())
}

/// Keyframe times are non-negative and increasing; rotation keys are unit quaternions (for
/// CUBICSPLINE, the values between the tangents).
fn check_animations(reader: &mut Reader<'_>) -> Result<(), String> {
    let root = reader.root;
    let (mut inputs, mut rotations) = (HashSet::new(), HashSet::new());
    for (n, anim) in array(root, "animations").iter().enumerate() {
        let samplers = array(anim, "samplers");
        for (s, sampler) in samplers.iter().enumerate() {
            let Some((a, data)) = reader.named(uint(sampler, "input"))? else { continue };
            if !inputs.insert(a) || data.components() != 1 {
                continue;
            }
            let at = format!("animations[{n}].samplers[{s}].input (accessors[{a}])");
            let mut previous = None;
            data.each(|e, v| {
                if v[0] < 0.0 {
                    return Err(format!("{at}: time {e} is {}, below zero", v[0]));
                }
                if let Some(p) = previous.filter(|p| v[0] <= *p) {
                    return Err(format!("{at}: time {e} is {}, not after the previous {p}", v[0]));
                }
                previous = Some(v[0]);
                Ok(())
            })?;
        }
        for (c, channel) in array(anim, "channels").iter().enumerate() {
            if channel.pointer("/target/path").and_then(Value::as_str) != Some("rotation") {
                continue;
            }
            let Some(sampler) = uint(channel, "sampler").and_then(|s| samplers.get(s as usize)) else { continue };
            let cubic = sampler.get("interpolation").and_then(Value::as_str) == Some("CUBICSPLINE");
            let Some((a, data)) = reader.named(uint(sampler, "output"))? else { continue };
            if data.components() != 4 || !rotations.insert((a, cubic)) {
                continue;
            }
            let at = format!("animations[{n}].channels[{c}]: rotation output accessors[{a}]");
            data.each(|e, v| {
                if cubic && e % 3 != 1 {
                    return Ok(()); // a tangent, not a rotation
                }
                let len = v.iter().map(|x| data.value(*x).powi(2)).sum::<f64>().sqrt();
                if (len - 1.0).abs() > UNIT_QUATERNION_TOLERANCE {
                    return Err(format!("{at}: element {e} has length {len}, not a unit quaternion"));
                }
                Ok(())
            })?;
        }
    }
    Ok(())
}

/// Inverse bind matrices are affine (last row 0, 0, 0, 1); in each vertex of a skinned mesh,
/// joints are within the skin, a joint with non-zero weight appears once, and weights are
/// non-negative and sum to 1. A primitive is read once, against the smallest skin it is
/// drawn with.
fn check_skins(reader: &mut Reader<'_>) -> Result<(), String> {
    let root = reader.root;
    for (s, skin) in array(root, "skins").iter().enumerate() {
        let Some((a, data)) = reader.named(uint(skin, "inverseBindMatrices"))? else { continue };
        if data.components() != 16 || data.component_type != 5126 {
            continue;
        }
        data.each(|e, m| {
            for (k, want) in [(3, 0.0), (7, 0.0), (11, 0.0), (15, 1.0)] {
                if m[k] != want {
                    return Err(format!(
                        "skins[{s}].inverseBindMatrices (accessors[{a}]): matrix {e} has {} at [{k}], where an affine matrix has {want}",
                        m[k]
                    ));
                }
            }
            Ok(())
        })?;
    }
    // Mesh -> the smallest skin it is drawn with: (joint count, skin, node).
    let mut smallest: HashMap<u64, (usize, usize, usize)> = HashMap::new();
    for (n, node) in array(root, "nodes").iter().enumerate() {
        let (Some(mesh), Some(s)) = (uint(node, "mesh"), uint(node, "skin")) else { continue };
        let Some(skin) = item(root, "skins", Some(s)) else { continue };
        let joints = array(skin, "joints").len();
        let entry = smallest.entry(mesh).or_insert((joints, s as usize, n));
        if joints < entry.0 {
            *entry = (joints, s as usize, n);
        }
    }
    let mut meshes: Vec<_> = smallest.into_iter().collect();
    meshes.sort_unstable();
    for (m, (joints, s, n)) in meshes {
        let Some(mesh) = item(root, "meshes", Some(m)) else { continue };
        for (p, prim) in array(mesh, "primitives").iter().enumerate() {
            let path = format!("meshes[{m}].primitives[{p}]");
            let mut sets = Vec::new();
            for k in 0.. {
                let attribute = |name: &str| prim.pointer(&format!("/attributes/{name}_{k}")).and_then(as_uint);
                let (Some(ja), Some(wa)) = (attribute("JOINTS"), attribute("WEIGHTS")) else { break };
                let (Some((_, jd)), Some((_, wd))) = (reader.named(Some(ja))?, reader.named(Some(wa))?) else { break };
                if jd.components() != 4 || wd.components() != 4 || jd.count != wd.count {
                    break;
                }
                sets.push((k, ja, jd, wd));
            }
            let vertices = sets.first().map_or(0, |s| s.2.count);
            let (mut j, mut w) = ([0f64; 16], [0f64; 16]);
            let mut used = Vec::with_capacity(16);
            for v in 0..vertices {
                used.clear();
                let (mut sum, mut tolerance) = (0f32, 0f64);
                for (k, ja, jd, wd) in &sets {
                    if jd.element(v, &mut j).is_none() || wd.element(v, &mut w).is_none() {
                        return Ok(());
                    }
                    for c in 0..4 {
                        if j[c] >= joints as f64 {
                            return Err(format!(
                                "{path}.attributes.JOINTS_{k} (accessors[{ja}]): vertex {v} names joint {}, but skins[{s}], which nodes[{n}] draws it with, has {joints}",
                                j[c]
                            ));
                        }
                        let weight = wd.value(w[c]);
                        if weight == 0.0 {
                            continue;
                        }
                        if used.contains(&j[c]) {
                            return Err(format!("{path}: vertex {v} lists joint {} twice with non-zero weights", j[c]));
                        }
                        used.push(j[c]);
                        if weight < 0.0 {
                            return Err(format!(
                                "{path}.attributes.WEIGHTS_{k}: vertex {v} has a negative weight {weight}"
                            ));
                        }
                        sum = (sum as f64 + weight) as f32;
                        tolerance += WEIGHT_SUM_TOLERANCE_PER_WEIGHT;
                    }
                }
                if (sum as f64 - 1.0).abs() > tolerance {
                    return Err(format!("{path}: the weights of vertex {v} sum to {sum}, not 1"));
                }
            }
        }
    }
    Ok(())
}
