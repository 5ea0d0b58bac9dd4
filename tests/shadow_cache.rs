//! The static casters' shadow cache (`shadow_cache=on`, render/shadow_cache.rs) against
//! drawing every caster every frame (`shadow_cache=off`): frame after frame of the showcase
//! (skinned figures walking through the map) with the camera moving, a static caster moved,
//! hidden and shown, and left to rest, the images are identical, for VSM (blurred and not)
//! and PCF; and the counters show the static casters were drawn again only when something
//! static changed.

mod common;

use std::path::PathBuf;

use glam::{Mat4, Vec3};
use yamidama::app::{create_context, offscreen_renderer};
use yamidama::assets::scene_file;
use yamidama::frame_input::FrameInput;
use yamidama::render::frame_data::{Camera, View};
use yamidama::render::shadow_cache::MOVING_FRAMES;
use yamidama::scene::Scene;
use yamidama::settings::Settings;

/// What happens before a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    Still,
    /// The camera moves (a metre sideways): the map's fit, so the cache, changes.
    MoveCamera,
    /// The static caster `draw` is moved (it is then a moving caster for a while).
    MoveDraw,
    HideDraw,
    ShowDraw,
}

fn showcase() -> Scene {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/showcase.toml");
    scene_file::load(&p).expect("the showcase")
}

/// A static, unanimated draw near what the camera looks at: the one the script moves.
fn movable_draw(scene: &Scene) -> usize {
    let target = scene.camera.target;
    let mut best = (f32::INFINITY, 0);
    for (i, d) in scene.draws.iter().enumerate() {
        let Some((lo, hi)) = scene.meshes[d.mesh].bounds() else { continue };
        let size = (hi - lo) * d.transform.to_scale_rotation_translation().0;
        if d.anim.is_some() || !d.morph_weights.is_empty() || size.max_element() > 4.0 {
            continue;
        }
        let at = d.transform.transform_point3((lo + hi) * 0.5);
        if at.distance(target) < best.0 {
            best = (at.distance(target), i);
        }
    }
    best.1
}

struct Run {
    images: Vec<image::RgbaImage>,
    /// Per frame: the cache's redraw count after it (cache on).
    redraws: Vec<u64>,
    dirty: Vec<u64>,
}

fn run(scene: &Scene, settings: &[&str], steps: &[Step]) -> Run {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let settings = Settings::from_pairs(settings).unwrap();
    let mut r = offscreen_renderer(&ctx.gpu, scene, (128, 96), View::Lit, &settings).expect("renderer");
    let mut camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    let draw = movable_draw(scene);
    let moved = Mat4::from_translation(Vec3::new(0.4, 0.0, -0.3)) * scene.draws[draw].transform;
    let mut out = Run { images: Vec::new(), redraws: Vec::new(), dirty: Vec::new() };
    for step in steps {
        let transform = match step {
            Step::MoveDraw | Step::ShowDraw => Some(Some(moved)),
            Step::HideDraw => Some(None),
            _ => None,
        };
        if let Some(t) = transform {
            r.apply(FrameInput { draw_transforms: vec![(draw, t)], ..Default::default() });
        }
        if *step == Step::MoveCamera {
            // Far enough to move the map by a step of its coarse grid (shadow_fit::SNAP_TEXELS:
            // about 3 m at 512 texels here); smaller moves keep the map and the cache.
            camera.position += camera.right() * 8.0;
        }
        r.render_offscreen(&camera).expect("frame");
        out.images.push(r.read_output().expect("read back"));
        let s = r.stats().shadow_cache;
        out.redraws.push(s.as_ref().map_or(0, |s| s.redraws));
        out.dirty.push(s.as_ref().map_or(0, |s| s.dirty_texels));
    }
    drop(r);
    common::assert_context_clean(ctx);
    out
}

#[test]
fn cached_shadows_match_drawing_every_caster_frame_after_frame() {
    let scene = showcase();
    use Step::*;
    let mut steps = vec![Still, Still, Still, MoveCamera, Still, Still, MoveDraw, Still, HideDraw, ShowDraw];
    // The moved caster rests: after MOVING_FRAMES it is static again, and the cache takes it.
    steps.extend(std::iter::repeat_n(Still, MOVING_FRAMES as usize + 2));
    let cases: [&[&str]; 3] =
        [&["shadow_size=512"], &["shadow_size=512", "shadow_filter=pcf2"], &["shadow_size=512", "shadow_blur=0"]];
    for case in cases {
        let with = |cache: &'static str| [case, &[cache]].concat();
        let reference = run(&scene, &with("shadow_cache=off"), &steps);
        let cached = run(&scene, &with("shadow_cache=on"), &steps);
        for (f, (a, b)) in reference.images.iter().zip(&cached.images).enumerate() {
            let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
            assert_eq!(differing, 0, "{case:?}, frame {f} ({:?}): {differing} pixels differ", steps[f]);
        }
        // Drawn again: the first frame, the camera's move, the caster's move (it leaves the
        // cache) and its rest (it comes back); never for the figures, nor for hiding and
        // showing a caster that is moving anyway.
        let redrawn: Vec<usize> = (0..steps.len())
            .filter(|&f| cached.redraws[f] > f.checked_sub(1).map_or(0, |p| cached.redraws[p]))
            .collect();
        let rest = 6 + MOVING_FRAMES as usize;
        assert_eq!(redrawn, vec![0, 3, 6, rest], "{case:?}: frames that redrew the cache");
        // The figures move every frame: their texels are redrawn, never the whole map.
        for (f, d) in cached.dirty.iter().enumerate() {
            assert!(*d > 0 && *d < 512 * 512 / 4, "{case:?}, frame {f}: {d} dirty texels");
        }
        assert!(reference.redraws.iter().all(|r| *r == 0), "no cache without it");
    }
}
