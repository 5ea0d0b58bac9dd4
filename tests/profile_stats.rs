//! The frame profiler's figures against `--stats-json`'s: over the same frames, the profile's
//! per-pass medians are the passes' `gpu_ms`; and the dev overlay (profiler, knob panel,
//! shader errors) drawn over an offscreen frame upsets no validation layer. Headless, on any
//! Vulkan device (lavapipe in CI).

mod common;

use yamidama::app::dev_overlay::DevOverlay;
use yamidama::app::{create_context, offscreen_renderer};
use yamidama::render::frame_data::{Camera, View};
use yamidama::render::stats::median;
use yamidama::scene::Scene;
use yamidama::settings::Settings;

#[test]
fn the_profiles_pass_medians_are_the_stats_medians_over_the_same_frames() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let scene = Scene::load(None).expect("the demo");
    let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    let settings = Settings::from_pairs(&["shadow_size=512"]).unwrap();
    let mut r = offscreen_renderer(&ctx.gpu, &scene, (160, 90), View::Lit, &settings).expect("renderer");
    for _ in 0..30 {
        r.render_offscreen(&camera).expect("frame");
    }
    r.finish_frames().expect("finish");
    let stats = r.stats();
    let samples = r.timing_samples();
    assert_eq!(stats.profile.passes.len(), stats.passes.len());
    for (p, q) in stats.passes.iter().zip(&stats.profile.passes) {
        assert_eq!(p.name, q.name);
        let all = &samples[p.name.as_str()];
        // The profile holds the last frames (at most 2 s of them): the same frames' median.
        assert!(q.frames > 0 && q.frames <= all.len(), "{}: {} of {}", p.name, q.frames, all.len());
        assert_eq!(q.median_ms, median(&all[all.len() - q.frames..]), "{}", p.name);
        if q.frames == p.samples {
            assert_eq!(q.median_ms, p.gpu_ms, "{}: every frame is recent, so the medians are one", p.name);
        }
        assert!(q.worst_ms >= q.median_ms, "{}", p.name);
    }
    for phase in ["wait", "record", "submit"] {
        let s = stats.profile.cpu.get(phase).unwrap_or_else(|| panic!("no {phase} in {:?}", stats.profile.cpu));
        assert!(s.frames > 0 && s.median_ms >= 0.0 && s.worst_ms >= s.median_ms, "{phase}: {s:?}");
    }
    let json = serde_json::to_value(&stats).unwrap();
    assert!(json["profile"]["passes"][0]["median_ms"].is_number(), "{}", json["profile"]);
    drop(r);
    common::assert_context_clean(ctx);
}

#[test]
fn the_dev_overlay_draws_over_an_offscreen_frame_without_validation_messages() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let scene = Scene::load(None).expect("the demo");
    let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    let mut settings = Settings::from_pairs(&["shadow_size=512"]).unwrap();
    settings.overlay = true;
    let mut r = offscreen_renderer(&ctx.gpu, &scene, (800, 450), View::Lit, &settings).expect("renderer");
    let mut dev = DevOverlay::default();
    for key in ["F1", "F2", "ArrowDown"] {
        assert!(dev.key(key, true, false), "{key}");
    }
    dev.set_shader_status(vec!["shaders_glsl/deferred/lighting.comp:42: error: 'x' : undeclared identifier".into()]);
    for _ in 0..4 {
        dev.draw(&mut r, 1.0, false);
        r.render_offscreen(&camera).expect("frame");
    }
    let image = r.read_output().expect("read back");
    // The shader error's band is dark red across the top, whatever the scene is.
    let p = image.get_pixel(796, 3);
    assert!(p[0] > p[1] && p[0] > p[2], "{p:?}");
    if let Some(path) = std::env::var_os("YAMIDAMA_DEV_OVERLAY_PNG") {
        image.save(path).expect("writing the picture");
    }
    assert!(r.stats().passes.iter().any(|p| p.name == "overlay"));
    drop(r);
    common::assert_context_clean(ctx);
}

/// The dev overlay's cost per frame, profiler and knob panel shown against hidden (the pass
/// kept, with no quads: as under a game's HUD): the layout's CPU time (`DevOverlay::draw`,
/// the snapshot included) and the overlay pass's GPU time. A measurement, not a check: run
/// `cargo test --release --test profile_stats -- --ignored --nocapture` (docs/rendering.md
/// has lavapipe's figures).
#[test]
#[ignore]
fn measure_the_overlays_cost() {
    use yamidama::frame_input::FrameInput;
    let ctx = create_context(&yamidama::app::DeviceOptions::default(), Vec::new(), false).expect("a Vulkan device");
    let scene = Scene::load(None).expect("the demo");
    let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    let settings = Settings { overlay: true, ..Default::default() };
    let mut r = offscreen_renderer(&ctx.gpu, &scene, (1280, 720), View::Lit, &settings).expect("renderer");
    let mut dev = DevOverlay::default();
    dev.key("F2", true, false);
    // Warm-up: the pipelines, the atlas, the profiler's timeline.
    for _ in 0..20 {
        dev.draw(&mut r, 1.0, false);
        r.render_offscreen(&camera).expect("frame");
    }
    dev.key("F2", true, false);
    let (mut layout_us, mut pass_ms) = ([Vec::new(), Vec::new()], [Vec::new(), Vec::new()]);
    for _run in 0..5 {
        for shown in [false, true] {
            if shown {
                dev.key("F1", true, false);
                dev.key("F2", true, false);
            } else {
                r.apply(FrameInput { overlay: Some(Vec::new()), ..Default::default() });
            }
            r.finish_frames().expect("finish");
            r.reset_timings();
            let mut us = Vec::new();
            for _ in 0..30 {
                let t0 = std::time::Instant::now();
                dev.draw(&mut r, 1.0, false);
                us.push(t0.elapsed().as_secs_f64() * 1e6);
                r.render_offscreen(&camera).expect("frame");
            }
            r.finish_frames().expect("finish");
            let i = shown as usize;
            layout_us[i].push(median(&us).unwrap_or(0.0));
            pass_ms[i].push(median(&r.timing_samples()["overlay"]).unwrap_or(f64::NAN));
            if shown {
                dev.key("F1", true, false);
                dev.key("F2", true, false);
            }
        }
    }
    for (i, what) in ["hidden", "shown"].into_iter().enumerate() {
        eprintln!(
            "{what}: layout {:.1} us, overlay pass {:.3} ms (medians of 5 runs of 30 frames, {}; runs {:?} us, {:?} ms)",
            median(&layout_us[i]).unwrap_or(0.0),
            median(&pass_ms[i]).unwrap_or(0.0),
            ctx.gpu.info.name,
            layout_us[i].iter().map(|v| v.round()).collect::<Vec<_>>(),
            pass_ms[i].iter().map(|v| (v * 1e3).round() / 1e3).collect::<Vec<_>>(),
        );
    }
}
