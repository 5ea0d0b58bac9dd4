//! Particle effects through the real renderer on lavapipe: flames over the fortress's fire
//! lights brighten the image around each torch and nowhere else, repeat exactly from run to
//! run, and are simulated only while visible or alive: looking away stops every emitter and
//! the fire dies out within its lifetime.

mod common;

use common::{assert_no_validation_messages, small_render};
use yamidama::app::create_context;
use yamidama::app::headless::render;
use yamidama::render::frame_data::{Camera, View};
use yamidama::render::{OutputKind, Renderer, RendererOptions};
use yamidama::scene::{Effect, Scene};

const FORTRESS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/fortress.toml");
/// The courtyard facing the keep's gate, with a torch either side of it.
const GATE_VIEW: &str = "camera=0,2,12,0,2.5,-5";

fn frame(effects: &str) -> (image::RgbaImage, yamidama::render::stats::Stats) {
    let mut args = small_render(160, 90);
    args.scene = Some(FORTRESS.to_string());
    args.frames = 20;
    args.settings.apply(GATE_VIEW).unwrap();
    args.settings.apply(&format!("effects={effects}")).unwrap();
    let out = render(&args, &[]).expect("render");
    assert_no_validation_messages(&out.stats, &out.validation_messages);
    (out.image, out.stats)
}

#[test]
fn flames_light_up_the_torches_and_repeat_exactly() {
    let (plain, none) = frame("sky");
    let (fire, stats) = frame("sky,particles");
    let (again, _) = frame("sky,particles");
    assert_eq!(fire.as_raw(), again.as_raw(), "the same frames twice give the same image");
    assert_eq!(none.particles.emitters, 0, "no particle system without the effect");
    assert!(!none.gpu_memory_bytes.contains_key("particles"));
    let p = &stats.particles;
    assert_eq!(p.emitters, 66, "one emitter per fire light of the fortress");
    assert!(p.visible_emitters > 0 && p.visible_emitters < p.emitters, "{p:?}");
    assert!(p.alive > p.alive_dust, "fire is alive: {p:?}");
    // Brighter somewhere (the flames), never darker by more than the dust's faint cover, and
    // most of the image untouched.
    let mut brighter = 0;
    let mut changed = 0;
    for (a, b) in fire.pixels().zip(plain.pixels()) {
        let d: i32 = (0..3).map(|c| a.0[c] as i32 - b.0[c] as i32).sum();
        if d > 30 {
            brighter += 1;
        }
        if d.abs() > 3 {
            changed += 1;
        }
    }
    assert!(brighter >= 4, "flames should brighten pixels at the torches ({brighter})");
    assert!(changed < fire.pixels().len() / 10, "{changed} pixels changed: more than the effects' footprint");
}

#[test]
fn emitters_out_of_view_spawn_nothing_and_their_fire_dies_out() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("device");
    let counters = ctx.counters.clone();
    {
        let mut scene = Scene::load(Some(FORTRESS)).expect("fortress");
        scene.effects = [Effect::Particles].into_iter().collect();
        let mut r = Renderer::new(
            &ctx.gpu,
            &scene,
            RendererOptions {
                width: 32,
                height: 18,
                output: OutputKind::Offscreen,
                view: View::Lit,
                settings: Default::default(),
                overlay: None,
            },
        )
        .expect("renderer");
        let gate = Camera::looking_at(glam::Vec3::new(0.0, 2.0, 12.0), glam::Vec3::new(0.0, 2.5, -5.0), 60.0);
        for _ in 0..30 {
            r.render_offscreen(&gate).expect("frame");
        }
        r.finish_frames().expect("finish");
        let seen = r.stats().particles;
        assert!(seen.visible_emitters > 0 && seen.alive > seen.alive_dust, "{seen:?}");
        // Straight up at the night sky: no torch in view.
        let sky = Camera::looking_at(glam::Vec3::new(0.0, 2.0, 12.0), glam::Vec3::new(0.0, 50.0, 12.5), 60.0);
        r.render_offscreen(&sky).expect("frame");
        r.finish_frames().expect("finish");
        let first = r.stats().particles;
        assert_eq!(first.visible_emitters, 0, "{first:?}");
        // Still alive right after looking away: what was spawned finishes its life.
        assert!(first.alive > first.alive_dust, "{first:?}");
        // Embers live at most 3 s: after 3.5 s (210 frames of 1/60 s) only dust is left.
        for _ in 0..210 {
            r.render_offscreen(&sky).expect("frame");
        }
        r.finish_frames().expect("finish");
        let later = r.stats().particles;
        assert_eq!(later.visible_emitters, 0);
        assert_eq!(later.alive, later.alive_dust, "fire left after its lifetime: {later:?}");
    }
    drop(ctx);
    let c = counters.counts();
    assert_eq!((c.errors, c.warnings), (0, 0), "{}", counters.messages().join("\n---\n"));
}
