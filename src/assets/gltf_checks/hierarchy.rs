//! Nodes and scenes: the node hierarchy a forest (one parent each, no cycles), matrices that
//! decompose into TRS, unit rotations, and scenes that list roots once each.

use serde_json::Value;

use super::json::{array, as_uint};

/// The node hierarchy once `check_nodes` has found it a forest: each node's root, and when a
/// depth-first walk enters and leaves it, so that "is an ancestor of" takes no walk up a
/// chain (a long chain would make per-node walks quadratic).
pub(super) struct Forest {
    pub(super) root: Vec<usize>,
    enter: Vec<usize>,
    leave: Vec<usize>,
}

impl Forest {
    pub(super) fn new(nodes: &[Value]) -> Forest {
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

    pub(super) fn is_ancestor_or_self(&self, a: usize, b: usize) -> bool {
        self.enter[a] <= self.enter[b] && self.leave[b] <= self.leave[a]
    }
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

pub(super) fn check_nodes(nodes: &[Value]) -> Result<(), String> {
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
            if (len2.sqrt() - 1.0).abs() > super::data::UNIT_QUATERNION_TOLERANCE {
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
                                            // Walks up from `start` while nodes are in state `from`, putting them in state `to`;
                                            // returns the node it stopped at.
    let walk = |state: &mut [u8], start: usize, from: u8, to: u8| {
        let mut n = start;
        while state[n] == from {
            state[n] = to;
            match parent[n] {
                Some(p) => n = p,
                None => break,
            }
        }
        n
    };
    for start in 0..nodes.len() {
        let n = walk(&mut state, start, 0, 1);
        if state[n] == 1 && parent[n].is_some() {
            return Err(format!("nodes[{n}] is part of a cycle"));
        }
        walk(&mut state, start, 1, 2);
    }
    Ok(())
}

pub(super) fn check_scenes(scenes: Option<&Value>, nodes: &[Value]) -> Result<(), String> {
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
