//! Animations: sampler inputs and outputs of the formats and counts their channels need, and
//! channels whose targets can be animated.

use serde_json::Value;

use super::json::{array, format, item, uint, view_of};

/// Animations: sampler inputs are float scalars with min and max (two keyframes at least for
/// CUBICSPLINE); sampler accessors' views take no byteStride; outputs have the format and count
/// their channel's path needs; a channel does not animate TRS of a node with a matrix, nor the
/// weights of a node without morph targets; no two channels share a target.
pub(super) fn check_animations(root: &Value) -> Result<(), String> {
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
