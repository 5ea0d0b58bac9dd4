//! What each frame in flight has of its own: set 0 and the buffers behind it (uniforms, joint
//! palette, morph weights, lights and their view-space spheres, light statistics, particles,
//! overlay quads). The CPU writes a slot while the GPU reads the others; the set's bindings are
//! written by their names in `FRAME_BINDINGS`, the one table the shaders are checked against.

use std::sync::Arc;

use ash::vk;

use super::frame_data::{FrameUniforms, FRAME_BINDINGS};
use super::shared_constants::{LIGHT_STATS_BINS, LIGHT_STAT_HISTOGRAM};
use crate::vk::descriptors::{write_set, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::frames::FRAMES_IN_FLIGHT;
use crate::vk::resources::{Buffer, BufferDesc};
use crate::vk::{Gpu, VkResult};

/// Sizes of a slot's buffers, in elements; a buffer the frame does not use is a small
/// placeholder (never read), counted under "placeholders".
#[derive(Clone, Copy, Debug)]
pub struct SlotSizes {
    pub joints: usize,
    pub morph_weights: usize,
    pub lights: usize,
    /// The particles effect's pool, or None.
    pub particles: Option<usize>,
    /// The overlay's quad limit, or None without the overlay.
    pub overlay_quads: Option<usize>,
}

/// One frame slot's buffers.
pub struct Slot {
    pub set: vk::DescriptorSet,
    pub uniforms: Buffer,
    pub palette: Buffer,
    pub morph_weights: Buffer,
    pub lights: Buffer,
    /// The lights' bounding spheres in view space (culling reads 16 bytes a light).
    pub light_spheres: Buffer,
    pub light_stats: Buffer,
    /// Whether `light_stats` holds a submitted frame's counts not read yet.
    pub light_stats_pending: bool,
    pub particles: Buffer,
    pub overlay: Buffer,
}

pub struct FrameSlots {
    /// Set 0's layout; the passes' pipeline layouts are made with it.
    pub layout: DescriptorSetLayout,
    _pool: DescriptorPool,
    pub slots: Vec<Slot>,
}

/// Bytes of the light statistics buffer (histogram, then bins).
pub const LIGHT_STATS_BYTES: u64 = ((LIGHT_STAT_HISTOGRAM + LIGHT_STATS_BINS) * 4) as u64;

impl FrameSlots {
    /// `morph_deltas`: the scene's morph displacement buffer (static, shared by every slot).
    /// `particle_size`, `quad_size`: bytes of one particle and one overlay quad.
    pub fn new(
        gpu: &Arc<Gpu>,
        sizes: SlotSizes,
        morph_deltas: (vk::Buffer, u64),
        element_sizes: (usize, usize, usize),
    ) -> VkResult<FrameSlots> {
        let (light_size, particle_size, quad_size) = element_sizes;
        let layout = DescriptorSetLayout::new(gpu, FRAME_BINDINGS, "set 0 (per frame)")?;
        let (pool, sets) = DescriptorPool::for_sets(gpu, &layout, FRAMES_IN_FLIGHT as u32, "set 0 (per frame)")?;
        let mut slots = Vec::new();
        for (i, set) in sets.into_iter().enumerate() {
            let buffer = |bytes: usize, usage, category: &'static str, what: &str| {
                let desc = BufferDesc::upload(bytes.max(4) as u64, usage).category(category);
                Buffer::new(gpu, desc, &format!("frame {i} {what}"))
            };
            let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
            let optional = |count: Option<usize>, size: usize, placeholder: usize, category, what: &str| match count {
                Some(n) => buffer(n * size, storage, category, what),
                None => buffer(placeholder, storage, "placeholders", &format!("{what} (placeholder)")),
            };
            let mut slot = Slot {
                set,
                uniforms: buffer(
                    std::mem::size_of::<FrameUniforms>(),
                    vk::BufferUsageFlags::UNIFORM_BUFFER,
                    "uniforms",
                    "uniforms",
                )?,
                palette: buffer(sizes.joints.max(1) * 64, storage, "joints", "joint palette")?,
                morph_weights: buffer(sizes.morph_weights.max(1) * 4, storage, "morph_weights", "morph weights")?,
                // Copied into the lighting pass's `light.data` image each frame (light_data.rs).
                lights: buffer(
                    sizes.lights.max(1) * light_size,
                    storage | vk::BufferUsageFlags::TRANSFER_SRC,
                    "lights",
                    "lights",
                )?,
                light_spheres: buffer(sizes.lights.max(1) * 16, storage, "lights", "light spheres (view space)")?,
                light_stats: buffer(LIGHT_STATS_BYTES as usize, storage, "lights", "light statistics")?,
                light_stats_pending: false,
                particles: optional(sizes.particles, particle_size, 32, "particles", "particles")?,
                overlay: optional(sizes.overlay_quads, quad_size, 48, "overlay", "overlay quads")?,
            };
            slot.palette.write_bytes(&identity_palette(sizes.joints.max(1)))?;
            slot.light_stats.write_bytes(&vec![0u8; LIGHT_STATS_BYTES as usize])?;
            let whole = |b: &Buffer| (b.raw, b.desc.size);
            let by_name: [(&str, Descriptor); 9] = [
                ("frame", Descriptor::UniformBuffer(slot.uniforms.raw, slot.uniforms.desc.size)),
                ("palette", storage_of(whole(&slot.palette))),
                ("morph", Descriptor::StorageBuffer(morph_deltas.0, morph_deltas.1)),
                ("morph_weights", storage_of(whole(&slot.morph_weights))),
                ("lights", storage_of(whole(&slot.lights))),
                ("light_stats", storage_of(whole(&slot.light_stats))),
                ("light_spheres", storage_of(whole(&slot.light_spheres))),
                ("particles", storage_of(whole(&slot.particles))),
                ("overlay", storage_of(whole(&slot.overlay))),
            ];
            let writes: Vec<(u32, Descriptor)> = by_name
                .into_iter()
                .map(|(name, d)| {
                    // A name missing from FRAME_BINDINGS is a bug in this table.
                    let b = FRAME_BINDINGS.iter().find(|b| b.name == name);
                    (b.unwrap_or_else(|| panic!("set 0 has no binding '{name}'")).binding, d)
                })
                .collect();
            write_set(gpu, &layout, slot.set, &writes);
            slots.push(slot);
        }
        Ok(FrameSlots { layout, _pool: pool, slots })
    }
}

fn storage_of((buffer, size): (vk::Buffer, u64)) -> Descriptor {
    Descriptor::StorageBuffer(buffer, size)
}

fn identity_palette(joints: usize) -> Vec<u8> {
    (0..joints).flat_map(|_| glam::Mat4::IDENTITY.to_cols_array()).flat_map(f32::to_le_bytes).collect()
}
