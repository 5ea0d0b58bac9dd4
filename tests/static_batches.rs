//! Static batches (`static_batching=on`, render/static_batches.rs) against drawing each draw
//! as the scene lists it: the fortress gives the same image from its hall and its courtyard
//! in far fewer draw calls (the batches' vertices are placed on the CPU, so an edge pixel may
//! round the other way: a stated bound), and a batched draw the game moves, hides and puts
//! back breaks its batch and mends it, frame for frame the image of the unbatched renderer.

mod common;

use std::path::PathBuf;

use common::{assert_no_validation_messages, small_render};
use glam::{Mat4, Vec3};
use yamidama::app::headless::render;
use yamidama::app::{create_context, offscreen_renderer};
use yamidama::assets::scene_file;
use yamidama::frame_input::FrameInput;
use yamidama::render::frame_data::{Camera, View};
use yamidama::scene::Scene;
use yamidama::settings::Settings;

const FORTRESS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/fortress.toml");

/// Pixels of `a` and `b` whose channels differ by more than `tolerance` (of 255).
fn differing(a: &image::RgbaImage, b: &image::RgbaImage, tolerance: u8) -> usize {
    a.pixels().zip(b.pixels()).filter(|(p, q)| p.0.iter().zip(q.0).any(|(x, y)| x.abs_diff(y) > tolerance)).count()
}

/// At most this share of the pixels may differ at all: an edge or a depth tie the pre-placed
/// vertices round the other way (measured: none in these views on lavapipe). 14 of 160x90.
const MAX_DIFFERING: f64 = 0.001;

#[test]
fn batched_frames_match_unbatched_ones_in_fewer_draw_calls() {
    for camera in ["camera=0,2.2,-3,1.5,2.6,-30", "camera=0,2,12,0,2.5,-5"] {
        let shot = |batching: &str| {
            let mut args = small_render(160, 90);
            args.scene = Some(FORTRESS.to_string());
            args.frames = 2;
            args.settings.apply(camera).unwrap();
            args.settings.apply(&format!("static_batching={batching}")).unwrap();
            let out = render(&args, &[]).expect("render");
            assert_no_validation_messages(&out.stats, &out.validation_messages);
            out
        };
        let (on, off) = (shot("on"), shot("off"));
        let n = (on.image.width() * on.image.height()) as f64;
        let d = differing(&on.image, &off.image, 0);
        eprintln!(
            "{camera}: {d} pixels differ; draw calls {} (batched) against {} of {} draws; {:?}",
            on.stats.draw_calls, off.stats.draw_calls, on.stats.draws, on.stats.static_batches
        );
        assert!(d as f64 <= MAX_DIFFERING * n, "{camera}: {d} of {n} pixels differ");
        // Off: every drawn draw is a call, and no batch exists.
        assert_eq!(off.stats.draw_calls, off.stats.draws_drawn);
        assert_eq!(off.stats.static_batches.batches, 0);
        // On: the same draws are drawn (culling is per draw), in at most half the calls.
        let b = &on.stats.static_batches;
        assert_eq!(on.stats.draws_drawn, off.stats.draws_drawn);
        assert!(b.batches > 0 && b.batched_draws >= 2 * b.batches, "{b:?}");
        assert_eq!(b.intact, b.batches, "nothing moved, every batch is whole");
        assert!(b.drawn > 0 && b.drawn <= b.intact);
        assert!(
            2 * on.stats.draw_calls <= off.stats.draw_calls,
            "{} calls against {}",
            on.stats.draw_calls,
            off.stats.draw_calls
        );
    }
}

/// Static, unanimated draws of the fortress in front of the camera within 25 m, those that
/// look largest from `eye` first.
fn draws_in_view(scene: &Scene, eye: Vec3, target: Vec3) -> Vec<usize> {
    let forward = (target - eye).normalize();
    let mut seen: Vec<(f32, usize)> = Vec::new();
    for (i, d) in scene.draws.iter().enumerate() {
        let Some((lo, hi)) = scene.meshes[d.mesh].bounds() else { continue };
        let size = ((hi - lo) * d.transform.to_scale_rotation_translation().0).abs();
        let to = d.transform.transform_point3((lo + hi) * 0.5) - eye;
        if d.anim.is_some() || !d.morph_weights.is_empty() || size.max_element() > 6.0 {
            continue;
        }
        if to.dot(forward) > 1.0 && to.length() < 25.0 {
            seen.push((size.length() / to.length(), i));
        }
    }
    seen.sort_by(|a, b| b.0.total_cmp(&a.0));
    seen.into_iter().map(|(_, i)| i).collect()
}

#[test]
fn a_batched_draw_moved_or_hidden_breaks_its_batch_and_nothing_else() {
    let scene = scene_file::load(&PathBuf::from(FORTRESS)).expect("the fortress");
    let (eye, target) = (Vec3::new(0.0, 2.0, 12.0), Vec3::new(0.0, 2.5, -5.0));
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let camera = Camera::looking_at(eye, target, 60.0);
    // The draw: the first batched one near the view whose hiding shows (so the test sees
    // what it moves).
    let draw = {
        let mut r = offscreen_renderer(&ctx.gpu, &scene, (160, 90), View::Lit, &Settings::default()).expect("renderer");
        let frame = |r: &mut yamidama::render::Renderer| {
            r.render_offscreen(&camera).expect("frame");
            r.read_output().expect("read back")
        };
        let visible = draws_in_view(&scene, eye, target).into_iter().take(24).find(|&d| {
            let shown = frame(&mut r);
            r.apply(FrameInput { draw_transforms: vec![(d, None)], ..Default::default() });
            let hidden = frame(&mut r);
            let b = r.stats().static_batches;
            r.apply(FrameInput { draw_transforms: vec![(d, Some(scene.draws[d].transform))], ..Default::default() });
            // The night's stone is dark: any change of a channel counts.
            let d = differing(&shown, &hidden, 0);
            // Well above what batched and unbatched frames may differ by (14).
            b.intact < b.batches && d > 40
        });
        visible.expect("a batched draw near the view that shows")
    };
    let rest = scene.draws[draw].transform;
    let moved = Mat4::from_translation(Vec3::new(0.0, 1.5, 0.0)) * rest;
    // Per frame: the transform given to the draw first (None: left as it is).
    let steps: [(&str, Option<Option<Mat4>>); 5] = [
        ("still", None),
        ("moved", Some(Some(moved))),
        ("hidden", Some(None)),
        ("back", Some(Some(rest))),
        ("still", None),
    ];
    let mut frames = Vec::new();
    for batching in ["on", "off"] {
        let settings = Settings::from_pairs(&[&format!("static_batching={batching}") as &str]).unwrap();
        let mut r = offscreen_renderer(&ctx.gpu, &scene, (160, 90), View::Lit, &settings).expect("renderer");
        let mut run = Vec::new();
        for (_, t) in &steps {
            if let Some(t) = t {
                r.apply(FrameInput { draw_transforms: vec![(draw, *t)], ..Default::default() });
            }
            r.render_offscreen(&camera).expect("frame");
            let s = r.stats();
            run.push((r.read_output().expect("read back"), s.static_batches, s.draw_calls));
        }
        frames.push(run);
    }
    common::assert_context_clean(ctx);
    let (on, off) = (&frames[0], &frames[1]);
    let batches = on[0].1.batches;
    let intact: Vec<u64> = on.iter().map(|f| f.1.intact).collect();
    eprintln!(
        "draw {draw}: intact per frame {intact:?} of {batches}; calls {:?}",
        on.iter().map(|f| f.2).collect::<Vec<_>>()
    );
    // The draw is in a batch: moving or hiding it breaks exactly that one; put back, it mends.
    assert_eq!(intact, vec![batches, batches - 1, batches - 1, batches, batches]);
    // Mended, the batch is drawn as before (broken, its visible members were drawn one by one).
    assert!(on[3].2 == on[0].2 && on[4].2 == on[0].2);
    let n = (160 * 90) as f64;
    for (f, (a, b)) in on.iter().zip(off).enumerate() {
        let d = differing(&a.0, &b.0, 0);
        eprintln!("frame {f} ({}): {d} pixels differ from the unbatched renderer's", steps[f].0);
        assert!(d as f64 <= MAX_DIFFERING * n, "frame {f} ({}): {d} pixels differ", steps[f].0);
    }
    // The move and the hiding show (the test would prove nothing if the draw were off-screen).
    let (moved, hidden) = (differing(&on[0].0, &on[1].0, 0), differing(&on[0].0, &on[2].0, 0));
    assert!(moved > 40 && hidden > 40, "the draw's move changed {moved} pixels, its hiding {hidden}");
}

#[test]
fn a_figures_skinned_parts_cast_one_shadow_draw_with_the_same_shadows() {
    // The showcase: the figures play their clips in the courtyard, frame after frame.
    let scene = scene_file::load(&PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/showcase.toml")))
        .expect("the showcase");
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    for cache in ["on", "off"] {
        let mut runs = Vec::new();
        for batching in ["on", "off"] {
            let pairs =
                [format!("static_batching={batching}"), format!("shadow_cache={cache}"), "shadow_size=512".into()];
            let settings = Settings::from_pairs(&pairs).unwrap();
            let mut r = offscreen_renderer(&ctx.gpu, &scene, (160, 90), View::Lit, &settings).expect("renderer");
            let mut images = Vec::new();
            for _ in 0..4 {
                r.render_offscreen(&camera).expect("frame");
                images.push(r.read_output().expect("read back"));
            }
            runs.push((images, r.stats().static_batches));
        }
        let (on, off) = (&runs[0], &runs[1]);
        eprintln!("shadow_cache={cache}: {:?}", on.1);
        assert!(on.1.caster_batches >= 3, "the hero, the soldier and the boss: {:?}", on.1);
        assert!(on.1.shadow_drawn >= 3, "the figures' casters drawn merged: {:?}", on.1);
        assert_eq!(off.1.shadow_drawn, 0);
        for (f, (a, b)) in on.0.iter().zip(&off.0).enumerate() {
            let d = differing(a, b, 0);
            assert!(d as f64 <= MAX_DIFFERING * (160.0 * 90.0), "shadow_cache={cache}, frame {f}: {d} pixels differ");
        }
        // The figures move: the frames differ from each other (their shadows with them).
        assert!(differing(&on.0[0], &on.0[3], 0) > 0);
    }
    common::assert_context_clean(ctx);
}
