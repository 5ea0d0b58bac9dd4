//! A frame plan written out: its passes in order with what each reads and writes and the
//! barriers placed before each step, and its targets with their formats and sizes. Computed
//! from the declarations alone, through the same `vk::barrier` logic the graph records with,
//! so it needs no GPU (`--stats-json`'s `frame_graph`).

use ash::vk;
use ash::vk::Handle;
use serde::Serialize;

use super::declare::{PassDecl, TargetDesc, TargetKind};
use crate::vk::barrier::{BarrierBatch, ResourceState, Target};

#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct FrameDescription {
    pub passes: Vec<PassDescription>,
    pub targets: Vec<TargetDescription>,
}

#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct PassDescription {
    pub name: String,
    /// raster, compute or transfer.
    pub kind: String,
    pub steps: usize,
    pub reads: Vec<String>,
    pub writes: Vec<String>,
    /// One line per barrier: "target: OLD -> NEW (SRC -> DST)".
    pub barriers: Vec<String>,
}

#[derive(Clone, Debug, Serialize, PartialEq, Eq)]
pub struct TargetDescription {
    pub name: String,
    pub format: String,
    pub width: u32,
    pub height: u32,
    pub mips: u32,
    pub layers: u32,
}

pub(super) fn describe<'a>(
    targets: &[TargetDesc],
    decls: impl Iterator<Item = &'a PassDecl>,
    screen: vk::Extent2D,
    render: vk::Extent2D,
    external_output: bool,
) -> FrameDescription {
    // A swapchain image starts as the frame finds it: acquired, its semaphore waited at
    // COLOR_ATTACHMENT_OUTPUT (`Graph::set_external_output`).
    let start = |t: &TargetDesc| match (t.kind, external_output) {
        (TargetKind::Output, true) => ResourceState::acquired(),
        _ => ResourceState::undefined(),
    };
    let mut states: Vec<ResourceState> = targets.iter().map(start).collect();
    let mut used = vec![false; targets.len()];
    let mut passes = Vec::new();
    for decl in decls {
        let (mut reads, mut writes, mut barriers) = (Vec::new(), Vec::new(), Vec::new());
        for step in 0..decl.steps.len() {
            for (t, access, discard) in decl.step_uses(step) {
                let i = t.0 as usize;
                let desc = &targets[i];
                used[i] = true;
                let list = if access.is_write() { &mut writes } else { &mut reads };
                if !list.contains(&desc.name.to_string()) {
                    list.push(desc.name.to_string());
                }
                // Stand-in handles: only the barrier logic's decisions are wanted here.
                let target = match desc.kind {
                    TargetKind::Buffer { .. } => Target::Buffer(vk::Buffer::from_raw(i as u64 + 1)),
                    _ => Target::Image(vk::Image::from_raw(i as u64 + 1), vk::ImageAspectFlags::COLOR),
                };
                let mut batch = BarrierBatch::default();
                batch.transition(target, &mut states[i], access, discard);
                let (layouts, buffers, src, dst) = batch.summary();
                for (old, new) in layouts {
                    barriers.push(format!("{}: {old:?} -> {new:?} ({src:?} -> {dst:?})", desc.name));
                }
                if buffers > 0 {
                    barriers.push(format!("{}: buffer ({src:?} -> {dst:?})", desc.name));
                }
            }
        }
        passes.push(PassDescription {
            name: decl.name.to_string(),
            kind: format!("{:?}", decl.kind).to_lowercase(),
            steps: decl.steps.len(),
            reads,
            writes,
            barriers,
        });
    }
    let targets = targets
        .iter()
        .zip(used)
        .filter(|(_, used)| *used)
        .map(|(t, _)| {
            let e = t.size.extent_scaled(screen, render);
            TargetDescription {
                name: t.name.to_string(),
                format: format!("{:?}", t.format),
                width: e.width,
                height: e.height,
                mips: t.mips,
                layers: t.layers(),
            }
        })
        .collect();
    FrameDescription { passes, targets }
}
