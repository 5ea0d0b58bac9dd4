//! Buffers, images and samplers described by `Desc` structs. Dropping one queues its handles
//! for destruction after the frames that may still use it have finished (`Gpu::retire`).

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
pub use gpu_allocator::MemoryLocation;

use super::barrier::{mip_barrier, pipeline_barrier};
use super::device::{Garbage, Gpu};
use super::error::{VkError, VkResult, VkResultExt};

/// What a buffer is, where it lives and which memory category it counts under in stats.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct BufferDesc {
    pub size: u64,
    pub usage: vk::BufferUsageFlags,
    pub location: MemoryLocation,
    pub category: &'static str,
}

impl BufferDesc {
    /// Device-local memory, filled through a staging copy.
    pub fn gpu_only(size: u64, usage: vk::BufferUsageFlags) -> Self {
        BufferDesc { size, usage, location: MemoryLocation::GpuOnly, category: "buffers" }
    }
    /// Host-visible memory the CPU writes every frame (uniforms, staging).
    pub fn upload(size: u64, usage: vk::BufferUsageFlags) -> Self {
        BufferDesc { size, usage, location: MemoryLocation::CpuToGpu, category: "buffers" }
    }
    /// Host-visible memory the GPU writes and the CPU reads back (screenshots, test results).
    pub fn readback(size: u64) -> Self {
        BufferDesc {
            size,
            usage: vk::BufferUsageFlags::TRANSFER_DST,
            location: MemoryLocation::GpuToCpu,
            category: "readback",
        }
    }
    pub fn category(mut self, category: &'static str) -> Self {
        self.category = category;
        self
    }
}

pub struct Buffer {
    gpu: Arc<Gpu>,
    pub raw: vk::Buffer,
    allocation: Option<Allocation>,
    pub desc: BufferDesc,
}

impl Buffer {
    pub fn new(gpu: &Arc<Gpu>, desc: BufferDesc, name: &str) -> VkResult<Buffer> {
        let info = vk::BufferCreateInfo::default()
            .size(desc.size.max(4))
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid device and create info.
        let raw = unsafe { gpu.raw.create_buffer(&info, None) }.vk("creating a buffer")?;
        let requirements = unsafe { gpu.raw.get_buffer_memory_requirements(raw) };
        let allocation = gpu.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: desc.location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(source) => {
                unsafe { gpu.raw.destroy_buffer(raw, None) };
                return Err(VkError::Alloc { what: format!("allocating buffer '{name}'"), source });
            }
        };
        // SAFETY: the allocation satisfies the buffer's requirements and is not bound elsewhere.
        if let Err(e) = unsafe { gpu.raw.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) } {
            let _ = gpu.allocator().free(allocation);
            unsafe { gpu.raw.destroy_buffer(raw, None) };
            return Err(VkError::Call { what: format!("binding memory to buffer '{name}'"), result: e });
        }
        gpu.count_memory(desc.category, allocation.size() as i64);
        gpu.set_name(raw, name);
        Ok(Buffer { gpu: gpu.clone(), raw, allocation: Some(allocation), desc })
    }

    /// The CPU view of a host-visible buffer; None for device-local memory.
    pub fn mapped(&self) -> Option<&[u8]> {
        self.allocation.as_ref().and_then(|a| a.mapped_slice())
    }

    pub fn mapped_mut(&mut self) -> Option<&mut [u8]> {
        self.allocation.as_mut().and_then(|a| a.mapped_slice_mut())
    }

    /// Copies `bytes` to the start of a host-visible buffer.
    pub fn write_bytes(&mut self, bytes: &[u8]) -> VkResult<()> {
        let dst = self
            .mapped_mut()
            .ok_or_else(|| VkError::Unsupported("write_bytes on a buffer that is not host-visible".into()))?;
        if bytes.len() > dst.len() {
            return Err(VkError::Unsupported(format!("{} bytes do not fit a {}-byte buffer", bytes.len(), dst.len())));
        }
        dst[..bytes.len()].copy_from_slice(bytes);
        Ok(())
    }

    /// Creates a device-local buffer holding `bytes`, through a staging copy.
    pub fn with_data(gpu: &Arc<Gpu>, desc: BufferDesc, bytes: &[u8], name: &str) -> VkResult<Buffer> {
        let desc =
            BufferDesc { size: bytes.len() as u64, usage: desc.usage | vk::BufferUsageFlags::TRANSFER_DST, ..desc };
        let buffer = Buffer::new(gpu, desc, name)?;
        let mut staging = Buffer::new(
            gpu,
            BufferDesc::upload(bytes.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC).category("staging"),
            &format!("{name} (staging)"),
        )?;
        staging.write_bytes(bytes)?;
        if bytes.is_empty() {
            return Ok(buffer);
        }
        gpu.one_shot(&format!("upload {name}"), |cmd| {
            let region = [vk::BufferCopy { src_offset: 0, dst_offset: 0, size: bytes.len() as u64 }];
            // The copy must be visible to whatever reads the buffer in later submissions.
            let barrier = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .dst_access_mask(vk::AccessFlags::MEMORY_READ)];
            // SAFETY: both buffers are live and large enough; one_shot waits for completion.
            unsafe { gpu.raw.cmd_copy_buffer(cmd, staging.raw, buffer.raw, &region) };
            pipeline_barrier(
                &gpu.raw,
                cmd,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::ALL_COMMANDS,
                &barrier,
                &[],
                &[],
            );
        })?;
        Ok(buffer)
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        if let Some(a) = self.allocation.take() {
            self.gpu.retire(Garbage::Buffer(self.raw, a, self.desc.category));
        }
    }
}

/// A 2D image (or a cube: six square layers) with its default view over every level.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ImageDesc {
    pub width: u32,
    pub height: u32,
    pub format: vk::Format,
    pub usage: vk::ImageUsageFlags,
    pub mip_levels: u32,
    pub category: &'static str,
    /// Six layers viewed as a cube map (environment maps).
    pub cube: bool,
}

impl ImageDesc {
    /// A screen-sized target a pass renders or writes into.
    pub fn render_target(format: vk::Format, width: u32, height: u32, usage: vk::ImageUsageFlags) -> Self {
        ImageDesc { width, height, format, usage, mip_levels: 1, category: "render_targets", cube: false }
    }

    /// A sampled texture with a full mip chain (filled by `Image::texture`).
    pub fn texture(format: vk::Format, width: u32, height: u32) -> Self {
        ImageDesc {
            width,
            height,
            format,
            usage: vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC,
            mip_levels: 32 - width.max(height).max(1).leading_zeros(),
            category: "textures",
            cube: false,
        }
    }
    pub fn aspect(&self) -> vk::ImageAspectFlags {
        if is_depth_format(self.format) {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        }
    }
    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D { width: self.width, height: self.height }
    }
}

pub fn is_depth_format(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::D32_SFLOAT | vk::Format::D16_UNORM | vk::Format::D24_UNORM_S8_UINT | vk::Format::D32_SFLOAT_S8_UINT
    )
}

pub struct Image {
    gpu: Arc<Gpu>,
    pub raw: vk::Image,
    pub view: vk::ImageView,
    allocation: Option<Allocation>,
    pub desc: ImageDesc,
}

impl Image {
    pub fn new(gpu: &Arc<Gpu>, desc: ImageDesc, name: &str) -> VkResult<Image> {
        if desc.width == 0 || desc.height == 0 {
            return Err(VkError::Unsupported(format!("image '{name}' would be {}x{}", desc.width, desc.height)));
        }
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.width, height: desc.height, depth: 1 })
            .mip_levels(desc.mip_levels.max(1))
            .array_layers(if desc.cube { 6 } else { 1 })
            .flags(if desc.cube { vk::ImageCreateFlags::CUBE_COMPATIBLE } else { vk::ImageCreateFlags::empty() })
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid device and create info.
        let raw = unsafe { gpu.raw.create_image(&info, None) }.vk("creating an image")?;
        let requirements = unsafe { gpu.raw.get_image_memory_requirements(raw) };
        let allocation = match gpu.allocator().allocate(&AllocationCreateDesc {
            name,
            requirements,
            location: MemoryLocation::GpuOnly,
            linear: false,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        }) {
            Ok(a) => a,
            Err(source) => {
                unsafe { gpu.raw.destroy_image(raw, None) };
                return Err(VkError::Alloc { what: format!("allocating image '{name}'"), source });
            }
        };
        // SAFETY: the allocation satisfies the image's requirements.
        if let Err(e) = unsafe { gpu.raw.bind_image_memory(raw, allocation.memory(), allocation.offset()) } {
            let _ = gpu.allocator().free(allocation);
            unsafe { gpu.raw.destroy_image(raw, None) };
            return Err(VkError::Call { what: format!("binding memory to image '{name}'"), result: e });
        }
        gpu.count_memory(desc.category, allocation.size() as i64);
        gpu.set_name(raw, name);
        // From here on Drop releases what exists (a null view is skipped by Vulkan).
        let mut image =
            Image { gpu: gpu.clone(), raw, view: vk::ImageView::null(), allocation: Some(allocation), desc };
        image.view = if image.desc.cube {
            image.create_view_of(vk::ImageViewType::CUBE, 0, image.desc.mip_levels.max(1), name)?
        } else {
            create_view(gpu, raw, image.desc.format, image.desc.aspect(), name)?
        };
        Ok(image)
    }

    pub fn subresource_range(&self) -> vk::ImageSubresourceRange {
        full_range(self.desc.aspect())
    }

    /// A view of `count` levels from `mip`, over every layer, of type `kind` (a cube's single
    /// level as a 2D array for storage writes, say). The caller keeps it in an `ImageView`.
    fn create_view_of(&self, kind: vk::ImageViewType, mip: u32, count: u32, name: &str) -> VkResult<vk::ImageView> {
        let info = vk::ImageViewCreateInfo::default()
            .image(self.raw)
            .view_type(kind)
            .format(self.desc.format)
            .subresource_range(vk::ImageSubresourceRange {
                aspect_mask: self.desc.aspect(),
                base_mip_level: mip,
                level_count: count,
                base_array_layer: 0,
                layer_count: vk::REMAINING_ARRAY_LAYERS,
            });
        // SAFETY: valid image of this device; the range lies within it.
        let view = unsafe { self.gpu.raw.create_image_view(&info, None) }.vk("creating an image view")?;
        self.gpu.set_name(view, &format!("{name} view"));
        Ok(view)
    }

    /// An extra view of the image (released with the returned wrapper).
    pub fn view_of(&self, kind: vk::ImageViewType, mip: u32, count: u32, name: &str) -> VkResult<ImageView> {
        Ok(ImageView { gpu: self.gpu.clone(), raw: self.create_view_of(kind, mip, count, name)? })
    }
}

pub use super::barrier::full_range;

/// A 2D view of a whole image, every mip level (also used for swapchain images).
pub fn create_view(
    gpu: &Gpu,
    image: vk::Image,
    format: vk::Format,
    aspect: vk::ImageAspectFlags,
    name: &str,
) -> VkResult<vk::ImageView> {
    let info = vk::ImageViewCreateInfo::default()
        .image(image)
        .view_type(vk::ImageViewType::TYPE_2D)
        .format(format)
        .subresource_range(full_range(aspect));
    // SAFETY: valid image of this device.
    let view = unsafe { gpu.raw.create_image_view(&info, None) }.vk("creating an image view")?;
    gpu.set_name(view, &format!("{name} view"));
    Ok(view)
}

impl Image {
    /// A texture from tightly packed RGBA8 pixels (`format` is an RGBA8 format, sRGB or
    /// UNORM), with its mip chain made by blits on the GPU. Ends in SHADER_READ_ONLY_OPTIMAL,
    /// visible to every later submission.
    pub fn texture(
        gpu: &Arc<Gpu>,
        format: vk::Format,
        width: u32,
        height: u32,
        rgba8: &[u8],
        name: &str,
    ) -> VkResult<Image> {
        let expected = width as usize * height as usize * 4;
        if rgba8.len() != expected {
            return Err(VkError::Unsupported(format!(
                "texture '{name}': {} bytes for {width}x{height} RGBA8",
                rgba8.len()
            )));
        }
        // Mips need linear blits from and to this format; without them, level 0 only.
        let features = unsafe { gpu.instance.raw.get_physical_device_format_properties(gpu.physical, format) }
            .optimal_tiling_features;
        let blit = vk::FormatFeatureFlags::BLIT_SRC
            | vk::FormatFeatureFlags::BLIT_DST
            | vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR;
        let mut desc = ImageDesc::texture(format, width, height);
        if !features.contains(blit) {
            desc.mip_levels = 1;
        }
        let levels = desc.mip_levels;
        let image = Image::new(gpu, desc, name)?;
        let mut staging = Buffer::new(
            gpu,
            BufferDesc::upload(rgba8.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC).category("staging"),
            &format!("{name} (staging)"),
        )?;
        staging.write_bytes(rgba8)?;
        let d = &gpu.raw;
        gpu.one_shot(&format!("upload {name}"), |cmd| {
            use vk::AccessFlags as A;
            use vk::ImageLayout as L;
            use vk::PipelineStageFlags as S;
            let all = |old, new, src, dst| mip_barrier(image.raw, 0, levels, old, new, src, dst);
            let one = |level, old, new, src, dst| mip_barrier(image.raw, level, 1, old, new, src, dst);
            let size = |level: u32| ((width >> level).max(1) as i32, (height >> level).max(1) as i32);
            let layers = |level| vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: level,
                base_array_layer: 0,
                layer_count: 1,
            };
            // SAFETY: the image and staging buffer live until one_shot has waited.
            unsafe {
                let b = [all(L::UNDEFINED, L::TRANSFER_DST_OPTIMAL, A::empty(), A::TRANSFER_WRITE)];
                pipeline_barrier(d, cmd, S::TOP_OF_PIPE, S::TRANSFER, &[], &[], &b);
                let region = [vk::BufferImageCopy {
                    image_subresource: layers(0),
                    image_extent: vk::Extent3D { width, height, depth: 1 },
                    ..Default::default()
                }];
                d.cmd_copy_buffer_to_image(cmd, staging.raw, image.raw, L::TRANSFER_DST_OPTIMAL, &region);
                for level in 1..levels {
                    let b = [one(
                        level - 1,
                        L::TRANSFER_DST_OPTIMAL,
                        L::TRANSFER_SRC_OPTIMAL,
                        A::TRANSFER_WRITE,
                        A::TRANSFER_READ,
                    )];
                    pipeline_barrier(d, cmd, S::TRANSFER, S::TRANSFER, &[], &[], &b);
                    let ((sw, sh), (dw, dh)) = (size(level - 1), size(level));
                    let blit = [vk::ImageBlit {
                        src_subresource: layers(level - 1),
                        src_offsets: [vk::Offset3D::default(), vk::Offset3D { x: sw, y: sh, z: 1 }],
                        dst_subresource: layers(level),
                        dst_offsets: [vk::Offset3D::default(), vk::Offset3D { x: dw, y: dh, z: 1 }],
                    }];
                    d.cmd_blit_image(
                        cmd,
                        image.raw,
                        L::TRANSFER_SRC_OPTIMAL,
                        image.raw,
                        L::TRANSFER_DST_OPTIMAL,
                        &blit,
                        vk::Filter::LINEAR,
                    );
                }
                // Levels below the last are TRANSFER_SRC now, the last TRANSFER_DST.
                let mut b = Vec::new();
                if levels > 1 {
                    b.push(mip_barrier(
                        image.raw,
                        0,
                        levels - 1,
                        L::TRANSFER_SRC_OPTIMAL,
                        L::SHADER_READ_ONLY_OPTIMAL,
                        A::TRANSFER_READ,
                        A::SHADER_READ,
                    ));
                }
                b.push(one(
                    levels - 1,
                    L::TRANSFER_DST_OPTIMAL,
                    L::SHADER_READ_ONLY_OPTIMAL,
                    A::TRANSFER_WRITE,
                    A::SHADER_READ,
                ));
                pipeline_barrier(d, cmd, S::TRANSFER, S::ALL_COMMANDS, &[], &[], &b);
            }
        })?;
        Ok(image)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        if self.view != vk::ImageView::null() {
            self.gpu.retire(Garbage::ImageView(self.view));
        }
        if let Some(a) = self.allocation.take() {
            self.gpu.retire(Garbage::Image(self.raw, a, self.desc.category));
        }
    }
}

/// An image view of its own (extra views of an image: one mip level, a 2D-array face set).
pub struct ImageView {
    gpu: Arc<Gpu>,
    pub raw: vk::ImageView,
}

impl Drop for ImageView {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::ImageView(self.raw));
    }
}

pub struct Sampler {
    gpu: Arc<Gpu>,
    pub raw: vk::Sampler,
}

impl Sampler {
    pub fn new(gpu: &Arc<Gpu>, info: &vk::SamplerCreateInfo<'_>, name: &str) -> VkResult<Sampler> {
        // SAFETY: valid device and create info.
        let raw = unsafe { gpu.raw.create_sampler(info, None) }.vk("creating a sampler")?;
        gpu.set_name(raw, name);
        Ok(Sampler { gpu: gpu.clone(), raw })
    }

    /// Point sampling with clamped edges: for reading targets texel by texel.
    pub fn nearest_clamp(gpu: &Arc<Gpu>, name: &str) -> VkResult<Sampler> {
        Sampler::clamped(gpu, vk::Filter::NEAREST, name)
    }

    /// Bilinear filtering of the top level with clamped edges (filtered targets: VSM moments).
    pub fn linear_clamp(gpu: &Arc<Gpu>, name: &str) -> VkResult<Sampler> {
        Sampler::clamped(gpu, vk::Filter::LINEAR, name)
    }

    /// Linear within and between levels, clamped, every level (mip chains: the environment).
    pub fn trilinear_clamp(gpu: &Arc<Gpu>, name: &str) -> VkResult<Sampler> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .mipmap_mode(vk::SamplerMipmapMode::LINEAR)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(vk::LOD_CLAMP_NONE);
        Sampler::new(gpu, &info, name)
    }

    fn clamped(gpu: &Arc<Gpu>, filter: vk::Filter, name: &str) -> VkResult<Sampler> {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(filter)
            .min_filter(filter)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(0.0);
        Sampler::new(gpu, &info, name)
    }
}

impl Drop for Sampler {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::Sampler(self.raw));
    }
}
