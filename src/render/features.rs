//! What a frame draws, decided once from the scene's effects, the settings and the output:
//! every pass, target, buffer and uniform flag reads this value rather than testing effect
//! names again.

use ash::vk;

use super::passes::OutputKind;
use super::render_scale::RenderScale;
use super::shared_constants::{
    CULLING_NONE, CULLING_PLANES, CULLING_TILED, FRAME_FLAG_BLOOM, FRAME_FLAG_SHADOWS, FRAME_FLAG_SKY_PASS, IBL_MIP,
    IBL_NONE, IBL_PREFILTERED, MAX_LIGHTS_PER_TILE, SHADOW_FILTER_HARD, SHADOW_FILTER_PCF2, SHADOW_FILTER_PCF5,
    SHADOW_FILTER_VSM,
};
use crate::scene::{Effect, Effects};
use crate::settings::{
    Culling, Diffuse, IblMode, LightPass, PositionMode, PostMode, RenderScaleSetting, Settings, ShadowFilter,
};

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
    /// Static casters cached across frames (`shadow_cache`, render/shadow_cache.rs).
    pub cache: bool,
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
    /// Post-processing in compute (`post=compute`); else the raster tonemap and FXAA passes.
    pub post_compute: bool,
    /// The render size's fraction of the output's now (always 1 with raster post, which
    /// has no upscale); `render_scale=auto` changes it between frames.
    pub render_scale: RenderScale,
    /// The post pass upscales: a render scale below 1, or auto (which may pick one).
    pub upscale: bool,
    /// With the upscale: one bilinear tap instead of Catmull-Rom's nine (`upscale=bilinear`).
    pub upscale_bilinear: bool,
    /// Per-tile light lists from a culling pass (`light_pass=split`, culling on).
    pub light_lists: Option<LightLists>,
    /// What the lighting shader branches on besides the view.
    pub shading: ShadingKey,
    /// The scene's point and spot lights (the light_data pass copies them).
    pub lights: u32,
}

/// The lighting shader's configuration, fixed for a renderer: the frame's uniforms carry it
/// (uniforms.rs) and the lighting pipelines are specialised on it (shading_key.glsl), so that
/// a driver compiles only the branches this renderer takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShadingKey {
    /// CULLING_*.
    pub culling: u32,
    pub stored_position: bool,
    /// `shading=off`.
    pub shading_off: bool,
    /// SHADOW_FILTER_*.
    pub shadow_filter: u32,
    /// IBL_*.
    pub ibl: u32,
    /// 0 Burley, 1 Lambert.
    pub diffuse: u32,
}

/// shading_key.glsl's KEY_FROM_FRAME: the shader reads the frame's uniform instead.
pub const KEY_FROM_FRAME: u32 = u32::MAX;

impl ShadingKey {
    fn new(settings: &Settings, ibl: bool) -> ShadingKey {
        ShadingKey {
            culling: match settings.culling {
                Culling::Tiled => CULLING_TILED,
                Culling::Planes => CULLING_PLANES,
                Culling::None => CULLING_NONE,
            },
            stored_position: settings.position == PositionMode::Stored,
            shading_off: !settings.shading,
            shadow_filter: match settings.shadow.filter {
                ShadowFilter::Vsm => SHADOW_FILTER_VSM,
                ShadowFilter::Hard => SHADOW_FILTER_HARD,
                ShadowFilter::Pcf2 => SHADOW_FILTER_PCF2,
                ShadowFilter::Pcf5 => SHADOW_FILTER_PCF5,
            },
            ibl: match (ibl, settings.ibl) {
                (false, _) => IBL_NONE,
                (true, IblMode::Prefiltered) => IBL_PREFILTERED,
                (true, IblMode::Mip) => IBL_MIP,
            },
            diffuse: (settings.diffuse == Diffuse::Lambert) as u32,
        }
    }
}

/// The split lighting form's per-tile lists: a block of `width` x `rows` R32_UINT entries per
/// tile, entry 0 the count the culling test found, then up to `capacity` light indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LightLists {
    pub tile: u32,
    pub capacity: u32,
    pub width: u32,
}

impl LightLists {
    /// Room for the scene's `lights`, at most MAX_LIGHTS_PER_TILE (more in a tile is overflow,
    /// counted as the fused form counts it): memory follows the scene's lights.
    pub fn new(tile: u32, lights: usize) -> LightLists {
        let capacity = (lights.min(MAX_LIGHTS_PER_TILE as usize) as u32).max(1);
        LightLists { tile, capacity, width: (capacity + 1).min(32) }
    }

    /// Rows of a tile's block: entry 0 and `capacity` indices.
    pub fn rows(&self) -> u32 {
        (self.capacity + self.width) / self.width
    }

    /// The lists' image at a render size, in texels (graph::Size::PerTile).
    pub fn image_extent(&self, render: (u32, u32)) -> (u32, u32) {
        (render.0.div_ceil(self.tile) * self.width, render.1.div_ceil(self.tile) * self.rows())
    }

    /// Whether the lists' image at `render` fits a device whose largest image side is
    /// `max_side`, and the shading pass's 8x8 workgroups lie in one tile each.
    pub fn fits(&self, render: (u32, u32), max_side: u32) -> bool {
        let (w, h) = self.image_extent(render);
        self.tile.is_multiple_of(8) && w <= max_side && h <= max_side
    }
}

/// The largest output the split lighting form is planned for (the lists' image must fit the
/// device's image limits when the window grows; an 8K screen).
pub const LIST_CHECK_EXTENT: (u32, u32) = (7680, 4320);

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
        let post_compute = settings.post == PostMode::Compute;
        // Only the compute post pass upscales: raster post renders at the output's size.
        let offscreen = output == OutputKind::Offscreen;
        let (scale, upscale) = match (settings.render_scale.for_output(offscreen), post_compute) {
            (_, false) => (1.0, false),
            (RenderScaleSetting::Fixed(s), true) => (s, s < 1.0),
            (RenderScaleSetting::Auto | RenderScaleSetting::ByOutput, true) => (1.0, true),
        };
        Features {
            output,
            shadows: on(Effect::Shadows).then_some(ShadowFeature {
                filter: s.filter,
                size: s.size,
                moment_bits: s.moment_bits,
                blur_radius: s.blur_radius,
                cache: s.cache,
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
            post_compute,
            render_scale: RenderScale(scale),
            upscale,
            upscale_bilinear: settings.upscale_bilinear,
            light_lists: None,
            shading: ShadingKey::new(settings, on(Effect::Ibl)),
            lights: 0,
        }
    }

    /// Chooses the lighting pass's form for this device (`light_pass=auto`) and sizes the
    /// split form's lists for the scene's `lights`; `max_image_2d` is the device's largest
    /// image side. Without this the fused form runs.
    pub fn with_light_pass(
        mut self,
        settings: &Settings,
        device_type: &str,
        max_image_2d: u32,
        lights: usize,
    ) -> Features {
        let form = settings.light_pass.unwrap_or_else(|| LightPass::for_device(device_type));
        let lists = LightLists::new(self.tile, lights);
        // culling=none (the reference) has no lists: the fused form's brute-force path. So
        // does a device whose images could not hold the lists of an 8K output, and a scene
        // without lights (nothing to cull).
        let fits = lists.fits(LIST_CHECK_EXTENT, max_image_2d) && lights > 0;
        self.light_lists = (form == LightPass::Split && settings.culling != Culling::None && fits).then_some(lists);
        self.lights = lights.min(u32::MAX as usize) as u32;
        self
    }

    /// The forward pass runs for the sky or the particles.
    pub fn forward(&self) -> bool {
        self.sky || self.particles
    }

    pub fn offscreen(&self) -> bool {
        self.output == OutputKind::Offscreen
    }

    /// The lighting pipelines' specialization constants (shading_key.glsl's ids 10 to 17):
    /// `view` a VIEW_* value, or KEY_FROM_FRAME for a pipeline that shows any view.
    pub fn shading_constants(&self, view: u32) -> [(u32, u32); 8] {
        let k = &self.shading;
        [
            (10, view),
            (11, self.frame_flags()),
            (12, k.culling),
            (13, k.stored_position as u32),
            (14, k.shading_off as u32),
            (15, k.shadow_filter),
            (16, k.ibl),
            (17, k.diffuse),
        ]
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
