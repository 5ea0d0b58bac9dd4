//! The window's swapchain. `SUBOPTIMAL` and `OUT_OF_DATE` are ordinary control flow: the caller
//! recreates the swapchain and carries on.

use std::sync::Arc;

use ash::{khr, vk};

use super::device::Gpu;
use super::error::{VkError, VkResult, VkResultExt};
use super::surface::Surface;

/// Whether a copy of RGBA8 bytes as they are can fill an image of `format` (four 8-bit channels
/// in RGBA or BGRA order): what the compute post pass's copy into the output needs; other
/// formats are blitted.
pub fn takes_rgba8_copy(format: vk::Format) -> bool {
    use vk::Format as F;
    matches!(
        format,
        F::R8G8B8A8_UNORM
            | F::R8G8B8A8_SRGB
            | F::B8G8R8A8_UNORM
            | F::B8G8R8A8_SRGB
            | F::A8B8G8R8_UNORM_PACK32
            | F::A8B8G8R8_SRGB_PACK32
    )
}

pub struct Swapchain {
    gpu: Arc<Gpu>,
    /// The surface outlives every swapchain made from it.
    _surface: Arc<Surface>,
    loader: khr::swapchain::Device,
    pub raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub views: Vec<vk::ImageView>,
    /// One per image: signalled when rendering to that image is done, waited by present.
    pub render_finished: Vec<vk::Semaphore>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub present_mode: vk::PresentModeKHR,
    /// The images take transfers in (TRANSFER_DST), as the compute post pass's copy needs.
    pub transfer_dst: bool,
}

/// How presented images reach the screen (`--set present=...`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PresentMode {
    /// Vsync: every image is shown, in order (the one mode every surface supports).
    Fifo,
    /// Vsync without waiting: a new image replaces the one queued.
    Mailbox,
    /// No vsync: an image is shown at once (it may tear).
    Immediate,
}

impl PresentMode {
    fn raw(self) -> vk::PresentModeKHR {
        match self {
            PresentMode::Fifo => vk::PresentModeKHR::FIFO,
            PresentMode::Mailbox => vk::PresentModeKHR::MAILBOX,
            PresentMode::Immediate => vk::PresentModeKHR::IMMEDIATE,
        }
    }
}

pub enum Acquired {
    /// The image index, and whether the swapchain no longer matches the surface exactly
    /// (the image is still usable; recreate after presenting it).
    Image(u32, bool),
    /// The surface changed: recreate and try again.
    OutOfDate,
}

impl Swapchain {
    /// Creates (or re-creates, when `old` is given) a swapchain of about `size` pixels, in
    /// `present_mode` where the surface offers it (else FIFO). Returns None while the surface
    /// has zero area (minimised window).
    pub fn new(
        gpu: &Arc<Gpu>,
        surface: &Arc<Surface>,
        size: (u32, u32),
        present_mode: PresentMode,
        old: Option<&Swapchain>,
    ) -> VkResult<Option<Swapchain>> {
        let loader = gpu
            .swapchain_ext
            .clone()
            .ok_or_else(|| VkError::Unsupported("the device was created without VK_KHR_swapchain".into()))?;
        let support = surface.support(gpu)?;
        let (caps, formats, modes) = (support.capabilities, support.formats, support.present_modes);
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: size.0.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: size.1.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        if extent.width == 0 || extent.height == 0 {
            return Ok(None);
        }
        // sRGB formats encode on store; UNORM ones make the tonemapper encode (see tonemap.frag).
        let format = formats
            .iter()
            .find(|f| f.format == vk::Format::B8G8R8A8_SRGB && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
            .or_else(|| formats.iter().find(|f| f.format == vk::Format::R8G8B8A8_SRGB))
            .or_else(|| formats.first())
            .copied()
            .ok_or_else(|| VkError::Unsupported("the surface offers no formats".into()))?;
        let present_mode =
            if modes.contains(&present_mode.raw()) { present_mode.raw() } else { vk::PresentModeKHR::FIFO };
        let mut image_count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            image_count = image_count.min(caps.max_image_count);
        }
        let composite = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::INHERIT,
        ]
        .into_iter()
        .find(|c| caps.supported_composite_alpha.contains(*c))
        .ok_or_else(|| VkError::Unsupported("the surface supports no composite alpha mode".into()))?;
        // The compute post pass copies its result in; without TRANSFER_DST the renderer falls
        // back to the raster post passes, which draw into the images.
        // A format the copy cannot take (not 8-bit RGBA) is blitted, which needs BLIT_DST.
        let blit_ok = takes_rgba8_copy(format.format) || {
            // SAFETY: a query on the instance's physical device.
            let props = unsafe { gpu.instance.raw.get_physical_device_format_properties(gpu.physical, format.format) };
            props.optimal_tiling_features.contains(vk::FormatFeatureFlags::BLIT_DST)
        };
        let transfer_dst = caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_DST) && blit_ok;
        let mut usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
        if transfer_dst {
            usage |= vk::ImageUsageFlags::TRANSFER_DST;
        }
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(image_count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(composite)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.map(|o| o.raw).unwrap_or_default());
        // SAFETY: valid surface; `old` (if any) is retired by the caller after this call.
        let raw = unsafe { loader.create_swapchain(&info, None) }.vk("creating the swapchain")?;
        gpu.set_name(raw, "swapchain");
        // Built up in place so that an error half-way is cleaned up by Drop.
        let mut sc = Swapchain {
            gpu: gpu.clone(),
            _surface: surface.clone(),
            loader,
            raw,
            images: Vec::new(),
            views: Vec::new(),
            render_finished: Vec::new(),
            format: format.format,
            extent,
            present_mode,
            transfer_dst,
        };
        sc.images = unsafe { sc.loader.get_swapchain_images(raw) }.vk("getting swapchain images")?;
        for (i, img) in sc.images.clone().into_iter().enumerate() {
            let name = format!("swapchain image {i}");
            gpu.set_name(img, &name);
            sc.views.push(super::resources::create_view(gpu, img, format.format, vk::ImageAspectFlags::COLOR, &name)?);
            let s = unsafe { gpu.raw.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                .vk("creating a semaphore")?;
            gpu.set_name(s, &format!("{name} render finished"));
            sc.render_finished.push(s);
        }
        Ok(Some(sc))
    }

    pub fn acquire(&self, signal: vk::Semaphore) -> VkResult<Acquired> {
        // SAFETY: valid swapchain; the semaphore is unsignalled (its last wait has been submitted).
        match unsafe { self.loader.acquire_next_image(self.raw, u64::MAX, signal, vk::Fence::null()) } {
            // Suboptimal still gives an image with a signalled semaphore: use it, then recreate.
            Ok((index, suboptimal)) => Ok(Acquired::Image(index, suboptimal)),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(result) => Err(VkError::Call { what: "acquiring a swapchain image".into(), result }),
        }
    }

    /// Presents `index`; returns true when the swapchain should be recreated.
    pub fn present(&self, index: u32) -> VkResult<bool> {
        let waits = [self.render_finished[index as usize]];
        let swapchains = [self.raw];
        let indices = [index];
        let info =
            vk::PresentInfoKHR::default().wait_semaphores(&waits).swapchains(&swapchains).image_indices(&indices);
        // SAFETY: the image was acquired and rendered; the semaphore is signalled by that submit.
        match unsafe { self.loader.queue_present(self.gpu.queue, &info) } {
            Ok(suboptimal) => Ok(suboptimal),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(true),
            Err(result) => Err(VkError::Call { what: "presenting".into(), result }),
        }
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // Presentation has no fence to wait for, so the swapchain waits for the whole device.
        // That only happens on resize and exit, where a stall is acceptable. The presentation
        // engine may still wait on `render_finished` after the device is idle; the window keeps
        // a replaced swapchain alive for a few more presents before dropping it (see
        // app/window/output.rs) since VK_EXT_swapchain_maintenance1 is not required.
        // SAFETY: the device is idle, so nothing uses these objects.
        unsafe {
            let _ = self.gpu.raw.device_wait_idle();
            for v in &self.views {
                self.gpu.raw.destroy_image_view(*v, None);
            }
            for s in &self.render_finished {
                self.gpu.raw.destroy_semaphore(*s, None);
            }
            self.loader.destroy_swapchain(self.raw, None);
        }
    }
}
