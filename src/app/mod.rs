//! The application edge: the subcommands (`cli/`), headless rendering, the window, the
//! bench, replays and the soak, and what they share. Errors here are `anyhow` with context;
//! nothing here touches `ash` (the window's surface is `vk::surface`).

pub mod bench;
pub mod capture;
pub mod cli;
pub mod dev_overlay;
pub mod game_session;
pub mod headless;
pub mod plot;
pub mod replay;
pub mod shader_watch;
pub mod soak;
pub mod watch_render;
pub mod window;

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context as _, Result};

use crate::frame_input::OverlayImage;
use crate::render::frame_data::View;
use crate::render::stats::Stats;
use crate::render::{OutputKind, Renderer, RendererOptions};
use crate::scene::Scene;
use crate::settings::Settings;
use crate::vk::instance::ValidationCounters;
use crate::vk::{Gpu, GpuChoice, Instance, InstanceOptions};

/// Options every command shares.
#[derive(Clone, Debug, Default)]
pub struct DeviceOptions {
    pub gpu: GpuChoice,
    pub validation: bool,
    /// Tests set this: a missing validation layer is an error, not a warning.
    pub require_validation: bool,
}

impl DeviceOptions {
    /// The device `--gpu` names (None: the best one), validated as `settings` say; a missing
    /// layer is an error when `YAMIDAMA_REQUIRE_VALIDATION` is set (the tests).
    pub fn new(gpu: Option<&str>, settings: &Settings) -> DeviceOptions {
        DeviceOptions {
            gpu: gpu.map(GpuChoice::parse).unwrap_or_default(),
            validation: settings.validation_enabled(),
            require_validation: std::env::var_os("YAMIDAMA_REQUIRE_VALIDATION").is_some(),
        }
    }
}

/// The instance, the chosen device, and the validation counters that outlive both.
pub struct Context {
    pub instance: Arc<Instance>,
    pub gpu: Arc<Gpu>,
    pub counters: Arc<ValidationCounters>,
}

pub fn create_context(
    options: &DeviceOptions,
    surface_extensions: Vec<&'static std::ffi::CStr>,
    swapchain: bool,
) -> Result<Context> {
    let instance = Instance::new(&InstanceOptions {
        validation: options.validation,
        require_validation: options.require_validation,
        surface_extensions,
    })?;
    let counters = instance.counters();
    let gpu = Gpu::new(instance.clone(), &options.gpu, swapchain)?;
    log::info!("using {} ({}, {})", gpu.info.name, gpu.info.device_type, gpu.info.driver);
    Ok(Context { instance, gpu, counters })
}

/// `yamidama gpus`: every Vulkan 1.2 device, the one `--gpu auto` would pick marked.
pub fn list_gpus() -> Result<String> {
    let instance = Instance::new(&InstanceOptions::default())?;
    let devices = crate::vk::device::enumerate(&instance)?;
    if devices.is_empty() {
        return Err(crate::vk::VkError::NoDevice(String::new()).into());
    }
    let auto = {
        let gpu = Gpu::new(instance.clone(), &GpuChoice::Auto, false)?;
        gpu.info.index
    };
    let mut out = String::new();
    for (_, d) in &devices {
        let mark = if d.index == auto { "*" } else { " " };
        out.push_str(&format!(
            "{mark} {}: {} ({}, Vulkan {}, {})\n",
            d.index, d.name, d.device_type, d.api_version, d.driver
        ));
    }
    out.push_str("* = chosen by default; pick another with --gpu INDEX or --gpu NAME\n");
    Ok(out)
}

/// A renderer drawing `scene` into an offscreen target of `size` (rendering headless, the
/// bench, replay screenshots).
pub fn offscreen_renderer(
    gpu: &Arc<Gpu>,
    scene: &Scene,
    size: (u32, u32),
    view: View,
    settings: &Settings,
) -> Result<Renderer> {
    let options = RendererOptions {
        width: size.0,
        height: size.1,
        output: OutputKind::Offscreen,
        view,
        settings: settings.clone(),
        // The game's HUD and menus (replay screenshots) need the UI atlas on the GPU.
        overlay: settings.overlay.then(|| OverlayImage::of(&crate::ui::Atlas::build())),
    };
    Renderer::new(gpu, scene, options).context("creating the renderer")
}

pub fn write_stats(path: &Path, stats: &Stats) -> Result<()> {
    let json = serde_json::to_string_pretty(stats).context("serialising stats")?;
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, json + "\n").with_context(|| format!("writing {}", path.display()))
}

/// Parses `WxH` (e.g. 1280x720).
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let err = || anyhow::anyhow!("--size '{s}': expected WIDTHxHEIGHT, e.g. 1280x720, each 1 to 16384");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(err)?;
    let w: u32 = w.trim().parse().map_err(|_| err())?;
    let h: u32 = h.trim().parse().map_err(|_| err())?;
    if !(1..=16384).contains(&w) || !(1..=16384).contains(&h) {
        return Err(err());
    }
    Ok((w, h))
}

#[cfg(test)]
mod tests {
    #[test]
    fn sizes_parse_and_bad_ones_fail() {
        assert_eq!(super::parse_size("1280x720").unwrap(), (1280, 720));
        assert_eq!(super::parse_size("64X48").unwrap(), (64, 48));
        for bad in ["", "12", "0x10", "10x0", "axb", "99999x10", "-1x5"] {
            assert!(super::parse_size(bad).is_err(), "{bad}");
        }
    }
}
