//! What a pass says about itself, once: the targets it creates, the attachments it draws into,
//! the shader bindings it fills (by the GLSL variable's name, from its pipeline layout) and any
//! other use (copies). Declaring is binding: the graph derives every barrier, render pass,
//! framebuffer and descriptor write from these declarations, and nothing else.

use ash::vk;

use super::super::passes::PipelineLayoutDesc;
use crate::vk::barrier::Access;

/// A target of one frame plan, as returned when it was declared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct TargetId(pub(super) u16);

/// How big a target is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// The screen's (the output's) size.
    Screen,
    /// The render size: the screen's times the render scale (`render_scale`), which the
    /// scene's targets follow while the output and the post targets keep the screen's.
    Scaled,
    /// The render size halved `n` times, at least 1x1 (bloom's chain, part of the scene).
    Halved(u32),
    /// Its own size whatever the screen (the shadow map, the environment's cubes).
    Fixed(u32, u32),
    /// A block of `block` texels per `tile` x `tile` tile of the render size (the lighting
    /// pass's per-tile light lists).
    PerTile { tile: u32, block: (u32, u32) },
}

impl Size {
    /// The size at render scale 1.
    pub fn extent(self, screen: vk::Extent2D) -> vk::Extent2D {
        self.extent_scaled(screen, screen)
    }

    /// The size with the screen's and the render size.
    pub fn extent_scaled(self, screen: vk::Extent2D, render: vk::Extent2D) -> vk::Extent2D {
        match self {
            Size::Screen => screen,
            Size::Scaled => render,
            Size::Halved(n) => vk::Extent2D {
                width: render.width.checked_shr(n).unwrap_or(0).max(1),
                height: render.height.checked_shr(n).unwrap_or(0).max(1),
            },
            Size::Fixed(width, height) => vk::Extent2D { width, height },
            Size::PerTile { tile, block } => vk::Extent2D {
                width: render.width.div_ceil(tile.max(1)).max(1) * block.0,
                height: render.height.div_ceil(tile.max(1)).max(1) * block.1,
            },
        }
    }
}

/// The render size at `scale` of the screen: each side rounded, at least 1.
pub fn render_extent(screen: vk::Extent2D, scale: f32) -> vk::Extent2D {
    let side = |n: u32| ((n as f32 * scale).round() as u32).clamp(1, n.max(1));
    vk::Extent2D { width: side(screen.width), height: side(screen.height) }
}

/// What a target is made of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TargetKind {
    Image,
    /// The displayed image: a swapchain image the frame is handed, or an offscreen image.
    Output,
    /// A host-visible buffer of `bytes_per_pixel` a pixel of its size (read-back).
    Buffer {
        bytes_per_pixel: u32,
    },
}

/// A target as the pass that makes it declares it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TargetDesc {
    /// Its name in debuggers, stats and `read_target`.
    pub name: &'static str,
    pub format: vk::Format,
    pub size: Size,
    pub mips: u32,
    /// Six layers viewed as a cube.
    pub cube: bool,
    /// The memory category it counts under in the stats.
    pub category: &'static str,
    pub kind: TargetKind,
}

impl TargetDesc {
    /// An image of one level at the render size (`Size::Scaled`: the scene's targets; the
    /// output and the post targets say `.sized(Size::Screen)`).
    pub const fn screen(name: &'static str, format: vk::Format) -> Self {
        TargetDesc {
            name,
            format,
            size: Size::Scaled,
            mips: 1,
            cube: false,
            category: "render_targets",
            kind: TargetKind::Image,
        }
    }

    /// The same kind of target under another name.
    pub const fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }

    pub const fn sized(mut self, size: Size) -> Self {
        self.size = size;
        self
    }

    pub const fn category(mut self, category: &'static str) -> Self {
        self.category = category;
        self
    }

    /// A cube of `mips` levels (six layers).
    pub const fn cube(mut self, mips: u32) -> Self {
        self.cube = true;
        self.mips = mips;
        self
    }

    pub fn layers(&self) -> u32 {
        if self.cube {
            6
        } else {
            1
        }
    }
}

/// What an attachment holds when its pass begins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Load {
    /// Cleared to a colour.
    Clear([f32; 4]),
    /// Cleared to a depth.
    ClearDepth(f32),
    /// Kept: the pass draws over what an earlier pass wrote.
    Keep,
    /// Undefined: the pass writes every pixel.
    Overwrite,
}

impl Load {
    pub fn op(self) -> vk::AttachmentLoadOp {
        match self {
            Load::Clear(_) | Load::ClearDepth(_) => vk::AttachmentLoadOp::CLEAR,
            Load::Keep => vk::AttachmentLoadOp::LOAD,
            Load::Overwrite => vk::AttachmentLoadOp::DONT_CARE,
        }
    }

    pub fn clear_value(self) -> vk::ClearValue {
        match self {
            Load::Clear(float32) => vk::ClearValue { color: vk::ClearColorValue { float32 } },
            Load::ClearDepth(depth) => {
                vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth, stencil: 0 } }
            }
            Load::Keep | Load::Overwrite => vk::ClearValue::default(),
        }
    }

    /// Whether the old contents are not needed.
    pub fn discards(self) -> bool {
        self != Load::Keep
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attachment {
    pub target: TargetId,
    pub load: Load,
}

/// How a sampled target is filtered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// Point sampling (texelFetch reads).
    Nearest,
    Linear,
    /// Linear between levels too (mip chains).
    Trilinear,
}

/// An image that is not a target of this frame (the environment's cubes, the UI atlas),
/// already in SHADER_READ_ONLY_OPTIMAL for as long as the frame exists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExternalImage {
    pub view: vk::ImageView,
    pub sampler: vk::Sampler,
}

/// What one shader binding of the pass's own set points at.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bind {
    Sampled(TargetId, Filter),
    /// Sampled in GENERAL, while a level of the same image is written (mip chains).
    SampledGeneral(TargetId, Filter),
    /// A storage image the step writes: every texel (None) or one level (and every layer).
    Storage(TargetId, Option<u32>),
    External(ExternalImage),
}

/// One dependent step of a pass (most passes have one): its bindings and other uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepDecl {
    pub bindings: Vec<(&'static str, Bind)>,
    /// Uses that are not bindings nor attachments (copies): target, access.
    pub uses: Vec<(TargetId, Access)>,
    /// Targets the step writes only part of (a rectangle copied or stored): their old
    /// contents are kept rather than discarded (the shadow cache's persistent maps).
    pub keep: Vec<TargetId>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassKind {
    Raster,
    Compute,
    Transfer,
}

/// Everything the graph needs to know about a pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PassDecl {
    pub name: &'static str,
    pub kind: PassKind,
    /// Its shaders' interface; the graph makes the pipeline layout and binds the sets.
    pub layout: Option<&'static PipelineLayoutDesc>,
    /// Set 0 is the frame's (per-frame uniforms and buffers); the pass's own bindings are then
    /// set 1. One-off frames (the environment) have no frame set: their bindings are set 0.
    pub frame_set: bool,
    pub colors: Vec<Attachment>,
    pub depth: Option<Attachment>,
    pub steps: Vec<StepDecl>,
}

impl PassDecl {
    fn new(name: &'static str, kind: PassKind, layout: Option<&'static PipelineLayoutDesc>) -> Self {
        PassDecl {
            name,
            kind,
            layout,
            frame_set: true,
            colors: Vec::new(),
            depth: None,
            steps: vec![StepDecl::default()],
        }
    }

    pub fn raster(name: &'static str, layout: &'static PipelineLayoutDesc) -> Self {
        Self::new(name, PassKind::Raster, Some(layout))
    }

    pub fn compute(name: &'static str, layout: &'static PipelineLayoutDesc) -> Self {
        Self::new(name, PassKind::Compute, Some(layout))
    }

    pub fn transfer(name: &'static str) -> Self {
        Self::new(name, PassKind::Transfer, None)
    }

    /// For one-off frames: no per-frame set; the pass's bindings are set 0.
    pub fn without_frame_set(mut self) -> Self {
        self.frame_set = false;
        self
    }

    /// The next colour attachment (in the fragment shader's output order).
    pub fn color(mut self, target: TargetId, load: Load) -> Self {
        self.colors.push(Attachment { target, load });
        self
    }

    pub fn depth(mut self, target: TargetId, load: Load) -> Self {
        self.depth = Some(Attachment { target, load });
        self
    }

    fn step(&mut self) -> &mut StepDecl {
        self.steps.last_mut().expect("a pass has at least one step")
    }

    pub fn bind(mut self, name: &'static str, what: Bind) -> Self {
        self.step().bindings.push((name, what));
        self
    }

    /// Binds a target point-sampled (texelFetch).
    pub fn sample(self, name: &'static str, target: TargetId) -> Self {
        self.bind(name, Bind::Sampled(target, Filter::Nearest))
    }

    pub fn sample_linear(self, name: &'static str, target: TargetId) -> Self {
        self.bind(name, Bind::Sampled(target, Filter::Linear))
    }

    /// Binds a storage image the step writes whole.
    pub fn storage(self, name: &'static str, target: TargetId) -> Self {
        self.bind(name, Bind::Storage(target, None))
    }

    pub fn external(self, name: &'static str, image: ExternalImage) -> Self {
        self.bind(name, Bind::External(image))
    }

    /// A use that is no binding (a copy's source or destination).
    pub fn uses(mut self, target: TargetId, access: Access) -> Self {
        self.step().uses.push((target, access));
        self
    }

    /// Keeps `target`'s old contents through this step's writes to it (which then cover
    /// only part of it): no write of the step discards it.
    pub fn keep(mut self, target: TargetId) -> Self {
        self.step().keep.push(target);
        self
    }

    /// Starts the pass's next dependent step: the graph places the barriers between them.
    pub fn next_step(mut self) -> Self {
        self.steps.push(StepDecl::default());
        self
    }

    /// The set the pass's own bindings are in.
    pub fn own_set(&self) -> usize {
        usize::from(self.frame_set)
    }

    /// What the step does to each target, in order, and whether it needs the old contents:
    /// attachments first, then bindings, then other uses.
    pub fn step_uses(&self, step: usize) -> Vec<(TargetId, Access, bool)> {
        let mut uses = Vec::new();
        for a in &self.colors {
            uses.push((a.target, Access::ColorAttachmentWrite, a.load.discards()));
        }
        if let Some(a) = &self.depth {
            uses.push((a.target, Access::DepthAttachmentWrite, a.load.discards()));
        }
        let sampled = if self.kind == PassKind::Raster { Access::SampledFragment } else { Access::SampledCompute };
        for (_, b) in &self.steps[step].bindings {
            match *b {
                Bind::Sampled(t, _) => uses.push((t, sampled, false)),
                Bind::SampledGeneral(t, _) => uses.push((t, Access::SampledGeneralCompute, false)),
                // A whole image written discards; one level of it keeps the others.
                Bind::Storage(t, level) => uses.push((t, Access::StorageWriteCompute, level.is_none())),
                Bind::External(_) => {}
            }
        }
        for (t, access) in &self.steps[step].uses {
            uses.push((*t, *access, access.is_write()));
        }
        for (t, _, discard) in &mut uses {
            *discard &= !self.steps[step].keep.contains(t);
        }
        uses
    }

    /// Checks the bindings against the layout's own set: every name declared there is bound
    /// exactly once per step, with a descriptor of its type. A mismatch is a bug in the pass.
    pub fn check_bindings(&self) -> Result<(), String> {
        let Some(layout) = self.layout else {
            return match self.steps.iter().any(|s| !s.bindings.is_empty()) {
                true => Err(format!("pass {} binds without a layout", self.name)),
                false => Ok(()),
            };
        };
        let declared = layout.sets.get(self.own_set()).copied().unwrap_or(&[]);
        for (i, step) in self.steps.iter().enumerate() {
            for d in declared {
                let n = step.bindings.iter().filter(|(name, _)| *name == d.name).count();
                if n != 1 {
                    return Err(format!("pass {} step {i}: '{}' is bound {n} times", self.name, d.name));
                }
            }
            for (name, b) in &step.bindings {
                let Some(d) = declared.iter().find(|d| d.name == *name) else {
                    return Err(format!("pass {} binds '{name}', which its layout does not declare", self.name));
                };
                let ty = match b {
                    Bind::Storage(..) => vk::DescriptorType::STORAGE_IMAGE,
                    _ => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                };
                if d.ty != ty {
                    return Err(format!("pass {}: '{name}' is a {:?} in the layout, bound as {ty:?}", self.name, d.ty));
                }
            }
        }
        Ok(())
    }
}
