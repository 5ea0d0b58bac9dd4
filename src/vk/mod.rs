//! The thin Vulkan layer: raw `ash` wrapped just enough to make lifetimes, naming and
//! synchronisation hard to get wrong. Nothing above `render` touches `ash` directly.
//!
//! Descriptor set convention: set 0 = per frame, set 1 = per pass, set 2 = per material/draw.

pub mod barrier;
pub mod descriptors;
pub mod device;
pub mod error;
pub mod frames;
pub mod instance;
pub mod pipeline;
pub mod reflect;
pub mod render_pass;
pub mod resources;
pub mod surface;
pub mod swapchain;
pub mod timestamps;

pub use ash::vk;
pub use device::{Gpu, GpuChoice, GpuInfo};
pub use error::{VkError, VkResult, VkResultExt};
pub use instance::{Instance, InstanceOptions, ValidationCounts};
