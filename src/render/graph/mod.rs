//! The frame as a list of declared passes. A `FramePlan` collects each pass's declaration (its
//! targets, attachments, bindings, other uses: `declare.rs`) with the function that makes its
//! pipelines; `Graph::build` then allocates exactly the targets the passes name, makes the
//! pipeline layouts, render passes, framebuffers and descriptor sets those declarations
//! imply, and `Graph::record` places every barrier (through `vk::barrier`), begins every
//! render pass and binds every set before handing each pass its command buffer. Nothing here
//! knows any technique: the passes live in `render/passes/`, the plan in `render/frame.rs`.

pub mod declare;
pub mod describe;
pub mod targets;

use std::sync::Arc;

use ash::vk;

pub use declare::{
    render_extent, Bind, ExternalImage, Filter, Load, PassDecl, PassKind, Size, TargetDesc, TargetId, TargetKind,
};
pub use targets::Targets;

use crate::vk::barrier::{Access, BarrierBatch, ResourceState, Target};
use crate::vk::descriptors::{write_set, Descriptor, DescriptorPool, DescriptorSetLayout};
use crate::vk::pipeline::{PipelineCache, PipelineLayout};
use crate::vk::render_pass::{Framebuffer, RenderPass, RenderPassDesc};
use crate::vk::resources::{Buffer, BufferDesc, Sampler};
use crate::vk::timestamps::GpuTimer;
use crate::vk::{Gpu, VkError, VkResult};

/// The kind of frame a graph records: what its passes get each frame besides the targets.
pub trait Frame {
    type Data<'a>;
}

/// A one-off frame with nothing but its targets (the environment maps).
impl Frame for () {
    type Data<'a> = ();
}

/// What a pass records with, for one step: the graph has placed the step's barriers, begun
/// the render pass (raster passes, with viewport and scissor set to it) and bound set 0 and
/// the pass's own set.
pub struct RecordContext<'a, 'f, F: Frame> {
    pub gpu: &'a Gpu,
    pub cmd: vk::CommandBuffer,
    /// The pass's pipeline layout (null for transfer passes).
    pub layout: vk::PipelineLayout,
    /// The render area, or for compute steps the size of what the step writes.
    pub extent: vk::Extent2D,
    pub step: usize,
    pub targets: &'a Targets,
    pub frame: &'a F::Data<'f>,
}

/// A pass's recording: pipelines bound, draws and dispatches issued.
pub trait PassRecord<F: Frame> {
    fn record(&mut self, ctx: &RecordContext<'_, '_, F>);
}

impl<F: Frame, T: FnMut(&RecordContext<'_, '_, F>)> PassRecord<F> for T {
    fn record(&mut self, ctx: &RecordContext<'_, '_, F>) {
        self(ctx)
    }
}

/// What a pass's maker is given to create its pipelines.
pub struct PassSetup<'a> {
    pub gpu: &'a Arc<Gpu>,
    pub cache: &'a PipelineCache,
    /// The pipeline layout made from the pass's `PipelineLayoutDesc`.
    pub layout: Option<&'a PipelineLayout>,
    /// The render pass made from its attachments (null for other passes).
    pub render_pass: vk::RenderPass,
    pub color_attachments: u32,
}

type MakePass<'a, F> = Box<dyn FnOnce(&PassSetup<'_>) -> VkResult<Box<dyn PassRecord<F>>> + 'a>;

/// The declarations of a frame, before anything exists on the GPU.
pub struct FramePlan<'a, F: Frame> {
    targets: Vec<TargetDesc>,
    passes: Vec<(PassDecl, MakePass<'a, F>)>,
    /// The render size over the screen's (`Size::Scaled` targets), 1 unless set.
    render_scale: f32,
}

impl<'a, F: Frame> Default for FramePlan<'a, F> {
    fn default() -> Self {
        FramePlan { targets: Vec::new(), passes: Vec::new(), render_scale: 1.0 }
    }
}

impl<'a, F: Frame> FramePlan<'a, F> {
    /// Declares a target; a pass that names it makes it exist.
    pub fn target(&mut self, desc: TargetDesc) -> TargetId {
        // Two targets of one name would make stats and read-back ambiguous: a planning bug.
        assert!(self.targets.iter().all(|t| t.name != desc.name), "target {} declared twice", desc.name);
        self.targets.push(desc);
        TargetId(self.targets.len() as u16 - 1)
    }

    pub fn desc(&self, id: TargetId) -> &TargetDesc {
        &self.targets[id.0 as usize]
    }

    /// Adds a pass: its declaration, and what makes its pipelines once the graph has made its
    /// layout and render pass.
    pub fn add(&mut self, decl: PassDecl, make: impl FnOnce(&PassSetup<'_>) -> VkResult<Box<dyn PassRecord<F>>> + 'a) {
        self.passes.push((decl, Box::new(make)));
    }

    pub fn pass_names(&self) -> Vec<&'static str> {
        self.passes.iter().map(|(d, _)| d.name).collect()
    }

    /// The render size's fraction of the screen's, which the `Size::Scaled` targets follow.
    pub fn set_render_scale(&mut self, scale: f32) {
        self.render_scale = scale;
    }

    pub fn decls(&self) -> impl Iterator<Item = &PassDecl> {
        self.passes.iter().map(|(d, _)| d)
    }

    /// The passes, targets and barriers this plan records at a screen size, without a GPU;
    /// `external_output`: the output is a swapchain image (acquired before the first pass).
    pub fn describe(&self, screen: vk::Extent2D, external_output: bool) -> describe::FrameDescription {
        let render = render_extent(screen, self.render_scale);
        describe::describe(&self.targets, self.decls(), screen, render, external_output)
    }
}

/// One pass with what the graph made for it.
struct Node<F: Frame> {
    decl: PassDecl,
    /// Each step's uses (`PassDecl::step_uses`), derived once: recording reads them each frame.
    uses: Vec<Vec<(TargetId, Access, bool)>>,
    /// The attachments' clear values, in attachment order.
    clear: Vec<vk::ClearValue>,
    /// The pass's own set layouts (from its own set on), kept while `layout` lives.
    set_layouts: Vec<DescriptorSetLayout>,
    layout: Option<PipelineLayout>,
    render_pass: Option<RenderPass>,
    /// One per output image when the pass draws into the output, else one.
    framebuffers: Vec<Framebuffer>,
    /// One set per step; a fresh pool at each bind (the old sets may be in use by a frame in
    /// flight and are released with their pool after it).
    sets: Option<(DescriptorPool, Vec<vk::DescriptorSet>)>,
    record: Box<dyn PassRecord<F>>,
}

/// The samplers bindings name by filter.
struct Samplers {
    nearest: Sampler,
    linear: Sampler,
    trilinear: Sampler,
}

impl Samplers {
    fn get(&self, filter: Filter) -> vk::Sampler {
        match filter {
            Filter::Nearest => self.nearest.raw,
            Filter::Linear => self.linear.raw,
            Filter::Trilinear => self.trilinear.raw,
        }
    }
}

/// The built frame: its passes, their targets and the tracked state of each target.
pub struct Graph<F: Frame> {
    gpu: Arc<Gpu>,
    nodes: Vec<Node<F>>,
    pub targets: Targets,
    descs: Vec<TargetDesc>,
    usage: Vec<vk::ImageUsageFlags>,
    used: Vec<bool>,
    states: Vec<ResourceState>,
    /// The output is a swapchain image set each frame rather than a target of ours.
    external_output: bool,
    samplers: Samplers,
    /// The render size's fraction of the screen's (`Size::Scaled` targets).
    render_scale: f32,
}

impl<F: Frame> Graph<F> {
    /// Makes everything the plan declares. `frame_layout` is set 0's layout (None for one-off
    /// frames); `outputs` the views of every output image when it is external.
    pub fn build(
        gpu: &Arc<Gpu>,
        cache: &PipelineCache,
        frame_layout: Option<&DescriptorSetLayout>,
        plan: FramePlan<'_, F>,
        extent: vk::Extent2D,
        external_output: bool,
    ) -> VkResult<Graph<F>> {
        let FramePlan { targets: descs, passes, render_scale } = plan;
        let mut usage = vec![vk::ImageUsageFlags::empty(); descs.len()];
        let mut used = vec![false; descs.len()];
        for (decl, _) in &passes {
            if let Err(e) = decl.check_bindings() {
                // The declaration disagrees with its own layout table: a bug in the pass.
                panic!("{e}");
            }
            for step in 0..decl.steps.len() {
                for (t, access, _) in decl.step_uses(step) {
                    usage[t.0 as usize] |= access.image_usage();
                    used[t.0 as usize] = true;
                }
            }
        }
        let render = render_extent(extent, render_scale);
        let (targets, _) =
            Targets::allocate_keeping(gpu, &descs, &usage, &used, extent, render, external_output, None)?;
        let trilinear = Sampler::trilinear_clamp(gpu, "graph sampler (trilinear)")?;
        let samplers = Samplers {
            nearest: Sampler::nearest_clamp(gpu, "graph sampler (nearest)")?,
            linear: Sampler::linear_clamp(gpu, "graph sampler (linear)")?,
            trilinear,
        };
        let mut nodes = Vec::new();
        for (decl, make) in passes {
            let (set_layouts, layout) = match decl.layout {
                Some(l) => {
                    let (own, layout) = l.create(gpu, if decl.frame_set { frame_layout } else { None })?;
                    (own, Some(layout))
                }
                None => (Vec::new(), None),
            };
            let render_pass = match decl.kind {
                PassKind::Raster => {
                    let format = |a: &declare::Attachment| descs[a.target.0 as usize].format;
                    let desc = RenderPassDesc {
                        colors: decl.colors.iter().map(|a| (format(a), a.load.op())).collect(),
                        depth: decl.depth.as_ref().map(|a| (format(a), a.load.op())),
                    };
                    Some(RenderPass::new(gpu, desc, &format!("{} render pass", decl.name))?)
                }
                _ => None,
            };
            let setup = PassSetup {
                gpu,
                cache,
                layout: layout.as_ref(),
                render_pass: render_pass.as_ref().map_or(vk::RenderPass::null(), |r| r.raw),
                color_attachments: decl.colors.len() as u32,
            };
            let record = make(&setup)?;
            let uses = (0..decl.steps.len()).map(|s| decl.step_uses(s)).collect();
            let clear = decl.colors.iter().chain(decl.depth.iter()).map(|a| a.load.clear_value()).collect();
            nodes.push(Node {
                decl,
                uses,
                clear,
                set_layouts,
                layout,
                render_pass,
                framebuffers: Vec::new(),
                sets: None,
                record,
            });
        }
        let states = vec![ResourceState::undefined(); descs.len()];
        Ok(Graph {
            gpu: gpu.clone(),
            nodes,
            targets,
            descs,
            usage,
            used,
            states,
            external_output,
            samplers,
            render_scale,
        })
    }

    /// Makes the pipelines of the passes `which` picks again from `plan`, a fresh plan of the
    /// same frame (the same passes in the same order: shader hot reload re-plans the frame it
    /// built, and a replaced shader is picked up by the pipelines made now). Every new pipeline
    /// is made before any is swapped in, so on an error every pass keeps its old ones; the old
    /// ones are destroyed once the frames using them finish. Returns the passes remade.
    pub fn remake_passes(
        &mut self,
        cache: &PipelineCache,
        plan: FramePlan<'_, F>,
        which: impl Fn(&PassDecl) -> bool,
    ) -> VkResult<Vec<&'static str>> {
        let planned: Vec<&'static str> = plan.passes.iter().map(|(d, _)| d.name).collect();
        if planned != self.pass_names() {
            return Err(VkError::Unsupported(format!(
                "the frame's plan changed ({planned:?} against {:?}): its pipelines cannot be remade in place",
                self.pass_names()
            )));
        }
        let mut made = Vec::new();
        for (i, ((_, make), node)) in plan.passes.into_iter().zip(&self.nodes).enumerate() {
            if !which(&node.decl) {
                continue;
            }
            let setup = PassSetup {
                gpu: &self.gpu,
                cache,
                layout: node.layout.as_ref(),
                render_pass: node.render_pass.as_ref().map_or(vk::RenderPass::null(), |r| r.raw),
                color_attachments: node.decl.colors.len() as u32,
            };
            made.push((i, make(&setup)?));
        }
        let mut names = Vec::new();
        for (i, record) in made {
            self.nodes[i].record = record;
            names.push(self.nodes[i].decl.name);
        }
        Ok(names)
    }

    /// Re-creates every target at a new size (the old ones are released once the frames using
    /// them finish) and binds the passes again.
    pub fn resize(&mut self, extent: vk::Extent2D, outputs: &[vk::ImageView]) -> VkResult<()> {
        let render = render_extent(extent, self.render_scale);
        // Targets whose size does not change are kept, contents and state (a new render scale
        // keeps the shadow maps and their cache); new images start undefined.
        let (targets, kept) = Targets::allocate_keeping(
            &self.gpu,
            &self.descs,
            &self.usage,
            &self.used,
            extent,
            render,
            self.external_output,
            Some(&mut self.targets),
        )?;
        self.targets = targets;
        for (s, kept) in self.states.iter_mut().zip(kept) {
            if !kept {
                *s = ResourceState::undefined();
            }
        }
        self.bind(outputs)
    }

    /// A new render scale: the targets that follow the render size are made again at it (as
    /// a resize makes them); the others are kept.
    pub fn set_render_scale(&mut self, scale: f32, outputs: &[vk::ImageView]) -> VkResult<()> {
        self.render_scale = scale;
        self.resize(self.targets.extent, outputs)
    }

    pub fn render_scale(&self) -> f32 {
        self.render_scale
    }

    /// Makes the framebuffers and writes the descriptor sets for the current targets.
    /// `outputs` are the views of every output image (swapchain images); offscreen, the
    /// output's own view is used.
    pub fn bind(&mut self, outputs: &[vk::ImageView]) -> VkResult<()> {
        let Graph { gpu, nodes, targets, samplers, .. } = self;
        for node in nodes.iter_mut() {
            let decl = &node.decl;
            if let Some(rp) = &node.render_pass {
                let attached: Vec<TargetId> = decl.colors.iter().chain(decl.depth.iter()).map(|a| a.target).collect();
                let output = attached.iter().position(|t| targets.desc(*t).kind == TargetKind::Output);
                let extent = attached.first().map_or(targets.extent, |t| targets.extent_of(*t));
                // The attachments' views, with the output's replaced by `view`.
                let views_with = |view: Option<vk::ImageView>| -> Vec<vk::ImageView> {
                    let own = |(k, t): (usize, &TargetId)| match view {
                        Some(v) if Some(k) == output => v,
                        _ => targets.view(*t),
                    };
                    attached.iter().enumerate().map(own).collect()
                };
                let all_views: Vec<Vec<vk::ImageView>> = match output {
                    Some(_) if !outputs.is_empty() => outputs.iter().map(|v| views_with(Some(*v))).collect(),
                    _ => vec![views_with(None)],
                };
                node.framebuffers = all_views
                    .iter()
                    .enumerate()
                    .map(|(i, views)| {
                        Framebuffer::new(gpu, rp, views, extent, &format!("{} framebuffer {i}", decl.name))
                    })
                    .collect::<VkResult<_>>()?;
            }
            let Some(own) = node.set_layouts.first().filter(|l| !l.bindings.is_empty()) else { continue };
            let (pool, sets) =
                DescriptorPool::for_sets(gpu, own, decl.steps.len() as u32, &format!("{} own set", decl.name))?;
            for (step, set) in decl.steps.iter().zip(&sets) {
                let mut writes = Vec::new();
                for (name, what) in &step.bindings {
                    let binding = own.bindings.iter().find(|b| b.name == *name).map(|b| b.binding).unwrap_or_default();
                    let d = match *what {
                        Bind::Sampled(t, f) => Descriptor::SampledImage(targets.view(t), samplers.get(f)),
                        Bind::SampledGeneral(t, f) => Descriptor::SampledImageGeneral(targets.view(t), samplers.get(f)),
                        Bind::Storage(t, None) => Descriptor::StorageImage(targets.view(t)),
                        Bind::Storage(t, Some(level)) => Descriptor::StorageImage(targets.level_view(t, level)?),
                        Bind::External(e) => Descriptor::SampledImage(e.view, e.sampler),
                    };
                    writes.push((binding, d));
                }
                write_set(gpu, own, *set, &writes);
            }
            node.sets = Some((pool, sets));
        }
        Ok(())
    }

    pub fn output(&self) -> Option<TargetId> {
        self.descs.iter().position(|d| d.kind == TargetKind::Output).map(|i| TargetId(i as u16))
    }

    /// Sets the swapchain image this frame renders to; its contents start undefined, with the
    /// acquire semaphore waited at COLOR_ATTACHMENT_OUTPUT.
    pub fn set_external_output(&mut self, image: vk::Image, view: vk::ImageView) {
        self.targets.external_output = Some((image, view));
        if let Some(o) = self.output() {
            self.states[o.0 as usize] = ResourceState::acquired();
        }
    }

    /// Records every pass in order: for each step, the barriers its declaration needs, then
    /// the render pass begun and the sets bound, then the pass itself; a debug label and (with
    /// a timer) timestamps around each pass. `output_index` picks the swapchain framebuffer.
    pub fn record(
        &mut self,
        cmd: vk::CommandBuffer,
        frame: &F::Data<'_>,
        frame_set: Option<vk::DescriptorSet>,
        output_index: usize,
        mut timer: Option<&mut GpuTimer>,
    ) {
        let Graph { gpu, nodes, targets, states, .. } = self;
        for node in nodes.iter_mut() {
            let decl = &node.decl;
            let query = timer.as_mut().map(|t| t.begin(cmd, decl.name));
            gpu.begin_label(cmd, decl.name);
            for step in 0..decl.steps.len() {
                let mut batch = BarrierBatch::default();
                let uses = &node.uses[step];
                for (t, access, discard) in uses {
                    if let Some(target) = targets.raw(*t) {
                        batch.transition(target, &mut states[t.0 as usize], *access, *discard);
                    }
                }
                batch.record(&gpu.raw, cmd);
                let fb = node.framebuffers.get(output_index).or(node.framebuffers.first());
                let extent = match (fb, uses.iter().find(|u| u.1.is_write())) {
                    (Some(fb), _) => fb.extent,
                    (None, Some(w)) => targets.extent_of(w.0),
                    (None, None) => targets.extent,
                };
                let layout = node.layout.as_ref().map_or(vk::PipelineLayout::null(), |l| l.raw);
                begin(gpu, cmd, node, fb, extent);
                let own = node.sets.as_ref().map(|(_, sets)| sets[step]);
                let (both, one);
                let sets: &[vk::DescriptorSet] = match (frame_set.filter(|_| decl.frame_set), own) {
                    (Some(f), Some(o)) => {
                        both = [f, o];
                        &both
                    }
                    (Some(s), None) | (None, Some(s)) => {
                        one = [s];
                        &one
                    }
                    (None, None) => &[],
                };
                let point = match decl.kind {
                    PassKind::Raster => Some(vk::PipelineBindPoint::GRAPHICS),
                    PassKind::Compute => Some(vk::PipelineBindPoint::COMPUTE),
                    PassKind::Transfer => None,
                };
                if let (Some(point), false) = (point, sets.is_empty()) {
                    // SAFETY: recording; the sets were written for this layout and stay alive.
                    unsafe { gpu.raw.cmd_bind_descriptor_sets(cmd, point, layout, 0, sets, &[]) };
                }
                let ctx = RecordContext { gpu, cmd, layout, extent, step, targets, frame };
                node.record.record(&ctx);
                if fb.is_some() {
                    // SAFETY: inside the render pass begun above.
                    unsafe { gpu.raw.cmd_end_render_pass(cmd) };
                }
            }
            gpu.end_label(cmd);
            if let (Some(t), Some(q)) = (timer.as_mut(), query) {
                t.end(cmd, q);
            }
        }
    }

    /// Moves a target to a final access after the passes (present, host read-back, sampling by
    /// later frames).
    pub fn finish(&mut self, cmd: vk::CommandBuffer, id: TargetId, access: Access) {
        let Some(target) = self.targets.raw(id) else { return };
        let mut batch = BarrierBatch::default();
        batch.transition(target, &mut self.states[id.0 as usize], access, false);
        batch.record(&self.gpu.raw, cmd);
    }

    /// Copies one level of a target (every layer) to host memory through a one-shot
    /// submission, for tests and debugging, then moves it to `then`. Returns tightly packed
    /// texels: 4 bytes for D32/RGBA8/RG16F, 8 for RGBA16F/RG32F, 16 for RGBA32F.
    pub fn copy_to_host(&mut self, id: TargetId, level: u32, then: Option<Access>) -> VkResult<Vec<u8>> {
        let name = self.descs[id.0 as usize].name;
        let image = self
            .targets
            .image(id)
            .ok_or_else(|| VkError::Unsupported(format!("target {name} does not exist in this frame")))?;
        let texel = match image.desc.format {
            vk::Format::R16G16B16A16_SFLOAT | vk::Format::R32G32_SFLOAT => 8,
            vk::Format::R32G32B32A32_SFLOAT => 16,
            _ => 4,
        };
        let layers = if image.desc.cube { 6 } else { 1 };
        let extent = image.desc.extent();
        let (w, h) = ((extent.width >> level).max(1), (extent.height >> level).max(1));
        let size = w as u64 * h as u64 * texel * layers;
        let buffer = Buffer::new(&self.gpu, BufferDesc::readback(size), &format!("{name} copy"))?;
        let (raw, aspect) = (image.raw, image.desc.aspect());
        let state = &mut self.states[id.0 as usize];
        let gpu = &self.gpu;
        gpu.one_shot(&format!("read back {name}"), |cmd| {
            let mut buffer_state = ResourceState::undefined();
            let mut before = BarrierBatch::default();
            before.transition(Target::Image(raw, aspect), state, Access::TransferSrc, false);
            before.transition(Target::Buffer(buffer.raw), &mut buffer_state, Access::TransferDst, true);
            before.record(&gpu.raw, cmd);
            let region = [vk::BufferImageCopy {
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: aspect,
                    mip_level: level,
                    base_array_layer: 0,
                    layer_count: layers as u32,
                },
                image_extent: vk::Extent3D { width: w, height: h, depth: 1 },
                ..Default::default()
            }];
            // SAFETY: the image is in TRANSFER_SRC_OPTIMAL after the barrier above.
            unsafe {
                gpu.raw.cmd_copy_image_to_buffer(cmd, raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, buffer.raw, &region)
            };
            let mut after = BarrierBatch::default();
            after.transition(Target::Buffer(buffer.raw), &mut buffer_state, Access::HostRead, false);
            if let Some(then) = then {
                after.transition(Target::Image(raw, aspect), state, then, false);
            }
            after.record(&gpu.raw, cmd);
        })?;
        Ok(buffer.mapped().map(|m| m[..size as usize].to_vec()).unwrap_or_default())
    }

    /// The sampler bindings of `filter` use (clamped), for images bound outside the graph.
    pub fn sampler(&self, filter: Filter) -> vk::Sampler {
        self.samplers.get(filter)
    }

    pub fn pass_names(&self) -> Vec<&'static str> {
        self.nodes.iter().map(|n| n.decl.name).collect()
    }

    /// The passes, targets and barriers this graph records.
    pub fn describe(&self) -> describe::FrameDescription {
        let (screen, render) = (self.targets.extent, self.targets.render);
        describe::describe(&self.descs, self.nodes.iter().map(|n| &n.decl), screen, render, self.external_output)
    }
}

/// Begins a raster pass's render pass over its framebuffer, with its clear values, and sets the
/// viewport and scissor to it.
fn begin<F: Frame>(gpu: &Gpu, cmd: vk::CommandBuffer, node: &Node<F>, fb: Option<&Framebuffer>, extent: vk::Extent2D) {
    let (Some(rp), Some(fb)) = (&node.render_pass, fb) else { return };
    let begin = vk::RenderPassBeginInfo::default()
        .render_pass(rp.raw)
        .framebuffer(fb.raw)
        .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
        .clear_values(&node.clear);
    let viewport = [vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    }];
    let scissor = [vk::Rect2D { offset: vk::Offset2D::default(), extent }];
    // SAFETY: recording outside a render pass; the framebuffer matches the render pass.
    unsafe {
        gpu.raw.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
        gpu.raw.cmd_set_viewport(cmd, 0, &viewport);
        gpu.raw.cmd_set_scissor(cmd, 0, &scissor);
    }
}
