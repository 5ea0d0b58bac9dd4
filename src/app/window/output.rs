//! What the window draws into: the window itself, its surface, the swapchain made for the
//! window's size (and the replaced ones the presentation engine may still use), the renderer
//! sized to it, and the device they live on.

use std::sync::Arc;

use anyhow::{Context as _, Result};
use winit::dpi::PhysicalSize;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use crate::app::{create_context, Context, DeviceOptions};
use crate::frame_input::OverlayImage;
use crate::render::frame_data::{Camera, View};
use crate::render::stats::Stats;
use crate::render::{FrameOutcome, OutputKind, Renderer, RendererOptions};
use crate::scene::Scene;
use crate::settings::Settings;
use crate::vk::surface::Surface;
use crate::vk::swapchain::Swapchain;

/// Presents after which a replaced swapchain is destroyed.
const RETIRED_SWAPCHAIN_PRESENTS: u64 = 8;

pub(super) struct Output {
    // Field order is drop order: the renderer, then the swapchains, then the surface (which
    // each swapchain holds too, and which holds the window), then the device.
    pub renderer: Option<Renderer>,
    swapchain: Option<Swapchain>,
    /// Replaced swapchains, kept for a few presents: the presentation engine may still wait
    /// on their semaphores, and without VK_EXT_swapchain_maintenance1 nothing says when it
    /// is done. (frame number when replaced, swapchain)
    retired: Vec<(u64, Swapchain)>,
    surface: Arc<Surface>,
    pub window: Arc<Window>,
    pub context: Context,
}

impl Output {
    /// Opens a window of `size` pixels, a device that can present to it, and its surface.
    pub fn open(event_loop: &ActiveEventLoop, size: (u32, u32), device: &DeviceOptions) -> Result<Output> {
        let attrs =
            Window::default_attributes().with_title("YAMIDAMA").with_inner_size(PhysicalSize::new(size.0, size.1));
        let window = Arc::new(event_loop.create_window(attrs).context("creating the window")?);
        let context = create_context(device, Surface::required_extensions(&*window)?, true)?;
        let surface = Arc::new(Surface::new(&context.instance, window.clone())?);
        Ok(Output { renderer: None, swapchain: None, retired: Vec::new(), surface, window, context })
    }

    pub fn has_swapchain(&self) -> bool {
        self.swapchain.is_some()
    }

    /// Replaces the swapchain with one of about `size` pixels and sizes the renderer to it, or
    /// makes a renderer of `scene` when there is none or the format changed. None while the
    /// surface has no area; else whether a renderer was made.
    pub fn recreate_swapchain(
        &mut self,
        size: (u32, u32),
        frames: u64,
        scene: &Scene,
        view: View,
        settings: &Settings,
    ) -> Result<Option<bool>> {
        let gpu = self.context.gpu.clone();
        // A minimised window can report zero area before the resize event arrives: keep the
        // old swapchain until the surface has area again.
        if !self.surface.has_area(&gpu)? {
            return Ok(None);
        }
        let old = self.swapchain.take();
        let new = Swapchain::new(&gpu, &self.surface, size, settings.present, old.as_ref())?;
        if let Some(old) = old {
            self.retired.push((frames, old));
        }
        let Some(sc) = new else { return Ok(None) };
        let (w, h) = (sc.extent.width, sc.extent.height);
        let output = OutputKind::Swapchain(sc.format);
        let format_changed = self.renderer.as_ref().map(|r| r.output() != output).unwrap_or(true);
        if format_changed {
            self.renderer = None;
            // The game's HUD and menus need the UI atlas on the GPU.
            let overlay = settings.overlay.then(|| OverlayImage::of(&crate::ui::Atlas::build()));
            let mut settings = settings.clone();
            if !sc.transfer_dst && settings.post == crate::settings::PostMode::Compute {
                log::warn!("the surface's images take no transfers (TRANSFER_DST): post=raster");
                settings.post = crate::settings::PostMode::Raster;
            }
            let options = RendererOptions { width: w, height: h, output, view, settings, overlay };
            let mut r = Renderer::new(&gpu, scene, options)?;
            r.bind_outputs(&sc.views)?;
            self.renderer = Some(r);
        } else if let Some(r) = self.renderer.as_mut() {
            r.resize(w, h, &sc.views)?;
        }
        self.swapchain = Some(sc);
        Ok(Some(format_changed))
    }

    /// Renders what `camera` sees and presents it (`frames` presented so far); None without a
    /// renderer or a swapchain.
    pub fn present(&mut self, camera: &Camera, frames: u64) -> Result<Option<FrameOutcome>> {
        self.retired.retain(|(replaced_at, _)| frames < replaced_at + RETIRED_SWAPCHAIN_PRESENTS);
        let (Some(renderer), Some(sc)) = (self.renderer.as_mut(), self.swapchain.as_ref()) else {
            return Ok(None);
        };
        Ok(Some(renderer.render_to_swapchain(sc, camera)?))
    }

    /// Destroys everything; returns the last renderer's stats, with the validation messages
    /// counted once the device and instance are gone, and the first messages.
    pub fn close(self) -> (Option<Stats>, Vec<String>) {
        let stats = self.renderer.as_ref().map(|r| r.stats());
        let counters = self.context.counters.clone();
        let validation = self.context.instance.validation_enabled;
        drop(self);
        let stats = stats.map(|mut s| {
            s.set_validation(validation, counters.counts());
            s
        });
        (stats, counters.messages())
    }
}
