//! A window's `VkSurfaceKHR`: the instance extensions it needs, its creation from the window's
//! handles, the queries a swapchain is made from, and its destruction once the swapchains
//! made from it are gone (each holds the surface).

use std::any::Any;
use std::ffi::CStr;
use std::sync::Arc;

use ash::{khr, vk};
use raw_window_handle::{HasDisplayHandle, HasWindowHandle, RawDisplayHandle};

use super::device::Gpu;
use super::error::{VkError, VkResult, VkResultExt};
use super::instance::Instance;

pub struct Surface {
    // Field order is drop order: the handle is destroyed (Drop) while the instance and the
    // window still live.
    loader: khr::surface::Instance,
    pub raw: vk::SurfaceKHR,
    _instance: Arc<Instance>,
    /// The window the surface presents to, kept alive as long as the surface.
    _window: Arc<dyn Any + Send + Sync>,
}

/// What the surface offers a device: what a swapchain is chosen from.
pub struct SurfaceSupport {
    pub capabilities: vk::SurfaceCapabilitiesKHR,
    pub formats: Vec<vk::SurfaceFormatKHR>,
    pub present_modes: Vec<vk::PresentModeKHR>,
}

fn display_handle(window: &impl HasDisplayHandle) -> VkResult<RawDisplayHandle> {
    window
        .display_handle()
        .map(|h| h.as_raw())
        .map_err(|e| VkError::Unsupported(format!("getting the display handle: {e}")))
}

impl Surface {
    /// The instance extensions a surface on `window`'s display needs.
    pub fn required_extensions(window: &impl HasDisplayHandle) -> VkResult<Vec<&'static CStr>> {
        let names = ash_window::enumerate_required_extensions(display_handle(window)?)
            .vk("finding the surface's instance extensions")?;
        // SAFETY: ash_window returns static NUL-terminated extension names.
        Ok(names.iter().map(|p| unsafe { CStr::from_ptr(*p) }).collect())
    }

    /// A surface presenting to `window`, on an instance created with `required_extensions`.
    pub fn new<W>(instance: &Arc<Instance>, window: Arc<W>) -> VkResult<Surface>
    where
        W: HasDisplayHandle + HasWindowHandle + Send + Sync + 'static,
    {
        let display = display_handle(&*window)?;
        let handle = window
            .window_handle()
            .map_err(|e| VkError::Unsupported(format!("getting the window handle: {e}")))?
            .as_raw();
        // SAFETY: the handles come from a live window, which the surface keeps alive until it
        // is destroyed.
        let raw = unsafe { ash_window::create_surface(&instance.entry, &instance.raw, display, handle, None) }
            .vk("creating the window surface")?;
        let loader = khr::surface::Instance::new(&instance.entry, &instance.raw);
        Ok(Surface { loader, raw, _instance: instance.clone(), _window: window })
    }

    /// The surface's capabilities, formats and present modes for `gpu`, and an error when its
    /// queue cannot present here.
    pub fn support(&self, gpu: &Gpu) -> VkResult<SurfaceSupport> {
        let pd = gpu.physical;
        // SAFETY: valid physical device and surface.
        let (capabilities, formats, present_modes, supported) = unsafe {
            (
                self.loader.get_physical_device_surface_capabilities(pd, self.raw).vk("querying the surface")?,
                self.loader.get_physical_device_surface_formats(pd, self.raw).vk("querying surface formats")?,
                self.loader.get_physical_device_surface_present_modes(pd, self.raw).vk("querying present modes")?,
                self.loader
                    .get_physical_device_surface_support(pd, gpu.queue_family, self.raw)
                    .vk("querying present support")?,
            )
        };
        if !supported {
            return Err(VkError::Unsupported(format!(
                "{} cannot present to this window from its graphics queue",
                gpu.info.name
            )));
        }
        Ok(SurfaceSupport { capabilities, formats, present_modes })
    }

    /// Whether the surface has area now: (0, 0) while the window is minimised on most
    /// platforms. Asked before recreating, so a minimised window keeps its old swapchain.
    pub fn has_area(&self, gpu: &Gpu) -> VkResult<bool> {
        // SAFETY: valid physical device and surface.
        let caps = unsafe { self.loader.get_physical_device_surface_capabilities(gpu.physical, self.raw) }
            .vk("querying the surface")?;
        Ok(caps.current_extent.width != 0 && caps.current_extent.height != 0)
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: every swapchain made from this surface holds an Arc to it, so none is left;
        // the instance and the window still live (fields dropped after this).
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}
