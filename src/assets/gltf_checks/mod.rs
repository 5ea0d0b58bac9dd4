//! Checks from the glTF 2.0 specification that the `gltf` crate does not make, run on the
//! JSON before it is parsed (`data` runs on the accessors' data once the buffers are read).
//! Each returns the first problem as a sentence with a JSON path.

pub mod data;
pub mod extensions;
mod schema;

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
    check_nodes(nodes)?;
    let forest = Forest::new(nodes);
    check_scenes(obj.get("scenes"), nodes)?;
    check_cameras(obj.get("cameras"))?;
    check_buffers(root)?;
    check_buffer_views(obj)?;
    check_accessors(root)?;
    check_buffer_view_usage(root)?;
    check_meshes(root)?;
    check_node_meshes(root)?;
    check_animations(root)?;
    if let Some(skins) = obj.get("skins").and_then(Value::as_array) {
        for (i, s) in skins.iter().enumerate() {
            if s.get("joints").and_then(Value::as_array).is_some_and(|j| j.is_empty()) {
                return Err(format!("skins[{i}].joints is empty"));
            }
            let mut seen = std::collections::HashSet::new();
            if let Some(j) = array(s, "joints").iter().find(|j| !seen.insert(as_uint(j))) {
                return Err(format!("skins[{i}].joints lists node {j} twice"));
            }
        }
        check_skin_roots(skins, &forest)?;
        check_inverse_bind_matrices(root)?;
    }
    for (i, img) in array(root, "images").iter().enumerate() {
        if view_of(root, img).is_some_and(|v| v.get("byteStride").is_some()) {
            return Err(format!("images[{i}]: its bufferView has a byteStride, which image data takes none of"));
        }
    }
    check_skins_in_scenes(root, nodes, &forest)?;
    check_uris(obj)?;
    Ok(())
}

/// In a GLB file, buffer 0 without a uri is the binary chunk, which must then be there.
pub fn check_glb_buffers(root: &Value, has_bin_chunk: bool) -> Result<(), String> {
    let first = array(root, "buffers").first();
    if first.is_some_and(|b| b.get("uri").is_none()) && !has_bin_chunk {
        return Err("buffers[0] has no uri, so it is the GLB binary chunk, which the file lacks".into());
    }
    Ok(())
}

/// What a file may ask for without holding it, against the budgets of `gltf_io.rs`: zeros
/// for accessors without a bufferView and for buffers without a uri (outside the GLB binary
/// chunk, `glb_bin`), and the buffers' declared lengths. Run on the JSON before anything is
/// allocated for them.
pub fn check_budgets(root: &Value, glb_bin: bool) -> Result<(), String> {
    use super::gltf_io::{human, MAX_BUFFER_BYTES, MAX_ZERO_BYTES};
    let (mut zeros, mut held) = (0u64, 0u64);
    for (i, b) in array(root, "buffers").iter().enumerate() {
        let len = uint(b, "byteLength").unwrap_or(0);
        if b.get("uri").is_none() && !(i == 0 && glb_bin) {
            zeros = zeros.saturating_add(len);
            if zeros > MAX_ZERO_BYTES {
                return Err(format!(
                    "buffers[{i}].byteLength {len}: a buffer without uri or data stands for zeros, more than the {} budget for them",
                    human(MAX_ZERO_BYTES)
                ));
            }
        } else {
            held = held.saturating_add(len);
            if held > MAX_BUFFER_BYTES {
                return Err(format!(
                    "buffers[{i}].byteLength {len}: the buffers would take more than the {} budget",
                    human(MAX_BUFFER_BYTES)
                ));
            }
        }
    }
    let mut joints = 0usize;
    for (i, s) in array(root, "skins").iter().enumerate() {
        joints += array(s, "joints").len();
        if joints > super::gltf_io::MAX_JOINTS {
            return Err(format!(
                "skins[{i}].joints: the skins list more than {} joints in all",
                super::gltf_io::MAX_JOINTS
            ));
        }
    }
    for (i, a) in array(root, "accessors").iter().enumerate() {
        let count = uint(a, "count").unwrap_or(0);
        if a.get("bufferView").is_none() {
            // An unknown type or component type (refused by the parser) counts as the largest.
            let element = element_layout(a).map_or(64, |l| l.2);
            zeros = zeros.saturating_add(element.saturating_mul(count));
            if zeros > MAX_ZERO_BYTES {
                return Err(format!(
                    "accessors[{i}].count {count}: an accessor without a bufferView stands for zeros, more than the {} budget for them",
                    human(MAX_ZERO_BYTES)
                ));
            }
        }
    }
    Ok(())
}

/// The array `key` of `v`, or an empty one.
fn array<'a>(v: &'a Value, key: &str) -> &'a [Value] {
    v.get(key).and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[])
}

/// A non-negative integer field (also written as an integral float, `4.0`, which is valid JSON
/// for a glTF integer).
fn uint(v: &Value, key: &str) -> Option<u64> {
    as_uint(v.get(key)?)
}

fn as_uint(n: &Value) -> Option<u64> {
    n.as_u64().or_else(|| n.as_f64().filter(|f| *f >= 0.0 && f.fract() == 0.0 && *f < 9.0e15).map(|f| f as u64))
}

/// The element `index` of the top-level array `key`.
fn item<'a>(root: &'a Value, key: &str, index: Option<u64>) -> Option<&'a Value> {
    array(root, key).get(usize::try_from(index?).ok()?)
}

/// The buffer view an accessor, sparse part or image names.
fn view_of<'a>(root: &'a Value, v: &Value) -> Option<&'a Value> {
    item(root, "bufferViews", uint(v, "bufferView"))
}

/// The columns and rows of an accessor type.
fn shape(kind: &str) -> Option<(u64, u64)> {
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
fn element_layout(a: &Value) -> Option<(u64, u64, u64)> {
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
fn format(a: &Value) -> (&str, u64, bool) {
    (
        a.get("type").and_then(Value::as_str).unwrap_or_default(),
        uint(a, "componentType").unwrap_or(0),
        a.get("normalized").and_then(Value::as_bool).unwrap_or(false),
    )
}

/// Buffers have a byteLength of at least 1.
fn check_buffers(root: &Value) -> Result<(), String> {
    for (i, b) in array(root, "buffers").iter().enumerate() {
        match uint(b, "byteLength") {
            None if b.get("byteLength").is_none() => return Err(format!("buffers[{i}] has no byteLength")),
            Some(0) => return Err(format!("buffers[{i}].byteLength is 0 (it must be at least 1)")),
            _ => {}
        }
    }
    Ok(())
}

/// Accessors: byteOffset only with a bufferView; normalized only for (u)byte and (u)short;
/// offsets aligned to the component size (matrices to 4 bytes); the view's byteStride at least
/// one element; all elements inside the view; sparse parts in range and inside their views.
fn check_accessors(root: &Value) -> Result<(), String> {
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
fn check_buffer_view_usage(root: &Value) -> Result<(), String> {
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

/// Allowed formats of the core vertex attributes, by semantic (without the set index).
fn attribute_format_ok(semantic: &str, (kind, component_type, normalized): (&str, u64, bool)) -> Option<bool> {
    let float = component_type == 5126;
    let unorm = normalized && matches!(component_type, 5121 | 5123);
    Some(match semantic.split('_').next()? {
        "POSITION" | "NORMAL" => kind == "VEC3" && float,
        "TANGENT" => kind == "VEC4" && float,
        "TEXCOORD" => kind == "VEC2" && (float || unorm),
        "COLOR" => matches!(kind, "VEC3" | "VEC4") && (float || unorm),
        "JOINTS" => kind == "VEC4" && !normalized && matches!(component_type, 5121 | 5123),
        "WEIGHTS" => kind == "VEC4" && (float || unorm),
        _ => return None,
    })
}

/// Mesh primitives: attribute accessors of an allowed format, never UNSIGNED_INT, 4-byte
/// aligned, all of one count, POSITION with min and max; as many JOINTS_n as WEIGHTS_n sets;
/// indices as unsigned integer scalars without byteStride; morph targets only for attributes
/// the primitive has, of the same count; every primitive of a mesh with as many morph targets,
/// and the mesh's weights one per target; the texture coordinate sets its material uses.
fn check_meshes(root: &Value) -> Result<(), String> {
    // KHR_mesh_quantization widens the allowed attribute formats (such files are refused by
    // name later, unless supported).
    let quantized = array(root, "extensionsUsed").iter().any(|e| e == "KHR_mesh_quantization");
    let accessor = |a: Option<u64>| item(root, "accessors", a);
    // Buffer views without byteStride that hold vertex attributes, and their accessors.
    let mut packed_views: std::collections::HashMap<u64, u64> = std::collections::HashMap::new();
    let mut material_sets: std::collections::HashMap<u64, Vec<(String, u64)>> = std::collections::HashMap::new();
    for (m, mesh) in array(root, "meshes").iter().enumerate() {
        let primitives = array(mesh, "primitives");
        let target_count = primitives.first().map_or(0, |p| array(p, "targets").len());
        for (p, prim) in primitives.iter().enumerate() {
            let path = format!("meshes[{m}].primitives[{p}]");
            if array(prim, "targets").len() != target_count {
                return Err(format!(
                    "{path} has {} morph targets, primitive 0 has {target_count}",
                    array(prim, "targets").len()
                ));
            }
            let empty = serde_json::Map::new();
            let attributes = prim.get("attributes").and_then(Value::as_object).unwrap_or(&empty);
            let mut vertex_count = None;
            let mut attribute_sets = std::iter::once(("attributes".to_string(), attributes)).chain(
                array(prim, "targets")
                    .iter()
                    .enumerate()
                    .filter_map(|(t, v)| Some((format!("targets[{t}]"), v.as_object()?))),
            );
            attribute_sets.try_for_each(|(set, list)| -> Result<(), String> {
                for (semantic, index) in list {
                    let Some(a) = accessor(as_uint(index)) else {
                        // (The parser would index past its accessors and panic.)
                        return Err(format!("{path}.{set}.{semantic}: accessors[{index}] does not exist"));
                    };
                    let at = format!("{path}.{set}.{semantic} (accessors[{index}])");
                    if set != "attributes" {
                        let Some(base) = attributes.get(semantic) else {
                            return Err(format!("{at}: a morph target for an attribute the primitive does not have"));
                        };
                        if accessor(as_uint(base)).is_some_and(|b| uint(b, "count") != uint(a, "count")) {
                            return Err(format!("{at}: its count differs from the base attribute's"));
                        }
                    } else if *vertex_count.get_or_insert(uint(a, "count")) != uint(a, "count") {
                        return Err(format!("{at}: its count differs from the primitive's other attributes"));
                    }
                    if semantic == "POSITION" && (a.get("min").is_none() || a.get("max").is_none()) {
                        return Err(format!("{at}: a POSITION accessor needs min and max"));
                    }
                    let fmt = format(a);
                    let ok = if set == "attributes" {
                        attribute_format_ok(semantic, fmt)
                    } else {
                        // Morph targets displace positions, normals and tangents as float VEC3.
                        matches!(semantic.as_str(), "POSITION" | "NORMAL" | "TANGENT")
                            .then_some(fmt.0 == "VEC3" && fmt.1 == 5126)
                    };
                    if !quantized && ok == Some(false) {
                        return Err(format!("{at}: format {}/{} is not allowed for {semantic}", fmt.0, fmt.1));
                    }
                    if fmt.1 == 5125 {
                        return Err(format!("{at}: vertex attributes cannot be UNSIGNED_INT"));
                    }
                    let view = view_of(root, a);
                    let length = element_layout(a).map_or(0, |l| l.1);
                    let packed = view.is_some_and(|v| v.get("byteStride").is_none());
                    if !uint(a, "byteOffset").unwrap_or(0).is_multiple_of(4) || (packed && !length.is_multiple_of(4)) {
                        return Err(format!("{at}: vertex attribute data is not aligned to 4 bytes"));
                    }
                    if let (true, Some(v), Some(i)) = (packed, uint(a, "bufferView"), as_uint(index)) {
                        if *packed_views.entry(v).or_insert(i) != i {
                            return Err(format!(
                                "{at}: bufferViews[{v}] holds two or more vertex accessors, so it needs a byteStride"
                            ));
                        }
                    }
                }
                Ok(())
            })?;
            let sets = |prefix: &str| attributes.keys().filter(|k| k.starts_with(prefix)).count();
            if sets("JOINTS_") != sets("WEIGHTS_") {
                return Err(format!(
                    "{path} has {} JOINTS_n but {} WEIGHTS_n attributes",
                    sets("JOINTS_"),
                    sets("WEIGHTS_")
                ));
            }
            if let Some(indices) = accessor(uint(prim, "indices")) {
                let (kind, component_type, _) = format(indices);
                if kind != "SCALAR" || !matches!(component_type, 5121 | 5123 | 5125) {
                    return Err(format!(
                        "{path}.indices: format {kind}/{component_type} is not an unsigned byte, short or int scalar"
                    ));
                }
                if view_of(root, indices).is_some_and(|v| v.get("byteStride").is_some()) {
                    return Err(format!("{path}.indices: its bufferView has a byteStride, which indices take none of"));
                }
            }
            if let Some(index) = uint(prim, "material").filter(|m| item(root, "materials", Some(*m)).is_some()) {
                // Once per material: primitives times material size would be quadratic.
                let sets = material_sets.entry(index).or_insert_with(|| {
                    item(root, "materials", Some(index))
                        .map(|m| texture_coordinate_sets(m, String::new()))
                        .unwrap_or_default()
                });
                for (texture, set) in sets.iter() {
                    let (texture, set) = (texture.as_str(), *set);
                    // (A set number beyond the attribute count cannot be there: no long loop.)
                    let present = set < attributes.len() as u64
                        && (0..=set).all(|n| attributes.contains_key(&format!("TEXCOORD_{n}")));
                    if !present {
                        return Err(format!(
                            "{path}: its material's {texture} reads TEXCOORD_{set}, which the primitive does not have"
                        ));
                    }
                }
            }
        }
        if let Some(weights) = mesh.get("weights").and_then(Value::as_array) {
            if weights.len() != target_count {
                return Err(format!(
                    "meshes[{m}].weights has {} entries for {target_count} morph targets",
                    weights.len()
                ));
            }
        }
    }
    Ok(())
}

/// The texture references of a material (any `...Texture` object with an `index`, core or in an
/// extension) and the texture coordinate set each reads (KHR_texture_transform may override it).
fn texture_coordinate_sets(v: &Value, path: String) -> Vec<(String, u64)> {
    let mut out = Vec::new();
    let Some(obj) = v.as_object() else { return out };
    for (key, child) in obj.iter().filter(|(k, _)| *k != "extras") {
        let here = if path.is_empty() { key.clone() } else { format!("{path}.{key}") };
        if key.ends_with("Texture") && child.get("index").is_some() {
            let transform = child.get("extensions").and_then(|e| e.get("KHR_texture_transform"));
            let set = transform.and_then(|t| uint(t, "texCoord")).or_else(|| uint(child, "texCoord")).unwrap_or(0);
            out.push((here, set));
        } else if child.is_object() {
            out.extend(texture_coordinate_sets(child, here));
        }
    }
    out
}

/// A node's skin needs a mesh with joints; its weights, one per morph target of its mesh.
fn check_node_meshes(root: &Value) -> Result<(), String> {
    let skinned = |p: &Value| {
        p.get("attributes").and_then(Value::as_object).is_some_and(|a| a.keys().any(|k| k.starts_with("JOINTS_")))
    };
    // Once per mesh: nodes times primitives would be quadratic.
    let mesh_skinned: Vec<bool> =
        array(root, "meshes").iter().map(|m| array(m, "primitives").iter().any(skinned)).collect();
    for (i, n) in array(root, "nodes").iter().enumerate() {
        let Some(mesh) = item(root, "meshes", uint(n, "mesh")) else { continue };
        let primitives = array(mesh, "primitives");
        let has_joints = uint(n, "mesh").and_then(|m| mesh_skinned.get(m as usize)).copied().unwrap_or(false);
        if n.get("skin").is_some() && !has_joints {
            return Err(format!("nodes[{i}] has a skin, but its mesh has no JOINTS_n attributes"));
        }
        if let Some(weights) = n.get("weights").and_then(Value::as_array) {
            let targets = primitives.first().map_or(0, |p| array(p, "targets").len());
            if weights.len() != targets {
                return Err(format!("nodes[{i}].weights has {} entries for {targets} morph targets", weights.len()));
            }
        }
    }
    Ok(())
}

/// Animations: sampler inputs are float scalars with min and max (two keyframes at least for
/// CUBICSPLINE); sampler accessors' views take no byteStride; outputs have the format and count
/// their channel's path needs; a channel does not animate TRS of a node with a matrix, nor the
/// weights of a node without morph targets; no two channels share a target.
fn check_animations(root: &Value) -> Result<(), String> {
    let accessor = |a: Option<u64>| item(root, "accessors", a);
    for (n, anim) in array(root, "animations").iter().enumerate() {
        let samplers = array(anim, "samplers");
        for (s, sampler) in samplers.iter().enumerate() {
            let path = format!("animations[{n}].samplers[{s}]");
            for key in ["input", "output"] {
                let view = accessor(uint(sampler, key)).and_then(|a| view_of(root, a));
                if view.is_some_and(|v| v.get("byteStride").is_some()) {
                    return Err(format!("{path}.{key}: its bufferView has a byteStride, which keyframes take none of"));
                }
            }
            let Some(input) = accessor(uint(sampler, "input")) else { continue };
            let (kind, component_type, _) = format(input);
            if kind != "SCALAR" || component_type != 5126 {
                return Err(format!("{path}.input: format {kind}/{component_type} is not a float scalar"));
            }
            if input.get("min").is_none() || input.get("max").is_none() {
                return Err(format!("{path}.input: an animation input accessor needs min and max"));
            }
            let cubic = sampler.get("interpolation").and_then(Value::as_str) == Some("CUBICSPLINE");
            if cubic && uint(input, "count").is_some_and(|c| c < 2) {
                return Err(format!("{path}: CUBICSPLINE needs at least two keyframes"));
            }
        }
        let mut targets = std::collections::HashSet::new();
        for (c, channel) in array(anim, "channels").iter().enumerate() {
            let path = format!("animations[{n}].channels[{c}]");
            let target = channel.get("target").unwrap_or(&Value::Null);
            let what = target.get("path").and_then(Value::as_str).unwrap_or_default();
            let Some(node_index) = uint(target, "node") else { continue };
            if !targets.insert((node_index, what)) {
                return Err(format!("{path}: another channel already targets node {node_index} {what}"));
            }
            let node = item(root, "nodes", Some(node_index));
            if node.is_none() {
                return Err(format!("{path}.target.node {node_index} does not exist"));
            }
            if uint(channel, "sampler").is_none_or(|s| s as usize >= samplers.len()) {
                return Err(format!("{path}.sampler does not exist"));
            }
            let morph_targets = node
                .and_then(|n| item(root, "meshes", uint(n, "mesh")))
                .and_then(|m| array(m, "primitives").first())
                .map_or(0, |p| array(p, "targets").len());
            match what {
                "translation" | "rotation" | "scale" if node.is_some_and(|n| n.get("matrix").is_some()) => {
                    return Err(format!("{path} animates {what} of node {node_index}, which has a matrix"));
                }
                "weights" if morph_targets == 0 => {
                    return Err(format!(
                        "{path} animates weights of node {node_index}, whose mesh has no morph targets"
                    ));
                }
                "translation" | "rotation" | "scale" | "weights" => {}
                // A path glTF does not define: the channel is ignored (gltf_prepass.rs).
                _ => continue,
            }
            let Some(sampler) = samplers.get(uint(channel, "sampler").unwrap_or(u64::MAX) as usize) else { continue };
            let (Some(input), Some(output)) = (accessor(uint(sampler, "input")), accessor(uint(sampler, "output")))
            else {
                continue;
            };
            let (kind, component_type, normalized) = format(output);
            let float = component_type == 5126;
            let snorm = normalized && matches!(component_type, 5120..=5123);
            let ok = match what {
                "translation" | "scale" => kind == "VEC3" && float,
                "rotation" => kind == "VEC4" && (float || snorm),
                "weights" => kind == "SCALAR" && (float || snorm),
                _ => true,
            };
            if !ok {
                return Err(format!("{path}: output format {kind}/{component_type} is not allowed for {what}"));
            }
            let cubic = sampler.get("interpolation").and_then(Value::as_str) == Some("CUBICSPLINE");
            let per_key = if cubic { 3 } else { 1 } * if what == "weights" { morph_targets as u64 } else { 1 };
            if let (Some(keys), Some(values)) = (uint(input, "count"), uint(output, "count")) {
                let needed = keys.saturating_mul(per_key);
                if per_key > 0 && needed != values {
                    return Err(format!(
                        "{path}: {keys} keyframes need {needed} output values, the accessor has {values}"
                    ));
                }
            }
        }
    }
    Ok(())
}

/// A skin's inverse bind matrices: float MAT4, at least one per joint, in a view without
/// byteStride.
fn check_inverse_bind_matrices(root: &Value) -> Result<(), String> {
    for (i, s) in array(root, "skins").iter().enumerate() {
        let Some(a) = item(root, "accessors", uint(s, "inverseBindMatrices")) else { continue };
        let (kind, component_type, _) = format(a);
        if kind != "MAT4" || component_type != 5126 {
            return Err(format!("skins[{i}].inverseBindMatrices: format {kind}/{component_type} is not a float MAT4"));
        }
        let joints = array(s, "joints").len() as u64;
        if uint(a, "count").is_some_and(|c| c < joints) {
            return Err(format!("skins[{i}].inverseBindMatrices has fewer matrices than the skin's {joints} joints"));
        }
        if view_of(root, a).is_some_and(|v| v.get("byteStride").is_some()) {
            return Err(format!(
                "skins[{i}].inverseBindMatrices: its bufferView has a byteStride, which matrices take none of"
            ));
        }
    }
    Ok(())
}

/// A skin's joints share one root, and its `skeleton` (if given) is an ancestor of, or one
/// of, every joint.
fn check_skin_roots(skins: &[Value], forest: &Forest) -> Result<(), String> {
    for (i, s) in skins.iter().enumerate() {
        let joints: Vec<usize> = array(s, "joints")
            .iter()
            .filter_map(as_uint)
            .map(|j| j as usize)
            .filter(|j| *j < forest.root.len())
            .collect();
        let roots: std::collections::HashSet<usize> = joints.iter().map(|j| forest.root[*j]).collect();
        if roots.len() > 1 {
            return Err(format!("skins[{i}]: its joints have no common root"));
        }
        if let Some(skeleton) = uint(s, "skeleton").map(|k| k as usize).filter(|k| *k < forest.root.len()) {
            if joints.iter().any(|j| !forest.is_ancestor_or_self(skeleton, *j)) {
                return Err(format!("skins[{i}].skeleton (node {skeleton}) is not a common root of its joints"));
            }
        }
    }
    Ok(())
}

/// The node hierarchy once `check_nodes` has found it a forest: each node's root, and when a
/// depth-first walk enters and leaves it, so that "is an ancestor of" takes no walk up a
/// chain (a long chain would make per-node walks quadratic).
struct Forest {
    root: Vec<usize>,
    enter: Vec<usize>,
    leave: Vec<usize>,
}

impl Forest {
    fn new(nodes: &[Value]) -> Forest {
        let n = nodes.len();
        let children: Vec<Vec<usize>> = nodes
            .iter()
            .map(|node| {
                array(node, "children").iter().filter_map(as_uint).map(|c| c as usize).filter(|c| *c < n).collect()
            })
            .collect();
        let mut has_parent = vec![false; n];
        for c in children.iter().flatten() {
            has_parent[*c] = true;
        }
        let (mut root, mut enter, mut leave) = (vec![usize::MAX; n], vec![0; n], vec![0; n]);
        let mut clock = 0;
        for r in (0..n).filter(|i| !has_parent[*i]) {
            root[r] = r;
            enter[r] = clock;
            clock += 1;
            let mut stack = vec![(r, 0usize)];
            while let Some(&(v, k)) = stack.last() {
                if let Some(&c) = children[v].get(k) {
                    if let Some(top) = stack.last_mut() {
                        top.1 += 1;
                    }
                    root[c] = r;
                    enter[c] = clock;
                    clock += 1;
                    stack.push((c, 0));
                } else {
                    leave[v] = clock;
                    clock += 1;
                    stack.pop();
                }
            }
        }
        Forest { root, enter, leave }
    }

    fn is_ancestor_or_self(&self, a: usize, b: usize) -> bool {
        self.enter[a] <= self.enter[b] && self.leave[b] <= self.leave[a]
    }
}

/// Data URIs of buffers and images: well formed, of an allowed media type, long enough, and
/// (for images) holding the format they declare; other URIs need a path.
fn check_uris(obj: &serde_json::Map<String, Value>) -> Result<(), String> {
    use super::gltf_prepass::parse_data_uri;
    let list = |k: &str| obj.get(k).and_then(Value::as_array).map(Vec::as_slice).unwrap_or(&[]);
    for (i, b) in list("buffers").iter().enumerate() {
        let Some(uri) = b.get("uri").and_then(Value::as_str) else { continue };
        if let Some((mime, data)) = parse_data_uri(uri) {
            if mime != "application/octet-stream" && mime != "application/gltf-buffer" {
                return Err(format!("buffers[{i}]: data URI media type '{mime}' is not application/octet-stream or application/gltf-buffer"));
            }
            let data = data.map_err(|_| format!("buffers[{i}]: data URI is not valid base64"))?;
            let declared = b.get("byteLength").and_then(Value::as_u64).unwrap_or(0);
            if (data.len() as u64) < declared {
                return Err(format!("buffers[{i}]: data URI holds {} bytes, byteLength says {declared}", data.len()));
            }
        } else {
            check_relative_uri(uri).map_err(|m| format!("buffers[{i}]: {m}"))?;
        }
    }
    // WebP is allowed where EXT_texture_webp is declared (`extensions.rs` checks that).
    let webp = list("extensionsUsed").iter().any(|e| e == "EXT_texture_webp");
    let allowed = |m: &str| m == "image/png" || m == "image/jpeg" || (webp && m == "image/webp");
    for (i, img) in list("images").iter().enumerate() {
        // Another declared type is valid (the validator warns); a texture may not use it
        // (`extensions.rs`), and it is drawn untextured.
        let declared = img.get("mimeType").and_then(Value::as_str);
        let Some(uri) = img.get("uri").and_then(Value::as_str) else { continue };
        if let Some((mime, data)) = parse_data_uri(uri) {
            if !allowed(mime) {
                return Err(format!("images[{i}]: data URI media type '{mime}' is not image/png or image/jpeg"));
            }
            let data = data.map_err(|_| format!("images[{i}]: data URI is not valid base64"))?;
            let actual = if data.starts_with(b"\x89PNG") {
                Some("image/png")
            } else if data.starts_with(&[0xff, 0xd8, 0xff]) {
                Some("image/jpeg")
            } else {
                None
            };
            if let Some(actual) = actual {
                if actual != mime || declared.is_some_and(|d| d != actual) {
                    return Err(format!(
                        "images[{i}] holds {actual} data but is declared as {}",
                        declared.unwrap_or(mime)
                    ));
                }
            }
        } else {
            check_relative_uri(uri).map_err(|m| format!("images[{i}]: {m}"))?;
        }
    }
    Ok(())
}

/// A URI that is not a data URI must be a relative path (RFC 3986 reference without a scheme).
fn check_relative_uri(uri: &str) -> Result<(), String> {
    if uri.is_empty() {
        return Err("empty URI".into());
    }
    if let Some((scheme, _)) = uri.split_once(':') {
        // A colon before any slash starts a scheme; an empty or odd one is malformed.
        if !scheme.contains('/') {
            if scheme.is_empty() || !scheme.chars().all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)) {
                return Err(format!("invalid URI '{uri}'"));
            }
            return Err(format!("URI '{uri}' is not a relative path (scheme '{scheme}' is not supported)"));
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

/// Whether a column-major matrix is translation * rotation * scale, as the validator judges
/// it: last row (0, 0, 0, 1), non-zero determinant, and the matrix rebuilt from its
/// decomposition of the same norm (largest column sum of magnitudes) within 5e-5. The
/// arithmetic is the validator's: double precision, rounded to single where it stores.
fn matrix_is_trs(m32: &[f32; 16]) -> bool {
    let f = |x: f64| x as f32 as f64;
    let m: Vec<f64> = m32.iter().map(|x| *x as f64).collect();
    if m[3] != 0.0 || m[7] != 0.0 || m[11] != 0.0 || m[15] != 1.0 {
        return false;
    }
    let det = glam::DMat4::from_cols_slice(&m).determinant();
    if det == 0.0 {
        return false;
    }
    let length = |c: usize| (m[c] * m[c] + m[c + 1] * m[c + 1] + m[c + 2] * m[c + 2]).sqrt();
    let mut scale = [length(0), length(4), length(8)];
    if det < 0.0 {
        scale[0] = -scale[0];
    }
    // The rotation part, stored in single precision, and its quaternion.
    let inverse = scale.map(|s| 1.0 / s);
    let r = |row: usize, col: usize| f(m[col * 4 + row] * inverse[col]);
    let trace = r(0, 0) + r(1, 1) + r(2, 2);
    let q = if trace > 0.0 {
        let s = (trace + 1.0).sqrt();
        let t = 0.5 / s;
        [(r(2, 1) - r(1, 2)) * t, (r(0, 2) - r(2, 0)) * t, (r(1, 0) - r(0, 1)) * t, s * 0.5]
    } else {
        let i = if r(0, 0) < r(1, 1) {
            if r(1, 1) < r(2, 2) {
                2
            } else {
                1
            }
        } else if r(0, 0) < r(2, 2) {
            2
        } else {
            0
        };
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        let s = (r(i, i) - r(j, j) - r(k, k) + 1.0).sqrt();
        let t = 0.5 / s;
        let mut q = [0.0f64; 4];
        q[i] = s * 0.5;
        q[3] = (r(k, j) - r(j, k)) * t;
        q[j] = (r(j, i) + r(i, j)) * t;
        q[k] = (r(k, i) + r(i, k)) * t;
        q
    };
    let [x, y, z, w] = q.map(f);
    let (x2, y2, z2) = (x + x, y + y, z + z);
    let (xx, xy, xz, yy, yz, zz) = (x * x2, x * y2, x * z2, y * y2, y * z2, z * z2);
    let (wx, wy, wz) = (w * x2, w * y2, w * z2);
    let rotation =
        [[1.0 - (yy + zz), xy + wz, xz - wy], [xy - wz, 1.0 - (xx + zz), yz + wx], [xz + wy, yz - wx, 1.0 - (xx + yy)]];
    let mut rebuilt = [0.0f64; 16];
    for c in 0..3 {
        for row in 0..3 {
            rebuilt[c * 4 + row] = f(f(rotation[c][row]) * f(scale[c]));
        }
    }
    rebuilt[12..15].copy_from_slice(&m[12..15]);
    rebuilt[15] = 1.0;
    let norm = |a: &[f64]| (0..4).map(|c| a[c * 4..c * 4 + 4].iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    (norm(&rebuilt) - norm(&m)).abs() < 5e-5
}

fn check_nodes(nodes: &[Value]) -> Result<(), String> {
    let mut parent: Vec<Option<usize>> = vec![None; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        let has = |k: &str| n.get(k).is_some();
        if has("matrix") && (has("translation") || has("rotation") || has("scale")) {
            return Err(format!("nodes[{i}] has both a matrix and translation/rotation/scale"));
        }
        if let Some(m) = n.get("matrix").and_then(Value::as_array) {
            let m: Vec<f32> = m.iter().filter_map(Value::as_f64).map(|x| x as f32).collect();
            if let Ok(m) = <[f32; 16]>::try_from(m) {
                if !matrix_is_trs(&m) {
                    return Err(format!("nodes[{i}].matrix is not decomposable into translation, rotation and scale"));
                }
            }
        }
        if let Some(q) = n.get("rotation").and_then(Value::as_array) {
            // Single-precision components, as the validator reads them.
            let len2: f64 = q.iter().filter_map(Value::as_f64).map(|x| (x as f32 as f64).powi(2)).sum();
            if (len2.sqrt() - 1.0).abs() > data::UNIT_QUATERNION_TOLERANCE {
                return Err(format!("nodes[{i}].rotation has length {}, not a unit quaternion", len2.sqrt()));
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
            for c in children {
                // Every spelling of an index (`1`, `1.0`) counts; anything else is no index.
                let Some(c) = as_uint(c).and_then(|c| usize::try_from(c).ok()) else {
                    return Err(format!("nodes[{i}].children holds {c}, which is not a node index"));
                };
                if c == i || c >= nodes.len() {
                    return Err(format!("nodes[{i}].children names node {c}, which it cannot be"));
                }
                if parent[c].replace(i).is_some() {
                    return Err(format!("nodes[{c}] has more than one parent"));
                }
            }
        }
    }
    // With at most one parent each, a cycle is a walk up that comes back to itself. Each
    // node is walked through once: a walk stops at a node an earlier walk has cleared.
    let mut state = vec![0u8; nodes.len()]; // 0 unseen, 1 on this walk, 2 leads to a root
    for start in 0..nodes.len() {
        let mut n = start;
        while state[n] == 0 {
            state[n] = 1;
            match parent[n] {
                Some(p) => n = p,
                None => break,
            }
        }
        if state[n] == 1 && parent[n].is_some() {
            return Err(format!("nodes[{n}] is part of a cycle"));
        }
        let mut m = start;
        while state[m] == 1 {
            state[m] = 2;
            match parent[m] {
                Some(p) => m = p,
                None => break,
            }
        }
    }
    Ok(())
}

/// A node with a skinned mesh and its skin's joints are in the same scene. Scenes list roots
/// (`check_scenes`), so a node is in a scene when its root is; a skin's joints share one root
/// (`check_skin_roots`).
fn check_skins_in_scenes(root: &Value, nodes: &[Value], forest: &Forest) -> Result<(), String> {
    use std::collections::{HashMap, HashSet};
    let joint_root: Vec<Option<(usize, usize)>> = array(root, "skins")
        .iter()
        .map(|s| array(s, "joints").iter().filter_map(as_uint).map(|j| j as usize).find(|j| *j < nodes.len()))
        .map(|j| j.map(|j| (forest.root[j], j)))
        .collect();
    // Root of a skinned node -> the roots its joints need beside it, with a node and joint
    // to name.
    let mut needs: HashMap<usize, HashMap<usize, (usize, usize)>> = HashMap::new();
    for (n, node) in nodes.iter().enumerate() {
        let Some(Some((rj, j))) = uint(node, "skin").and_then(|s| joint_root.get(s as usize)) else { continue };
        if forest.root[n] != *rj {
            needs.entry(forest.root[n]).or_default().entry(*rj).or_insert((n, *j));
        }
    }
    if needs.is_empty() {
        return Ok(());
    }
    // Bounded work even for pathological files (many scenes times many skinned roots).
    let mut work = 0usize;
    for (i, s) in array(root, "scenes").iter().enumerate() {
        let listed: HashSet<usize> = array(s, "nodes").iter().filter_map(as_uint).map(|n| n as usize).collect();
        for rn in &listed {
            for (rj, (n, j)) in needs.get(rn).into_iter().flatten() {
                work += 1;
                if work > 10_000_000 {
                    return Err(format!("scenes[{i}]: too many skinned nodes across too many scenes to check"));
                }
                if !listed.contains(rj) {
                    return Err(format!("scenes[{i}] draws node {n} with a skin whose joint {j} is not in the scene"));
                }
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
            // Listed twice, a root's whole tree would be drawn twice.
            let mut seen = std::collections::HashSet::new();
            if let Some(n) = list.iter().find(|n| !seen.insert(as_uint(n))) {
                return Err(format!("scenes[{i}].nodes lists node {n} twice"));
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
