//! The scene's geometry on the GPU: one vertex buffer, one index buffer, and a draw list.

use std::sync::Arc;

use ash::vk;

use crate::scene::{Scene, Vertex};
use crate::vk::resources::{Buffer, BufferDesc};
use crate::vk::{Gpu, VkResult};

/// Push constants of one G-buffer draw (`Draw` in gbuffer.vert/frag): 96 bytes, std430.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrawPush {
    pub model: [f32; 16],
    pub base_color: [f32; 4],
    pub material: [f32; 4],
}

impl DrawPush {
    pub fn as_bytes(&self) -> &[u8] {
        // SAFETY: repr(C), f32 only, no padding.
        unsafe { std::slice::from_raw_parts((self as *const Self).cast::<u8>(), std::mem::size_of::<Self>()) }
    }
}

pub struct GpuDraw {
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
    pub push: DrawPush,
}

pub struct SceneGpu {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub draws: Vec<GpuDraw>,
    pub triangle_count: u64,
}

impl SceneGpu {
    pub fn upload(gpu: &Arc<Gpu>, scene: &Scene) -> VkResult<SceneGpu> {
        let mut vertices: Vec<Vertex> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut ranges = Vec::new();
        for m in &scene.meshes {
            ranges.push((indices.len() as u32, m.indices.len() as u32, vertices.len() as i32));
            vertices.extend_from_slice(&m.vertices);
            indices.extend_from_slice(&m.indices);
        }
        let mut triangle_count = 0;
        let draws = scene
            .draws
            .iter()
            .filter_map(|d| {
                let (first_index, index_count, vertex_offset) = *ranges.get(d.mesh)?;
                triangle_count += index_count as u64 / 3;
                let m = &d.material;
                Some(GpuDraw {
                    first_index,
                    index_count,
                    vertex_offset,
                    push: DrawPush {
                        model: d.transform.to_cols_array(),
                        base_color: [m.base_color.x, m.base_color.y, m.base_color.z, m.occlusion],
                        material: [m.metallic, m.roughness, 0.0, 0.0],
                    },
                })
            })
            .collect();
        // SAFETY (both casts): Vertex is repr(C) f32 data; u32 has no invalid bit patterns.
        let vbytes = unsafe {
            std::slice::from_raw_parts(vertices.as_ptr().cast::<u8>(), std::mem::size_of_val(vertices.as_slice()))
        };
        let ibytes = unsafe {
            std::slice::from_raw_parts(indices.as_ptr().cast::<u8>(), std::mem::size_of_val(indices.as_slice()))
        };
        let vertices = Buffer::with_data(
            gpu,
            BufferDesc::gpu_only(0, vk::BufferUsageFlags::VERTEX_BUFFER).category("geometry"),
            vbytes,
            &format!("{} vertices", scene.name),
        )?;
        let indices = Buffer::with_data(
            gpu,
            BufferDesc::gpu_only(0, vk::BufferUsageFlags::INDEX_BUFFER).category("geometry"),
            ibytes,
            &format!("{} indices", scene.name),
        )?;
        Ok(SceneGpu { vertices, indices, draws, triangle_count })
    }
}
