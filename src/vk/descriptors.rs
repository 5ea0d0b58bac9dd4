//! Descriptor set layouts written by hand as data (`BindingDesc` tables), so that the test
//! `shader_layouts` can compare each table with what the SPIR-V declares.

use std::sync::Arc;

use ash::vk;

use super::device::{Garbage, Gpu};
use super::error::{VkResult, VkResultExt};

/// One binding of a descriptor set layout, as a pass module declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BindingDesc {
    pub binding: u32,
    pub ty: vk::DescriptorType,
    pub count: u32,
    pub stages: vk::ShaderStageFlags,
    /// The GLSL variable's name, for error messages.
    pub name: &'static str,
}

impl BindingDesc {
    pub const fn new(binding: u32, ty: vk::DescriptorType, stages: vk::ShaderStageFlags, name: &'static str) -> Self {
        BindingDesc { binding, ty, count: 1, stages, name }
    }
}

pub struct DescriptorSetLayout {
    gpu: Arc<Gpu>,
    pub raw: vk::DescriptorSetLayout,
    pub bindings: &'static [BindingDesc],
}

impl DescriptorSetLayout {
    pub fn new(gpu: &Arc<Gpu>, bindings: &'static [BindingDesc], name: &str) -> VkResult<Self> {
        let vk_bindings: Vec<_> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.ty)
                    .descriptor_count(b.count)
                    .stage_flags(b.stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&vk_bindings);
        // SAFETY: valid device and create info.
        let raw =
            unsafe { gpu.raw.create_descriptor_set_layout(&info, None) }.vk("creating a descriptor set layout")?;
        gpu.set_name(raw, name);
        Ok(DescriptorSetLayout { gpu: gpu.clone(), raw, bindings })
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::DescriptorSetLayout(self.raw));
    }
}

/// A pool sized exactly for `sets` copies of one layout; sets live as long as the pool.
pub struct DescriptorPool {
    gpu: Arc<Gpu>,
    pub raw: vk::DescriptorPool,
}

impl DescriptorPool {
    /// Allocates `count` sets of `layout` from a pool made for them.
    pub fn for_sets(
        gpu: &Arc<Gpu>,
        layout: &DescriptorSetLayout,
        count: u32,
        name: &str,
    ) -> VkResult<(DescriptorPool, Vec<vk::DescriptorSet>)> {
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for b in layout.bindings {
            match sizes.iter_mut().find(|s| s.ty == b.ty) {
                Some(s) => s.descriptor_count += b.count * count,
                None => sizes.push(vk::DescriptorPoolSize { ty: b.ty, descriptor_count: b.count * count }),
            }
        }
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(count).pool_sizes(&sizes);
        // SAFETY: valid device and create info.
        let raw = unsafe { gpu.raw.create_descriptor_pool(&info, None) }.vk("creating a descriptor pool")?;
        gpu.set_name(raw, name);
        let pool = DescriptorPool { gpu: gpu.clone(), raw };
        let layouts = vec![layout.raw; count as usize];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(raw).set_layouts(&layouts);
        let sets = unsafe { gpu.raw.allocate_descriptor_sets(&alloc) }.vk("allocating descriptor sets")?;
        for (i, s) in sets.iter().enumerate() {
            gpu.set_name(*s, &format!("{name} #{i}"));
        }
        Ok((pool, sets))
    }
}

impl Drop for DescriptorPool {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::DescriptorPool(self.raw));
    }
}

/// What one binding of a set points at.
pub enum Descriptor {
    UniformBuffer(vk::Buffer, u64),
    /// A range of a uniform buffer shared by several sets: (buffer, offset, size); the offset
    /// a multiple of `minUniformBufferOffsetAlignment`.
    UniformBufferRange(vk::Buffer, u64, u64),
    StorageBuffer(vk::Buffer, u64),
    /// Sampled image in SHADER_READ_ONLY_OPTIMAL with its sampler.
    SampledImage(vk::ImageView, vk::Sampler),
    /// Sampled image in GENERAL (read while another level is written: environment maps).
    SampledImageGeneral(vk::ImageView, vk::Sampler),
    /// Storage image in GENERAL.
    StorageImage(vk::ImageView),
}

/// Writes `descriptors` (binding number, what) into `set`, checking each against the layout.
pub fn write_set(gpu: &Gpu, layout: &DescriptorSetLayout, set: vk::DescriptorSet, descriptors: &[(u32, Descriptor)]) {
    let mut buffer_infos = Vec::with_capacity(descriptors.len());
    let mut image_infos = Vec::with_capacity(descriptors.len());
    for (binding, d) in descriptors {
        let declared = layout.bindings.iter().find(|b| b.binding == *binding);
        let ty = match d {
            Descriptor::UniformBuffer(b, size) => {
                buffer_infos.push((*binding, vk::DescriptorBufferInfo { buffer: *b, offset: 0, range: *size }));
                vk::DescriptorType::UNIFORM_BUFFER
            }
            Descriptor::UniformBufferRange(b, offset, size) => {
                buffer_infos.push((*binding, vk::DescriptorBufferInfo { buffer: *b, offset: *offset, range: *size }));
                vk::DescriptorType::UNIFORM_BUFFER
            }
            Descriptor::StorageBuffer(b, size) => {
                buffer_infos.push((*binding, vk::DescriptorBufferInfo { buffer: *b, offset: 0, range: *size }));
                vk::DescriptorType::STORAGE_BUFFER
            }
            Descriptor::SampledImage(view, sampler) | Descriptor::SampledImageGeneral(view, sampler) => {
                let image_layout = if matches!(d, Descriptor::SampledImage(..)) {
                    vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL
                } else {
                    vk::ImageLayout::GENERAL
                };
                image_infos
                    .push((*binding, vk::DescriptorImageInfo { sampler: *sampler, image_view: *view, image_layout }));
                vk::DescriptorType::COMBINED_IMAGE_SAMPLER
            }
            Descriptor::StorageImage(view) => {
                image_infos.push((
                    *binding,
                    vk::DescriptorImageInfo {
                        sampler: vk::Sampler::null(),
                        image_view: *view,
                        image_layout: vk::ImageLayout::GENERAL,
                    },
                ));
                vk::DescriptorType::STORAGE_IMAGE
            }
        };
        // Writing a binding the layout does not declare is a bug in the pass module.
        assert_eq!(declared.map(|b| b.ty), Some(ty), "binding {binding} does not match its layout");
    }
    let ty_of = |binding: u32| layout.bindings.iter().find(|b| b.binding == binding).map(|b| b.ty).unwrap_or_default();
    let write = |binding: u32| {
        vk::WriteDescriptorSet::default().dst_set(set).dst_binding(binding).descriptor_type(ty_of(binding))
    };
    let mut writes: Vec<_> =
        buffer_infos.iter().map(|(binding, info)| write(*binding).buffer_info(std::slice::from_ref(info))).collect();
    writes.extend(image_infos.iter().map(|(binding, info)| write(*binding).image_info(std::slice::from_ref(info))));
    // SAFETY: the set is not in use by the GPU (fresh, or its frame's fence was waited for).
    unsafe { gpu.raw.update_descriptor_sets(&writes, &[]) };
}
