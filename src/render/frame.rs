//! The frame, in order: the one place passes are planned. Each pass module's `add` declares
//! its targets and its pass and returns the targets later passes read; what the features
//! leave out is never declared, so never created. Adding a pass is one module in `passes/`
//! and one line here.

use super::environment::EnvironmentViews;
use super::features::Features;
use super::frame_data::MainFrame;
use super::graph::Size;
use super::graph::{ExternalImage, FramePlan, TargetDesc, TargetId, TargetKind};
use super::passes::post;
use super::passes::{
    bloom, forward, fxaa, gbuffer, light_cull, light_data, lighting, overlay, readback, shadow_map, tonemap,
};

/// The targets the renderer itself reads: the output, and its read-back copy offscreen.
#[derive(Clone, Copy, Debug)]
pub struct FrameTargets {
    pub output: TargetId,
    pub readback: Option<TargetId>,
}

/// Plans the frame for `features`. `atlas` is the overlay's texture (with the overlay).
pub fn plan<'a>(
    features: &Features,
    env: &EnvironmentViews,
    atlas: Option<ExternalImage>,
) -> (FramePlan<'a, MainFrame>, FrameTargets) {
    let mut plan = FramePlan::default();
    plan.set_render_scale(features.render_scale.0);
    let mut output_desc = TargetDesc::screen("output", features.output.format()).sized(Size::Screen);
    output_desc.kind = TargetKind::Output;
    let output = plan.target(output_desc);
    let g = gbuffer::add(&mut plan, features);
    // The map, its cache and its blur (shadow_map.rs).
    let shadow = features.shadows.map(|s| shadow_map::add(&mut plan, features, &s));
    // Without lights nothing reads the lights' image: the lighting pass binds a placeholder.
    let light_data = (features.lights > 0).then(|| light_data::add(&mut plan, features.lights));
    let tile_lists = features.light_lists.map(|lists| (lists, light_cull::add(&mut plan, &lists, &g)));
    let hdr = lighting::add(&mut plan, features, &g, shadow.as_ref(), env, light_data, tile_lists);
    if features.forward() {
        forward::add(&mut plan, features, hdr, g.depth, env);
    }
    let bloom = features.bloom_levels.map(|levels| bloom::add(&mut plan, hdr, levels));
    if features.post_compute {
        post::add(&mut plan, features, hdr, bloom, output);
    } else {
        let tonemapped = tonemap::add(&mut plan, features, hdr, bloom, output);
        if let Some(preset) = features.fxaa {
            fxaa::add(&mut plan, tonemapped, output, preset);
        }
    }
    if let (true, Some(atlas)) = (features.overlay, atlas) {
        overlay::add(&mut plan, output, atlas);
    }
    let readback = features.offscreen().then(|| readback::add(&mut plan, output));
    (plan, FrameTargets { output, readback })
}

#[cfg(test)]
mod tests {
    use ash::vk;

    use super::*;
    use crate::render::passes::OutputKind;
    use crate::scene::{Effect, Effects};
    use crate::settings::{PostMode, Settings};

    /// The pass names with raster post (the reference): compute post's are tested on their own.
    fn names(effects: &[Effect], output: OutputKind, settings: &Settings) -> Vec<&'static str> {
        let effects: Effects = effects.iter().copied().collect();
        let settings = &Settings { post: PostMode::Raster, ..settings.clone() };
        let f = Features::resolve(&effects, settings, output, false, settings.overlay);
        let atlas = ExternalImage { view: vk::ImageView::null(), sampler: vk::Sampler::null() };
        plan(&f, &EnvironmentViews::default(), Some(atlas)).0.pass_names()
    }

    #[test]
    fn plan_runs_only_what_the_scene_and_output_need() {
        let s = Settings::default();
        let window = OutputKind::Swapchain(vk::Format::B8G8R8A8_SRGB);
        let off = OutputKind::Offscreen;
        assert_eq!(names(&[], window, &s), vec!["gbuffer", "lighting", "tonemap"]);
        assert_eq!(names(&[Effect::Sky], off, &s), vec!["gbuffer", "lighting", "forward", "tonemap", "readback"]);
        // The shadow cache (on by default): the static casters and their blur, the copy back
        // from it, the moving casters and the blur of what they changed.
        assert_eq!(
            names(&[Effect::Shadows], window, &s),
            vec![
                "gbuffer",
                "shadow_cache",
                "shadow_cache_blur",
                "shadow_restore",
                "shadow_map",
                "shadow_blur_h",
                "shadow_blur_v",
                "lighting",
                "tonemap"
            ]
        );
        let uncached = Settings::from_pairs(&["shadow_cache=off"]).unwrap();
        assert_eq!(
            names(&[Effect::Shadows], window, &uncached),
            vec!["gbuffer", "shadow_map", "shadow_blur_h", "shadow_blur_v", "lighting", "tonemap"]
        );
        // PCF and an unblurred VSM need no blur passes.
        let cached = ["gbuffer", "shadow_cache", "shadow_restore", "shadow_map", "lighting", "tonemap"];
        let pcf = Settings::from_pairs(&["shadow_filter=pcf5"]).unwrap();
        assert_eq!(names(&[Effect::Shadows], window, &pcf), cached);
        let sharp = Settings::from_pairs(&["shadow_blur=0"]).unwrap();
        assert_eq!(names(&[Effect::Shadows], window, &sharp), cached);
        let pcf = Settings::from_pairs(&["shadow_filter=pcf5", "shadow_cache=off"]).unwrap();
        assert_eq!(names(&[Effect::Shadows], window, &pcf), vec!["gbuffer", "shadow_map", "lighting", "tonemap"]);
        // The game's overlay comes last before the read-back, and only when asked for.
        let game = Settings { overlay: true, ..Default::default() };
        assert_eq!(names(&[], off, &game), vec!["gbuffer", "lighting", "tonemap", "overlay", "readback"]);
        assert!(!names(&[Effect::Sky], off, &s).contains(&"overlay"));
        let all = [Effect::Bloom, Effect::Fxaa, Effect::Particles];
        assert_eq!(
            names(&all, off, &s),
            vec!["gbuffer", "lighting", "forward", "bloom", "tonemap", "fxaa", "readback"]
        );
    }

    #[test]
    fn every_declaration_agrees_with_its_layout() {
        let stored = Settings::from_pairs(&["position=stored", "shadow_filter=vsm"]).unwrap();
        for settings in [Settings { overlay: true, ..Default::default() }, stored] {
            let all = Effect::ALL.iter().copied().collect();
            let f = Features::resolve(&all, &settings, OutputKind::Offscreen, true, settings.overlay);
            let atlas = ExternalImage { view: vk::ImageView::null(), sampler: vk::Sampler::null() };
            let (plan, _) = plan(&f, &EnvironmentViews::default(), Some(atlas));
            for decl in plan.decls() {
                decl.check_bindings().unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }

    #[test]
    fn the_description_shows_targets_only_when_used_and_every_needed_barrier() {
        let effects: Effects = [Effect::Bloom].into_iter().collect();
        let raster = Settings { post: PostMode::Raster, ..Default::default() };
        let f = Features::resolve(&effects, &raster, OutputKind::Offscreen, false, false);
        let d = plan(&f, &EnvironmentViews::default(), None).0.describe(vk::Extent2D { width: 64, height: 32 }, false);
        let target = |n: &str| d.targets.iter().find(|t| t.name == n).cloned();
        assert_eq!(target("bloom.down0").map(|t| (t.width, t.height)), Some((32, 16)));
        assert!(target("shadow.depth").is_none() && target("gbuffer.position").is_none());
        let lighting = d.passes.iter().find(|p| p.name == "lighting").expect("lighting");
        assert!(lighting.reads.contains(&"depth".to_string()) && lighting.writes == vec!["hdr".to_string()]);
        // The G-buffer's depth goes from attachment to sampled: one barrier before lighting.
        assert!(lighting.barriers.iter().any(|b| b.starts_with("depth: DEPTH_STENCIL_ATTACHMENT_OPTIMAL")));
        let tonemap = d.passes.iter().find(|p| p.name == "tonemap").expect("tonemap");
        assert!(tonemap.reads.contains(&"bloom.up0".to_string()));
    }

    #[test]
    fn a_swapchain_frame_starts_its_output_at_the_acquire_stage() {
        let window = OutputKind::Swapchain(vk::Format::B8G8R8A8_SRGB);
        let raster = Settings { post: PostMode::Raster, ..Default::default() };
        let f = Features::resolve(&Effects::new(), &raster, window, false, false);
        let d = plan(&f, &EnvironmentViews::default(), None).0.describe(vk::Extent2D { width: 8, height: 8 }, true);
        let tonemap = d.passes.iter().find(|p| p.name == "tonemap").expect("tonemap");
        let output = tonemap.barriers.iter().find(|b| b.starts_with("output:")).expect("a barrier on the output");
        assert!(output.contains("(COLOR_ATTACHMENT_OUTPUT -> COLOR_ATTACHMENT_OUTPUT)"), "{output}");
        // Compute post copies into the swapchain image: its transition waits for the acquire.
        let f = Features::resolve(&Effects::new(), &Settings::default(), window, false, false);
        let d = plan(&f, &EnvironmentViews::default(), None).0.describe(vk::Extent2D { width: 8, height: 8 }, true);
        let copy = d.passes.iter().find(|p| p.name == "post_copy").expect("post_copy");
        let output = copy.barriers.iter().find(|b| b.starts_with("output:")).expect("a barrier on the output");
        assert!(output.contains("TRANSFER_DST_OPTIMAL (COLOR_ATTACHMENT_OUTPUT -> TRANSFER)"), "{output}");
    }

    #[test]
    fn compute_post_is_one_pass_and_a_copy_and_only_the_scene_follows_the_render_scale() {
        let all = [Effect::Bloom, Effect::Fxaa];
        let post = |pairs: &[&str]| {
            let effects: Effects = all.iter().copied().collect();
            let s = Settings::from_pairs(pairs).unwrap();
            let f = Features::resolve(&effects, &s, OutputKind::Offscreen, false, false);
            plan(&f, &EnvironmentViews::default(), None).0.describe(vk::Extent2D { width: 101, height: 57 }, false)
        };
        let d = post(&[]);
        let names: Vec<&str> = d.passes.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, vec!["gbuffer", "lighting", "bloom", "post", "post_copy", "readback"]);
        let steps = |d: &crate::render::graph::describe::FrameDescription| {
            d.passes.iter().find(|p| p.name == "post").map(|p| p.steps)
        };
        // Tonemap then FXAA; with an upscale, FXAA at the render size and the upscale after.
        assert_eq!(steps(&d), Some(2));
        let half = post(&["render_scale=0.5"]);
        assert_eq!(steps(&half), Some(3));
        let size = |d: &crate::render::graph::describe::FrameDescription, n: &str| {
            d.targets.iter().find(|t| t.name == n).map(|t| (t.width, t.height))
        };
        assert_eq!(size(&half, "hdr"), Some((51, 29)));
        assert_eq!(size(&half, "depth"), Some((51, 29)));
        assert_eq!(size(&half, "bloom.down0"), Some((25, 14)));
        assert_eq!(size(&half, "post.fxaa"), Some((51, 29)));
        assert_eq!(size(&half, "post.out"), Some((101, 57)));
        assert_eq!(size(&half, "output"), Some((101, 57)));
        // Raster post has no upscale: it renders at the output's size whatever the scale.
        let raster = post(&["render_scale=0.5", "post=raster"]);
        assert_eq!(size(&raster, "hdr"), Some((101, 57)));
        assert!(raster.passes.iter().any(|p| p.name == "tonemap") && steps(&raster).is_none());
    }
}
