//! The passes of a frame, one module each, and the plan that picks them.

pub mod bloom;
pub mod forward;
pub mod fxaa;
pub mod gbuffer;
pub mod lighting;
pub mod overlay;
pub mod readback;
pub mod screen_compute;
pub mod shadow_blur;
pub mod shadow_map;
pub mod tonemap;

use std::sync::Arc;

use ash::vk;

use crate::scene::{Effect, Effects};
use crate::vk::descriptors::{BindingDesc, DescriptorSetLayout};
use crate::vk::pipeline::{PipelineCache, PipelineLayout};
use crate::vk::{Gpu, VkResult};

use super::graph::{Pass, TargetConfig};
use crate::settings::ShadowFilter;

/// A pipeline's interface written by hand: its shaders, set layouts and push constants. The
/// pass creates its Vulkan layout from this, and the test `shader_layouts` checks it against
/// the SPIR-V of `shaders`.
pub struct PipelineLayoutDesc {
    pub name: &'static str,
    pub shaders: &'static [&'static str],
    /// Set layouts by set number (0 = per frame, 1 = per pass, 2 = per draw).
    pub sets: &'static [&'static [BindingDesc]],
    /// (stages, size in bytes); offsets are 0.
    pub push_constants: Option<(vk::ShaderStageFlags, u32)>,
}

impl PipelineLayoutDesc {
    /// Creates the set layouts other than set 0 (shared, passed in) and the pipeline layout.
    pub fn create(
        &self,
        gpu: &Arc<Gpu>,
        frame_layout: &DescriptorSetLayout,
    ) -> VkResult<(Vec<DescriptorSetLayout>, PipelineLayout)> {
        let mut own = Vec::new();
        for (i, set) in self.sets.iter().enumerate().skip(1) {
            own.push(DescriptorSetLayout::new(gpu, set, &format!("{} set {i}", self.name))?);
        }
        let mut refs: Vec<&DescriptorSetLayout> = vec![frame_layout];
        refs.extend(own.iter());
        let ranges: Vec<_> = self
            .push_constants
            .iter()
            .map(|(stages, size)| vk::PushConstantRange { stage_flags: *stages, offset: 0, size: *size })
            .collect();
        let layout = PipelineLayout::new(gpu, &refs, &ranges, &format!("{} layout", self.name))?;
        Ok((own, layout))
    }
}

/// Every pipeline layout of every pass, for the layout test.
pub fn all_pipeline_layouts() -> Vec<&'static PipelineLayoutDesc> {
    vec![
        &gbuffer::LAYOUT,
        &shadow_map::LAYOUT,
        &shadow_blur::LAYOUT,
        &lighting::LAYOUT,
        &forward::LAYOUT,
        &bloom::LAYOUT,
        &tonemap::LAYOUT,
        &fxaa::LAYOUT,
        &overlay::LAYOUT,
    ]
}

/// Where a frame's output goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// A swapchain image of this format.
    Swapchain(vk::Format),
    /// An offscreen RGBA8 sRGB image, copied to a host buffer after each frame.
    Offscreen,
}

impl OutputKind {
    pub fn format(self) -> vk::Format {
        match self {
            OutputKind::Swapchain(f) => f,
            OutputKind::Offscreen => vk::Format::R8G8B8A8_SRGB,
        }
    }
}

/// Names of the passes a frame will run, in order, for the scene's effects, the settings and
/// the output. The renderer creates exactly these; anything not listed is never created.
pub fn plan(effects: &Effects, output: OutputKind, settings: &crate::settings::Settings) -> Vec<&'static str> {
    let mut names = vec![gbuffer::NAME];
    if effects.contains(&Effect::Shadows) {
        names.push(shadow_map::NAME);
        if settings.shadow.filter == ShadowFilter::Vsm && settings.shadow.blur_radius > 0 {
            names.push(shadow_blur::NAME_H);
            names.push(shadow_blur::NAME_V);
        }
    }
    names.push(lighting::NAME);
    if effects.contains(&Effect::Sky) || effects.contains(&Effect::Particles) {
        names.push(forward::NAME);
    }
    if effects.contains(&Effect::Bloom) {
        names.push(bloom::NAME);
    }
    names.push(tonemap::NAME);
    if effects.contains(&Effect::Fxaa) {
        names.push(fxaa::NAME);
    }
    if settings.overlay {
        names.push(overlay::NAME);
    }
    if output == OutputKind::Offscreen {
        names.push(readback::NAME);
    }
    names
}

/// Creates the planned passes.
#[allow(clippy::too_many_arguments)] // the frame's shared objects, then what picks the passes
pub fn create(
    gpu: &Arc<Gpu>,
    cache: &PipelineCache,
    frame_layout: &DescriptorSetLayout,
    effects: &Effects,
    output: OutputKind,
    skinned: bool,
    settings: &crate::settings::Settings,
    env: &super::environment::EnvironmentViews,
    atlas: Option<&crate::ui::Atlas>,
) -> VkResult<Vec<Box<dyn Pass>>> {
    let stored = settings.position == crate::settings::PositionMode::Stored;
    let shadows = effects.contains(&Effect::Shadows).then_some(settings.shadow.filter);
    let config = TargetConfig::from_settings(settings);
    let vsm = shadows == Some(ShadowFilter::Vsm);
    let (radius, bits) = (settings.shadow.blur_radius, settings.shadow.moment_bits);
    let mut passes: Vec<Box<dyn Pass>> = Vec::new();
    for name in plan(effects, output, settings) {
        let pass: Box<dyn Pass> = match name {
            gbuffer::NAME => Box::new(gbuffer::GbufferPass::new(gpu, cache, frame_layout, skinned, stored)?),
            shadow_map::NAME => {
                Box::new(shadow_map::ShadowMapPass::new(gpu, cache, frame_layout, &config, skinned, vsm)?)
            }
            shadow_blur::NAME_H => {
                Box::new(shadow_blur::ShadowBlurPass::new(gpu, cache, frame_layout, radius, bits, false)?)
            }
            shadow_blur::NAME_V => {
                Box::new(shadow_blur::ShadowBlurPass::new(gpu, cache, frame_layout, radius, bits, true)?)
            }
            lighting::NAME => {
                Box::new(lighting::LightingPass::new(gpu, cache, frame_layout, settings.tile, stored, shadows, env)?)
            }
            forward::NAME => Box::new(forward::ForwardPass::new(
                gpu,
                cache,
                frame_layout,
                env,
                effects.contains(&Effect::Sky),
                effects.contains(&Effect::Particles),
            )?),
            bloom::NAME => Box::new(bloom::BloomPass::new(gpu, cache, frame_layout, settings.bloom.levels)?),
            tonemap::NAME => Box::new(tonemap::TonemapPass::new(
                gpu,
                cache,
                frame_layout,
                output.format(),
                effects.contains(&Effect::Fxaa),
                effects.contains(&Effect::Bloom).then(|| bloom::result(settings.bloom.levels)),
            )?),
            fxaa::NAME => Box::new(fxaa::new(gpu, cache, frame_layout, output.format(), settings.fxaa)?),
            overlay::NAME => {
                let atlas = atlas.expect("the renderer builds the atlas when the overlay is on");
                Box::new(overlay::OverlayPass::new(gpu, cache, frame_layout, output.format(), atlas)?)
            }
            readback::NAME => Box::new(readback::ReadbackPass),
            other => unreachable!("plan() named an unknown pass '{other}'"),
        };
        passes.push(pass);
    }
    Ok(passes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plan_runs_only_what_the_scene_and_output_need() {
        let none = Effects::new();
        let sky: Effects = [Effect::Sky].into_iter().collect();
        let shadows: Effects = [Effect::Shadows].into_iter().collect();
        let s = crate::settings::Settings::default();
        assert_eq!(
            plan(&none, OutputKind::Swapchain(vk::Format::B8G8R8A8_SRGB), &s),
            vec!["gbuffer", "lighting", "tonemap"]
        );
        assert_eq!(
            plan(&sky, OutputKind::Offscreen, &s),
            vec!["gbuffer", "lighting", "forward", "tonemap", "readback"]
        );
        let window = OutputKind::Swapchain(vk::Format::B8G8R8A8_SRGB);
        assert_eq!(
            plan(&shadows, window, &s),
            vec!["gbuffer", "shadow_map", "shadow_blur_h", "shadow_blur_v", "lighting", "tonemap"]
        );
        // PCF and an unblurred VSM need no blur passes.
        let pcf = crate::settings::Settings::from_pairs(&["shadow_filter=pcf5"]).unwrap();
        assert_eq!(plan(&shadows, window, &pcf), vec!["gbuffer", "shadow_map", "lighting", "tonemap"]);
        // The game's overlay comes last before the read-back, and only when asked for.
        let game = crate::settings::Settings { overlay: true, ..Default::default() };
        assert_eq!(
            plan(&none, OutputKind::Offscreen, &game),
            vec!["gbuffer", "lighting", "tonemap", "overlay", "readback"]
        );
        assert!(!plan(&sky, OutputKind::Offscreen, &s).contains(&"overlay"));
        let sharp = crate::settings::Settings::from_pairs(&["shadow_blur=0"]).unwrap();
        assert_eq!(plan(&shadows, window, &sharp), vec!["gbuffer", "shadow_map", "lighting", "tonemap"]);
    }
}
