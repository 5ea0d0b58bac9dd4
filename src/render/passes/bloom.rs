//! Bloom pass (compute, `bloom` effect): a bright pass and a chain of half-size levels down
//! (13-tap, Karis's average on the first level), then back up (3x3 tent, each level adding
//! its down level), as one pass of `2 levels - 1` dependent steps whose barriers the graph
//! places. The tonemap pass adds the top of the up chain to the image (`--set bloom=...`).

use ash::vk;

use super::compute::ComputeDispatch;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{Bind, Filter, FramePlan, PassDecl, Size, TargetDesc, TargetId};
use crate::render::shared_constants::{BLOOM_STEP_DOWN, BLOOM_STEP_PREFILTER, BLOOM_STEP_UP};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;

pub const NAME: &str = "bloom";

/// Most levels bloom's chains have (`--set bloom_levels`).
pub const MAX_BLOOM_LEVELS: usize = 8;
const DOWN_NAMES: [&str; MAX_BLOOM_LEVELS] = [
    "bloom.down0",
    "bloom.down1",
    "bloom.down2",
    "bloom.down3",
    "bloom.down4",
    "bloom.down5",
    "bloom.down6",
    "bloom.down7",
];
const UP_NAMES: [&str; MAX_BLOOM_LEVELS] =
    ["bloom.up0", "bloom.up1", "bloom.up2", "bloom.up3", "bloom.up4", "bloom.up5", "bloom.up6", "bloom.up7"];

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const SAMPLED: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

/// Set 1 of post/bloom.comp.
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, SAMPLED, CS, "src"),
    BindingDesc::new(1, SAMPLED, CS, "add"),
    BindingDesc::new(2, vk::DescriptorType::STORAGE_IMAGE, CS, "dst"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/bloom.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

/// The HDR image the chain starts from, or a level of one of its two chains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Level {
    Hdr,
    Down(u8),
    Up(u8),
}

/// One dispatch: its mode, what it reads (and adds), what it writes.
#[derive(Clone, Copy, Debug)]
struct Step {
    mode: u32,
    src: Level,
    add: Option<Level>,
    dst: Level,
}

fn plan_steps(levels: u32) -> Vec<Step> {
    let n = levels.clamp(1, MAX_BLOOM_LEVELS as u32) as u8;
    let mut steps = vec![Step { mode: BLOOM_STEP_PREFILTER, src: Level::Hdr, add: None, dst: Level::Down(0) }];
    for i in 1..n {
        steps.push(Step { mode: BLOOM_STEP_DOWN, src: Level::Down(i - 1), add: None, dst: Level::Down(i) });
    }
    for i in (0..n.saturating_sub(1)).rev() {
        let below = if i + 2 == n { Level::Down(i + 1) } else { Level::Up(i + 1) };
        steps.push(Step { mode: BLOOM_STEP_UP, src: below, add: Some(Level::Down(i)), dst: Level::Up(i) });
    }
    steps
}

/// Declares both chains (level i is 1/2^(i+1) of the screen, RGBA16F) and the pass of
/// dependent steps over them; returns what the tonemap pass adds: the top of the up chain
/// (or the one down level).
pub fn add(plan: &mut FramePlan<'_, MainFrame>, hdr: TargetId, levels: u32) -> TargetId {
    let steps = plan_steps(levels);
    let n = levels.clamp(1, MAX_BLOOM_LEVELS as u32) as usize;
    let level = |names: &[&'static str; MAX_BLOOM_LEVELS], i: usize| {
        TargetDesc::screen(names[i], vk::Format::R16G16B16A16_SFLOAT)
            .sized(Size::Halved(i as u32 + 1))
            .category("bloom")
    };
    let down: Vec<TargetId> = (0..n).map(|i| plan.target(level(&DOWN_NAMES, i))).collect();
    let up: Vec<TargetId> = (0..n.saturating_sub(1)).map(|i| plan.target(level(&UP_NAMES, i))).collect();
    let id = |l: Level| match l {
        Level::Hdr => hdr,
        Level::Down(i) => down[i as usize],
        Level::Up(i) => up[i as usize],
    };
    let mut decl = PassDecl::compute(NAME, &LAYOUT);
    for (i, s) in steps.iter().enumerate() {
        if i > 0 {
            decl = decl.next_step();
        }
        // Down steps read no second input: the source stands in, never read.
        decl = decl
            .sample_linear("src", id(s.src))
            .bind("add", Bind::Sampled(id(s.add.unwrap_or(s.src)), Filter::Nearest))
            .storage("dst", id(s.dst));
    }
    // One pipeline per step, specialised to its mode (constant 0): a mode read at run time
    // made a CPU driver run the down and the up filter at every pixel of every step.
    let modes: Vec<Vec<(u32, u32)>> = steps.iter().map(|s| vec![(0, s.mode)]).collect();
    plan.add(decl, move |setup| Ok(Box::new(ComputeDispatch::per_step(setup, &LAYOUT, 0, &modes)?.with_group(8))));
    steps.last().map_or(down[0], |s| id(s.dst))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_chain_goes_down_then_up_reading_only_what_was_written() {
        let steps = plan_steps(4);
        assert_eq!(steps.len(), 7);
        let mut written = vec![Level::Hdr];
        for s in &steps {
            assert!(written.contains(&s.src), "{s:?} reads before a write");
            if let Some(a) = s.add {
                assert!(written.contains(&a), "{s:?}");
            }
            written.push(s.dst);
        }
        assert_eq!(steps.last().map(|s| s.dst), Some(Level::Up(0)));
        assert_eq!(plan_steps(1).len(), 1);
        assert_eq!(plan_steps(1)[0].dst, Level::Down(0));
    }
}
