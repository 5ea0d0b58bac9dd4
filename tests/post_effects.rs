//! Bloom through the real passes and its filters in a test shader, and effects on demand
//! across scenes: exactly the passes, targets and memory categories each effect list calls
//! for, and a scene with every effect free of validation messages.

mod common;

use common::{assert_no_validation_messages, small_render};
use glam::{Mat4, Vec3};
use yamidama::app::create_context;
use yamidama::app::headless::{render, render_scene, RenderArgs};
use yamidama::render::frame_data::View;
use yamidama::render::shader_test::run_table;
use yamidama::render::stats::Stats;
use yamidama::scene::{Draw, Effect, Effects, Material, Scene};

const W: u32 = 128;
const H: u32 = 96;

/// A dark floor and one small, very bright emissive sphere in the middle of the view.
fn bright_spot(emission: f32) -> Scene {
    let mut s = Scene::load(None).expect("built-in scene");
    let (plane, sphere) = (0, 2);
    let mut glow = Material::dielectric(Vec3::splat(0.1), 0.5);
    glow.emissive = Vec3::new(1.0, 0.6, 0.3) * emission;
    s.draws = vec![
        Draw {
            mesh: plane,
            transform: Mat4::from_scale(Vec3::new(40.0, 1.0, 40.0)),
            material: Material::dielectric(Vec3::splat(0.05), 0.9),
            anim: None,
            morph_weights: Vec::new(),
        },
        Draw {
            mesh: sphere,
            transform: Mat4::from_scale_rotation_translation(
                Vec3::splat(0.3),
                glam::Quat::IDENTITY,
                Vec3::new(0.0, 1.0, 0.0),
            ),
            material: glow,
            anim: None,
            morph_weights: Vec::new(),
        },
    ];
    s.lights.clear();
    s.sun.ambient = 0.2;
    s.camera.position = Vec3::new(0.0, 1.5, 6.0);
    s.camera.target = Vec3::new(0.0, 1.0, 0.0);
    s
}

fn shoot(s: &Scene, effects: &[Effect], configure: impl Fn(&mut RenderArgs)) -> (image::RgbaImage, Stats) {
    let mut s = s.clone();
    s.effects = effects.iter().copied().collect();
    let mut args = small_render(W, H);
    args.frames = 1;
    configure(&mut args);
    let out = render_scene(&s, &args, &[]).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    (out.image, out.stats)
}

fn luma(p: &image::Rgba<u8>) -> f32 {
    (0.2126 * p.0[0] as f32 + 0.7152 * p.0[1] as f32 + 0.0722 * p.0[2] as f32) / 255.0
}

#[test]
fn bloom_spills_bright_light_around_it_and_leaves_the_dark_alone() {
    let s = bright_spot(40.0);
    let (plain, _) = shoot(&s, &[], |_| {});
    let (bloomed, stats) = shoot(&s, &[Effect::Bloom], |_| {});
    assert!(stats.passes.iter().any(|p| p.name == "bloom"));
    // The sphere covers the centre; a ring a few pixels out gains light, the corners barely.
    let (cx, cy) = (W / 2, H as f32 * 0.5);
    let mut near_gain = Vec::new();
    let mut far_gain = 0.0f32;
    for (x, y, p) in bloomed.enumerate_pixels() {
        let q = plain.get_pixel(x, y);
        let r = ((x as f32 - cx as f32).powi(2) + (y as f32 - cy).powi(2)).sqrt();
        let gain = luma(p) - luma(q);
        assert!(gain >= -1.5 / 255.0, "bloom darkened ({x}, {y}) by {gain}");
        if (9.0..13.0).contains(&r) && luma(q) < 0.5 {
            near_gain.push(gain);
        }
        if r > 55.0 {
            far_gain = far_gain.max(gain);
        }
    }
    near_gain.sort_by(f32::total_cmp);
    let median = near_gain[near_gain.len() / 2];
    assert!(median > 0.04, "around the light bloom adds only {median}");
    assert!(far_gain < 0.03, "far from the light bloom adds {far_gain}");

    // Nothing above the threshold: the bloom view is black.
    let dim = bright_spot(0.5);
    let (view, _) = shoot(&dim, &[Effect::Bloom], |a| a.view = View::Bloom);
    let brightest = view.pixels().map(luma).fold(0.0, f32::max);
    assert!(brightest <= 1.0 / 255.0, "a scene below the threshold blooms to {brightest}");
    // More intensity, more bloom; zero intensity, none.
    let (off, _) = shoot(&s, &[Effect::Bloom], |a| a.settings.apply("bloom=0").unwrap());
    assert!(off.pixels().zip(plain.pixels()).all(|(a, b)| a.0.iter().zip(b.0).all(|(x, y)| x.abs_diff(y) <= 1)));
}

#[test]
fn bloom_filters_hold_off_nan_inf_and_fireflies() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let (nan, inf) = (f32::NAN, f32::INFINITY);
    let rows: Vec<[f32; 4]> = vec![
        [0.5, 0.5, 0.5, 1.0],
        [0.6, 0.6, 0.6, 1.0],
        [1.0, 1.0, 1.0, 1.0],
        [1.4, 1.2, 1.0, 1.0],
        [3.0, 2.0, 1.0, 1.0],
        [nan, 1.0, 1.0, 1.0],
        [inf, 0.0, 0.0, 1.0],
        [-inf, -5.0, 2.0, 1.0],
        [1e30, 1e30, 1e30, 1.0],
        [1e4, 1e4, 1e4, 1.0],
    ];
    let out = run_table(&ctx.gpu, "tests/bloom.comp", &rows, 4).expect("shader test");
    for (k, r) in rows.iter().enumerate() {
        let [c, bright, karis, plain] = [out[4 * k], out[4 * k + 1], out[4 * k + 2], out[4 * k + 3]];
        for v in [c, bright, karis, plain] {
            assert!(v.iter().all(|x| x.is_finite() && *x >= 0.0), "{r:?} -> {v:?}");
        }
        assert!(c[..3].iter().all(|x| *x <= 65000.0), "{r:?}: sanitised to {c:?}");
        let peak = c[0].max(c[1]).max(c[2]);
        // Below threshold - knee nothing passes; above threshold + knee, the excess.
        if peak <= 0.5 {
            assert!(bright[..3].iter().all(|x| *x == 0.0), "{r:?}: {bright:?}");
        }
        if peak >= 1.5 {
            let want = peak - 1.0;
            let got = bright[0].max(bright[1]).max(bright[2]);
            assert!((got - want).abs() <= 1e-3 * want.max(1.0), "{r:?}: bright pass {got}, want {want}");
        }
        // Karis: a lone bright box of luma L contributes 0.5 L/(1+L) / (0.5/(1+L) + 0.5),
        // which stays below 1 however bright it is; the plain average grows with it.
        let l = karis[3];
        let want = 0.5 * (1.0 / (1.0 + l)) / (0.5 / (1.0 + l) + 0.5) * c[0];
        assert!((karis[0] - want).abs() <= 1e-3 * want.max(1.0), "{r:?}: Karis {} want {want}", karis[0]);
        assert!(bloom_luma(&karis) <= 1.0 + 1e-3, "{r:?}: a firefly flares to {karis:?}");
        assert!((plain[0] - 0.5 * c[0]).abs() <= 1e-3 * c[0].max(1.0), "{r:?}: plain {plain:?}");
    }
    // The bright pass is continuous through the knee.
    let sweep: Vec<[f32; 4]> = (0..=200).map(|i| [i as f32 * 0.01, 0.0, 0.0, 1.0]).collect();
    let out = run_table(&ctx.gpu, "tests/bloom.comp", &sweep, 4).expect("shader test");
    for w in (0..sweep.len()).collect::<Vec<_>>().windows(2) {
        let (a, b) = (out[4 * w[0] + 1][0], out[4 * w[1] + 1][0]);
        assert!(b >= a - 1e-6 && b - a <= 0.011, "bright pass jumps from {a} to {b} at {}", sweep[w[1]][0]);
    }
    common::assert_context_clean(ctx);
}

fn bloom_luma(c: &[f32; 4]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// What each effect leaves in the stats: (pass, target, memory category) it must bring.
fn signature(e: Effect) -> (&'static [&'static str], &'static [&'static str], Option<&'static str>) {
    match e {
        // The sky cube is counted under "environment", shared with ibl: checked below.
        Effect::Sky => (&[], &[], None),
        Effect::Ibl => (&[], &[], None),
        // Its pass is the forward pass, shared with the sky: checked below.
        Effect::Particles => (&[], &[], Some("particles")),
        // A step of the compute post pass, reading the tonemapped image it needs at scale 1
        // (post=raster: the fxaa pass and its `ldr` target).
        Effect::Fxaa => (&[], &["post.ldr"], None),
        Effect::Shadows => (
            &["shadow_map", "shadow_blur_h", "shadow_blur_v"],
            &["shadow.depth", "shadow.moments"],
            Some("shadow_maps"),
        ),
        Effect::Bloom => (&["bloom"], &["bloom.down0", "bloom.up0"], Some("bloom")),
    }
}

#[test]
fn each_scene_gets_exactly_the_passes_targets_and_memory_its_effects_need() {
    let fortress = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/fortress.toml");
    let showcase = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/showcase.toml");
    let all: Effects = Effect::ALL.iter().copied().collect();
    let cases: Vec<(Option<&str>, Option<&str>)> = vec![
        (None, None),                   // the demo as it is: sky only
        (None, Some("shadows,bloom")),  // the demo with two effects
        (Some(fortress), None),         // the fortress: every effect
        (Some(fortress), Some("")),     // the fortress with every effect off
        (Some(fortress), Some("fxaa")), // and with one
        (Some(showcase), Some("bloom,sky")),
        (None, Some("ibl")),
        (Some(fortress), Some("particles")),
    ];
    for (scene, effects) in cases {
        let mut args = small_render(96, 64);
        args.frames = 1;
        args.scene = scene.map(str::to_string);
        if let Some(e) = effects {
            args.settings.apply(&format!("effects={e}")).unwrap();
        }
        let out = render(&args, &[]).expect("render");
        let label = format!("{scene:?} with effects={effects:?}");
        assert_no_validation_messages(&out.stats, &out.validation_messages);
        let st = &out.stats;
        let on: Effects = st.effects.iter().map(|n| Effect::parse(n).expect("known effect")).collect();
        if scene == Some(fortress) && effects.is_none() {
            assert_eq!(on, all, "the fortress asks for every effect");
        }
        let passes: Vec<&str> = st.passes.iter().map(|p| p.name.as_str()).collect();
        for e in Effect::ALL {
            let (want_passes, want_targets, category) = signature(*e);
            let has = on.contains(e);
            for p in want_passes {
                assert_eq!(passes.contains(p), has, "{label}: pass {p} (effect {} on: {has})", e.name());
            }
            for t in want_targets {
                assert_eq!(st.targets.iter().any(|x| x == t), has, "{label}: target {t}");
            }
            if let Some(c) = category {
                let bytes = st.gpu_memory_bytes.get(c).copied().unwrap_or(0);
                assert_eq!(bytes > 0, has, "{label}: {c} memory is {bytes} bytes");
            }
        }
        // The environment's cubes exist for the sky and for IBL, and only then.
        let env = st.gpu_memory_bytes.get("environment").copied().unwrap_or(0);
        let wants_env = on.contains(&Effect::Sky) || on.contains(&Effect::Ibl);
        assert_eq!(env > 0, wants_env, "{label}: environment memory {env} bytes");
        if !on.contains(&Effect::Ibl) && wants_env {
            // The sky cube alone: 256 a face, six faces, a full chain of RGBA16F.
            let cube: u64 = (0..9).map(|l| 6 * 8 * ((256u64 >> l) * (256u64 >> l))).sum();
            assert!(env >= cube && env < cube * 2, "{label}: environment memory {env}, sky cube {cube}");
        }
        let forward = on.contains(&Effect::Sky) || on.contains(&Effect::Particles);
        assert_eq!(passes.contains(&"forward"), forward, "{label}: the forward pass");
        // The core frame is always there, in order (post in compute, copied into the output).
        let core_passes = ["gbuffer", "lighting", "post", "post_copy", "readback"];
        let core: Vec<&str> = passes.iter().copied().filter(|p| core_passes.contains(p)).collect();
        assert_eq!(core, core_passes, "{label}");
    }
}
