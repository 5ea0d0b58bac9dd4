//! The images and buffers of one frame plan, allocated from the targets' declarations with the
//! union of the usages their passes' accesses need.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use super::declare::{TargetDesc, TargetId, TargetKind};
use crate::vk::barrier::Target;
use crate::vk::resources::{Buffer, BufferDesc, Image, ImageDesc, ImageView};
use crate::vk::{Gpu, VkResult};

/// What passes may use while recording.
pub struct Targets {
    /// The screen's size, which `Size::Screen` targets follow.
    pub extent: vk::Extent2D,
    /// The render size (the screen's times the render scale), which `Size::Scaled` and
    /// `Size::Halved` targets follow.
    pub render: vk::Extent2D,
    descs: Vec<TargetDesc>,
    images: Vec<Option<Image>>,
    buffers: Vec<Option<Buffer>>,
    /// Single-level views (storage writes to one level of a chain), made on demand.
    level_views: BTreeMap<(TargetId, u32), ImageView>,
    /// The current output image when it is external (a swapchain image).
    pub(super) external_output: Option<(vk::Image, vk::ImageView)>,
}

impl Targets {
    /// Allocates every target that some access names. `usage` is each target's union of
    /// usages; `render` the render size; `external_output` leaves the output to the swapchain.
    /// With `old` (the same plan's targets at another size) every image and buffer whose size
    /// is unchanged is taken from it instead: a new render scale keeps the shadow maps, their
    /// cache and the other fixed-size targets with their contents. Returns which were kept.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn allocate_keeping(
        gpu: &Arc<Gpu>,
        descs: &[TargetDesc],
        usage: &[vk::ImageUsageFlags],
        used: &[bool],
        extent: vk::Extent2D,
        render: vk::Extent2D,
        external_output: bool,
        mut old: Option<&mut Targets>,
    ) -> VkResult<(Targets, Vec<bool>)> {
        let mut images = Vec::new();
        let mut buffers = Vec::new();
        let mut kept = vec![false; descs.len()];
        let mut level_views = BTreeMap::new();
        for (i, desc) in descs.iter().enumerate() {
            let size = desc.size.extent_scaled(extent, render);
            if let Some(o) = old.as_deref_mut() {
                let same = o.descs.get(i).is_some_and(|d| d.size.extent_scaled(o.extent, o.render) == size);
                let has = o.images.get(i).is_some_and(Option::is_some) || o.buffers.get(i).is_some_and(Option::is_some);
                if same && has && used[i] {
                    images.push(o.images[i].take());
                    buffers.push(o.buffers[i].take());
                    kept[i] = true;
                    let id = TargetId(i as u16);
                    let levels: Vec<_> = o.level_views.keys().filter(|(t, _)| *t == id).copied().collect();
                    for key in levels {
                        if let Some(v) = o.level_views.remove(&key) {
                            level_views.insert(key, v);
                        }
                    }
                    continue;
                }
            }
            let (mut image, mut buffer) = (None, None);
            match desc.kind {
                _ if !used[i] => {}
                TargetKind::Buffer { bytes_per_pixel } => {
                    let bytes = size.width as u64 * size.height as u64 * bytes_per_pixel as u64;
                    buffer = Some(Buffer::new(gpu, BufferDesc::readback(bytes), desc.name)?);
                }
                TargetKind::Output if external_output => {}
                TargetKind::Image | TargetKind::Output => {
                    // TRANSFER_SRC on every target keeps each one inspectable (copy_to_host).
                    let mut usage = usage[i] | vk::ImageUsageFlags::TRANSFER_SRC;
                    // Every image gets a view, which needs a usage views have: one only copied
                    // into (the output behind the compute post pass's copy) is made sampled.
                    let viewable = vk::ImageUsageFlags::SAMPLED
                        | vk::ImageUsageFlags::STORAGE
                        | vk::ImageUsageFlags::COLOR_ATTACHMENT
                        | vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT;
                    if !usage.intersects(viewable) {
                        usage |= vk::ImageUsageFlags::SAMPLED;
                    }
                    let mut d = ImageDesc::render_target(desc.format, size.width, size.height, usage);
                    d.mip_levels = desc.mips;
                    d.cube = desc.cube;
                    d.category = desc.category;
                    image = Some(Image::new(gpu, d, desc.name)?);
                }
            }
            images.push(image);
            buffers.push(buffer);
        }
        let targets =
            Targets { extent, render, descs: descs.to_vec(), images, buffers, level_views, external_output: None };
        Ok((targets, kept))
    }

    pub fn desc(&self, id: TargetId) -> &TargetDesc {
        &self.descs[id.0 as usize]
    }

    /// A target by name.
    pub fn find(&self, name: &str) -> Option<TargetId> {
        self.descs.iter().position(|d| d.name == name).map(|i| TargetId(i as u16))
    }

    pub fn image(&self, id: TargetId) -> Option<&Image> {
        self.images.get(id.0 as usize).and_then(Option::as_ref)
    }

    pub fn buffer(&self, id: TargetId) -> Option<&Buffer> {
        self.buffers.get(id.0 as usize).and_then(Option::as_ref)
    }

    /// The image behind a target: its own, or the swapchain's for an external output.
    pub fn raw_image(&self, id: TargetId) -> Option<vk::Image> {
        match (self.desc(id).kind, self.external_output) {
            (TargetKind::Output, Some((image, _))) => Some(image),
            _ => self.image(id).map(|i| i.raw),
        }
    }

    /// The view passes bind: every level (and layer) of the target.
    pub fn view(&self, id: TargetId) -> vk::ImageView {
        match (self.desc(id).kind, self.external_output) {
            (TargetKind::Output, Some((_, view))) => view,
            _ => self.image(id).map(|i| i.view).unwrap_or_default(),
        }
    }

    /// A view of one level of a target, every layer (a 2D array for cubes).
    pub(super) fn level_view(&mut self, id: TargetId, level: u32) -> VkResult<vk::ImageView> {
        if let Some(v) = self.level_views.get(&(id, level)) {
            return Ok(v.raw);
        }
        let Some(image) = self.image(id) else { return Ok(vk::ImageView::null()) };
        let name = format!("{} level {level}", self.desc(id).name);
        let view = image.view_of(vk::ImageViewType::TYPE_2D_ARRAY, level, 1, &name)?;
        let raw = view.raw;
        self.level_views.insert((id, level), view);
        Ok(raw)
    }

    pub(super) fn raw(&self, id: TargetId) -> Option<Target> {
        if let Some(b) = self.buffer(id) {
            return Some(Target::Buffer(b.raw));
        }
        let aspect = self.image(id).map_or(vk::ImageAspectFlags::COLOR, |i| i.desc.aspect());
        self.raw_image(id).map(|image| Target::Image(image, aspect))
    }

    /// A target's own size (the screen's, the render size, or its fixed one).
    pub fn extent_of(&self, id: TargetId) -> vk::Extent2D {
        self.desc(id).size.extent_scaled(self.extent, self.render)
    }

    /// Names of the targets that exist.
    pub fn allocated(&self) -> impl Iterator<Item = &'static str> + '_ {
        self.descs
            .iter()
            .enumerate()
            .filter(|(i, _)| self.images[*i].is_some() || self.buffers[*i].is_some())
            .map(|(_, d)| d.name)
    }
}
