//! What a frame draws, decided once from the scene's effects, the settings and the output:
//! every pass, target, buffer and uniform flag reads this value rather than testing effect
//! names again.

use ash::vk;

use super::passes::OutputKind;
use super::shared_constants::{FRAME_FLAG_BLOOM, FRAME_FLAG_SHADOWS, FRAME_FLAG_SKY_PASS};
use crate::scene::{Effect, Effects};
use crate::settings::{PositionMode, Settings, ShadowFilter};

/// The sun's shadow map, when the scene has the `shadows` effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadowFeature {
    pub filter: ShadowFilter,
    /// Edge of the map's targets in texels.
    pub size: u32,
    /// 32 or 16: the VSM moments' bits (RG32F or RG16F).
    pub moment_bits: u32,
    /// The VSM moments' blur radius in texels; 0 (or a filter other than VSM) runs no blur.
    pub blur_radius: u32,
}

impl ShadowFeature {
    /// Variance shadow maps: a moments target besides depth.
    pub fn moments(&self) -> bool {
        self.filter == ShadowFilter::Vsm
    }

    pub fn blurred(&self) -> bool {
        self.moments() && self.blur_radius > 0
    }

    pub fn moments_format(&self) -> vk::Format {
        if self.moment_bits == 16 {
            vk::Format::R16G16_SFLOAT
        } else {
            vk::Format::R32G32_SFLOAT
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Features {
    pub output: OutputKind,
    pub shadows: Option<ShadowFeature>,
    /// The sky cube drawn behind geometry (`sky`), and made for IBL even without it.
    pub sky: bool,
    pub ibl: bool,
    pub particles: bool,
    /// Bloom's chain length (`bloom` effect).
    pub bloom_levels: Option<u32>,
    /// FXAA's preset, 0 low to 2 high (`fxaa` effect).
    pub fxaa: Option<u32>,
    /// The game's HUD and menus.
    pub overlay: bool,
    /// World positions in a G-buffer target (`position=stored`) rather than from depth.
    pub stored_position: bool,
    /// The scene has skinned meshes: skinned pipeline variants are made.
    pub skinned: bool,
    /// The light-culling tile's edge in pixels.
    pub tile: u32,
}

impl Features {
    /// `overlay`: the game's HUD and menus are drawn (the renderer was given their texture).
    pub fn resolve(
        effects: &Effects,
        settings: &Settings,
        output: OutputKind,
        skinned: bool,
        overlay: bool,
    ) -> Features {
        let on = |e: Effect| effects.contains(&e);
        let s = &settings.shadow;
        Features {
            output,
            shadows: on(Effect::Shadows).then_some(ShadowFeature {
                filter: s.filter,
                size: s.size,
                moment_bits: s.moment_bits,
                blur_radius: s.blur_radius,
            }),
            sky: on(Effect::Sky),
            ibl: on(Effect::Ibl),
            particles: on(Effect::Particles),
            bloom_levels: on(Effect::Bloom).then_some(settings.bloom.levels),
            fxaa: on(Effect::Fxaa).then_some(settings.fxaa),
            overlay,
            stored_position: settings.position == PositionMode::Stored,
            skinned,
            tile: settings.tile,
        }
    }

    /// The forward pass runs for the sky or the particles.
    pub fn forward(&self) -> bool {
        self.sky || self.particles
    }

    pub fn offscreen(&self) -> bool {
        self.output == OutputKind::Offscreen
    }

    /// The frame uniforms' flags (`FRAME_FLAG_*`).
    pub fn frame_flags(&self) -> u32 {
        let mut flags = 0;
        if self.sky {
            flags |= FRAME_FLAG_SKY_PASS;
        }
        if self.shadows.is_some() {
            flags |= FRAME_FLAG_SHADOWS;
        }
        if self.bloom_levels.is_some() {
            flags |= FRAME_FLAG_BLOOM;
        }
        flags
    }
}
