//! Physical device choice, the logical device, the allocator, debug names and deferred release.

use std::collections::BTreeMap;
use std::ffi::CStr;
use std::mem::ManuallyDrop;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use ash::{ext, khr, vk};
use gpu_allocator::vulkan::{Allocation, Allocator, AllocatorCreateDesc};

use super::error::{VkError, VkResult, VkResultExt};
use super::instance::Instance;

/// Which GPU to use: `--gpu` takes an index from `yamidama gpus` or part of a name.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum GpuChoice {
    #[default]
    Auto,
    Index(usize),
    Name(String),
}

impl GpuChoice {
    pub fn parse(s: &str) -> GpuChoice {
        match s.parse::<usize>() {
            Ok(i) => GpuChoice::Index(i),
            Err(_) if s.is_empty() || s == "auto" => GpuChoice::Auto,
            Err(_) => GpuChoice::Name(s.to_owned()),
        }
    }
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct GpuInfo {
    pub index: usize,
    pub name: String,
    #[serde(rename = "type")]
    pub device_type: String,
    pub driver: String,
    pub api_version: String,
    pub vendor_id: u32,
    pub device_id: u32,
    #[serde(skip)]
    pub pipeline_cache_uuid: [u8; 16],
    #[serde(skip)]
    rank: u32,
}

fn type_name(t: vk::PhysicalDeviceType) -> (&'static str, u32) {
    // Lower rank is preferred: discrete > integrated > virtual > CPU.
    match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => ("discrete", 0),
        vk::PhysicalDeviceType::INTEGRATED_GPU => ("integrated", 1),
        vk::PhysicalDeviceType::VIRTUAL_GPU => ("virtual", 2),
        vk::PhysicalDeviceType::CPU => ("cpu", 3),
        _ => ("other", 4),
    }
}

/// Every physical device with Vulkan 1.2, in the loader's order.
pub fn enumerate(instance: &Instance) -> VkResult<Vec<(vk::PhysicalDevice, GpuInfo)>> {
    // SAFETY: plain queries on a live instance.
    let devices = unsafe { instance.raw.enumerate_physical_devices() }.vk("listing physical devices")?;
    let mut out = Vec::new();
    for (index, pd) in devices.into_iter().enumerate() {
        // SAFETY: valid physical device; the 1.2 driver-properties struct is only chained for
        // devices that report 1.2.
        let p = unsafe { instance.raw.get_physical_device_properties(pd) };
        if p.api_version < vk::API_VERSION_1_2 {
            continue;
        }
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
        unsafe { instance.raw.get_physical_device_properties2(pd, &mut props2) };
        let (type_str, rank) = type_name(p.device_type);
        let cstr = |c: &[std::ffi::c_char]| {
            // SAFETY: Vulkan returns NUL-terminated fixed arrays.
            unsafe { CStr::from_ptr(c.as_ptr()) }.to_string_lossy().into_owned()
        };
        out.push((
            pd,
            GpuInfo {
                index,
                name: cstr(&p.device_name),
                device_type: type_str.into(),
                driver: format!("{} {}", cstr(&driver.driver_name), cstr(&driver.driver_info)).trim().to_owned(),
                api_version: format!(
                    "{}.{}.{}",
                    vk::api_version_major(p.api_version),
                    vk::api_version_minor(p.api_version),
                    vk::api_version_patch(p.api_version)
                ),
                vendor_id: p.vendor_id,
                device_id: p.device_id,
                pipeline_cache_uuid: p.pipeline_cache_uuid,
                rank,
            },
        ));
    }
    Ok(out)
}

/// Something whose Vulkan objects must outlive the frames that may still use them.
pub enum Garbage {
    Buffer(vk::Buffer, Allocation, &'static str),
    Image(vk::Image, Allocation, &'static str),
    ImageView(vk::ImageView),
    Sampler(vk::Sampler),
    Framebuffer(vk::Framebuffer),
    RenderPass(vk::RenderPass),
    Pipeline(vk::Pipeline),
    PipelineLayout(vk::PipelineLayout),
    DescriptorSetLayout(vk::DescriptorSetLayout),
    DescriptorPool(vk::DescriptorPool),
    QueryPool(vk::QueryPool),
}

#[derive(Default)]
struct GarbageQueue {
    /// (serial of the last submission that may use it, the object)
    items: Vec<(u64, Garbage)>,
}

/// The logical device and everything created with it. Shared through `Arc`; resources hold
/// an `Arc<Gpu>` so the device outlives them, and their `Drop` only queues their handles.
pub struct Gpu {
    pub instance: Arc<Instance>,
    pub physical: vk::PhysicalDevice,
    pub info: GpuInfo,
    pub raw: ash::Device,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub limits: vk::PhysicalDeviceLimits,
    /// `shaderStorageImageExtendedFormats` is enabled (storage images of RG32F, RG16F...).
    pub storage_extended_formats: bool,
    /// Nanoseconds per timestamp tick, or None when the queue cannot write timestamps.
    pub timestamp_period_ns: Option<f64>,
    pub swapchain_ext: Option<khr::swapchain::Device>,
    debug_utils: Option<ext::debug_utils::Device>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    garbage: Mutex<GarbageQueue>,
    /// Serial the next queue submission will carry.
    next_serial: AtomicU64,
    /// Every submission with a serial at or below this has finished on the GPU.
    completed_serial: AtomicU64,
    memory: Mutex<BTreeMap<&'static str, u64>>,
}

impl Gpu {
    /// Picks a device (discrete > integrated > virtual > CPU, unless `choice` names one) and
    /// creates it with one queue that does graphics and compute. `want_swapchain` enables
    /// `VK_KHR_swapchain` (required for windows, never for headless rendering).
    pub fn new(instance: Arc<Instance>, choice: &GpuChoice, want_swapchain: bool) -> VkResult<Arc<Gpu>> {
        let devices = enumerate(&instance)?;
        if devices.is_empty() {
            return Err(VkError::NoDevice(String::new()));
        }
        let (physical, info) = match choice {
            GpuChoice::Auto => {
                devices.iter().min_by_key(|(_, i)| (i.rank, i.index)).cloned().expect("devices is not empty")
            }
            GpuChoice::Index(n) => devices
                .iter()
                .find(|(_, i)| i.index == *n)
                .cloned()
                .ok_or_else(|| VkError::GpuNotFound(n.to_string()))?,
            GpuChoice::Name(name) => {
                let lower = name.to_lowercase();
                devices
                    .iter()
                    .find(|(_, i)| i.name.to_lowercase().contains(&lower))
                    .cloned()
                    .ok_or_else(|| VkError::GpuNotFound(name.clone()))?
            }
        };

        // SAFETY: plain queries on a valid physical device.
        let families = unsafe { instance.raw.get_physical_device_queue_family_properties(physical) };
        let want = vk::QueueFlags::GRAPHICS | vk::QueueFlags::COMPUTE;
        let queue_family = families
            .iter()
            .position(|f| f.queue_flags.contains(want))
            .ok_or_else(|| VkError::NoDevice(format!(" ({} has no graphics+compute queue)", info.name)))?
            as u32;
        let props = unsafe { instance.raw.get_physical_device_properties(physical) };
        let timestamp_period_ns = (families[queue_family as usize].timestamp_valid_bits > 0
            && props.limits.timestamp_compute_and_graphics == vk::TRUE)
            .then_some(props.limits.timestamp_period as f64);

        let exts =
            unsafe { instance.raw.enumerate_device_extension_properties(physical) }.vk("listing device extensions")?;
        let has_swapchain =
            exts.iter().any(|e| e.extension_name_as_c_str().map(|n| n == khr::swapchain::NAME).unwrap_or(false));
        if want_swapchain && !has_swapchain {
            return Err(VkError::Unsupported(format!(
                "{} cannot present to a window (no VK_KHR_swapchain)",
                info.name
            )));
        }
        let mut ext_names = Vec::new();
        if want_swapchain {
            ext_names.push(khr::swapchain::NAME.as_ptr());
        }

        let priorities = [1.0f32];
        let queue_info =
            [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        // Nothing optional is required. Storage images of two-channel formats (the VSM blur's
        // RG32F/RG16F) are enabled where the device has them; without, shadows fall back to PCF.
        let supported = unsafe { instance.raw.get_physical_device_features(physical) };
        let storage_extended_formats = supported.shader_storage_image_extended_formats == vk::TRUE;
        let features =
            vk::PhysicalDeviceFeatures::default().shader_storage_image_extended_formats(storage_extended_formats);
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_extension_names(&ext_names)
            .enabled_features(&features);
        // SAFETY: valid create info whose pointers live across the call.
        let raw = unsafe { instance.raw.create_device(physical, &device_info, None) }.vk("creating the device")?;
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.raw.clone(),
            device: raw.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        })
        .map_err(|source| VkError::Alloc { what: "creating the memory allocator".into(), source })?;

        let debug_utils = instance.debug_utils_enabled.then(|| ext::debug_utils::Device::new(&instance.raw, &raw));
        let swapchain_ext = want_swapchain.then(|| khr::swapchain::Device::new(&instance.raw, &raw));

        let gpu = Gpu {
            instance,
            physical,
            info,
            raw,
            queue,
            queue_family,
            limits: props.limits,
            storage_extended_formats,
            timestamp_period_ns,
            swapchain_ext,
            debug_utils,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            garbage: Mutex::new(GarbageQueue::default()),
            next_serial: AtomicU64::new(1),
            completed_serial: AtomicU64::new(0),
            memory: Mutex::new(BTreeMap::new()),
        };
        gpu.set_name(gpu.queue, "main queue");
        Ok(Arc::new(gpu))
    }

    /// Names an object for validation messages and RenderDoc (`VK_EXT_debug_utils`).
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        let Some(du) = &self.debug_utils else { return };
        let Ok(cname) = std::ffi::CString::new(name) else {
            return;
        };
        let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&cname);
        // SAFETY: the handle belongs to this device. A failure to name is not worth reporting.
        let _ = unsafe { du.set_debug_utils_object_name(&info) };
    }

    /// Opens a labelled region in a command buffer (RenderDoc shows passes by these).
    pub fn begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        let Some(du) = &self.debug_utils else { return };
        let Ok(cname) = std::ffi::CString::new(name) else {
            return;
        };
        let label = vk::DebugUtilsLabelEXT::default().label_name(&cname).color([0.6, 0.4, 0.9, 1.0]);
        // SAFETY: cmd is in the recording state.
        unsafe { du.cmd_begin_debug_utils_label(cmd, &label) };
    }

    pub fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(du) = &self.debug_utils {
            // SAFETY: paired with begin_label on the same command buffer.
            unsafe { du.cmd_end_debug_utils_label(cmd) };
        }
    }

    pub(crate) fn allocator(&self) -> MutexGuard<'_, Allocator> {
        // A poisoned allocator means a panic mid-allocation: a bug, not a recoverable state.
        self.allocator.lock().expect("allocator mutex poisoned")
    }

    pub(crate) fn count_memory(&self, category: &'static str, bytes: i64) {
        if let Ok(mut m) = self.memory.lock() {
            let e = m.entry(category).or_insert(0);
            *e = (*e as i64 + bytes).max(0) as u64;
        }
    }

    /// GPU memory currently allocated, by category (render_targets, buffers, readback...).
    pub fn memory_by_category(&self) -> BTreeMap<String, u64> {
        self.memory
            .lock()
            .map(|m| m.iter().filter(|(_, v)| **v > 0).map(|(k, v)| (k.to_string(), *v)).collect())
            .unwrap_or_default()
    }

    /// Device memory the allocator holds in blocks (allocated or not), in bytes.
    pub fn memory_reserved(&self) -> u64 {
        self.allocator().generate_report().total_capacity_bytes
    }

    /// The serial the next submission will carry; call `submitted` right after submitting.
    pub fn next_serial(&self) -> u64 {
        self.next_serial.load(Ordering::Acquire)
    }

    pub(crate) fn submitted(&self) -> u64 {
        self.next_serial.fetch_add(1, Ordering::AcqRel)
    }

    /// Records that every submission up to `serial` has completed (its fence was waited for),
    /// then frees what was waiting for it.
    pub(crate) fn completed(&self, serial: u64) {
        self.completed_serial.fetch_max(serial, Ordering::AcqRel);
        self.collect_garbage();
    }

    /// Queues an object for destruction once the work already recorded has finished.
    pub fn retire(&self, item: Garbage) {
        let serial = self.next_serial.load(Ordering::Acquire);
        if let Ok(mut g) = self.garbage.lock() {
            g.items.push((serial, item));
        }
    }

    fn collect_garbage(&self) {
        let done = self.completed_serial.load(Ordering::Acquire);
        let ready: Vec<Garbage> = {
            let Ok(mut g) = self.garbage.lock() else {
                return;
            };
            let (ready, keep): (Vec<_>, Vec<_>) = g.items.drain(..).partition(|(s, _)| *s <= done);
            g.items = keep;
            ready.into_iter().map(|(_, item)| item).collect()
        };
        for item in ready {
            self.destroy(item);
        }
    }

    fn destroy(&self, item: Garbage) {
        let d = &self.raw;
        // SAFETY: each handle came from this device and the GPU no longer uses it
        // (its last submission's fence was waited for, or the device is idle).
        unsafe {
            match item {
                Garbage::Buffer(b, a, cat) => {
                    self.count_memory(cat, -(a.size() as i64));
                    let _ = self.allocator().free(a);
                    d.destroy_buffer(b, None);
                }
                Garbage::Image(i, a, cat) => {
                    self.count_memory(cat, -(a.size() as i64));
                    let _ = self.allocator().free(a);
                    d.destroy_image(i, None);
                }
                Garbage::ImageView(v) => d.destroy_image_view(v, None),
                Garbage::Sampler(s) => d.destroy_sampler(s, None),
                Garbage::Framebuffer(f) => d.destroy_framebuffer(f, None),
                Garbage::RenderPass(r) => d.destroy_render_pass(r, None),
                Garbage::Pipeline(p) => d.destroy_pipeline(p, None),
                Garbage::PipelineLayout(p) => d.destroy_pipeline_layout(p, None),
                Garbage::DescriptorSetLayout(l) => d.destroy_descriptor_set_layout(l, None),
                Garbage::DescriptorPool(p) => d.destroy_descriptor_pool(p, None),
                Garbage::QueryPool(q) => d.destroy_query_pool(q, None),
            }
        }
    }

    pub fn wait_idle(&self) -> VkResult<()> {
        // SAFETY: valid device.
        unsafe { self.raw.device_wait_idle() }.vk("waiting for the device")?;
        // Everything submitted so far is done; the next serial has not been submitted yet.
        self.completed(self.next_serial.load(Ordering::Acquire).saturating_sub(1));
        Ok(())
    }

    /// A transient command pool with one primary command buffer, both named.
    pub fn command_pool_with_buffer(&self, name: &str) -> VkResult<(vk::CommandPool, vk::CommandBuffer)> {
        let d = &self.raw;
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(self.queue_family)
            .flags(vk::CommandPoolCreateFlags::TRANSIENT);
        // SAFETY: valid device; the caller owns (and destroys) the pool.
        let pool = unsafe { d.create_command_pool(&info, None) }.vk("creating a command pool")?;
        self.set_name(pool, &format!("{name} pool"));
        let alloc = vk::CommandBufferAllocateInfo::default()
            .command_pool(pool)
            .level(vk::CommandBufferLevel::PRIMARY)
            .command_buffer_count(1);
        match unsafe { d.allocate_command_buffers(&alloc) } {
            Ok(cmds) => {
                self.set_name(cmds[0], name);
                Ok((pool, cmds[0]))
            }
            Err(result) => {
                unsafe { d.destroy_command_pool(pool, None) };
                Err(VkError::Call { what: format!("allocating command buffer '{name}'"), result })
            }
        }
    }

    /// Records commands into a throw-away command buffer, submits them and waits. For uploads
    /// at load time, never inside a frame.
    pub fn one_shot(&self, what: &str, record: impl FnOnce(vk::CommandBuffer)) -> VkResult<()> {
        let d = &self.raw;
        let (pool, cmd) = self.command_pool_with_buffer(what)?;
        // SAFETY: objects created here are destroyed here after the fence wait.
        let result = unsafe {
            (|| {
                d.begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .vk("beginning a one-shot command buffer")?;
                self.begin_label(cmd, what);
                record(cmd);
                self.end_label(cmd);
                d.end_command_buffer(cmd).vk("ending a one-shot command buffer")?;
                let fence = d.create_fence(&vk::FenceCreateInfo::default(), None).vk("creating a fence")?;
                let cmds = [cmd];
                let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
                let serial = self.next_serial();
                let r = d.queue_submit(self.queue, &submit, fence).vk(what).and_then(|_| {
                    self.submitted();
                    d.wait_for_fences(&[fence], true, u64::MAX).vk(what)
                });
                d.destroy_fence(fence, None);
                r?;
                self.completed(serial);
                Ok(())
            })()
        };
        // SAFETY: the submission (if any) has completed or failed; nothing uses the pool.
        unsafe { d.destroy_command_pool(pool, None) };
        result
    }
}

impl Drop for Gpu {
    fn drop(&mut self) {
        // SAFETY: last owner: nothing else can submit. Wait, free everything, then the
        // allocator (which must go before the device), then the device.
        unsafe {
            let _ = self.raw.device_wait_idle();
            self.completed_serial.store(u64::MAX, Ordering::Release);
            self.collect_garbage();
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
        }
    }
}
