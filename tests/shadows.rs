//! The sun's shadows through the real passes on lavapipe: every filter (VSM, hard, 2x2 and
//! 5x5 PCF) against a CPU ray cast of the same scene, the hard cases (grazing light on a flat
//! floor, overlapping occluders, receivers past the map's border), the shader functions that
//! guard the moments and the blur against degenerate values, and the effect's targets and
//! passes existing only when the scene asks for shadows.

mod common;

use common::{assert_no_validation_messages, small_render};
use glam::{Mat4, Quat, Vec3, Vec4Swizzles};
use yamidama::app::create_context;
use yamidama::app::headless::{render_scene, RenderArgs};
use yamidama::render::frame_data::{Camera, View};
use yamidama::render::shader_test::run_table;
use yamidama::render::stats::Stats;
use yamidama::scene::{Draw, Effect, Material, Scene};

const W: u32 = 128;
const H: u32 = 96;

/// A floor and axis-aligned boxes (centre, half extents) under a sun, with shadows on.
fn scene(boxes: &[(Vec3, Vec3)], towards_sun: Vec3, eye: Vec3, target: Vec3) -> Scene {
    let mut s = Scene::load(None).expect("built-in scene");
    let (plane, cube) = (0, 1); // meshes of the built-in scene
    let stone = Material::dielectric(Vec3::splat(0.5), 0.8);
    s.draws = vec![Draw {
        mesh: plane,
        transform: Mat4::from_scale(Vec3::new(40.0, 1.0, 40.0)),
        material: stone,
        anim: None,
        morph_weights: Vec::new(),
    }];
    for (c, h) in boxes {
        s.draws.push(Draw {
            mesh: cube,
            transform: Mat4::from_scale_rotation_translation(*h * 2.0, Quat::IDENTITY, *c),
            material: stone,
            anim: None,
            morph_weights: Vec::new(),
        });
    }
    s.lights.clear();
    s.sun.direction = towards_sun.normalize();
    s.camera.position = eye;
    s.camera.target = target;
    s.camera.fov_y_degrees = 50.0;
    s.effects = [Effect::Shadows].into_iter().collect();
    s
}

struct Shot {
    /// The sun's visibility per pixel (the `shadow` view stores it as v * 255).
    visibility: Vec<f32>,
    stats: Stats,
}

fn shoot(s: &Scene, configure: impl Fn(&mut RenderArgs)) -> Shot {
    let mut args = small_render(W, H);
    args.frames = 1;
    args.view = View::Shadow;
    args.settings.shadow.size = 1024;
    configure(&mut args);
    let out = render_scene(s, &args, &[]).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    let visibility = out.image.pixels().map(|p| p.0[0] as f32 / 255.0).collect();
    Shot { visibility, stats: out.stats }
}

fn ray_box(o: Vec3, d: Vec3, c: Vec3, h: Vec3) -> bool {
    let (lo, hi) = (c - h, c + h);
    let inv = d.recip();
    let t1 = (lo - o) * inv;
    let t2 = (hi - o) * inv;
    let near = t1.min(t2).max_element();
    let far = t1.max(t2).min_element();
    far >= near.max(0.0)
}

/// Per pixel: where the camera ray meets the floor (y = 0), if it does.
fn floor_points(s: &Scene) -> Vec<Option<Vec3>> {
    let cam = Camera::looking_at(s.camera.position, s.camera.target, s.camera.fov_y_degrees);
    let inv = (cam.projection(W as f32 / H as f32) * cam.view()).inverse();
    let mut out = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let ndc = |depth: f32| {
                let p = inv
                    * glam::Vec4::new(
                        (x as f32 + 0.5) / W as f32 * 2.0 - 1.0,
                        (y as f32 + 0.5) / H as f32 * 2.0 - 1.0,
                        depth,
                        1.0,
                    );
                p.xyz() / p.w
            };
            let (a, b) = (ndc(1.0), ndc(0.5));
            let d = (b - a).normalize();
            // The floor is 40 m square; beyond it the pixel shows nothing.
            let hit = (d.y < -1e-4).then(|| a + d * (-a.y / d.y));
            out.push(hit.filter(|p| p.x.abs() < 19.5 && p.z.abs() < 19.5));
        }
    }
    out
}

/// For floor pixels not covered by a box: Some(true) if the sun is hidden from every point
/// within `margin` of it, Some(false) if from none, None near an edge or off the floor.
fn classify(s: &Scene, boxes: &[(Vec3, Vec3)], margin: f32) -> Vec<Option<bool>> {
    let sun = s.sun.direction.normalize();
    let cam = s.camera.position;
    floor_points(s)
        .into_iter()
        .map(|p| {
            let p = p?;
            // Pixels where a box stands between the camera and the floor show the box.
            if boxes.iter().any(|(c, h)| ray_box(cam, (p - cam).normalize(), *c, *h + 0.05)) {
                return None;
            }
            let mut hidden = 0;
            // The point and a ring of 16 around it.
            let offsets: Vec<(f32, f32)> = std::iter::once((0.0, 0.0))
                .chain((0..16).map(|k| {
                    let a = k as f32 * std::f32::consts::TAU / 16.0;
                    (a.cos(), a.sin())
                }))
                .collect();
            for &(dx, dz) in &offsets {
                let q = p + Vec3::new(dx * margin, 0.001, dz * margin);
                if boxes.iter().any(|(c, h)| ray_box(q, sun, *c, *h)) {
                    hidden += 1;
                }
            }
            match hidden {
                0 => Some(false),
                n if n == offsets.len() => Some(true),
                _ => None,
            }
        })
        .collect()
}

const FILTERS: [&str; 4] = ["vsm", "hard", "pcf2", "pcf5"];

#[test]
fn every_filter_shadows_what_a_ray_cast_hides_and_lights_the_rest() {
    let boxes =
        [(Vec3::new(0.0, 2.0, 0.0), Vec3::new(1.5, 0.1, 1.0)), (Vec3::new(-3.0, 0.75, -2.0), Vec3::splat(0.75))];
    let s = scene(&boxes, Vec3::new(0.8, 1.0, 0.5), Vec3::new(-7.0, 8.0, -6.0), Vec3::new(-1.0, 0.0, -1.0));
    let truth = classify(&s, &boxes, 0.35);
    let (shadowed, lit) =
        (truth.iter().filter(|t| **t == Some(true)).count(), truth.iter().filter(|t| **t == Some(false)).count());
    assert!(shadowed > 150 && lit > 3000, "the scene shows both: {shadowed} shadowed, {lit} lit pixels");
    // VSM also with 16-bit moments, whose rounding the bound allows for (shadow.glsl): read as
    // exact, they leaked light into 26 of these shadowed pixels.
    let runs = FILTERS.iter().map(|f| (*f, "32")).chain([("vsm", "16")]);
    for (filter, bits) in runs {
        let shot = shoot(&s, |a| {
            a.settings.apply(&format!("shadow_filter={filter}")).unwrap();
            a.settings.apply(&format!("shadow_moments={bits}")).unwrap();
        });
        let filter = format!("{filter} ({bits}-bit moments)");
        let filter = filter.as_str();
        let mut wrong_dark = 0;
        let mut wrong_lit = 0;
        for (v, t) in shot.visibility.iter().zip(&truth) {
            match t {
                Some(true) if *v > 0.1 => wrong_lit += 1,
                Some(false) if *v < 0.95 => wrong_dark += 1,
                _ => {}
            }
        }
        assert_eq!(wrong_dark, 0, "{filter}: {wrong_dark} of {lit} lit pixels darkened (acne or bleeding)");
        assert_eq!(wrong_lit, 0, "{filter}: {wrong_lit} of {shadowed} shadowed pixels lit");
        let names: Vec<_> = shot.stats.passes.iter().map(|p| p.name.as_str()).collect();
        assert!(names.contains(&"shadow_map"), "{filter}: {names:?}");
        assert_eq!(names.contains(&"shadow_blur_h"), filter.starts_with("vsm"), "{filter}: {names:?}");
    }
}

#[test]
fn grazing_sun_on_a_flat_floor_gives_no_acne() {
    // 8 degrees above the horizon: the depth changes by seven texels' worth per texel.
    let towards_sun = Vec3::new(1.0, (8f32).to_radians().tan(), 0.2);
    let s = scene(&[], towards_sun, Vec3::new(0.0, 4.0, 8.0), Vec3::new(0.0, 0.0, -4.0));
    let floor = floor_points(&s);
    for filter in FILTERS {
        for bits in ["32", "16"] {
            if bits == "16" && filter != "vsm" {
                continue;
            }
            let shot = shoot(&s, |a| {
                a.settings.apply(&format!("shadow_filter={filter}")).unwrap();
                a.settings.apply(&format!("shadow_moments={bits}")).unwrap();
            });
            let darkest =
                shot.visibility.iter().zip(&floor).filter(|(_, p)| p.is_some()).map(|(v, _)| *v).fold(1.0f32, f32::min);
            assert!(darkest >= 0.95, "{filter} ({bits}-bit moments): a bare floor darkened to {darkest}");
        }
    }
}

#[test]
fn overlapping_occluders_bleed_no_more_than_the_reduction_allows() {
    // A high slab over a low one: under both, VSM's bound lets light through (bleeding) in
    // proportion to the depth gap; the reduction cuts it.
    let boxes =
        [(Vec3::new(0.0, 5.0, 0.0), Vec3::new(2.5, 0.05, 2.5)), (Vec3::new(0.0, 0.6, 0.0), Vec3::new(0.9, 0.05, 0.9))];
    let s = scene(&boxes, Vec3::new(0.15, 1.0, 0.1), Vec3::new(0.0, 3.5, 7.0), Vec3::new(0.0, 0.0, 0.0));
    let truth = classify(&s, &boxes, 0.35);
    for bits in ["32", "16"] {
        let worst_in_shadow = |bleed: &str| {
            let shot = shoot(&s, |a| {
                a.settings.apply(&format!("shadow_bleed={bleed}")).unwrap();
                a.settings.apply(&format!("shadow_moments={bits}")).unwrap();
            });
            shot.visibility
                .iter()
                .zip(&truth)
                .filter(|(_, t)| **t == Some(true))
                .map(|(v, _)| *v)
                .fold(0.0f32, f32::max)
        };
        let (raw, reduced) = (worst_in_shadow("0"), worst_in_shadow("0.3"));
        assert!(reduced <= raw, "{bits}-bit moments: the reduction never adds light: {reduced} > {raw}");
        assert!(reduced <= 0.1, "{bits}-bit moments: with the default reduction, shadowed floor reaches {reduced}");
    }
}

#[test]
fn receivers_past_the_maps_border_are_lit_and_finite() {
    // The map covers 4 m from the camera; a box 25 m away casts nothing beyond the map.
    let boxes = [(Vec3::new(0.0, 1.0, -25.0), Vec3::new(3.0, 1.0, 0.5))];
    let s = scene(&boxes, Vec3::new(0.0, 1.0, 1.0), Vec3::new(0.0, 2.0, 6.0), Vec3::new(0.0, 0.5, -20.0));
    let floor = floor_points(&s);
    for filter in FILTERS {
        let shot = shoot(&s, |a| {
            a.settings.apply(&format!("shadow_filter={filter}")).unwrap();
            a.settings.apply("shadow_distance=4").unwrap();
        });
        let cam = s.camera.position;
        for (v, p) in shot.visibility.iter().zip(&floor) {
            let Some(p) = p else { continue };
            if (p - cam).length() > 12.0 && !ray_box(cam, (*p - cam).normalize(), boxes[0].0, boxes[0].1 + 0.05) {
                assert!(*v >= 0.99, "{filter}: floor beyond the map at {p} has visibility {v}");
            }
        }
    }
}

#[test]
fn shadow_targets_and_passes_exist_only_with_the_effect() {
    let boxes = [(Vec3::new(0.0, 1.0, 0.0), Vec3::splat(0.5))];
    let mut s = scene(&boxes, Vec3::new(0.3, 1.0, 0.2), Vec3::new(0.0, 5.0, 6.0), Vec3::ZERO);
    let size = 512u64;
    let memory = |st: &Stats| st.gpu_memory_bytes.get("shadow_maps").copied().unwrap_or(0);
    let names = |st: &Stats| st.passes.iter().map(|p| p.name.clone()).collect::<Vec<_>>();
    let setup = |filter: &'static str, bits: &'static str| {
        move |a: &mut RenderArgs| {
            a.settings.apply("shadow_size=512").unwrap();
            a.settings.apply(&format!("shadow_filter={filter}")).unwrap();
            a.settings.apply(&format!("shadow_moments={bits}")).unwrap();
            a.settings.apply("shadow_cache=off").unwrap();
        }
    };
    // Without the shadow cache (render/shadow_cache.rs; below with it). VSM: depth (4 bytes), moments and the blur's intermediate (8 bytes each, or 4 at 16 bits).
    let vsm = shoot(&s, setup("vsm", "32")).stats;
    assert_eq!(memory(&vsm), size * size * (4 + 8 + 8));
    assert!(vsm.targets.iter().any(|t| t == "shadow.moments") && vsm.targets.iter().any(|t| t == "shadow.blur"));
    let vsm16 = shoot(&s, setup("vsm", "16")).stats;
    assert_eq!(memory(&vsm16), size * size * (4 + 4 + 4));
    // PCF: the depth map alone, no blur.
    let pcf = shoot(&s, setup("pcf5", "32")).stats;
    assert_eq!(memory(&pcf), size * size * 4);
    assert_eq!(names(&pcf), ["gbuffer", "shadow_map", "lighting", "post", "post_copy", "readback"]);
    // The cache doubles the maps (the static casters' depth and moments besides the frame's)
    // and keeps the blurred moments of both.
    let cached = |filter: &'static str| {
        move |a: &mut RenderArgs| {
            setup(filter, "32")(a);
            a.settings.apply("shadow_cache=on").unwrap();
        }
    };
    let vsm = shoot(&s, cached("vsm")).stats;
    assert_eq!(memory(&vsm), size * size * (2 * (4 + 8) + 8 + 2 * 8));
    let pcf = shoot(&s, cached("pcf5")).stats;
    assert_eq!(memory(&pcf), size * size * 2 * 4);
    let shadow_passes: Vec<String> = names(&pcf).into_iter().filter(|n| n.starts_with("shadow")).collect();
    assert_eq!(shadow_passes, ["shadow_cache", "shadow_restore", "shadow_map"]);
    // Without the effect: no shadow target, no shadow memory, no shadow pass.
    s.effects.clear();
    let none = shoot(&s, setup("vsm", "32")).stats;
    assert_eq!(memory(&none), 0);
    assert!(!none.gpu_memory_bytes.contains_key("shadow_maps"));
    assert!(none.targets.iter().all(|t| !t.starts_with("shadow")), "{:?}", none.targets);
    assert_eq!(names(&none), ["gbuffer", "lighting", "post", "post_copy", "readback"]);
}

/// The moments a fragment writes and the blur's tap accumulation (shadow.glsl), driven with
/// degenerate values: depth outside [0, 1], NaN and Inf, huge slopes; and runs of taps with
/// NaN or Inf among them, which must be dropped rather than spread.
#[test]
fn moments_and_blur_stay_finite_whatever_they_are_fed() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    // Rows: (z, dz/dx, dz/dy, unused) for the moments; (m1, m2) of the same rows as a run of
    // blur taps with weights 1, 2, 1 over each row and its neighbours.
    let rows: Vec<[f32; 4]> = vec![
        [0.25, 0.0, 0.0, 0.0],
        [0.5, 0.01, -0.02, 0.0],
        [-3.0, 0.0, 0.0, 0.0],
        [7.0, 0.0, 0.0, 0.0],
        [nan, 0.0, 0.0, 0.0],
        [inf, 0.0, 0.0, 0.0],
        [0.4, 1e20, -1e20, 0.0],
        [0.4, nan, inf, 0.0],
        [0.6, 0.0, 0.0, 0.0],
    ];
    let out = run_table(&ctx.gpu, "tests/shadow_moments.comp", &rows, 1).expect("shader test");
    for (r, o) in rows.iter().zip(&out) {
        let z = if r[0].is_finite() { r[0].clamp(0.0, 1.0) } else { 1.0 };
        assert!(o.iter().all(|x| x.is_finite()), "{r:?} -> {o:?}");
        assert!((o[0] - z).abs() < 1e-6, "{r:?}: first moment {} (want {z})", o[0]);
        assert!(o[1] >= z * z - 1e-6 && o[1] <= 1.0 && o[1] <= z * z + 0.01 + 1e-6, "{r:?}: second moment {}", o[1]);
    }
    // The blur over the raw rows (as moments): finite rows average exactly; NaN/Inf drop out.
    for (i, o) in out.iter().enumerate() {
        let mut acc = (0.0f64, 0.0f64, 0.0f64);
        for (j, w) in [(i as isize - 1, 1.0), (i as isize, 2.0), (i as isize + 1, 1.0)] {
            let Some(r) = usize::try_from(j).ok().and_then(|j| rows.get(j)) else { continue };
            if r[0].is_finite() && r[1].is_finite() {
                acc = (acc.0 + w * r[0] as f64, acc.1 + w * r[1] as f64, acc.2 + w);
            }
        }
        let want = if acc.2 > 0.0 { ((acc.0 / acc.2) as f32, (acc.1 / acc.2) as f32) } else { (1.0, 1.0) };
        assert!(o[2].is_finite() && o[3].is_finite(), "row {i}: blur gave {o:?}");
        let tol = 1e-4 * want.1.abs().max(1.0);
        if want.1.abs() < 1e10 {
            assert!((o[2] - want.0).abs() <= tol && (o[3] - want.1).abs() <= tol, "row {i}: {o:?}, want {want:?}");
        }
    }
    common::assert_context_clean(ctx);
}
