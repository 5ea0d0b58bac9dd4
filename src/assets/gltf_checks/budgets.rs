//! What a file may ask for without holding it (zeros, declared buffer lengths, joints),
//! against the budgets of `gltf_io.rs`, before anything is allocated for it.

use serde_json::Value;

use super::json::{array, element_layout, uint};

/// What a file may ask for without holding it, against the budgets of `gltf_io.rs`: zeros
/// for accessors without a bufferView and for buffers without a uri (outside the GLB binary
/// chunk, `glb_bin`), and the buffers' declared lengths. Run on the JSON before anything is
/// allocated for them.
pub fn check_budgets(root: &Value, glb_bin: bool) -> Result<(), String> {
    use crate::assets::gltf_io::{human, MAX_BUFFER_BYTES, MAX_ZERO_BYTES};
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
        if joints > crate::assets::gltf_io::MAX_JOINTS {
            return Err(format!(
                "skins[{i}].joints: the skins list more than {} joints in all",
                crate::assets::gltf_io::MAX_JOINTS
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
