//! The compute post pass against the raster one (the reference), and the render scale: the
//! scene rendered smaller and upscaled by the post pass, on lavapipe, with no validation
//! messages. The two post paths share their GLSL (tonemap.glsl, fxaa.glsl); what they may
//! differ by is rounding: raster post without FXAA writes linear values into the _SRGB output,
//! whose store encodes them (the device's rounding), while compute post encodes in the shader
//! (tonemap.glsl's curve) and stores UNORM bytes. So each channel may differ by 1 in 255, no
//! more; with FXAA both paths encode in the shader and agree exactly on lavapipe.

mod common;

use common::{assert_no_validation_messages, small_render};
use yamidama::app::headless::{render_scene, RenderArgs};
use yamidama::render::stats::Stats;
use yamidama::scene::{Effect, Scene};
use yamidama::settings::Settings;

fn demo(effects: &[Effect]) -> Scene {
    let mut s = Scene::load(None).expect("built-in scene");
    s.effects = effects.iter().copied().collect();
    s
}

fn fortress() -> Scene {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/fortress.toml");
    Scene::load(Some(path)).expect("the fortress")
}

fn shoot(scene: &Scene, size: (u32, u32), pairs: &[&str]) -> (image::RgbaImage, Stats) {
    shoot_frames(scene, size, pairs, 2)
}

fn shoot_frames(scene: &Scene, size: (u32, u32), pairs: &[&str], frames: u32) -> (image::RgbaImage, Stats) {
    let mut args: RenderArgs = small_render(size.0, size.1);
    args.frames = frames;
    for p in pairs {
        args.settings.apply(p).unwrap();
    }
    let out = render_scene(scene, &args, &[]).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    assert_eq!((out.image.width(), out.image.height()), size);
    (out.image, out.stats)
}

/// The largest per-channel difference (colour channels; alpha is 1 in both).
fn max_diff(a: &image::RgbaImage, b: &image::RgbaImage) -> u8 {
    a.pixels().zip(b.pixels()).flat_map(|(p, q)| (0..3).map(move |c| p.0[c].abs_diff(q.0[c]))).max().unwrap_or(0)
}

fn psnr(a: &image::RgbaImage, b: &image::RgbaImage) -> f64 {
    let (mut se, mut n) = (0.0f64, 0.0f64);
    for (p, q) in a.pixels().zip(b.pixels()) {
        for c in 0..3 {
            se += (p.0[c] as f64 - q.0[c] as f64).powi(2);
            n += 1.0;
        }
    }
    let mse = se / n;
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0 * 255.0 / mse).log10()
    }
}

fn names(stats: &Stats) -> Vec<&str> {
    stats.passes.iter().map(|p| p.name.as_str()).collect()
}

#[test]
fn compute_post_matches_raster_post_within_one_step_of_rounding() {
    let cases: Vec<(&str, Scene)> = vec![
        ("demo", demo(&[Effect::Sky])),
        ("demo+bloom", demo(&[Effect::Sky, Effect::Bloom])),
        ("demo+fxaa", demo(&[Effect::Sky, Effect::Fxaa])),
        ("demo+bloom+fxaa", demo(&[Effect::Sky, Effect::Bloom, Effect::Fxaa])),
        ("fortress", fortress()),
    ];
    for (name, scene) in &cases {
        let (compute, cs) = shoot(scene, (96, 54), &["post=compute"]);
        let (raster, rs) = shoot(scene, (96, 54), &["post=raster"]);
        assert!(names(&cs).contains(&"post") && names(&cs).contains(&"post_copy"), "{name}: {:?}", names(&cs));
        assert!(!names(&cs).contains(&"tonemap") && !names(&cs).contains(&"fxaa"), "{name}");
        assert!(names(&rs).contains(&"tonemap") && !names(&rs).contains(&"post"), "{name}");
        let d = max_diff(&compute, &raster);
        eprintln!("{name}: max difference {d}/255, PSNR {:.1} dB", psnr(&compute, &raster));
        assert!(d <= 1, "{name}: compute post differs from raster post by {d}/255");
    }
}

#[test]
fn a_smaller_render_scale_renders_smaller_and_upscales_close_to_full_size() {
    for (name, scene) in [("demo", demo(&[Effect::Sky, Effect::Bloom])), ("fortress", fortress())] {
        let (full, fs) = shoot(&scene, (128, 72), &[]);
        assert_eq!((fs.render_scale, fs.render_size), (1.0, [128, 72]));
        assert!(!names(&fs).contains(&"tonemap"));
        for (scale, render, bound) in [("0.75", [96, 54], 27.0), ("0.5", [64, 36], 25.0)] {
            let (img, st) = shoot(&scene, (128, 72), &[&format!("render_scale={scale}")]);
            assert_eq!(st.size, [128, 72]);
            assert_eq!(st.render_size, render, "{name} at {scale}");
            let target = |n: &str| st.frame_graph.targets.iter().find(|t| t.name == n).map(|t| [t.width, t.height]);
            assert_eq!(target("hdr"), Some(render));
            assert_eq!(target("depth"), Some(render));
            assert_eq!(target("post.out"), Some([128, 72]));
            assert!(img.pixels().any(|p| p.0[..3].iter().any(|c| *c > 16)), "{name} at {scale}: black");
            let p = psnr(&img, &full);
            eprintln!("{name} at render_scale {scale}: PSNR {p:.1} dB against scale 1");
            assert!(p >= bound, "{name} at render_scale {scale}: PSNR {p:.1} dB under {bound}");
            // The one-tap filter: a different image, within 2 dB of Catmull-Rom's.
            let (bilinear, _) = shoot(&scene, (128, 72), &[&format!("render_scale={scale}"), "upscale=bilinear"]);
            let pb = psnr(&bilinear, &full);
            eprintln!("{name} at render_scale {scale}, bilinear: PSNR {pb:.1} dB against scale 1");
            assert!(bilinear != img && pb >= bound - 2.0, "{name} at {scale}, bilinear: PSNR {pb:.1} dB");
        }
    }
}

#[test]
fn odd_output_sizes_render_at_every_scale_and_auto_stays_in_range() {
    let scene = demo(&[Effect::Sky, Effect::Bloom, Effect::Fxaa]);
    for (pairs, render) in [
        (vec!["render_scale=0.5"], [51, 29]),
        (vec!["render_scale=0.75"], [76, 43]),
        (vec!["render_scale=1"], [101, 57]),
        (vec!["render_scale=0.5", "post=raster"], [101, 57]),
    ] {
        let (img, st) = shoot(&scene, (101, 57), &pairs);
        assert_eq!(st.render_size, render, "{pairs:?}");
        assert!(img.pixels().any(|p| p.0[..3].iter().any(|c| *c > 16)), "{pairs:?}: black");
    }
    // A target no device meets: once the controller has its samples (8 frames) it steps down,
    // and the targets follow (the stats are the last frame's).
    let (img, st) = shoot_frames(&scene, (101, 57), &["render_scale=auto", "frame_target_ms=0.001"], 16);
    if !st.passes.is_empty() {
        assert!(st.render_scale < 1.0 && st.render_scale >= 0.5, "auto kept {}", st.render_scale);
        assert!(st.render_size[0] < 101 && st.render_size[1] < 57, "{:?}", st.render_size);
    }
    assert!(img.pixels().any(|p| p.0[..3].iter().any(|c| *c > 16)), "auto: black");
    assert!(names(&st).contains(&"post"));
}

#[test]
fn render_scales_outside_half_to_one_and_words_other_than_auto_are_refused() {
    for bad in ["0.3", "abc", "1.5", "0", "-1", "nan", ""] {
        let e = Settings::from_pairs(&[format!("render_scale={bad}")]).unwrap_err().to_string();
        assert!(e.contains("0.5 to 1, or auto"), "render_scale={bad}: {e}");
    }
    for good in ["0.5", "0.75", "1", "auto"] {
        assert!(Settings::from_pairs(&[format!("render_scale={good}")]).is_ok(), "{good}");
    }
    let (code, _, err) = common::run(common::yamidama().args(["render", "--set", "render_scale=0.3"]));
    assert_ne!(code, 0);
    assert!(err.contains("render_scale=0.3: expected a number from 0.5 to 1, or auto"), "{err}");
    assert!(Settings::from_pairs(&["post=fast"]).unwrap_err().to_string().contains("compute or raster"));
}

/// A render-scale change remakes the targets that follow the render size and keeps the others:
/// the shadow maps and their cache survive it, so the last frame of a run whose scale `auto`
/// lowered is the frame a run fixed at that scale makes, and the static casters were drawn once.
#[test]
fn a_new_render_scale_keeps_the_shadow_cache() {
    let scene = fortress();
    let (auto, st) = shoot_frames(&scene, (101, 57), &["render_scale=auto", "frame_target_ms=0.001"], 16);
    if st.passes.is_empty() {
        return; // no timestamps: auto never moves
    }
    assert!(st.render_scale < 1.0, "auto kept {}", st.render_scale);
    let cache = st.shadow_cache.as_ref().expect("the fortress casts shadows through the cache");
    assert_eq!(cache.redraws, 1, "the static casters were drawn again after the scale changed");
    let fixed = format!("render_scale={}", st.render_scale);
    let (same, fs) = shoot_frames(&scene, (101, 57), &[&fixed], 16);
    assert_eq!(fs.render_size, st.render_size);
    assert!(auto == same, "the frame after a scale change differs from one rendered at that scale");
}
