//! The frame as a list of passes. Each pass declares the resources it reads and writes; the
//! graph allocates only the targets those declarations name, and derives every barrier and
//! layout transition from them (through `vk::barrier`), in one place: `Graph::record_pass`.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use crate::vk::barrier::{Access, BarrierBatch, ResourceState, Target};
use crate::vk::resources::{Buffer, BufferDesc, Image, ImageDesc};
use crate::vk::{Gpu, VkError, VkResult};

/// Every resource a pass can name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ResourceId {
    /// D32_SFLOAT, reversed Z.
    Depth,
    GbufferAlbedo,
    GbufferNormal,
    GbufferMaterial,
    /// Emitted radiance (RGBA16F): emissive materials, and unlit ones' colour.
    GbufferEmission,
    /// World position (RGBA32F), only with `position=stored`: the original engine's layout,
    /// kept so the bench can compare it with reconstruction from depth.
    GbufferPosition,
    /// Linear HDR radiance the lighting pass writes.
    Hdr,
    /// The tonemapped image (sRGB-encoded RGBA8 UNORM) FXAA reads (`fxaa` effect only).
    Ldr,
    /// The displayed image: a swapchain image, or an offscreen target for headless frames.
    Output,
    /// Host-visible copy of `Output` (headless frames only).
    Readback,
    /// The sun's shadow map depth (D32, not reversed), `shadows` effect only; its size is the
    /// map's (`--set shadow_size`), not the screen's.
    ShadowDepth,
    /// VSM depth moments (E[z], E[z^2]), RG32F or RG16F, the map's size.
    ShadowMoments,
    /// The horizontally blurred moments between the blur's two passes.
    ShadowBlur,
    /// Bloom's downsample chain (`bloom` effect): level i is 1/2^(i+1) of the screen, RGBA16F.
    BloomDown(u8),
    /// Bloom's upsample chain: level i holds level i of the down chain plus everything below.
    BloomUp(u8),
}

/// Most levels bloom's chains have (`--set bloom_levels`).
pub const MAX_BLOOM_LEVELS: usize = 8;
const BLOOM_DOWN_NAMES: [&str; MAX_BLOOM_LEVELS] = [
    "bloom.down0",
    "bloom.down1",
    "bloom.down2",
    "bloom.down3",
    "bloom.down4",
    "bloom.down5",
    "bloom.down6",
    "bloom.down7",
];
const BLOOM_UP_NAMES: [&str; MAX_BLOOM_LEVELS] =
    ["bloom.up0", "bloom.up1", "bloom.up2", "bloom.up3", "bloom.up4", "bloom.up5", "bloom.up6", "bloom.up7"];

impl ResourceId {
    pub fn name(self) -> &'static str {
        match self {
            ResourceId::Depth => "depth",
            ResourceId::GbufferAlbedo => "gbuffer.albedo",
            ResourceId::GbufferNormal => "gbuffer.normal",
            ResourceId::GbufferMaterial => "gbuffer.material",
            ResourceId::GbufferEmission => "gbuffer.emission",
            ResourceId::GbufferPosition => "gbuffer.position",
            ResourceId::Hdr => "hdr",
            ResourceId::Ldr => "ldr",
            ResourceId::Output => "output",
            ResourceId::Readback => "readback",
            ResourceId::ShadowDepth => "shadow.depth",
            ResourceId::ShadowMoments => "shadow.moments",
            ResourceId::ShadowBlur => "shadow.blur",
            ResourceId::BloomDown(i) => BLOOM_DOWN_NAMES[(i as usize).min(MAX_BLOOM_LEVELS - 1)],
            ResourceId::BloomUp(i) => BLOOM_UP_NAMES[(i as usize).min(MAX_BLOOM_LEVELS - 1)],
        }
    }

    /// The allocation category its memory is counted under in the stats.
    pub fn category(self) -> &'static str {
        match self {
            ResourceId::ShadowDepth | ResourceId::ShadowMoments | ResourceId::ShadowBlur => "shadow_maps",
            ResourceId::BloomDown(_) | ResourceId::BloomUp(_) => "bloom",
            _ => "render_targets",
        }
    }

    /// The format of each screen-sized image; `Output` depends on where the frame goes.
    pub fn format(self, output: vk::Format) -> vk::Format {
        match self {
            ResourceId::Depth => vk::Format::D32_SFLOAT,
            ResourceId::GbufferAlbedo => vk::Format::R8G8B8A8_SRGB,
            ResourceId::GbufferNormal => vk::Format::R16G16_SFLOAT,
            ResourceId::GbufferMaterial => vk::Format::R8G8B8A8_UNORM,
            ResourceId::GbufferEmission => vk::Format::R16G16B16A16_SFLOAT,
            ResourceId::GbufferPosition => vk::Format::R32G32B32A32_SFLOAT,
            ResourceId::Hdr => vk::Format::R16G16B16A16_SFLOAT,
            ResourceId::Ldr => vk::Format::R8G8B8A8_UNORM,
            ResourceId::Output | ResourceId::Readback => output,
            ResourceId::ShadowDepth => vk::Format::D32_SFLOAT,
            ResourceId::ShadowMoments | ResourceId::ShadowBlur => vk::Format::R32G32_SFLOAT,
            ResourceId::BloomDown(_) | ResourceId::BloomUp(_) => vk::Format::R16G16B16A16_SFLOAT,
        }
    }
}

/// Level `level` of bloom's chains: the screen halved `level + 1` times, at least 1x1.
pub fn bloom_extent(screen: vk::Extent2D, level: u32) -> vk::Extent2D {
    vk::Extent2D { width: (screen.width >> (level + 1)).max(1), height: (screen.height >> (level + 1)).max(1) }
}

/// What sizes and formats of targets depend on besides the screen: the settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TargetConfig {
    /// Edge of the shadow map's targets in texels.
    pub shadow_size: u32,
    /// Format of the VSM moments (and their blur intermediate).
    pub moments_format: vk::Format,
}

impl Default for TargetConfig {
    fn default() -> Self {
        TargetConfig { shadow_size: 2048, moments_format: vk::Format::R32G32_SFLOAT }
    }
}

impl TargetConfig {
    pub fn from_settings(settings: &crate::settings::Settings) -> Self {
        TargetConfig {
            shadow_size: settings.shadow.size,
            moments_format: if settings.shadow.moment_bits == 16 {
                vk::Format::R16G16_SFLOAT
            } else {
                vk::Format::R32G32_SFLOAT
            },
        }
    }

    pub fn format(&self, id: ResourceId, output: vk::Format) -> vk::Format {
        match id {
            ResourceId::ShadowMoments | ResourceId::ShadowBlur => self.moments_format,
            _ => id.format(output),
        }
    }

    pub fn extent(&self, id: ResourceId, screen: vk::Extent2D) -> vk::Extent2D {
        match id {
            ResourceId::ShadowDepth | ResourceId::ShadowMoments | ResourceId::ShadowBlur => {
                vk::Extent2D { width: self.shadow_size, height: self.shadow_size }
            }
            ResourceId::BloomDown(i) | ResourceId::BloomUp(i) => bloom_extent(screen, i as u32),
            _ => screen,
        }
    }
}

/// What passes may use while recording.
pub struct Targets {
    pub extent: vk::Extent2D,
    images: BTreeMap<ResourceId, Image>,
    pub readback: Option<Buffer>,
    /// The current output image when it is external (swapchain).
    external_output: Option<(vk::Image, vk::ImageView)>,
}

impl Targets {
    pub fn image(&self, id: ResourceId) -> &Image {
        // A pass asking for a target it did not declare is a bug in that pass.
        self.images.get(&id).unwrap_or_else(|| panic!("target {} was not declared by any pass", id.name()))
    }

    pub fn view(&self, id: ResourceId) -> vk::ImageView {
        match (id, self.external_output) {
            (ResourceId::Output, Some((_, view))) => view,
            _ => self.image(id).view,
        }
    }

    fn raw(&self, id: ResourceId) -> Option<Target> {
        match (id, self.external_output) {
            (ResourceId::Readback, _) => self.readback.as_ref().map(|b| Target::Buffer(b.raw)),
            (ResourceId::Output, Some((image, _))) => Some(Target::Image(image, vk::ImageAspectFlags::COLOR)),
            _ => self.images.get(&id).map(|i| Target::Image(i.raw, i.desc.aspect())),
        }
    }

    /// A target's own size (the screen's, or the shadow map's).
    pub fn extent_of(&self, id: ResourceId) -> vk::Extent2D {
        self.image(id).desc.extent()
    }

    pub fn allocated(&self) -> impl Iterator<Item = ResourceId> + '_ {
        self.images.keys().copied().chain(self.readback.as_ref().map(|_| ResourceId::Readback))
    }
}

/// Per frame, what a pass records with.
pub struct RecordContext<'a> {
    pub gpu: &'a Gpu,
    pub cmd: vk::CommandBuffer,
    pub targets: &'a Targets,
    /// Set 0 for this frame slot.
    pub frame_set: vk::DescriptorSet,
    /// Which output image (swapchain index, or 0) this frame renders to.
    pub output_index: usize,
    pub scene: &'a super::scene_gpu::SceneGpu,
    /// Live particles in this frame's particle buffer (set 0 binding 7).
    pub particles: u32,
    /// Quads in this frame's overlay buffer (set 0 binding 8).
    pub overlay_quads: u32,
    /// Per scene draw: inside the camera's frustum, and inside the sun's map (culling.rs).
    pub visible: &'a [bool],
    pub shadow_visible: &'a [bool],
}

/// What changes from frame to frame.
pub struct FrameInputs<'a> {
    pub cmd: vk::CommandBuffer,
    pub frame_set: vk::DescriptorSet,
    pub output_index: usize,
    pub scene: &'a super::scene_gpu::SceneGpu,
    pub particles: u32,
    pub overlay_quads: u32,
    pub visible: &'a [bool],
    pub shadow_visible: &'a [bool],
}

/// One pass of the frame: one module, one entry point (`record`).
pub trait Pass {
    fn name(&self) -> &'static str;
    /// What the pass reads and writes, in the order it does so (for passes of several steps,
    /// everything any step touches). Writes of whole targets that do not need the old contents
    /// are flagged by `discards`.
    fn accesses(&self) -> &[(ResourceId, Access)];
    /// Passes made of dependent steps (the bloom chain's levels) record each step after the
    /// barriers its own accesses need, under one label and one timing.
    fn steps(&self) -> usize {
        1
    }
    fn step_accesses(&self, _step: usize) -> &[(ResourceId, Access)] {
        self.accesses()
    }
    fn record_step(&mut self, ctx: &RecordContext<'_>, _step: usize) {
        self.record(ctx);
    }
    fn discards(&self, _id: ResourceId) -> bool {
        false
    }
    /// Called when targets are (re)created: rebuild descriptor sets and framebuffers.
    /// `outputs` are the views of every output image (all swapchain images, or one).
    fn bind_targets(&mut self, targets: &Targets, outputs: &[vk::ImageView]) -> VkResult<()>;
    fn record(&mut self, ctx: &RecordContext<'_>);
}

/// The pass list, its targets and the tracked state of each resource.
pub struct Graph {
    gpu: Arc<Gpu>,
    pub passes: Vec<Box<dyn Pass>>,
    pub targets: Targets,
    states: BTreeMap<ResourceId, ResourceState>,
    output_format: vk::Format,
    /// `Output` is a swapchain image set each frame rather than a target of ours.
    external_output: bool,
    config: TargetConfig,
}

impl Graph {
    /// Allocates exactly the targets the passes declare, each with the union of the usages
    /// its accesses need. `external_output` means `Output` is a swapchain image.
    pub fn new(
        gpu: &Arc<Gpu>,
        passes: Vec<Box<dyn Pass>>,
        extent: vk::Extent2D,
        output_format: vk::Format,
        external_output: bool,
        config: TargetConfig,
    ) -> VkResult<Graph> {
        let targets = Self::allocate(gpu, &passes, extent, output_format, external_output, &config)?;
        Ok(Graph { gpu: gpu.clone(), passes, targets, states: BTreeMap::new(), output_format, external_output, config })
    }

    fn allocate(
        gpu: &Arc<Gpu>,
        passes: &[Box<dyn Pass>],
        extent: vk::Extent2D,
        output_format: vk::Format,
        external_output: bool,
        config: &TargetConfig,
    ) -> VkResult<Targets> {
        let mut usage: BTreeMap<ResourceId, vk::ImageUsageFlags> = BTreeMap::new();
        for p in passes {
            for (id, access) in p.accesses() {
                *usage.entry(*id).or_default() |= access.image_usage();
            }
        }
        let mut images = BTreeMap::new();
        let mut readback = None;
        for (id, usage) in usage {
            match id {
                ResourceId::Readback => {
                    let size = extent.width as u64 * extent.height as u64 * 4;
                    readback = Some(Buffer::new(gpu, BufferDesc::readback(size), "readback")?);
                }
                ResourceId::Output if external_output => {}
                _ => {
                    // TRANSFER_SRC on every target keeps each one inspectable (copy_to_host).
                    let usage = usage | vk::ImageUsageFlags::TRANSFER_SRC;
                    let size = config.extent(id, extent);
                    let mut desc =
                        ImageDesc::render_target(config.format(id, output_format), size.width, size.height, usage);
                    desc.category = id.category();
                    images.insert(id, Image::new(gpu, desc, id.name())?);
                }
            }
        }
        Ok(Targets { extent, images, readback, external_output: None })
    }

    /// Re-creates every target at a new size (the old ones are released once the frames
    /// using them finish) and rebinds the passes.
    pub fn resize(&mut self, extent: vk::Extent2D, outputs: &[vk::ImageView]) -> VkResult<()> {
        self.targets =
            Self::allocate(&self.gpu, &self.passes, extent, self.output_format, self.external_output, &self.config)?;
        // New images start undefined; remembering the old ones' states would be wrong.
        self.states.clear();
        self.bind(outputs)
    }

    pub fn bind(&mut self, outputs: &[vk::ImageView]) -> VkResult<()> {
        for p in &mut self.passes {
            p.bind_targets(&self.targets, outputs)?;
        }
        Ok(())
    }

    pub fn output_view(&self) -> Option<vk::ImageView> {
        self.targets.images.get(&ResourceId::Output).map(|i| i.view)
    }

    /// Sets the swapchain image this frame renders to; its contents start undefined, with the
    /// acquire semaphore waited at COLOR_ATTACHMENT_OUTPUT.
    pub fn set_external_output(&mut self, image: vk::Image, view: vk::ImageView) {
        self.targets.external_output = Some((image, view));
        self.states.insert(ResourceId::Output, ResourceState::acquired());
    }

    /// Records every pass in order: for each, the barriers its declarations need, a debug
    /// label, timestamps around it, then the pass itself.
    pub fn record(&mut self, frame: &FrameInputs<'_>, timer: &mut crate::vk::timestamps::GpuTimer) {
        let Graph { gpu, passes, targets, states, .. } = self;
        let ctx = RecordContext {
            gpu,
            cmd: frame.cmd,
            targets,
            frame_set: frame.frame_set,
            output_index: frame.output_index,
            scene: frame.scene,
            particles: frame.particles,
            overlay_quads: frame.overlay_quads,
            visible: frame.visible,
            shadow_visible: frame.shadow_visible,
        };
        for pass in passes.iter_mut() {
            let name = pass.name();
            let q = timer.begin(ctx.cmd, name);
            gpu.begin_label(ctx.cmd, name);
            for step in 0..pass.steps() {
                let mut batch = BarrierBatch::default();
                for (id, access) in pass.step_accesses(step) {
                    if let Some(target) = ctx.targets.raw(*id) {
                        let state = states.entry(*id).or_insert_with(ResourceState::undefined);
                        batch.transition(target, state, *access, access.is_write() && pass.discards(*id));
                    }
                }
                batch.record(&gpu.raw, ctx.cmd);
                pass.record_step(&ctx, step);
            }
            gpu.end_label(ctx.cmd);
            timer.end(ctx.cmd, q);
        }
    }

    /// Moves a resource to a final access after the passes (present, or host read-back).
    pub fn finish(&mut self, cmd: vk::CommandBuffer, id: ResourceId, access: Access) {
        let Some(target) = self.targets.raw(id) else {
            return;
        };
        let state = self.states.entry(id).or_insert_with(ResourceState::undefined);
        let mut batch = BarrierBatch::default();
        batch.transition(target, state, access, false);
        batch.record(&self.gpu.raw, cmd);
    }

    /// Copies a target to host memory through a one-shot submission (tests and debugging).
    /// Returns tightly packed texels: 4 bytes for D32/RGBA8/RG16F, 8 for RGBA16F/RG32F, 16 for
    /// RGBA32F.
    pub fn copy_to_host(&mut self, id: ResourceId) -> VkResult<Vec<u8>> {
        let image = self
            .targets
            .images
            .get(&id)
            .ok_or_else(|| VkError::Unsupported(format!("target {} does not exist in this frame", id.name())))?;
        let texel = match image.desc.format {
            vk::Format::R16G16B16A16_SFLOAT | vk::Format::R32G32_SFLOAT => 8,
            vk::Format::R32G32B32A32_SFLOAT => 16,
            _ => 4,
        };
        let extent = image.desc.extent();
        let size = extent.width as u64 * extent.height as u64 * texel;
        let buffer = Buffer::new(&self.gpu, BufferDesc::readback(size), &format!("{} copy", id.name()))?;
        let (raw, aspect) = (image.raw, image.desc.aspect());
        let state = self.states.entry(id).or_insert_with(ResourceState::undefined);
        let gpu = &self.gpu;
        gpu.one_shot(&format!("read back {}", id.name()), |cmd| {
            let mut buffer_state = ResourceState::undefined();
            let mut before = BarrierBatch::default();
            before.transition(Target::Image(raw, aspect), state, Access::TransferSrc, false);
            before.transition(Target::Buffer(buffer.raw), &mut buffer_state, Access::TransferDst, true);
            before.record(&gpu.raw, cmd);
            let region = [vk::BufferImageCopy {
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: aspect,
                    mip_level: 0,
                    base_array_layer: 0,
                    layer_count: 1,
                },
                image_extent: vk::Extent3D { width: extent.width, height: extent.height, depth: 1 },
                ..Default::default()
            }];
            // SAFETY: the image is in TRANSFER_SRC_OPTIMAL after the barrier above.
            unsafe {
                gpu.raw.cmd_copy_image_to_buffer(cmd, raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, buffer.raw, &region)
            };
            let mut after = BarrierBatch::default();
            after.transition(Target::Buffer(buffer.raw), &mut buffer_state, Access::HostRead, false);
            after.record(&gpu.raw, cmd);
        })?;
        Ok(buffer.mapped().map(|m| m[..size as usize].to_vec()).unwrap_or_default())
    }

    pub fn pass_names(&self) -> Vec<&'static str> {
        self.passes.iter().map(|p| p.name()).collect()
    }
}
