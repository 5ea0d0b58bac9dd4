//! Meshes and the nodes that draw them: attribute and index formats, counts and alignment,
//! morph targets, the UV sets materials read, skins and weights on nodes.

use serde_json::Value;

use super::json::{array, as_uint, element_layout, format, item, uint, view_of};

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
pub(super) fn check_meshes(root: &Value) -> Result<(), String> {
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
pub(super) fn check_node_meshes(root: &Value) -> Result<(), String> {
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
