//! Skins: joints listed once with one common root, a skeleton that is their ancestor, inverse
//! bind matrices, and skinned nodes drawn in the same scenes as their joints.

use serde_json::Value;

use super::hierarchy::Forest;
use super::json::{array, as_uint, format, item, uint, view_of};

/// Each skin's joints: not empty, none twice, one common root; then its inverse bind matrices.
pub(super) fn check(root: &Value, forest: &Forest) -> Result<(), String> {
    if let Some(skins) = root.get("skins").and_then(Value::as_array) {
        for (i, s) in skins.iter().enumerate() {
            if s.get("joints").and_then(Value::as_array).is_some_and(|j| j.is_empty()) {
                return Err(format!("skins[{i}].joints is empty"));
            }
            let mut seen = std::collections::HashSet::new();
            if let Some(j) = array(s, "joints").iter().find(|j| !seen.insert(as_uint(j))) {
                return Err(format!("skins[{i}].joints lists node {j} twice"));
            }
        }
        check_skin_roots(skins, forest)?;
        check_inverse_bind_matrices(root)?;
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

/// A node with a skinned mesh and its skin's joints are in the same scene. Scenes list roots
/// (`check_scenes`), so a node is in a scene when its root is; a skin's joints share one root
/// (`check_skin_roots`).
pub(super) fn check_skins_in_scenes(root: &Value, nodes: &[Value], forest: &Forest) -> Result<(), String> {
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
