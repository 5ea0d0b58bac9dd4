//! Runs a test compute shader over a table of inputs and returns its outputs: the harness with
//! which tests drive the renderer's own GLSL functions (the BRDF, the light falloff...) and
//! compare them with f64 references in Rust. A test shader reads `vec4 inputs[]` (set 0
//! binding 0) and writes `vec4 outputs[]` (binding 1), `OUTPUTS_PER_ROW` per input row, in
//! workgroups of 64.

use std::sync::Arc;

use ash::vk;

use crate::vk::barrier::{Access, BarrierBatch, ResourceState, Target};
use crate::vk::descriptors::{write_set, BindingDesc, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{PipelineCache, PipelineLayout};
use crate::vk::resources::{Buffer, BufferDesc};
use crate::vk::{Gpu, VkError, VkResult};

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, vk::DescriptorType::STORAGE_BUFFER, CS, "inputs"),
    BindingDesc::new(1, vk::DescriptorType::STORAGE_BUFFER, CS, "outputs"),
];

/// Runs `shader` (a name under shaders_glsl/, e.g. "tests/brdf.comp") on `inputs`, with
/// `outputs_per_row` vec4 results per input row.
pub fn run_table(gpu: &Arc<Gpu>, shader: &str, inputs: &[[f32; 4]], outputs_per_row: usize) -> VkResult<Vec<[f32; 4]>> {
    if inputs.is_empty() {
        return Ok(Vec::new());
    }
    let set_layout = DescriptorSetLayout::new(gpu, BINDINGS, "shader test set")?;
    let layout = PipelineLayout::new(gpu, &[&set_layout], &[], "shader test layout")?;
    let cache = PipelineCache::load(gpu)?;
    let pipeline = cache.compute(&layout, shader, &format!("{shader} (test)"))?;
    let in_size = std::mem::size_of_val(inputs) as u64;
    let out_size = in_size * outputs_per_row as u64;
    let mut input = Buffer::new(
        gpu,
        BufferDesc::upload(in_size, vk::BufferUsageFlags::STORAGE_BUFFER).category("test"),
        "shader test inputs",
    )?;
    // SAFETY: [f32; 4] has no padding.
    input.write_bytes(unsafe { std::slice::from_raw_parts(inputs.as_ptr().cast::<u8>(), in_size as usize) })?;
    let output = Buffer::new(
        gpu,
        BufferDesc::upload(out_size, vk::BufferUsageFlags::STORAGE_BUFFER).category("test"),
        "shader test outputs",
    )?;
    let (_pool, mut sets) = DescriptorPool::for_sets(gpu, &set_layout, 1, "shader test set")?;
    let set = sets.remove(0);
    write_set(
        gpu,
        &set_layout,
        set,
        &[(0, Descriptor::StorageBuffer(input.raw, in_size)), (1, Descriptor::StorageBuffer(output.raw, out_size))],
    );
    let rows = inputs.len() as u32;
    gpu.one_shot(&format!("shader test {shader}"), |cmd| {
        // Barriers from the one helper: the buffer becomes the shader's to write, then the
        // host's to read.
        let mut state = ResourceState::undefined();
        let mut before = BarrierBatch::default();
        before.transition(Target::Buffer(output.raw), &mut state, Access::StorageWriteCompute, true);
        before.record(&gpu.raw, cmd);
        // SAFETY: recording; the objects live until the submission has finished.
        unsafe {
            gpu.raw.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.raw);
            gpu.raw.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, layout.raw, 0, &[set], &[]);
            gpu.raw.cmd_dispatch(cmd, rows.div_ceil(64), 1, 1);
        }
        let mut after = BarrierBatch::default();
        after.transition(Target::Buffer(output.raw), &mut state, Access::HostRead, false);
        after.record(&gpu.raw, cmd);
    })?;
    let bytes = output.mapped().ok_or_else(|| VkError::Unsupported("test output is not host-visible".into()))?;
    Ok(bytes[..out_size as usize]
        .chunks_exact(16)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes([c[i], c[i + 1], c[i + 2], c[i + 3]]);
            [f(0), f(4), f(8), f(12)]
        })
        .collect())
}
