//! `yamidama render --watch`: a still frame that follows its shaders. The frame is rendered
//! and written as `render` does; then, until interrupted, every save under the watched
//! `shaders_glsl/` recompiles the shaders that use the file (`shader_watch.rs`), swaps the
//! pipelines and writes the frame again, printing how long the save took to reach the file.
//! A shader that does not compile or fit keeps its old pipeline, and the error is printed.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};

use super::headless::RenderArgs;
use super::shader_watch::{self, ShaderWatcher};
use super::{create_context, offscreen_renderer};
use crate::render::frame_data::Camera;
use crate::render::Renderer;
use crate::scene::Scene;

/// Renders `args` and keeps it up to date with its shaders until the process is stopped.
pub fn run(args: &RenderArgs) -> Result<()> {
    let out = args.out.as_deref().context("--watch needs an output file")?;
    let scene = Scene::load(args.scene.as_deref())?;
    let mut scene = scene;
    args.settings.apply_to_scene(&mut scene);
    let dir = shader_watch::source_dir(args.settings.shader_dir.as_deref());
    let mut watcher = ShaderWatcher::start(&dir)?;
    let ctx = create_context(&args.device, Vec::new(), false)?;
    let mut renderer = offscreen_renderer(&ctx.gpu, &scene, (args.width, args.height), args.view, &args.settings)?;
    let camera = Camera::looking_at(scene.camera.position, scene.camera.target, scene.camera.fov_y_degrees);
    draw(&mut renderer, &camera, args.frames, out)?;
    println!("wrote {}; watching {} (Ctrl-C stops)", out.display(), watcher.dir.display());
    loop {
        let Some(batch) = watcher.wait(Duration::from_secs(1))? else { continue };
        let saved_at = batch.saved_at;
        let changed = batch.changed.join(", ");
        let applied = watcher.apply(batch, &mut renderer);
        if applied.passes.is_empty() {
            if applied.errors.is_empty() {
                println!("{changed} changed: no pass of this frame runs it");
            } else {
                println!("{changed}: kept the old pipelines (the errors are logged above)");
            }
            continue;
        }
        draw(&mut renderer, &camera, args.frames, out)?;
        let ms = saved_at.map_or(0.0, shader_watch::ms_since);
        println!(
            "reloaded {} ({} remade): wrote {} {ms:.0} ms after the save (compiling {:.0} ms)",
            applied.shaders.join(", "),
            applied.passes.join(", "),
            out.display(),
            applied.compile_ms
        );
        let v = ctx.counters.counts();
        if v.errors + v.warnings > 0 {
            println!("validation: {} error(s), {} warning(s) so far", v.errors, v.warnings);
        }
    }
}

/// Renders `frames` frames and writes the last one through a temporary file, so that an
/// image viewer watching `out` never reads half a PNG.
fn draw(renderer: &mut Renderer, camera: &Camera, frames: u32, out: &Path) -> Result<()> {
    let t0 = Instant::now();
    // The same moment each time (animation, particles): only the shaders change the image.
    renderer.restart_clock();
    for f in 0..frames.max(1) {
        renderer.render_offscreen(camera).with_context(|| format!("rendering frame {f}"))?;
    }
    let image = renderer.read_output()?;
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    // In the format `out`'s extension names, as `render` writes it.
    let format =
        image::ImageFormat::from_path(out).with_context(|| format!("{}: unknown image format", out.display()))?;
    let name = out.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = out.with_file_name(format!(".{name}.partial"));
    image.save_with_format(&tmp, format).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, out).with_context(|| format!("writing {}", out.display()))?;
    log::debug!("frame written in {:.0} ms", t0.elapsed().as_secs_f64() * 1e3);
    Ok(())
}
