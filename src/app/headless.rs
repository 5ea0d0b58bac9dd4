//! Rendering without a window (`yamidama render`, the tests): frames of a scene offscreen, the
//! last one read back (and written to PNG), and the stats.

use std::path::PathBuf;

use anyhow::{Context as _, Result};

use super::capture::{self, RenderDoc};
use super::{create_context, offscreen_renderer, write_stats, DeviceOptions};
use crate::render::frame_data::{Camera, View};
use crate::render::stats::Stats;
use crate::scene::Scene;
use crate::settings::Settings;

#[derive(Clone, Debug)]
pub struct RenderArgs {
    pub scene: Option<String>,
    pub out: Option<PathBuf>,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub view: View,
    pub settings: Settings,
    pub stats_json: Option<PathBuf>,
    pub device: DeviceOptions,
    /// Capture this frame (1-based) with RenderDoc, which must have launched the process.
    pub capture_frame: Option<u32>,
}

impl Default for RenderArgs {
    fn default() -> Self {
        RenderArgs {
            scene: None,
            out: None,
            width: 1280,
            height: 720,
            frames: 1,
            view: View::Lit,
            settings: Settings::default(),
            stats_json: None,
            device: DeviceOptions::default(),
            capture_frame: None,
        }
    }
}

pub struct RenderOutput {
    pub image: image::RgbaImage,
    /// With validation counts taken after the device and instance were destroyed, so leaks
    /// reported at destruction count too.
    pub stats: Stats,
    pub validation_messages: Vec<String>,
    /// Contents of the targets asked for in `read_targets`, as `Graph::copy_to_host` packs them.
    pub targets: Vec<(&'static str, Vec<u8>)>,
    /// The RenderDoc capture `args.capture_frame` made (None if RenderDoc wrote no file).
    pub capture: Option<PathBuf>,
}

/// RenderDoc, when `args.capture_frame` asks for a capture: the frame must be one of those
/// rendered, and RenderDoc must have launched us (checked before any work, to fail fast).
fn capture_target(args: &RenderArgs) -> Result<Option<&'static RenderDoc>> {
    let Some(n) = args.capture_frame else { return Ok(None) };
    let frames = args.frames.max(1);
    if n == 0 || n > frames {
        anyhow::bail!(
            "--capture-frame {n}: frames count from 1 and {frames} frame(s) are rendered (--frames {frames}); \
             pick 1 to {frames}"
        );
    }
    Ok(Some(capture::renderdoc().context("--capture-frame needs RenderDoc")?))
}

/// Renders `args.frames` frames of the scene `args.scene` names and returns the last image and
/// the stats. Reads back the targets in `read_targets` after the last frame (tests, debugging).
pub fn render(args: &RenderArgs, read_targets: &[&'static str]) -> Result<RenderOutput> {
    capture_target(args)?;
    let t0 = std::time::Instant::now();
    let mut scene = Scene::load(args.scene.as_deref())?;
    let load_ms = t0.elapsed().as_secs_f64() * 1e3;
    args.settings.apply_to_scene(&mut scene);
    let mut out = render_scene(&scene, args, read_targets)?;
    out.stats.scene_load_ms = Some(load_ms);
    if let Some(path) = &args.stats_json {
        write_stats(path, &out.stats)?;
    }
    Ok(out)
}

/// As `render`, for a scene already in memory (`args.scene` is ignored).
pub fn render_scene(scene: &Scene, args: &RenderArgs, read_targets: &[&'static str]) -> Result<RenderOutput> {
    // Before the device exists, as RenderDoc's API asks.
    let renderdoc = capture_target(args)?;
    let ctx = create_context(&args.device, Vec::new(), false)?;
    let validation = ctx.instance.validation_enabled;
    let counters = ctx.counters.clone();
    let mut capture = None;
    let (image, mut stats, targets) = {
        let t_setup = std::time::Instant::now();
        let mut renderer = offscreen_renderer(&ctx.gpu, scene, (args.width, args.height), args.view, &args.settings)?;
        let setup_ms = t_setup.elapsed().as_secs_f64() * 1e3;
        let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
        let frames = args.frames.max(1);
        let progress = frames >= 50;
        for f in 0..frames {
            let capturing = match renderdoc {
                Some(rd) if args.capture_frame == Some(f + 1) => Some(rd.start_frame()?),
                _ => None,
            };
            renderer.render_offscreen(&camera).with_context(|| format!("rendering frame {f}"))?;
            if let Some(c) = capturing {
                capture = c.end().with_context(|| format!("capturing frame {}", f + 1))?;
            }
            if progress && (f + 1) % (frames / 10).max(1) == 0 {
                eprintln!("  frame {}/{frames}", f + 1);
            }
        }
        let image = renderer.read_output()?;
        let mut targets = Vec::new();
        for id in read_targets {
            targets.push((*id, renderer.read_target(id)?));
        }
        let mut stats = renderer.stats();
        stats.renderer_setup_ms = Some(setup_ms);
        (image, stats, targets)
    };
    // Tear down everything before reading the counters, so destruction-time reports count.
    drop(ctx);
    stats.set_validation(validation, counters.counts());
    if let Some(path) = &args.out {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        image.save(path).with_context(|| format!("writing {}", path.display()))?;
    }
    if let Some(path) = &args.stats_json {
        write_stats(path, &stats)?;
    }
    Ok(RenderOutput { image, stats, validation_messages: counters.messages(), targets, capture })
}
