//! `--set key=value` knobs. Every knob is one row of `knobs()`: its key, the values it takes,
//! what it does and how it is set; parsing and `yamidama render --help` both read that table.
//! An unknown key or a value of the wrong kind is an error that lists what is accepted.

use anyhow::{bail, Result};

mod knobs;

pub use crate::vk::swapchain::PresentMode;
pub use knobs::{help_text, knobs, Knob};

#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The game's overlay (HUD, menus, banners): set by the game, not a `--set` knob; without
    /// it the overlay pass and its atlas are never created.
    pub overlay: bool,
    /// Multiplier on scene radiance before tonemapping.
    pub exposure: f32,
    /// Sun illuminance multiplier.
    pub sun_intensity: f32,
    /// Window present mode: fifo (vsync, default), mailbox, immediate.
    pub present: PresentMode,
    /// Validation layer: on, off, or auto (on in debug builds).
    pub validation: Option<bool>,
    /// Shader hot reload in windows and `render --watch`: on, off, or auto (on in debug builds).
    pub shader_reload: Option<bool>,
    /// The GLSL folder hot reload watches (default: the `shaders_glsl` the binary was built from).
    pub shader_dir: Option<std::path::PathBuf>,
    /// Camera override (eye, target), replacing the scene's starting camera.
    pub camera: Option<([f32; 3], [f32; 3])>,
    /// Clip every animated model plays (default: each one's first clip).
    pub anim: Option<String>,
    /// Animation time in seconds (default: the frame's time).
    pub anim_time: Option<f32>,
    /// Light culling: per-tile lists (default) or none (every light at every pixel).
    pub culling: Culling,
    /// How the lighting pass is dispatched (None: chosen by the device, `LightPass::for_device`).
    pub light_pass: Option<LightPass>,
    /// Point lights to draw: the scene's, trimmed or extended deterministically to this many.
    pub lights: Option<usize>,
    /// Light-culling tile edge in pixels: 8, 16 (default) or 32.
    pub tile: u32,
    /// World positions reconstructed from depth (default) or stored in a G-buffer target.
    pub position: PositionMode,
    /// Point-light shading on (default); off runs culling alone, to time it (a measurement
    /// mode: the lights do not appear).
    pub shading: bool,
    /// The tonemapping curve.
    pub tonemap: Tonemap,
    /// FXAA quality preset (scenes with the `fxaa` effect): 0 low, 1 medium, 2 high.
    pub fxaa: u32,
    /// Effects for this run in place of the scene's list (`effects=` turns every optional
    /// effect off).
    pub effects: Option<crate::scene::Effects>,
    /// The sun's shadow map (scenes with the `shadows` effect).
    pub shadow: ShadowSettings,
    /// Bloom (scenes with the `bloom` effect).
    pub bloom: BloomSettings,
    /// Image-based lighting: the prefiltered GGX chain with the BRDF table (default), or the
    /// original engine's plain sky mip picked by roughness.
    pub ibl: IblMode,
    /// Edge of the sky cube's faces in texels.
    pub sky_size: u32,
    /// The BRDF's diffuse term.
    pub diffuse: Diffuse,
    /// Skip draws outside the camera's frustum (G-buffer) and the sun's map (shadows).
    pub draw_culling: bool,
    /// Static draws of one model sharing a material merged into fewer draws at upload
    /// (`static_batching`; off draws each as the scene lists it, the reference).
    pub static_batching: bool,
    /// Post-processing (tonemap, FXAA, upscale) in compute (default) or the raster passes.
    pub post: PostMode,
    /// The scene's render size relative to the output (`--set render_scale`).
    pub render_scale: RenderScaleSetting,
    /// The upscale's filter: Catmull-Rom (default) or bilinear (one tap, for weak devices).
    pub upscale_bilinear: bool,
    /// The GPU frame time `render_scale=auto` holds, in milliseconds.
    pub frame_target_ms: f32,
}

/// Where post-processing runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PostMode {
    /// Compute passes writing a storage image, copied into the output (default).
    #[default]
    Compute,
    /// The full-screen raster passes (tonemap, fxaa): the reference and the fallback.
    Raster,
}

/// The scene's render size: a fixed fraction of the output, or one a controller picks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RenderScaleSetting {
    /// In [MIN_RENDER_SCALE, 1].
    Fixed(f32),
    /// Held at the frame time target (`frame_target_ms`) by `render::render_scale`.
    Auto,
    /// Without a `--set`: `Auto` in a window, where a player wants the frame rate held, and 1
    /// offscreen, where `render`, the bench and the tests want the same image every time.
    ByOutput,
}

impl RenderScaleSetting {
    /// The setting for a window's frames (`offscreen` false) or offscreen ones.
    pub fn for_output(self, offscreen: bool) -> RenderScaleSetting {
        match self {
            RenderScaleSetting::ByOutput if offscreen => RenderScaleSetting::Fixed(1.0),
            RenderScaleSetting::ByOutput => RenderScaleSetting::Auto,
            other => other,
        }
    }
}

/// The smallest render scale accepted: below half the output's size the upscale blurs more
/// than the time saved is worth.
pub const MIN_RENDER_SCALE: f32 = 0.5;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum IblMode {
    #[default]
    Prefiltered,
    Mip,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BloomSettings {
    /// How much of the bloom is added to the image.
    pub intensity: f32,
    /// Brightness (linear, after exposure is not applied) where the bright pass starts.
    pub threshold: f32,
    /// Half-width of the soft knee around the threshold.
    pub knee: f32,
    /// Levels of the chain (1 to 8), each half the size of the one above.
    pub levels: u32,
}

impl Default for BloomSettings {
    fn default() -> Self {
        BloomSettings { intensity: 0.8, threshold: 1.0, knee: 0.5, levels: 6 }
    }
}

/// How the sun's shadows are made and filtered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSettings {
    /// Edge of the square shadow map in texels (512 to 4096).
    pub size: u32,
    pub filter: ShadowFilter,
    /// Bits per moment of the VSM moments target: 32 (RG32F) or 16 (RG16F).
    pub moment_bits: u32,
    /// Gaussian blur radius of the moments in texels (0: no blur passes).
    pub blur_radius: u32,
    /// Chebyshev's minimum variance, in the shadow map's normalised depth units squared.
    pub min_variance: f32,
    /// Light-bleeding reduction in [0, 1): the bound's tail below this is cut off.
    pub bleed_reduction: f32,
    /// How far from the camera (m) the map covers.
    pub distance: f32,
    /// Static casters drawn once into a cache and only the moving ones each frame
    /// (`shadow_cache`; off draws every caster every frame, the reference).
    pub cache: bool,
}

impl Default for ShadowSettings {
    fn default() -> Self {
        ShadowSettings {
            size: 2048,
            filter: ShadowFilter::Vsm,
            moment_bits: 32,
            blur_radius: 4,
            min_variance: 1e-6,
            bleed_reduction: 0.3,
            distance: 40.0,
            cache: true,
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShadowFilter {
    /// Variance shadow map: blurred depth moments and Chebyshev's bound.
    #[default]
    Vsm,
    /// One depth comparison per pixel (the reference for aliasing).
    Hard,
    /// Bilinear 2x2 percentage-closer filtering (the original engine's).
    Pcf2,
    /// 5x5 bilinear PCF: the wide reference VSM approximates.
    Pcf5,
}

impl ShadowFilter {
    pub const ALL: &'static [ShadowFilter] =
        &[ShadowFilter::Vsm, ShadowFilter::Hard, ShadowFilter::Pcf2, ShadowFilter::Pcf5];

    pub fn name(self) -> &'static str {
        match self {
            ShadowFilter::Vsm => "vsm",
            ShadowFilter::Hard => "hard",
            ShadowFilter::Pcf2 => "pcf2",
            ShadowFilter::Pcf5 => "pcf5",
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Tonemap {
    /// Narkowicz's fit of the ACES filmic curve.
    #[default]
    Aces,
    /// Khronos PBR Neutral.
    Neutral,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PositionMode {
    #[default]
    Reconstructed,
    Stored,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Culling {
    #[default]
    Tiled,
    /// Tiled with the plane and depth tests only.
    Planes,
    None,
}

/// The lighting pass's two forms: the same culling test and shading, dispatched differently.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightPass {
    /// A culling pass (one invocation per tile, lists in an image), then a shading pass (one
    /// invocation per pixel): no shared memory, no barriers.
    Split,
    /// One workgroup per tile culls into shared memory and shades its pixels.
    Fused,
}

impl LightPass {
    /// `light_pass=auto`: on a CPU driver (lavapipe) the fused form's barriers and shared
    /// atomics cost more than they save (docs/perf.md); GPUs keep the fused form until the
    /// bench says otherwise.
    pub fn for_device(device_type: &str) -> LightPass {
        if device_type == "cpu" {
            LightPass::Split
        } else {
            LightPass::Fused
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Diffuse {
    #[default]
    Burley,
    Lambert,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            exposure: 1.0,
            sun_intensity: 2.0,
            present: PresentMode::Fifo,
            validation: None,
            shader_reload: None,
            shader_dir: None,
            camera: None,
            anim: None,
            anim_time: None,
            culling: Culling::Tiled,
            light_pass: None,
            lights: None,
            overlay: false,
            // The renderer's TILE_SIZE (render/uniforms.rs checks that they agree).
            tile: 16,
            position: PositionMode::Reconstructed,
            shading: true,
            tonemap: Tonemap::Aces,
            fxaa: 1,
            effects: None,
            shadow: ShadowSettings::default(),
            bloom: BloomSettings::default(),
            ibl: IblMode::Prefiltered,
            sky_size: 256,
            diffuse: Diffuse::Burley,
            draw_culling: true,
            static_batching: true,
            post: PostMode::Compute,
            render_scale: RenderScaleSetting::ByOutput,
            upscale_bilinear: false,
            frame_target_ms: 33.3,
        }
    }
}

/// The quality presets (`--set quality=...`; knobs set after it override it), points on the
/// Pareto fronts `yamidama bench` measured on the H100 and on lavapipe (docs/bench): PCF 2x2
/// was faster and closer to the reference than VSM on both, so the shadow map's size is the
/// main axis; prefiltered IBL, Burley diffuse, reconstructed positions and tiled culling cost
/// nothing over their alternatives and are closer, so every preset keeps them (the defaults).
/// `ultra` takes the most accurate setting of each knob measured. `low` is the preset for
/// software and weak drivers: in a window the render scale follows the frame time (auto, the
/// window's default) and its upscale takes one bilinear tap, 3.4 of the post pass's 7.4 ms
/// less on lavapipe at 640x360 at the same PSNR against the full-size frame (28.9 dB against
/// Catmull-Rom's 28.7 in the demo at scale 0.5; PSNR does not see the bicubic's sharper
/// edges: docs/perf.md). The shadow cache, the
/// compute post pass and the lighting form chosen by device are every preset's (the defaults).
pub const QUALITY_PRESETS: &[(&str, &[&str])] = &[
    ("low", &["shadow_filter=pcf2", "shadow_size=1024", "bloom_levels=3", "fxaa=low", "upscale=bilinear"]),
    ("medium", &["shadow_filter=pcf2", "shadow_size=2048", "bloom_levels=6", "fxaa=low"]),
    ("high", &["shadow_filter=pcf2", "shadow_size=4096", "bloom_levels=6", "fxaa=low"]),
    ("ultra", &["shadow_filter=hard", "shadow_size=4096", "bloom_levels=6", "fxaa=high"]),
];

impl Settings {
    /// Puts the `camera` and `effects` overrides (if any) in place of the scene's.
    pub fn apply_to_scene(&self, scene: &mut crate::scene::Scene) {
        if let Some((eye, target)) = self.camera {
            scene.camera.position = eye.into();
            scene.camera.target = target.into();
        }
        if let Some(effects) = &self.effects {
            scene.effects = effects.clone();
        }
    }
}

impl Settings {
    /// Sets one knob from `key=value`; an unknown key or a bad value is an error naming what
    /// is accepted.
    pub fn apply(&mut self, pair: &str) -> Result<()> {
        let Some((key, value)) = pair.split_once('=') else {
            bail!("--set {pair}: expected key=value\n{}", help_text());
        };
        let (key, value) = (key.trim(), value.trim());
        let Some(knob) = knobs().iter().find(|k| k.key == key) else {
            bail!("--set {key}: unknown key\n{}", help_text());
        };
        knob.set(self, value)
    }

    pub fn from_pairs<S: AsRef<str>>(pairs: &[S]) -> Result<Settings> {
        let mut s = Settings::default();
        for p in pairs {
            s.apply(p.as_ref())?;
        }
        Ok(s)
    }

    pub fn shader_reload_enabled(&self) -> bool {
        self.shader_reload.unwrap_or(cfg!(debug_assertions))
    }

    pub fn validation_enabled(&self) -> bool {
        self.validation.unwrap_or(cfg!(debug_assertions))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_keys_parse_and_unknown_ones_fail_with_the_list() {
        let s = Settings::from_pairs(&["exposure=2", "present=mailbox", "validation=off"]).unwrap();
        assert_eq!(s.exposure, 2.0);
        assert_eq!(s.present, PresentMode::Mailbox);
        assert_eq!(s.validation, Some(false));
        let e = Settings::from_pairs(&["bogus=1"]).unwrap_err().to_string();
        assert!(e.contains("unknown key") && e.contains("exposure"), "{e}");
        assert!(Settings::from_pairs(&["exposure=abc"]).is_err());
        assert!(Settings::from_pairs(&["exposure=-1"]).is_err());
        assert!(Settings::from_pairs(&["exposure=nan"]).is_err());
        assert!(Settings::from_pairs(&["exposure"]).is_err());
    }

    #[test]
    fn every_word_parses_and_the_defaults_the_help_states_are_the_defaults() {
        let defaults = Settings::default();
        let with = |key: &str, value: &str| Settings::from_pairs(&[format!("{key}={value}")]);
        for k in knobs() {
            if k.takes.contains('|') {
                for word in k.takes.split('|') {
                    assert!(with(k.key, word).is_ok(), "{}={word}", k.key);
                }
            }
            // "(default V": V is what the knob is without a --set.
            if let Some(rest) = k.does.split("(default ").nth(1) {
                let v = rest.split([')', ';', ':']).next().unwrap_or_default().trim();
                assert_eq!(with(k.key, v).unwrap(), defaults, "{}: the help says the default is {v}", k.key);
            }
            // "(default)" after one of its words' descriptions: the first word.
            if k.does.contains("(default)") || k.does.contains("(default;") {
                let first = k.takes.split('|').next().unwrap_or_default();
                assert_eq!(with(k.key, first).unwrap(), defaults, "{}: the default is {first}", k.key);
            }
        }
    }

    #[test]
    fn quality_presets_set_their_knobs_and_later_knobs_override_them() {
        let low = Settings::from_pairs(&["quality=low"]).unwrap();
        assert_eq!((low.shadow.filter, low.shadow.size, low.bloom.levels, low.fxaa), (ShadowFilter::Pcf2, 1024, 3, 0));
        let high = Settings::from_pairs(&["quality=high", "shadow_size=2048"]).unwrap();
        assert_eq!((high.shadow.size, high.bloom.levels), (2048, 6));
        for (name, _) in QUALITY_PRESETS {
            assert!(Settings::from_pairs(&[format!("quality={name}")]).is_ok(), "{name}");
        }
        assert!(Settings::from_pairs(&["quality=epic"]).is_err());
    }
}
