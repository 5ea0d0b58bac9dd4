//! `--set key=value` knobs. Every key is listed here with its meaning; an unknown key or a
//! value of the wrong kind is an error that lists what is accepted.

use anyhow::{bail, Context as _, Result};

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
    /// Camera override (eye, target), replacing the scene's starting camera.
    pub camera: Option<([f32; 3], [f32; 3])>,
    /// Clip every animated model plays (default: each one's first clip).
    pub anim: Option<String>,
    /// Animation time in seconds (default: the frame's time).
    pub anim_time: Option<f32>,
    /// Light culling: per-tile lists (default) or none (every light at every pixel).
    pub culling: Culling,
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
}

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

    /// The shader's SHADOW_FILTER_* value.
    pub fn shader_value(self) -> u32 {
        use crate::render::shared_constants as sc;
        match self {
            ShadowFilter::Vsm => sc::SHADOW_FILTER_VSM,
            ShadowFilter::Hard => sc::SHADOW_FILTER_HARD,
            ShadowFilter::Pcf2 => sc::SHADOW_FILTER_PCF2,
            ShadowFilter::Pcf5 => sc::SHADOW_FILTER_PCF5,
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

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Diffuse {
    #[default]
    Burley,
    Lambert,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PresentMode {
    Fifo,
    Mailbox,
    Immediate,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            exposure: 1.0,
            sun_intensity: 2.0,
            present: PresentMode::Fifo,
            validation: None,
            camera: None,
            anim: None,
            anim_time: None,
            culling: Culling::Tiled,
            lights: None,
            overlay: false,
            tile: crate::render::shared_constants::TILE_SIZE,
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
        }
    }
}

/// The quality presets (`--set quality=...`; knobs set after it override it), points on the
/// Pareto fronts `yamidama bench` measured on the H100 and on lavapipe (docs/bench): PCF 2x2
/// was faster and closer to the reference than VSM on both, so the shadow map's size is the
/// main axis; prefiltered IBL, Burley diffuse, reconstructed positions and tiled culling cost
/// nothing over their alternatives and are closer, so every preset keeps them (the defaults).
/// `ultra` takes the most accurate setting of each knob measured.
pub const QUALITY_PRESETS: &[(&str, &[&str])] = &[
    ("low", &["shadow_filter=pcf2", "shadow_size=1024", "bloom_levels=3", "fxaa=low"]),
    ("medium", &["shadow_filter=pcf2", "shadow_size=2048", "bloom_levels=6", "fxaa=low"]),
    ("high", &["shadow_filter=pcf2", "shadow_size=4096", "bloom_levels=6", "fxaa=low"]),
    ("ultra", &["shadow_filter=hard", "shadow_size=4096", "bloom_levels=6", "fxaa=high"]),
];

/// (key, what it takes, what it does): printed by `--help` and in error messages.
pub const KEYS: &[(&str, &str, &str)] = &[
    ("exposure", "number > 0", "multiplier on scene radiance before tonemapping (default 1)"),
    ("sun_intensity", "number >= 0", "sun illuminance multiplier (default 2)"),
    ("present", "fifo|mailbox|immediate", "window present mode (default fifo: vsync)"),
    ("validation", "on|off|auto", "Vulkan validation layer (auto: on in debug builds)"),
    ("anim", "clip name", "clip the scene's animated models play (default: each one's first)"),
    ("anim_time", "seconds >= 0", "animation time (default: 1/60 s per frame headless, real time in a window)"),
    (
        "culling",
        "tiled|planes|none",
        "light culling: per-tile lists (default; planes: without the box test) or none, the brute-force reference",
    ),
    ("diffuse", "burley|lambert", "diffuse BRDF term: Burley, renormalised (default) or Lambert"),
    ("position", "reconstructed|stored", "world position: from depth (default) or an RGBA32F G-buffer target"),
    ("tonemap", "aces|neutral", "tonemapping curve: ACES fitted (default) or Khronos PBR Neutral"),
    ("fxaa", "low|medium|high", "FXAA quality preset, for scenes with the fxaa effect (default medium)"),
    ("effects", "a,b,c (or empty)", "the scene's optional effects for this run (sky, ...); empty turns all off"),
    ("shadow_size", "512..=4096", "shadow map edge in texels (default 2048)"),
    ("shadow_filter", "vsm|hard|pcf2|pcf5", "sun shadows: variance shadow map (default), hard test, 2x2 or 5x5 PCF"),
    ("shadow_moments", "32|16", "bits per VSM moment: RG32F (default) or RG16F"),
    ("shadow_blur", "0..=16", "VSM moments blur radius in texels (default 4; 0 = no blur)"),
    (
        "shadow_min_variance",
        "number >= 0",
        "VSM minimum variance, normalised depth squared (default 1e-6; 16-bit moments raise it to their rounding's floor)",
    ),
    ("shadow_bleed", "0..1", "VSM light-bleeding reduction (default 0.3)"),
    ("shadow_distance", "metres > 0", "how far from the camera the sun's shadow map reaches (default 40)"),
    ("bloom", "number >= 0", "bloom intensity, for scenes with the bloom effect (default 0.8)"),
    ("bloom_threshold", "number >= 0", "radiance where bloom's bright pass starts (default 1)"),
    ("bloom_knee", "number >= 0", "half-width of the bright pass's soft knee (default 0.5)"),
    ("bloom_levels", "1..=8", "levels of bloom's half-size chain (default 6)"),
    ("ibl", "prefiltered|mip", "image-based lighting: GGX-prefiltered with a BRDF table (default) or plain sky mips"),
    ("sky_size", "32..=2048", "sky cube face edge in texels (default 256)"),
    (
        "quality",
        "low|medium|high|ultra",
        "a preset of the knobs below, chosen on the bench's measured fronts (docs/bench)",
    ),
    ("draw_culling", "on|off", "skip draws outside the view and casters outside the sun's map (default on)"),
    ("shading", "on|off", "point-light shading; off times light culling alone (measurement mode)"),
    ("tile", "8|16|32", "light-culling tile edge in pixels (default 16)"),
    ("lights", "integer 0..=65536", "point lights: the scene's, trimmed or extended (placed deterministically) to N"),
    ("camera", "x,y,z,tx,ty,tz", "start the camera at (x,y,z) looking at (tx,ty,tz) (default: the scene's)"),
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

pub fn help_text() -> String {
    let mut s = String::from("Knobs for --set key=value:\n");
    for (k, v, d) in KEYS {
        s.push_str(&format!("  {k:<14} {v:<24} {d}\n"));
    }
    s
}

fn number(key: &str, value: &str) -> Result<f32> {
    let v: f32 = value.parse().with_context(|| format!("--set {key}={value}: '{value}' is not a number"))?;
    if !v.is_finite() {
        bail!("--set {key}={value}: the value must be finite");
    }
    Ok(v)
}

impl Settings {
    pub fn apply(&mut self, pair: &str) -> Result<()> {
        let Some((key, value)) = pair.split_once('=') else {
            bail!("--set {pair}: expected key=value\n{}", help_text());
        };
        let (key, value) = (key.trim(), value.trim());
        match key {
            "exposure" => {
                self.exposure = number(key, value)?;
                if self.exposure <= 0.0 {
                    bail!("--set exposure={value}: must be greater than 0");
                }
            }
            "sun_intensity" => {
                self.sun_intensity = number(key, value)?;
                if self.sun_intensity < 0.0 {
                    bail!("--set sun_intensity={value}: must not be negative");
                }
            }
            "present" => {
                self.present = match value {
                    "fifo" => PresentMode::Fifo,
                    "mailbox" => PresentMode::Mailbox,
                    "immediate" => PresentMode::Immediate,
                    _ => bail!("--set present={value}: expected fifo, mailbox or immediate"),
                }
            }
            "validation" => {
                self.validation = match value {
                    "on" | "true" | "1" => Some(true),
                    "off" | "false" | "0" => Some(false),
                    "auto" => None,
                    _ => bail!("--set validation={value}: expected on, off or auto"),
                }
            }
            "anim" => self.anim = Some(value.to_string()),
            "culling" => {
                self.culling = match value {
                    "tiled" => Culling::Tiled,
                    "planes" => Culling::Planes,
                    "none" => Culling::None,
                    _ => bail!("--set culling={value}: expected tiled, planes or none"),
                }
            }
            "position" => {
                self.position = match value {
                    "reconstructed" => PositionMode::Reconstructed,
                    "stored" => PositionMode::Stored,
                    _ => bail!("--set position={value}: expected reconstructed or stored"),
                }
            }
            "tonemap" => {
                self.tonemap = match value {
                    "aces" => Tonemap::Aces,
                    "neutral" => Tonemap::Neutral,
                    _ => bail!("--set tonemap={value}: expected aces or neutral"),
                }
            }
            "fxaa" => {
                self.fxaa = match value {
                    "low" => 0,
                    "medium" => 1,
                    "high" => 2,
                    _ => bail!("--set fxaa={value}: expected low, medium or high"),
                }
            }
            "effects" => {
                let mut set = crate::scene::Effects::new();
                for name in value.split(',').map(str::trim).filter(|n| !n.is_empty()) {
                    let e = crate::scene::Effect::parse(name).with_context(|| {
                        let known: Vec<_> = crate::scene::Effect::ALL.iter().map(|e| e.name()).collect();
                        format!("--set effects={value}: unknown effect '{name}' (known: {})", known.join(", "))
                    })?;
                    set.insert(e);
                }
                self.effects = Some(set);
            }
            "shadow_size" => {
                let n: u32 =
                    value.parse().with_context(|| format!("--set shadow_size={value}: expected a whole number"))?;
                if !(512..=4096).contains(&n) {
                    bail!("--set shadow_size={value}: expected 512 to 4096 texels");
                }
                self.shadow.size = n;
            }
            "shadow_filter" => {
                self.shadow.filter = ShadowFilter::ALL
                    .iter()
                    .copied()
                    .find(|f| f.name() == value)
                    .with_context(|| format!("--set shadow_filter={value}: expected vsm, hard, pcf2 or pcf5"))?;
            }
            "shadow_moments" => {
                self.shadow.moment_bits = match value {
                    "32" => 32,
                    "16" => 16,
                    _ => bail!("--set shadow_moments={value}: expected 32 or 16"),
                }
            }
            "shadow_blur" => {
                let n: u32 =
                    value.parse().with_context(|| format!("--set shadow_blur={value}: expected a whole number"))?;
                if n > 16 {
                    bail!("--set shadow_blur={value}: at most 16 texels");
                }
                self.shadow.blur_radius = n;
            }
            "shadow_min_variance" => {
                let v = number(key, value)?;
                if v < 0.0 {
                    bail!("--set shadow_min_variance={value}: must not be negative");
                }
                self.shadow.min_variance = v;
            }
            "shadow_bleed" => {
                let v = number(key, value)?;
                if !(0.0..1.0).contains(&v) {
                    bail!("--set shadow_bleed={value}: expected a number in [0, 1)");
                }
                self.shadow.bleed_reduction = v;
            }
            "shadow_distance" => {
                let v = number(key, value)?;
                if v <= 0.0 {
                    bail!("--set shadow_distance={value}: must be greater than 0");
                }
                self.shadow.distance = v;
            }
            "bloom" | "bloom_threshold" | "bloom_knee" => {
                let v = number(key, value)?;
                if v < 0.0 {
                    bail!("--set {key}={value}: must not be negative");
                }
                match key {
                    "bloom" => self.bloom.intensity = v,
                    "bloom_threshold" => self.bloom.threshold = v,
                    _ => self.bloom.knee = v,
                }
            }
            "bloom_levels" => {
                let n: u32 =
                    value.parse().with_context(|| format!("--set bloom_levels={value}: expected a whole number"))?;
                if !(1..=8).contains(&n) {
                    bail!("--set bloom_levels={value}: expected 1 to 8");
                }
                self.bloom.levels = n;
            }
            "ibl" => {
                self.ibl = match value {
                    "prefiltered" => IblMode::Prefiltered,
                    "mip" => IblMode::Mip,
                    _ => bail!("--set ibl={value}: expected prefiltered or mip"),
                }
            }
            "sky_size" => {
                let n: u32 =
                    value.parse().with_context(|| format!("--set sky_size={value}: expected a whole number"))?;
                if !(32..=2048).contains(&n) || !n.is_power_of_two() {
                    bail!("--set sky_size={value}: expected a power of two from 32 to 2048");
                }
                self.sky_size = n;
            }
            "diffuse" => {
                self.diffuse = match value {
                    "burley" => Diffuse::Burley,
                    "lambert" => Diffuse::Lambert,
                    _ => bail!("--set diffuse={value}: expected burley or lambert"),
                }
            }
            "quality" => {
                let preset = QUALITY_PRESETS
                    .iter()
                    .find(|(name, _)| *name == value)
                    .with_context(|| format!("--set quality={value}: expected low, medium, high or ultra"))?;
                for pair in preset.1 {
                    self.apply(pair)?;
                }
            }
            "draw_culling" => {
                self.draw_culling = match value {
                    "on" => true,
                    "off" => false,
                    _ => bail!("--set draw_culling={value}: expected on or off"),
                }
            }
            "shading" => {
                self.shading = match value {
                    "on" => true,
                    "off" => false,
                    _ => bail!("--set shading={value}: expected on or off"),
                }
            }
            "tile" => {
                self.tile = match value {
                    "8" => 8,
                    "16" => 16,
                    "32" => 32,
                    _ => bail!("--set tile={value}: expected 8, 16 or 32"),
                }
            }
            "lights" => {
                let n: usize =
                    value.parse().with_context(|| format!("--set lights={value}: expected a whole number"))?;
                if n > 65536 {
                    bail!("--set lights={value}: at most 65536");
                }
                self.lights = Some(n);
            }
            "anim_time" => {
                let v = number(key, value)?;
                if v < 0.0 {
                    bail!("--set anim_time={value}: must not be negative");
                }
                self.anim_time = Some(v);
            }
            "camera" => {
                let v: Vec<f32> = value
                    .split(',')
                    .map(|x| x.trim().parse::<f32>())
                    .collect::<std::result::Result<_, _>>()
                    .ok()
                    .filter(|v: &Vec<f32>| v.len() == 6 && v.iter().all(|x| x.is_finite()))
                    .with_context(|| format!("--set camera={value}: expected six finite numbers x,y,z,tx,ty,tz"))?;
                if (v[0] - v[3]).abs() + (v[1] - v[4]).abs() + (v[2] - v[5]).abs() < 1e-6 {
                    bail!("--set camera={value}: the eye and the target must differ");
                }
                self.camera = Some(([v[0], v[1], v[2]], [v[3], v[4], v[5]]));
            }
            _ => bail!("--set {key}: unknown key\n{}", help_text()),
        }
        Ok(())
    }

    pub fn from_pairs<S: AsRef<str>>(pairs: &[S]) -> Result<Settings> {
        let mut s = Settings::default();
        for p in pairs {
            s.apply(p.as_ref())?;
        }
        Ok(s)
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
