//! Skinning and node animation through the real pipeline: a box bound to a moving joint moves
//! by the joint's translation, a box weighted half to it moves half as far, an animated
//! unskinned node moves its mesh, and the same animation time renders the same image.

mod common;

use common::{assert_no_validation_messages, small_render};
use serde_json::json;
use yamidama::app::headless::render;
use yamidama::content::gltf_writer::{AnimChannel, AnimValues, GltfWriter, MaterialDesc, PrimitiveData};
use yamidama::content::shapes::add_aabb;

const SIZE: u32 = 64;

/// A file with a root joint and a `bone` child; clip "slide" moves `bone` from x = 0 to x = 2
/// over one second (playback loops). The upper box (y 1..2) follows `bone` fully; the lower box (y -2..-1) has
/// half its weight on `bone` and half on the root. With `skinned` false the two boxes are an
/// ordinary mesh on the `bone` node instead.
fn write_model(dir: &std::path::Path, skinned: bool) -> std::path::PathBuf {
    let mut w = GltfWriter::new();
    let mat = w.material(&MaterialDesc::plain("white", [0.8; 3], 0.0, 0.8));
    let mut upper = PrimitiveData::default();
    add_aabb(&mut upper, glam::Vec3::new(-0.5, 1.0, -0.5), glam::Vec3::new(0.5, 2.0, 0.5), 1.0);
    let mut lower = PrimitiveData::default();
    add_aabb(&mut lower, glam::Vec3::new(-0.5, -2.0, -0.5), glam::Vec3::new(0.5, -1.0, 0.5), 1.0);
    if skinned {
        upper.joints = vec![[1, 0, 0, 0]; upper.positions.len()];
        upper.weights = vec![[1.0, 0.0, 0.0, 0.0]; upper.positions.len()];
        lower.joints = vec![[1, 0, 0, 0]; lower.positions.len()];
        lower.weights = vec![[0.5, 0.5, 0.0, 0.0]; lower.positions.len()];
    }
    let mesh = w.mesh("boxes", &[(&upper, mat), (&lower, mat)]);
    let root = w.node(json!({ "name": "root" }));
    let bone =
        if skinned { w.node(json!({ "name": "bone" })) } else { w.node(json!({ "name": "bone", "mesh": mesh })) };
    w.set_children(root, &[bone]);
    let mut roots = vec![root];
    if skinned {
        let identity = glam::Mat4::IDENTITY.to_cols_array();
        let skin = w.skin("skin", &[root, bone], &[identity, identity], root);
        roots.push(w.node(json!({ "name": "skinned boxes", "mesh": mesh, "skin": skin })));
    }
    w.animation(
        "slide",
        &[AnimChannel {
            node: bone,
            times: vec![0.0, 1.0],
            values: AnimValues::Translation(vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]),
        }],
    );
    let path = dir.join(if skinned { "skinned.glb" } else { "animated.glb" });
    std::fs::write(&path, w.finish("test", &roots)).unwrap();
    path
}

/// Mean x (pixels) of the covered pixels in the upper and lower halves of the image.
fn centroids(path: &std::path::Path, t: f32) -> (f32, f32, yamidama::render::stats::Stats, Vec<u8>) {
    let mut args = small_render(SIZE, SIZE);
    args.scene = Some(path.to_str().unwrap().to_string());
    args.settings.camera = Some(([0.0, 0.0, 8.0], [0.0, 0.0, 0.0]));
    args.settings.anim_time = Some(t);
    let out = render(&args, &["depth"]).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    let depth = &out.targets[0].1;
    let mut sums = [(0.0f32, 0u32); 2];
    for (i, c) in depth.chunks_exact(4).enumerate() {
        if f32::from_le_bytes([c[0], c[1], c[2], c[3]]) > 0.0 {
            let (x, y) = (i as u32 % SIZE, i as u32 / SIZE);
            let half = (y >= SIZE / 2) as usize;
            sums[half].0 += x as f32 + 0.5;
            sums[half].1 += 1;
        }
    }
    assert!(sums[0].1 > 20 && sums[1].1 > 20, "both boxes must be visible: {sums:?}");
    (sums[0].0 / sums[0].1 as f32, sums[1].0 / sums[1].1 as f32, out.stats, out.image.into_raw())
}

/// Pixels per metre at the boxes' front faces, from the 1 m wide upper box seen head-on:
/// its widest covered row.
fn px_per_m(path: &std::path::Path) -> f32 {
    let mut args = small_render(SIZE, SIZE);
    args.scene = Some(path.to_str().unwrap().to_string());
    args.settings.camera = Some(([0.0, 0.0, 8.0], [0.0, 0.0, 0.0]));
    args.settings.anim_time = Some(0.0);
    let out = render(&args, &["depth"]).expect("render");
    let depth = &out.targets[0].1;
    (0..SIZE / 2)
        .map(|y| {
            (0..SIZE)
                .filter(|x| {
                    let i = ((y * SIZE + x) * 4) as usize;
                    f32::from_le_bytes([depth[i], depth[i + 1], depth[i + 2], depth[i + 3]]) > 0.0
                })
                .count() as f32
        })
        .fold(0.0, f32::max)
}

#[test]
fn skinned_vertices_follow_their_weighted_joints() {
    let dir = std::env::temp_dir().join(format!("yamidama-anim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = write_model(&dir, true);
    let (u0, l0, stats, _) = centroids(&path, 0.0);
    assert_eq!(stats.skinned_draws, 2);
    assert_eq!(stats.joints, 2);
    assert!((u0 - 32.0).abs() < 1.5 && (l0 - 32.0).abs() < 1.5, "rest pose is centred: {u0} {l0}");
    // Clips loop (t = 1 is t = 0 again): three quarters of the way, the joint is 1.5 m along.
    let (u1, l1, _, _) = centroids(&path, 0.75);
    let expect = 1.5 * px_per_m(&path);
    assert!(((u1 - u0) - expect).abs() < 2.0, "fully weighted box moved {} px, expected {expect}", u1 - u0);
    assert!(
        ((l1 - l0) - expect / 2.0).abs() < 2.0,
        "half-weighted box moved {} px, expected {}",
        l1 - l0,
        expect / 2.0
    );
    // Halfway through the clip, linear keys put the joint halfway.
    let (uh, _, _, _) = centroids(&path, 0.5);
    assert!(((uh - u0) - px_per_m(&path)).abs() < 2.0, "at t = 0.5 moved {} px", uh - u0);
}

#[test]
fn animated_nodes_move_their_meshes_and_renders_repeat() {
    let dir = std::env::temp_dir().join(format!("yamidama-anim-node-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = write_model(&dir, false);
    let (u0, l0, stats, image0) = centroids(&path, 0.0);
    assert_eq!(stats.skinned_draws, 0);
    let (u1, l1, _, _) = centroids(&path, 0.75);
    let expect = 1.5 * px_per_m(&path);
    assert!(((u1 - u0) - expect).abs() < 2.0 && ((l1 - l0) - expect).abs() < 2.0, "{u0}->{u1}, {l0}->{l1}");
    let (_, _, _, again) = centroids(&path, 0.0);
    assert!(image0 == again, "the same animation time must render the same image");
}

/// A 1 m box at the origin with one morph target that moves every vertex 2 m along +X: with
/// `animate`, clip "grow" takes its weight from 0 to 1 over a second; without, the mesh's
/// default weight is 0.5.
fn write_morph_model(dir: &std::path::Path, animate: bool) -> std::path::PathBuf {
    let mut w = GltfWriter::new();
    let mat = w.material(&MaterialDesc::plain("white", [0.8; 3], 0.0, 0.8));
    let mut upper = PrimitiveData::default();
    add_aabb(&mut upper, glam::Vec3::new(-0.5, 1.0, -0.5), glam::Vec3::new(0.5, 2.0, 0.5), 1.0);
    let mut lower = PrimitiveData::default();
    add_aabb(&mut lower, glam::Vec3::new(-0.5, -2.0, -0.5), glam::Vec3::new(0.5, -1.0, 0.5), 1.0);
    // Only the upper box morphs; the lower one is the fixed reference.
    upper.morph_positions = vec![vec![[2.0, 0.0, 0.0]; upper.positions.len()]];
    let morphing = w.mesh("morphing", &[(&upper, mat)]);
    let fixed = w.mesh("fixed", &[(&lower, mat)]);
    if !animate {
        w.set_mesh_weights(morphing, &[0.5]);
    }
    let a = w.node(json!({ "name": "morphing", "mesh": morphing }));
    let b = w.node(json!({ "name": "fixed", "mesh": fixed }));
    if animate {
        w.animation(
            "grow",
            &[AnimChannel { node: a, times: vec![0.0, 1.0], values: AnimValues::Weights(vec![0.0, 1.0]) }],
        );
    }
    let path = dir.join(if animate { "morph-animated.glb" } else { "morph-static.glb" });
    std::fs::write(&path, w.finish("test", &[a, b])).unwrap();
    path
}

#[test]
fn morph_targets_blend_by_their_weights() {
    let dir = std::env::temp_dir().join(format!("yamidama-morph-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // The default weight (0.5, no animation): the upper box sits 1 m right of the lower one.
    let path = write_morph_model(&dir, false);
    let ppm = px_per_m(&path);
    let (u, l, stats, _) = centroids(&path, 0.0);
    assert_eq!(stats.morph_draws, 1);
    assert!(((u - l) - ppm).abs() < 2.0, "default weight 0.5: {} px apart, expected {ppm}", u - l);
    // Animated weights: 0 at the start, 0.75 three quarters through (1.5 m).
    let path = write_morph_model(&dir, true);
    let (u0, l0, _, _) = centroids(&path, 0.0);
    assert!((u0 - l0).abs() < 1.0, "weight 0 leaves the box in place: {u0} vs {l0}");
    let (u1, l1, _, _) = centroids(&path, 0.75);
    let expect = 1.5 * px_per_m(&path);
    assert!(((u1 - l1) - expect).abs() < 2.0, "weight 0.75: {} px apart, expected {expect}", u1 - l1);
}
