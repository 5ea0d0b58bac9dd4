//! Tiled light culling against the brute-force reference: the same frames rendered with
//! `culling=tiled` and `culling=none` must agree to within rounding, on ordinary and hard
//! scenes, while the tiled pass evaluates far fewer lights. No NaN or Inf reaches the HDR target.

mod common;

use common::{assert_no_validation_messages, f16_to_f32, small_render};
use glam::Vec3;
use yamidama::app::headless::{render, render_scene, RenderArgs};
use yamidama::render::stats::Stats;
use yamidama::scene::{PointLight, Scene};
use yamidama::settings::Culling;

struct Frame {
    image: Vec<u8>,
    hdr: Vec<f32>,
    stats: Stats,
}

fn frame(scene: Option<&Scene>, culling: Culling, configure: impl Fn(&mut RenderArgs)) -> Frame {
    let mut args = small_render(96, 64);
    args.frames = 2;
    args.settings.culling = culling;
    configure(&mut args);
    let out = match scene {
        Some(s) => render_scene(s, &args, &["hdr"]),
        None => render(&args, &["hdr"]),
    }
    .expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    let hdr = out.targets[0].1.chunks_exact(2).map(|c| f16_to_f32(u16::from_le_bytes([c[0], c[1]]))).collect();
    Frame { image: out.image.into_raw(), hdr, stats: out.stats }
}

/// Renders both ways and checks agreement; returns (tiled, reference) evaluations.
fn compare(name: &str, scene: Option<&Scene>, configure: impl Fn(&mut RenderArgs) + Copy) -> (u64, u64) {
    let tiled = frame(scene, Culling::Tiled, configure);
    let reference = frame(scene, Culling::None, configure);
    for f in [&tiled, &reference] {
        assert!(f.hdr.iter().all(|x| x.is_finite()), "{name}: NaN or Inf in the HDR target");
    }
    let worst = tiled.image.iter().zip(&reference.image).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    assert!(worst <= 1, "{name}: tiled and brute-force images differ by up to {worst}/255");
    // In HDR: relative agreement (the sum runs in another order).
    for (a, b) in tiled.hdr.iter().zip(&reference.hdr) {
        assert!((a - b).abs() <= 2e-3 * b.abs().max(1.0), "{name}: HDR {a} vs {b}");
    }
    assert_eq!(tiled.stats.lights.tile_overflows, 0, "{name}");
    (tiled.stats.lights.light_evaluations, reference.stats.lights.light_evaluations)
}

fn fortress() -> Option<String> {
    Some(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/fortress.toml").to_string())
}

#[test]
fn tiled_equals_brute_force_in_the_fortress() {
    let views = [
        ("first hall", [0.0, 2.2, -3.0, 1.5, 2.6, -30.0]),
        ("courtyard", [0.0, 2.6, 30.5, 0.0, 1.4, 22.0]),
        // A pillar's edge in front of the far wall: tiles spanning a depth discontinuity.
        ("pillar edge", [-3.5, 2.0, -6.5, -5.0, 2.0, -16.0]),
    ];
    for (name, c) in views {
        let (tiled, reference) = compare(name, None, |a| {
            a.scene = fortress();
            a.settings.camera = Some(([c[0], c[1], c[2]], [c[3], c[4], c[5]]));
            a.settings.lights = Some(256);
        });
        assert!(tiled * 5 < reference, "{name}: {tiled} evaluations tiled vs {reference} brute force");
    }
}

#[test]
fn tiled_equals_brute_force_in_hard_cases() {
    let mut scene = Scene::load(None).unwrap();
    scene.camera.position = Vec3::new(0.0, 2.0, 6.0);
    scene.camera.target = Vec3::new(0.0, 1.0, 0.0);
    let eye = scene.camera.position;
    let light = |position: Vec3, radius: f32, intensity: f32| PointLight {
        position,
        color: Vec3::new(1.0, 0.7, 0.4),
        intensity,
        radius,
        spot: None,
    };
    scene.lights = vec![
        light(eye + Vec3::new(0.0, 0.0, -0.05), 3.0, 2.0), // touching the near plane
        light(eye + Vec3::new(0.0, 0.0, 2.0), 4.0, 5.0),   // behind the camera, reaching forward
        light(Vec3::new(0.0, 3.0, -2.0), 1000.0, 0.5),     // huge radius
        light(Vec3::new(1.0, 0.2, 0.0), 0.01, 50.0),       // tiny radius
        light(Vec3::new(-2.0, 0.0, 0.0), 2.0, 3.0),        // on the floor (distance ~0)
        light(Vec3::new(2.0, 1.0, -4.0), 0.0, 3.0),        // radius 0: contributes nothing
        PointLight { spot: Some((Vec3::NEG_Y, 0.9, 0.7)), ..light(Vec3::new(0.0, 4.0, -1.0), 8.0, 20.0) },
    ];
    compare("hard cases", Some(&scene), |_| {});
    // Lights everywhere: hundreds per tile, still within the list.
    compare("many lights", Some(&scene), |a| a.settings.lights = Some(400));
}

#[test]
fn light_counts_scale_the_reference_not_the_tiles() {
    let count = |n: usize, culling| {
        frame(None, culling, |a| {
            a.scene = fortress();
            a.settings.camera = Some(([0.0, 2.2, -3.0], [1.5, 2.6, -30.0]));
            a.settings.lights = Some(n);
        })
        .stats
        .lights
    };
    let (few, many) = (count(64, Culling::None), count(1024, Culling::None));
    assert_eq!(many.light_evaluations, few.light_evaluations / 64 * 1024, "brute force: pixels x lights");
    let tiled = count(1024, Culling::Tiled);
    assert_eq!(tiled.count, 1024);
    assert!(
        tiled.light_evaluations * 20 < many.light_evaluations,
        "{} vs {}",
        tiled.light_evaluations,
        many.light_evaluations
    );
    assert!(tiled.lights_per_tile_max <= 512 && tiled.lights_per_tile_mean > 0.0);
    assert_eq!(tiled.lights_per_tile_histogram.iter().sum::<u32>(), tiled.tiles_shaded);
}

#[test]
fn every_tile_size_equals_brute_force() {
    let mut evaluations = Vec::new();
    for tile in [8u32, 16, 32] {
        let (tiled, reference) = compare(&format!("tile {tile}"), None, |a| {
            a.scene = fortress();
            a.settings.camera = Some(([0.0, 2.2, -3.0], [1.5, 2.6, -30.0]));
            a.settings.lights = Some(256);
            a.settings.tile = tile;
        });
        assert!(tiled < reference);
        evaluations.push(tiled);
    }
    // Smaller tiles fit their lights more tightly.
    assert!(evaluations[0] <= evaluations[1] && evaluations[1] <= evaluations[2], "{evaluations:?}");
}

/// position=stored (the original engine's G-buffer layout, an RGBA32F world-position target)
/// against reconstruction from depth: the same lighting to within rounding, and the target
/// exists only when asked for.
#[test]
fn stored_and_reconstructed_positions_light_alike() {
    use yamidama::settings::PositionMode;
    let run = |position| {
        frame(None, Culling::Tiled, |a| {
            a.scene = fortress();
            a.settings.camera = Some(([0.0, 2.2, -3.0], [1.5, 2.6, -30.0]));
            a.settings.position = position;
        })
    };
    let (rec, stored) = (run(PositionMode::Reconstructed), run(PositionMode::Stored));
    assert!(!rec.stats.targets.iter().any(|t| t == "gbuffer.position"));
    assert!(stored.stats.targets.iter().any(|t| t == "gbuffer.position"));
    let worst = rec.image.iter().zip(&stored.image).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
    let differing = rec.image.chunks(4).zip(stored.image.chunks(4)).filter(|(a, b)| a != b).count();
    // Interpolated and reconstructed positions differ by float rounding: a light's falloff
    // edge may move a level here and there.
    assert!(worst <= 2 && differing < rec.image.len() / 4 / 20, "up to {worst}/255 apart, {differing} pixels differ");
}

/// A surface emitting half float's range beside a blinding light: the lighting pass's sum of
/// direct, ambient and emitted light once overflowed to infinity in the HDR target on GPUs
/// that round a too-large half float to infinity, and the tonemapper showed it black. It must
/// be stored finite and shown white. (lavapipe saturates such stores instead, so there this
/// passes either way; tests/radiance.rs checks the sum itself on every device.)
#[test]
fn blinding_emission_beside_a_light_shows_white() {
    let mut scene = Scene::load(None).unwrap();
    for d in &mut scene.draws {
        d.material.emissive = Vec3::splat(1e6);
    }
    scene.lights = vec![PointLight {
        position: scene.camera.target + Vec3::new(0.0, 0.5, 0.0),
        color: Vec3::ONE,
        intensity: 1e6,
        radius: 50.0,
        spot: None,
    }];
    let f = frame(Some(&scene), Culling::Tiled, |_| {});
    assert!(f.hdr.iter().all(|x| x.is_finite() && *x <= 65504.0), "an HDR value overflowed half float");
    let mut bright = 0;
    for (k, rgba) in f.hdr.chunks_exact(4).enumerate() {
        if rgba[..3].iter().all(|x| *x >= 1000.0) {
            bright += 1;
            let px = &f.image[4 * k..4 * k + 3];
            assert!(px.iter().all(|c| *c >= 250), "pixel {k}: HDR {rgba:?} shows as {px:?}");
        }
    }
    assert!(bright > f.hdr.len() / 16, "the emissive scene covers only {bright} pixels");
}

/// The lighting pass's two forms (`light_pass=split`: a culling pass, then shading from its
/// lists; `fused`: one pass culling in shared memory) cull with the same test and shade with
/// the same code: the same statistics, at every tile size, lit and in the views that show the
/// lists. The split form sums a tile's lights in ascending order, the fused one in the order
/// its invocations found them, which is ascending when the tile's invocations test each light
/// once (fewer lights than invocations, as the fortress's 66 at tile 16): there the images are
/// the same bit for bit; with more lights they agree to the rounding of the sum's order.
#[test]
fn the_split_and_fused_forms_agree() {
    use yamidama::render::frame_data::View;
    use yamidama::settings::LightPass;
    let cases =
        [(16, View::Lit, None), (16, View::Lit, Some(300)), (8, View::Lit, Some(300)), (32, View::Lit, Some(300))];
    let views = [(16, View::Lights, Some(300)), (16, View::Shadow, None)];
    for (tile, view, lights) in cases.into_iter().chain(views) {
        let render = |form: LightPass| {
            frame(None, Culling::Tiled, |a| {
                a.scene = fortress();
                a.settings.camera = Some(([0.0, 2.2, -3.0], [1.5, 2.6, -30.0]));
                a.settings.lights = lights;
                a.settings.tile = tile;
                a.settings.light_pass = Some(form);
                a.view = view;
            })
        };
        let (split, fused) = (render(LightPass::Split), render(LightPass::Fused));
        let what = format!("tile {tile}, view {view:?}, lights {lights:?}");
        if tile * tile >= 66 && lights.is_none() {
            assert!(split.image == fused.image && split.hdr == fused.hdr, "{what}: the forms differ");
        }
        let worst = split.image.iter().zip(&fused.image).map(|(a, b)| a.abs_diff(*b)).max().unwrap_or(0);
        assert!(worst <= 1, "{what}: the forms' images differ by up to {worst}/255");
        // The HDR target is half floats: a sum in another order may round to the next one.
        for (a, b) in split.hdr.iter().zip(&fused.hdr) {
            assert!((a - b).abs() <= 1e-3 * b.abs().max(1.0), "{what}: HDR {a} vs {b}");
        }
        let (s, f) = (&split.stats.lights, &fused.stats.lights);
        assert_eq!(
            (s.light_evaluations, s.tiles_shaded, &s.lights_per_tile_histogram, s.lights_per_tile_max),
            (f.light_evaluations, f.tiles_shaded, &f.lights_per_tile_histogram, f.lights_per_tile_max),
            "{what}"
        );
        assert!(s.light_evaluations > 0, "{what}");
    }
}
