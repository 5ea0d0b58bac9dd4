//! The backend's error type: what was being done, and the `vk::Result` or cause.

use ash::vk;

/// Debian/Ubuntu package names, the most common case; other systems are named in the README.
const INSTALL_HINT: &str = "install a Vulkan driver: on Debian/Ubuntu `sudo apt install libvulkan1 \
     mesa-vulkan-drivers` (Mesa includes lavapipe, which runs on the CPU), or your GPU vendor's driver";

#[derive(Debug, thiserror::Error)]
pub enum VkError {
    #[error("no Vulkan loader could be opened ({0}); {INSTALL_HINT}")]
    NoLoader(String),
    #[error("no usable Vulkan 1.2 device was found{0}; {INSTALL_HINT}")]
    NoDevice(String),
    #[error("no GPU matches '{0}'; `yamidama gpus` lists the devices")]
    GpuNotFound(String),
    #[error("{what} failed: {result}")]
    Call { what: String, result: vk::Result },
    #[error("{what}: {source}")]
    Alloc {
        what: String,
        #[source]
        source: gpu_allocator::AllocationError,
    },
    #[error("{0}")]
    Unsupported(String),
    /// A shader's SPIR-V does not fit the pipeline layout written for it.
    #[error("{0}")]
    ShaderLayout(String),
}

impl VkError {
    /// True for the errors a user fixes by installing something: the CLI exits with 2 for these.
    pub fn is_missing_driver(&self) -> bool {
        matches!(self, VkError::NoLoader(_) | VkError::NoDevice(_))
    }
}

pub type VkResult<T> = Result<T, VkError>;

/// `ash` calls return `Result<T, vk::Result>`; this names what was being done.
pub trait VkResultExt<T> {
    fn vk(self, what: &str) -> VkResult<T>;
}

impl<T> VkResultExt<T> for Result<T, vk::Result> {
    fn vk(self, what: &str) -> VkResult<T> {
        self.map_err(|result| VkError::Call { what: what.to_owned(), result })
    }
}
