//! The knobs' table: one row per `--set` key with the values it takes, what it does and how a
//! value is checked and set. Parsing (`Settings::apply`) and `--help` (`help_text`) both read it.

use std::sync::OnceLock;

use anyhow::{bail, Context as _, Result};

use super::*;

/// One `--set` knob: its key, what its value may be and what it does (a row of `--help`,
/// printed with the errors too), and how a value is checked and set. `knobs()` lists every
/// one; parsing and the help are both read from it.
pub struct Knob {
    pub key: &'static str,
    pub takes: String,
    pub does: &'static str,
    set: Box<Setter>,
}

/// Checks a knob's value and sets it.
type Setter = dyn Fn(&mut Settings, &str) -> Result<()> + Send + Sync;

/// Where a number knob's values start.
#[derive(Clone, Copy)]
enum Bound {
    /// Greater than zero.
    Positive,
    /// Zero or more.
    NonNegative,
}

impl Knob {
    /// A knob whose value is one of `words`; `a|b` names a word and its aliases (only the first
    /// is shown).
    fn choice<T: Copy + Send + Sync + 'static>(
        key: &'static str,
        words: Vec<(&'static str, T)>,
        does: &'static str,
        set: fn(&mut Settings, T),
    ) -> Knob {
        Knob::choice_with(key, words, does, move |s, v| {
            set(s, v);
            Ok(())
        })
    }

    /// As `choice`, with a setter that may fail.
    fn choice_with<T: Copy + Send + Sync + 'static>(
        key: &'static str,
        words: Vec<(&'static str, T)>,
        does: &'static str,
        set: impl Fn(&mut Settings, T) -> Result<()> + Send + Sync + 'static,
    ) -> Knob {
        let shown: Vec<&str> = words.iter().map(|(w, _)| w.split('|').next().unwrap_or(w)).collect();
        let takes = shown.join("|");
        let expected = match shown.split_last() {
            Some((last, [])) => last.to_string(),
            Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
            None => String::new(),
        };
        let parse = move |s: &mut Settings, value: &str| {
            let Some((_, v)) = words.iter().find(|(w, _)| w.split('|').any(|alias| alias == value)) else {
                bail!("--set {key}={value}: expected {expected}");
            };
            set(s, *v)
        };
        Knob { key, takes, does, set: Box::new(parse) }
    }

    /// A finite number, `unit > 0` or `unit >= 0`.
    fn number(key: &'static str, unit: &str, bound: Bound, does: &'static str, set: fn(&mut Settings, f32)) -> Knob {
        let takes = match bound {
            Bound::Positive => format!("{unit} > 0"),
            Bound::NonNegative => format!("{unit} >= 0"),
        };
        let parse = move |s: &mut Settings, value: &str| {
            let v = number(key, value)?;
            match bound {
                Bound::Positive if v <= 0.0 => bail!("--set {key}={value}: must be greater than 0"),
                Bound::NonNegative if v < 0.0 => bail!("--set {key}={value}: must not be negative"),
                _ => {}
            }
            set(s, v);
            Ok(())
        };
        Knob { key, takes, does, set: Box::new(parse) }
    }

    /// A whole number in `range` (`unit` follows it in the error).
    fn whole<T>(
        key: &'static str,
        range: std::ops::RangeInclusive<T>,
        unit: &'static str,
        does: &'static str,
        set: fn(&mut Settings, T),
    ) -> Knob
    where
        T: std::str::FromStr<Err = std::num::ParseIntError>
            + PartialOrd
            + Default
            + Copy
            + std::fmt::Display
            + Send
            + Sync
            + 'static,
    {
        let (lo, hi) = (*range.start(), *range.end());
        let parse = move |s: &mut Settings, value: &str| {
            let n: T = value.parse().with_context(|| format!("--set {key}={value}: expected a whole number"))?;
            if !range.contains(&n) {
                if lo == T::default() {
                    bail!("--set {key}={value}: at most {hi}{unit}");
                }
                bail!("--set {key}={value}: expected {lo} to {hi}{unit}");
            }
            set(s, n);
            Ok(())
        };
        Knob { key, takes: format!("{lo}..={hi}"), does, set: Box::new(parse) }
    }

    /// Any other value: `takes` as shown, and its own check.
    fn other(
        key: &'static str,
        takes: &str,
        does: &'static str,
        set: impl Fn(&mut Settings, &str) -> Result<()> + Send + Sync + 'static,
    ) -> Knob {
        Knob { key, takes: takes.to_string(), does, set: Box::new(set) }
    }
}

const ON_OFF: [(&str, bool); 2] = [("on", true), ("off", false)];

/// Every `--set` knob, in `--help`'s order.
/// The words of a switch whose default depends on the build (`auto`).
fn on_off_auto() -> Vec<(&'static str, Option<bool>)> {
    vec![("on|true|1", Some(true)), ("off|false|0", Some(false)), ("auto", None)]
}

pub fn knobs() -> &'static [Knob] {
    static KNOBS: OnceLock<Vec<Knob>> = OnceLock::new();
    KNOBS.get_or_init(|| {
        use Bound::{NonNegative, Positive};
        vec![
            Knob::number("exposure", "number", Positive, "multiplier on scene radiance before tonemapping (default 1)", |s, v| {
                s.exposure = v
            }),
            Knob::number("sun_intensity", "number", NonNegative, "sun illuminance multiplier (default 2)", |s, v| {
                s.sun_intensity = v
            }),
            Knob::choice(
                "present",
                vec![("fifo", PresentMode::Fifo), ("mailbox", PresentMode::Mailbox), ("immediate", PresentMode::Immediate)],
                "window present mode (default fifo: vsync)",
                |s, v| s.present = v,
            ),
            Knob::choice(
                "validation",
                on_off_auto(),
                "Vulkan validation layer (auto: on in debug builds)",
                |s, v| s.validation = v,
            ),
            Knob::choice(
                "shader_reload",
                on_off_auto(),
                "recompile edited GLSL while a window runs (auto: on in debug builds, for windows a person drives)",
                |s, v| s.shader_reload = v,
            ),
            Knob::other("shader_dir", "folder", "the shaders_glsl folder hot reload watches (default: the source tree's)", |s, v| {
                if v.is_empty() {
                    bail!("shader_dir needs a folder");
                }
                s.shader_dir = Some(std::path::PathBuf::from(v));
                Ok(())
            }),
            Knob::other("anim", "clip name", "clip the scene's animated models play (default: each one's first)", |s, v| {
                s.anim = Some(v.to_string());
                Ok(())
            }),
            Knob::number(
                "anim_time",
                "seconds",
                NonNegative,
                "animation time (default: 1/60 s per frame headless, real time in a window)",
                |s, v| s.anim_time = Some(v),
            ),
            Knob::choice(
                "culling",
                vec![("tiled", Culling::Tiled), ("planes", Culling::Planes), ("none", Culling::None)],
                "light culling: per-tile lists (default; planes: without the box test) or none, the brute-force reference",
                |s, v| s.culling = v,
            ),
            Knob::choice(
                "light_pass",
                vec![
                    ("auto", None),
                    ("split", Some(LightPass::Split)),
                    ("fused", Some(LightPass::Fused)),
                ],
                "lighting as a culling pass then a shading pass (split), or one pass culling in shared \
                 memory (fused); auto: split on CPU drivers, fused on GPUs (default auto)",
                |s, v| s.light_pass = v,
            ),
            Knob::choice(
                "diffuse",
                vec![("burley", Diffuse::Burley), ("lambert", Diffuse::Lambert)],
                "diffuse BRDF term: Burley, renormalised (default) or Lambert",
                |s, v| s.diffuse = v,
            ),
            Knob::choice(
                "position",
                vec![("reconstructed", PositionMode::Reconstructed), ("stored", PositionMode::Stored)],
                "world position: from depth (default) or an RGBA32F G-buffer target",
                |s, v| s.position = v,
            ),
            Knob::choice(
                "tonemap",
                vec![("aces", Tonemap::Aces), ("neutral", Tonemap::Neutral)],
                "tonemapping curve: ACES fitted (default) or Khronos PBR Neutral",
                |s, v| s.tonemap = v,
            ),
            Knob::choice(
                "fxaa",
                vec![("low", 0), ("medium", 1), ("high", 2)],
                "FXAA quality preset, for scenes with the fxaa effect (default medium)",
                |s, v| s.fxaa = v,
            ),
            Knob::other(
                "effects",
                "a,b,c (or empty)",
                "the scene's optional effects for this run (sky, ...); empty turns all off",
                |s, value| {
                    let mut set = crate::scene::Effects::new();
                    for name in value.split(',').map(str::trim).filter(|n| !n.is_empty()) {
                        let e = crate::scene::Effect::parse(name).with_context(|| {
                            let known: Vec<_> = crate::scene::Effect::ALL.iter().map(|e| e.name()).collect();
                            format!("--set effects={value}: unknown effect '{name}' (known: {})", known.join(", "))
                        })?;
                        set.insert(e);
                    }
                    s.effects = Some(set);
                    Ok(())
                },
            ),
            Knob::whole("shadow_size", 512..=4096u32, " texels", "shadow map edge in texels (default 2048)", |s, n| {
                s.shadow.size = n
            }),
            Knob::choice(
                "shadow_filter",
                ShadowFilter::ALL.iter().map(|f| (f.name(), *f)).collect(),
                "sun shadows: variance shadow map (default), hard test, 2x2 or 5x5 PCF",
                |s, v| s.shadow.filter = v,
            ),
            Knob::choice(
                "shadow_moments",
                vec![("32", 32), ("16", 16)],
                "bits per VSM moment: RG32F (default) or RG16F",
                |s, v| s.shadow.moment_bits = v,
            ),
            Knob::whole("shadow_blur", 0..=16u32, " texels", "VSM moments blur radius in texels (default 4; 0 = no blur)", |s, n| {
                s.shadow.blur_radius = n
            }),
            Knob::number(
                "shadow_min_variance",
                "number",
                NonNegative,
                "VSM minimum variance, normalised depth squared (default 1e-6; 16-bit moments raise it to their rounding's floor)",
                |s, v| s.shadow.min_variance = v,
            ),
            Knob::other("shadow_bleed", "0..1", "VSM light-bleeding reduction (default 0.3)", |s, value| {
                let v = number("shadow_bleed", value)?;
                if !(0.0..1.0).contains(&v) {
                    bail!("--set shadow_bleed={value}: expected a number in [0, 1)");
                }
                s.shadow.bleed_reduction = v;
                Ok(())
            }),
            Knob::number(
                "shadow_distance",
                "metres",
                Positive,
                "how far from the camera the sun's shadow map reaches (default 40)",
                |s, v| s.shadow.distance = v,
            ),
            Knob::choice(
                "shadow_cache",
                ON_OFF.to_vec(),
                "static casters cached, only moving ones drawn each frame (default on; off = every caster every frame)",
                |s, v| s.shadow.cache = v,
            ),
            Knob::number("bloom", "number", NonNegative, "bloom intensity, for scenes with the bloom effect (default 0.8)", |s, v| {
                s.bloom.intensity = v
            }),
            Knob::number("bloom_threshold", "number", NonNegative, "radiance where bloom's bright pass starts (default 1)", |s, v| {
                s.bloom.threshold = v
            }),
            Knob::number("bloom_knee", "number", NonNegative, "half-width of the bright pass's soft knee (default 0.5)", |s, v| {
                s.bloom.knee = v
            }),
            Knob::whole("bloom_levels", 1..=8u32, "", "levels of bloom's half-size chain (default 6)", |s, n| s.bloom.levels = n),
            Knob::choice(
                "ibl",
                vec![("prefiltered", IblMode::Prefiltered), ("mip", IblMode::Mip)],
                "image-based lighting: GGX-prefiltered with a BRDF table (default) or plain sky mips",
                |s, v| s.ibl = v,
            ),
            Knob::other("sky_size", "32..=2048", "sky cube face edge in texels (default 256)", |s, value| {
                let n: u32 = value.parse().with_context(|| format!("--set sky_size={value}: expected a whole number"))?;
                if !(32..=2048).contains(&n) || !n.is_power_of_two() {
                    bail!("--set sky_size={value}: expected a power of two from 32 to 2048");
                }
                s.sky_size = n;
                Ok(())
            }),
            Knob::choice_with(
                "quality",
                QUALITY_PRESETS.to_vec(),
                "a preset of the knobs below, chosen on the bench's measured fronts (docs/bench)",
                |s, pairs| pairs.iter().try_for_each(|pair| s.apply(pair)),
            ),
            Knob::choice(
                "post",
                vec![("compute", PostMode::Compute), ("raster", PostMode::Raster)],
                "tonemap, FXAA and upscale in compute passes (default compute) or raster passes (the reference)",
                |s, v| s.post = v,
            ),
            Knob::choice(
                "upscale",
                vec![("catmull_rom", false), ("bilinear", true)],
                "the upscale's filter below render scale 1: Catmull-Rom bicubic, nine taps (default) or bilinear, one",
                |s, v| s.upscale_bilinear = v,
            ),
            Knob::other(
                "render_scale",
                "0.5..=1 or auto",
                "scene render size over the output size, upscaled by the post pass; auto holds frame_target_ms (default: auto in a window, 1 offscreen)",
                |s, value| {
                    if value == "auto" {
                        s.render_scale = RenderScaleSetting::Auto;
                        return Ok(());
                    }
                    let v: f32 = value.parse().ok().filter(|v: &f32| v.is_finite()).with_context(|| {
                        format!("--set render_scale={value}: expected a number from {MIN_RENDER_SCALE} to 1, or auto")
                    })?;
                    if !(MIN_RENDER_SCALE..=1.0).contains(&v) {
                        bail!("--set render_scale={value}: expected a number from {MIN_RENDER_SCALE} to 1, or auto");
                    }
                    s.render_scale = RenderScaleSetting::Fixed(v);
                    Ok(())
                },
            ),
            Knob::number(
                "frame_target_ms",
                "ms",
                Positive,
                "frame time render_scale=auto holds: the GPU's, and on a CPU driver the time between frames (default 33.3)",
                |s, v| s.frame_target_ms = v,
            ),
            Knob::choice(
                "draw_culling",
                ON_OFF.to_vec(),
                "skip draws outside the view and casters outside the sun's map (default on)",
                |s, v| s.draw_culling = v,
            ),
            Knob::choice(
                "static_batching",
                ON_OFF.to_vec(),
                "static draws of one model sharing a material merged into fewer draws (default on)",
                |s, v| s.static_batching = v,
            ),
            Knob::choice(
                "shading",
                ON_OFF.to_vec(),
                "point-light shading; off times light culling alone (measurement mode)",
                |s, v| s.shading = v,
            ),
            Knob::choice("tile", vec![("8", 8), ("16", 16), ("32", 32)], "light-culling tile edge in pixels (default 16)", |s, v| {
                s.tile = v
            }),
            Knob {
                takes: "integer 0..=65536".into(),
                ..Knob::whole(
                    "lights",
                    0..=65536usize,
                    "",
                    "point lights: the scene's, trimmed or extended (placed deterministically) to N",
                    |s, n| s.lights = Some(n),
                )
            },
            Knob::other(
                "camera",
                "x,y,z,tx,ty,tz",
                "start the camera at (x,y,z) looking at (tx,ty,tz) (default: the scene's)",
                |s, value| {
                    let v: Vec<f32> = value
                        .split(',')
                        .map(|x| x.trim().parse::<f32>())
                        .collect::<std::result::Result<_, _>>()
                        .ok()
                        .filter(|v: &Vec<f32>| v.len() == 6 && v.iter().all(|x| x.is_finite()))
                        .with_context(|| {
                            format!("--set camera={value}: expected six finite numbers x,y,z,tx,ty,tz")
                        })?;
                    if (v[0] - v[3]).abs() + (v[1] - v[4]).abs() + (v[2] - v[5]).abs() < 1e-6 {
                        bail!("--set camera={value}: the eye and the target must differ");
                    }
                    s.camera = Some(([v[0], v[1], v[2]], [v[3], v[4], v[5]]));
                    Ok(())
                },
            ),
        ]
    })
}

/// The knobs' table, as `yamidama render --help` ends.
pub fn help_text() -> String {
    let mut s = String::from("Knobs for --set key=value:\n");
    for k in knobs() {
        s.push_str(&format!("  {:<14} {:<24} {}\n", k.key, k.takes, k.does));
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

impl Knob {
    /// Checks `value` and sets it on `settings`.
    pub fn set(&self, settings: &mut Settings, value: &str) -> Result<()> {
        (self.set)(settings, value)
    }
}
