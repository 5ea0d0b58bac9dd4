//! The Vulkan instance, the validation layer and the debug messenger that counts its messages.

use std::ffi::{c_char, c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};

use ash::{ext, vk};

use super::error::{VkError, VkResult, VkResultExt};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";
/// How many message texts are kept for reports; the counters count every message.
const KEPT_MESSAGES: usize = 64;

/// Messages from the validation layer and the loader, counted by severity.
#[derive(Default, Debug)]
pub struct ValidationCounters {
    errors: AtomicU32,
    warnings: AtomicU32,
    messages: Mutex<Vec<String>>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct ValidationCounts {
    pub errors: u32,
    pub warnings: u32,
}

impl ValidationCounters {
    pub fn counts(&self) -> ValidationCounts {
        ValidationCounts {
            errors: self.errors.load(Ordering::Relaxed),
            warnings: self.warnings.load(Ordering::Relaxed),
        }
    }
    /// The first messages of warning or error severity, for test failure reports.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }
    fn record(&self, severity: vk::DebugUtilsMessageSeverityFlagsEXT, text: String) {
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            self.errors.fetch_add(1, Ordering::Relaxed);
        } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
            self.warnings.fetch_add(1, Ordering::Relaxed);
        } else {
            return;
        }
        if let Ok(mut m) = self.messages.lock() {
            if m.len() < KEPT_MESSAGES {
                m.push(text);
            }
        }
    }
}

#[derive(Clone, Debug, Default)]
pub struct InstanceOptions {
    /// Enable `VK_LAYER_KHRONOS_validation` with synchronization validation.
    pub validation: bool,
    /// Fail instead of warning when validation was asked for but the layer is not installed.
    pub require_validation: bool,
    /// Instance extensions a window surface needs (`Surface::required_extensions`).
    pub surface_extensions: Vec<&'static CStr>,
}

pub struct Instance {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    debug_utils: Option<ext::debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
    /// Shared (Arc) so the messenger's user-data pointer stays valid for the instance's life,
    /// and callers can read the counts after the instance is gone.
    counters: Arc<ValidationCounters>,
    pub validation_enabled: bool,
    pub debug_utils_enabled: bool,
}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes valid callback data; `user` is the `ValidationCounters` that
    // the instance keeps alive until after the messenger is destroyed.
    let (text, counters) = unsafe {
        let data = &*data;
        let text = if data.p_message.is_null() {
            String::from("(no message)")
        } else {
            CStr::from_ptr(data.p_message).to_string_lossy().into_owned()
        };
        (text, &*(user as *const ValidationCounters))
    };
    let line = format!("[vulkan {kind:?}] {text}");
    if kind == vk::DebugUtilsMessageTypeFlagsEXT::GENERAL {
        // Loader chatter ("Found no drivers!") repeats what our own error then says clearly;
        // it is still counted below.
        log::debug!("{line}");
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        log::error!("{line}");
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        log::warn!("{line}");
    } else {
        log::debug!("{line}");
    }
    counters.record(severity, line);
    vk::FALSE
}

impl Instance {
    pub fn new(options: &InstanceOptions) -> VkResult<Arc<Instance>> {
        // SAFETY: loading the system's libvulkan; its initialisers are trusted like any driver.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| VkError::NoLoader(e.to_string()))?;

        // SAFETY: plain queries on a loaded entry.
        let api = unsafe { entry.try_enumerate_instance_version() }
            .vk("querying the Vulkan version")?
            .unwrap_or(vk::API_VERSION_1_0);
        if api < vk::API_VERSION_1_2 {
            return Err(VkError::NoDevice(format!(
                " (the loader offers Vulkan {}.{}, this program needs 1.2)",
                vk::api_version_major(api),
                vk::api_version_minor(api)
            )));
        }
        let layers = unsafe { entry.enumerate_instance_layer_properties() }.vk("listing layers")?;
        let have_validation =
            layers.iter().any(|l| l.layer_name_as_c_str().map(|n| n == VALIDATION_LAYER).unwrap_or(false));
        let extensions =
            unsafe { entry.enumerate_instance_extension_properties(None) }.vk("listing instance extensions")?;
        let have_ext =
            |name: &CStr| extensions.iter().any(|e| e.extension_name_as_c_str().map(|n| n == name).unwrap_or(false));

        let mut validation = options.validation;
        if validation && !have_validation {
            if options.require_validation {
                return Err(VkError::Unsupported(
                    "validation was required but VK_LAYER_KHRONOS_validation is not installed \
                     (Debian/Ubuntu: `sudo apt install vulkan-validationlayers`)"
                        .into(),
                ));
            }
            log::warn!(
                "VK_LAYER_KHRONOS_validation is not installed; running without validation \
                 (Debian/Ubuntu: `sudo apt install vulkan-validationlayers`)"
            );
            validation = false;
        }
        let debug_utils_enabled = have_ext(ext::debug_utils::NAME);

        let mut ext_names: Vec<*const c_char> = options.surface_extensions.iter().map(|e| e.as_ptr()).collect();
        if debug_utils_enabled {
            ext_names.push(ext::debug_utils::NAME.as_ptr());
        }
        let layer_names: Vec<*const c_char> = if validation { vec![VALIDATION_LAYER.as_ptr()] } else { vec![] };

        let app_info = vk::ApplicationInfo::default()
            .application_name(c"yamidama")
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(c"yamidama")
            .api_version(vk::API_VERSION_1_2);

        let counters = Arc::new(ValidationCounters::default());
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                    | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::INFO,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(on_message))
            .user_data(Arc::as_ptr(&counters) as *mut c_void);

        let enabled_features = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut validation_features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);

        let mut create_info = vk::InstanceCreateInfo::default()
            .application_info(&app_info)
            .enabled_layer_names(&layer_names)
            .enabled_extension_names(&ext_names);
        if debug_utils_enabled {
            // Chained here too so instance creation and destruction are also reported.
            create_info = create_info.push_next(&mut messenger_info);
        }
        if validation {
            create_info = create_info.push_next(&mut validation_features);
        }

        // SAFETY: every pointer in create_info lives until the call returns.
        let raw = unsafe { entry.create_instance(&create_info, None) }.map_err(|result| match result {
            vk::Result::ERROR_INCOMPATIBLE_DRIVER => VkError::NoDevice(" (no driver is installed)".into()),
            result => VkError::Call { what: "creating the Vulkan instance".into(), result },
        })?;

        let (debug_utils, messenger) = if debug_utils_enabled {
            let du = ext::debug_utils::Instance::new(&entry, &raw);
            let messenger_info = vk::DebugUtilsMessengerCreateInfoEXT { p_next: std::ptr::null(), ..messenger_info };
            // SAFETY: valid instance and create info.
            let m =
                unsafe { du.create_debug_utils_messenger(&messenger_info, None) }.vk("creating the debug messenger")?;
            (Some(du), m)
        } else {
            (None, vk::DebugUtilsMessengerEXT::null())
        };

        Ok(Arc::new(Instance {
            entry,
            raw,
            debug_utils,
            messenger,
            counters,
            validation_enabled: validation,
            debug_utils_enabled,
        }))
    }

    /// Counters shared with the messenger; they outlive the instance so tests can read the
    /// messages emitted while the device and instance are destroyed.
    pub fn counters(&self) -> Arc<ValidationCounters> {
        self.counters.clone()
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every device made from this instance holds an Arc to it, so none is left.
        unsafe {
            if let Some(du) = &self.debug_utils {
                du.destroy_debug_utils_messenger(self.messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}
