//! Shader modules, pipeline layouts, compute and graphics pipelines, and the on-disk
//! pipeline cache.

use std::path::PathBuf;
use std::sync::Arc;

use ash::vk;

use super::descriptors::DescriptorSetLayout;
use super::device::{Garbage, Gpu};
use super::error::{VkError, VkResult, VkResultExt};

/// A shader's SPIR-V as pipelines are made from it now (compiled by build.rs, or replaced by
/// hot reload), by path under `shaders_glsl/` (e.g. "deferred/lighting.comp").
pub fn spirv(name: &str) -> VkResult<Vec<u32>> {
    match crate::shaders::current(name) {
        Some(crate::shaders::Code::Replaced(words)) => Ok(words.to_vec()),
        Some(crate::shaders::Code::Embedded(bytes)) => ash::util::read_spv(&mut std::io::Cursor::new(bytes))
            .map_err(|e| VkError::Unsupported(format!("shader '{name}' is not valid SPIR-V: {e}"))),
        None => Err(VkError::Unsupported(format!("no shader named '{name}' was compiled"))),
    }
}

/// The SPIR-V build.rs embedded for a shader, whatever hot reload did since.
pub fn embedded_spirv(name: &str) -> Option<Vec<u32>> {
    let bytes = crate::shaders::get(name)?;
    ash::util::read_spv(&mut std::io::Cursor::new(bytes)).ok()
}

fn shader_module(gpu: &Gpu, name: &str) -> VkResult<vk::ShaderModule> {
    let code = spirv(name)?;
    let info = vk::ShaderModuleCreateInfo::default().code(&code);
    // SAFETY: the code is SPIR-V produced by shaderc (at build time, or by hot reload, which
    // checked it against the pass's layout).
    let m = unsafe { gpu.raw.create_shader_module(&info, None) }.vk("creating a shader module")?;
    gpu.set_name(m, name);
    Ok(m)
}

/// A shader module that exists only while pipelines are created from it.
struct TempModule<'a>(&'a Gpu, vk::ShaderModule);
impl Drop for TempModule<'_> {
    fn drop(&mut self) {
        // SAFETY: pipelines keep no reference to their modules once created.
        unsafe { self.0.raw.destroy_shader_module(self.1, None) };
    }
}

/// A pipeline's interface written by hand: its shaders, set layouts and push constants. The
/// frame graph makes the Vulkan layout from this, and the test `shader_layouts` checks it
/// against the SPIR-V of `shaders`.
#[derive(Debug, PartialEq)]
pub struct PipelineLayoutDesc {
    pub name: &'static str,
    pub shaders: &'static [&'static str],
    /// Set layouts by set number (0 = per frame, 1 = per pass, 2 = per draw; one-off frames
    /// have no per-frame set).
    pub sets: &'static [&'static [super::descriptors::BindingDesc]],
    /// (stages, size in bytes); offsets are 0.
    pub push_constants: Option<(vk::ShaderStageFlags, u32)>,
}

impl PipelineLayoutDesc {
    /// Creates the set layouts after set 0 when `frame_layout` (set 0, shared) is given, else
    /// every set's, and the pipeline layout.
    pub fn create(
        &self,
        gpu: &Arc<Gpu>,
        frame_layout: Option<&DescriptorSetLayout>,
    ) -> VkResult<(Vec<DescriptorSetLayout>, PipelineLayout)> {
        let skip = usize::from(frame_layout.is_some());
        let mut own = Vec::new();
        for (i, set) in self.sets.iter().enumerate().skip(skip) {
            own.push(DescriptorSetLayout::new(gpu, set, &format!("{} set {i}", self.name))?);
        }
        let mut refs: Vec<&DescriptorSetLayout> = frame_layout.into_iter().collect();
        refs.extend(own.iter());
        let ranges: Vec<_> = self
            .push_constants
            .iter()
            .map(|(stages, size)| vk::PushConstantRange { stage_flags: *stages, offset: 0, size: *size })
            .collect();
        let layout = PipelineLayout::new(gpu, &refs, &ranges, &format!("{} layout", self.name))?;
        Ok((own, layout))
    }

    /// Whether one of this layout's shaders, as reflected from its SPIR-V, fits the layout:
    /// every binding it uses is declared with its type and count and visible to its stage
    /// (and, from set 1 on, under the GLSL name passes bind it by, where the SPIR-V keeps
    /// names), and its push constants fit the range. Returns the push-constant bytes it reads. Hot reload refuses a shader
    /// that fails this; the test `shader_layouts` runs it over every shader that ships.
    pub fn check_shader(&self, shader: &str, r: &super::reflect::Reflection) -> VkResult<Option<u32>> {
        self.mismatch(shader, r).map_err(VkError::ShaderLayout)
    }

    /// `check_shader`'s checks, the first failure as a sentence.
    fn mismatch(&self, shader: &str, r: &super::reflect::Reflection) -> Result<Option<u32>, String> {
        let name = self.name;
        for b in &r.bindings {
            let set = self
                .sets
                .get(b.set as usize)
                .ok_or_else(|| format!("{name}: {shader} uses set {} which the layout does not have", b.set))?;
            let d = set.iter().find(|d| d.binding == b.binding).ok_or_else(|| {
                format!(
                    "{name}: {shader} uses set {} binding {} ({}) missing from the layout",
                    b.set, b.binding, b.name
                )
            })?;
            if d.ty != b.ty {
                return Err(format!(
                    "{name}: {shader}: set {} binding {} ({}) is {:?} in the shader, {:?} in the layout",
                    b.set, b.binding, b.name, b.ty, d.ty
                ));
            }
            if d.count != b.count {
                return Err(format!(
                    "{name}: {shader}: set {} binding {} ({}) has {} descriptors in the shader, {} in the layout",
                    b.set, b.binding, b.name, b.count, d.count
                ));
            }
            if !d.stages.contains(r.stage) {
                return Err(format!(
                    "{name}: {shader}: binding {} ({}) is not visible to {:?}",
                    b.binding, b.name, r.stage
                ));
            }
            // Release builds strip names from their SPIR-V: then the binding numbers decide.
            if b.set > 0 && !b.name.is_empty() && d.name != b.name {
                return Err(format!(
                    "{name}: {shader}: set {} binding {} is named {} in the shader, {} in the layout",
                    b.set, b.binding, b.name, d.name
                ));
            }
        }
        if let Some(size) = r.push_constant_size {
            let (stages, declared) =
                self.push_constants.ok_or_else(|| format!("{name}: {shader} has push constants, the layout none"))?;
            if !stages.contains(r.stage) {
                return Err(format!("{name}: {shader}: push constants are not visible to {:?}", r.stage));
            }
            if size > declared {
                return Err(format!("{name}: {shader} reads {size} push-constant bytes, the range has {declared}"));
            }
        }
        Ok(r.push_constant_size)
    }
}

pub struct PipelineLayout {
    gpu: Arc<Gpu>,
    pub raw: vk::PipelineLayout,
}

impl PipelineLayout {
    pub fn new(
        gpu: &Arc<Gpu>,
        sets: &[&DescriptorSetLayout],
        push_constants: &[vk::PushConstantRange],
        name: &str,
    ) -> VkResult<Self> {
        let set_layouts: Vec<_> = sets.iter().map(|s| s.raw).collect();
        let info =
            vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts).push_constant_ranges(push_constants);
        // SAFETY: valid device and create info.
        let raw = unsafe { gpu.raw.create_pipeline_layout(&info, None) }.vk("creating a pipeline layout")?;
        gpu.set_name(raw, name);
        Ok(PipelineLayout { gpu: gpu.clone(), raw })
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::PipelineLayout(self.raw));
    }
}

pub struct Pipeline {
    gpu: Arc<Gpu>,
    pub raw: vk::Pipeline,
    pub bind_point: vk::PipelineBindPoint,
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        self.gpu.retire(Garbage::Pipeline(self.raw));
    }
}

/// The driver's pipeline cache, loaded from and saved to the user's cache folder. The file
/// starts with the cache header (vendor, device, UUID), checked before the data is used.
pub struct PipelineCache {
    gpu: Arc<Gpu>,
    pub raw: vk::PipelineCache,
    path: Option<PathBuf>,
}

fn cache_dir() -> Option<PathBuf> {
    std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .map(|d| d.join("yamidama"))
}

impl PipelineCache {
    pub fn load(gpu: &Arc<Gpu>) -> VkResult<PipelineCache> {
        let path =
            cache_dir().map(|d| d.join(format!("pipelines-{:04x}-{:04x}.bin", gpu.info.vendor_id, gpu.info.device_id)));
        let data =
            path.as_ref().and_then(|p| std::fs::read(p).ok()).filter(|d| header_matches(d, gpu)).unwrap_or_default();
        let info = vk::PipelineCacheCreateInfo::default().initial_data(&data);
        // SAFETY: the data's header was checked against this device.
        let raw = unsafe { gpu.raw.create_pipeline_cache(&info, None) }.vk("creating the pipeline cache")?;
        gpu.set_name(raw, "pipeline cache");
        Ok(PipelineCache { gpu: gpu.clone(), raw, path })
    }

    /// Writes the cache to disk; failure only costs the next start some compile time.
    pub fn save(&self) {
        let Some(path) = &self.path else { return };
        // SAFETY: valid cache.
        let Ok(data) = (unsafe { self.gpu.raw.get_pipeline_cache_data(self.raw) }) else {
            return;
        };
        if let Some(dir) = path.parent() {
            let _ = std::fs::create_dir_all(dir);
        }
        let tmp = path.with_extension("tmp");
        if std::fs::write(&tmp, &data).and_then(|_| std::fs::rename(&tmp, path)).is_err() {
            log::debug!("could not save the pipeline cache to {}", path.display());
        }
    }

    pub fn compute(&self, layout: &PipelineLayout, shader: &str, name: &str) -> VkResult<Pipeline> {
        self.compute_specialized(layout, shader, name, &[])
    }

    /// A compute pipeline with 32-bit specialization constants `(constant_id, value)` (a
    /// workgroup size, say).
    pub fn compute_specialized(
        &self,
        layout: &PipelineLayout,
        shader: &str,
        name: &str,
        constants: &[(u32, u32)],
    ) -> VkResult<Pipeline> {
        let gpu = &self.gpu;
        let module = TempModule(gpu, shader_module(gpu, shader)?);
        let entries: Vec<vk::SpecializationMapEntry> = (0..constants.len())
            .map(|i| vk::SpecializationMapEntry { constant_id: constants[i].0, offset: 4 * i as u32, size: 4 })
            .collect();
        let data: Vec<u8> = constants.iter().flat_map(|c| c.1.to_le_bytes()).collect();
        let spec = vk::SpecializationInfo::default().map_entries(&entries).data(&data);
        let mut stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module.1)
            .name(c"main");
        if !constants.is_empty() {
            stage = stage.specialization_info(&spec);
        }
        let info = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw)];
        // SAFETY: valid module and layout.
        let raw = unsafe { gpu.raw.create_compute_pipelines(self.raw, &info, None) }
            .map_err(|(_, result)| VkError::Call { what: format!("creating pipeline '{name}'"), result })?[0];
        gpu.set_name(raw, name);
        Ok(Pipeline { gpu: gpu.clone(), raw, bind_point: vk::PipelineBindPoint::COMPUTE })
    }

    pub fn graphics(&self, desc: &GraphicsDesc<'_>, name: &str) -> VkResult<Pipeline> {
        let gpu = &self.gpu;
        let vs = TempModule(gpu, shader_module(gpu, desc.vertex)?);
        let fs = TempModule(gpu, shader_module(gpu, desc.fragment)?);
        let stages = [
            vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vs.1).name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fs.1)
                .name(c"main"),
        ];
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(desc.vertex_bindings)
            .vertex_attribute_descriptions(desc.vertex_attributes);
        let input_assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let raster = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth_test.is_some())
            .depth_write_enable(desc.depth_test.is_some() && desc.depth_write)
            .depth_compare_op(desc.depth_test.unwrap_or(vk::CompareOp::ALWAYS));
        let blend_attachments: Vec<_> = (0..desc.color_attachments)
            .map(|_| {
                vk::PipelineColorBlendAttachmentState::default()
                    .blend_enable(desc.blend)
                    .src_color_blend_factor(vk::BlendFactor::ONE)
                    .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                    .color_blend_op(vk::BlendOp::ADD)
                    .src_alpha_blend_factor(vk::BlendFactor::ONE)
                    .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
                    .alpha_blend_op(vk::BlendOp::ADD)
                    .color_write_mask(vk::ColorComponentFlags::RGBA)
            })
            .collect();
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let info = [vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&raster)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(desc.layout.raw)
            .render_pass(desc.render_pass)
            .subpass(0)];
        // SAFETY: every referenced state struct lives across the call.
        let raw = unsafe { gpu.raw.create_graphics_pipelines(self.raw, &info, None) }
            .map_err(|(_, result)| VkError::Call { what: format!("creating pipeline '{name}'"), result })?[0];
        gpu.set_name(raw, name);
        Ok(Pipeline { gpu: gpu.clone(), raw, bind_point: vk::PipelineBindPoint::GRAPHICS })
    }
}

fn header_matches(data: &[u8], gpu: &Gpu) -> bool {
    // VkPipelineCacheHeaderVersionOne: length, version, vendor, device, uuid[16].
    if data.len() < 32 {
        return false;
    }
    let word = |i: usize| u32::from_le_bytes([data[i], data[i + 1], data[i + 2], data[i + 3]]);
    word(4) == 1
        && word(8) == gpu.info.vendor_id
        && word(12) == gpu.info.device_id
        && data[16..32] == gpu.info.pipeline_cache_uuid
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        // SAFETY: pipeline creation is synchronous; no use of the cache can be pending.
        unsafe { self.gpu.raw.destroy_pipeline_cache(self.raw, None) };
    }
}

/// The few things our raster pipelines differ in.
pub struct GraphicsDesc<'a> {
    pub vertex: &'a str,
    pub fragment: &'a str,
    pub vertex_bindings: &'a [vk::VertexInputBindingDescription],
    pub vertex_attributes: &'a [vk::VertexInputAttributeDescription],
    pub layout: &'a PipelineLayout,
    pub render_pass: vk::RenderPass,
    pub color_attachments: u32,
    /// Depth test with this compare op; None disables depth.
    pub depth_test: Option<vk::CompareOp>,
    /// Whether passing fragments write depth (with a test).
    pub depth_write: bool,
    /// Premultiplied-alpha blending over the target (translucent effects).
    pub blend: bool,
    pub cull: vk::CullModeFlags,
}
