//! Post pass (compute, `post=compute`): the HDR image (with bloom) to display values, FXAA
//! (`fxaa` effect) and the upscale from the render size to the output's (`render_scale`), as
//! one pass of dependent steps (post/post.comp) whose last writes the sRGB-encoded storage
//! image `post.out` at the output's size; `post_copy` then moves it into the output. The
//! raster passes (tonemap.rs, fxaa.rs) share its GLSL and stay as the reference.

use ash::vk;

use super::compute::ComputeDispatch;
use super::post_copy;
use crate::render::features::Features;
use crate::render::frame_data::{MainFrame, FRAME_BINDINGS};
use crate::render::graph::{FramePlan, PassDecl, Size, TargetDesc, TargetId};
use crate::render::shared_constants::{POST_STEP_FXAA, POST_STEP_TONEMAP, POST_STEP_UPSCALE};
use crate::vk::descriptors::BindingDesc;
use crate::vk::pipeline::PipelineLayoutDesc;

pub const NAME: &str = "post";

const CS: vk::ShaderStageFlags = vk::ShaderStageFlags::COMPUTE;
const SAMPLED: vk::DescriptorType = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;

/// Set 1 of post/post.comp.
const BINDINGS: &[BindingDesc] = &[
    BindingDesc::new(0, SAMPLED, CS, "src"),
    BindingDesc::new(1, SAMPLED, CS, "bloom_in"),
    BindingDesc::new(2, vk::DescriptorType::STORAGE_IMAGE, CS, "dst"),
];

pub static LAYOUT: PipelineLayoutDesc = PipelineLayoutDesc {
    name: NAME,
    shaders: &["post/post.comp"],
    sets: &[FRAME_BINDINGS, BINDINGS],
    push_constants: None,
};

/// The images the steps read and write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Image {
    Hdr,
    /// Tonemapped, at the render size.
    Ldr,
    /// Tonemapped and anti-aliased, at the render size (before an upscale).
    Smooth,
    /// The last step's, at the output's size.
    Out,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Step {
    mode: u32,
    src: Image,
    dst: Image,
}

/// The steps for FXAA and an upscale: tonemapping alone when neither (one dispatch into
/// the output-sized image); FXAA needs its neighbours tonemapped, and the upscale its taps
/// anti-aliased, so each is a step of its own after the tonemap.
fn plan_steps(fxaa: bool, upscale: bool) -> Vec<Step> {
    let step = |mode, src, dst| Step { mode, src, dst };
    match (fxaa, upscale) {
        (false, false) => vec![step(POST_STEP_TONEMAP, Image::Hdr, Image::Out)],
        (true, false) => {
            vec![step(POST_STEP_TONEMAP, Image::Hdr, Image::Ldr), step(POST_STEP_FXAA, Image::Ldr, Image::Out)]
        }
        (false, true) => {
            vec![step(POST_STEP_TONEMAP, Image::Hdr, Image::Ldr), step(POST_STEP_UPSCALE, Image::Ldr, Image::Out)]
        }
        (true, true) => vec![
            step(POST_STEP_TONEMAP, Image::Hdr, Image::Ldr),
            step(POST_STEP_FXAA, Image::Ldr, Image::Smooth),
            step(POST_STEP_UPSCALE, Image::Smooth, Image::Out),
        ],
    }
}

/// Declares the pass and the copy into `output` after it.
pub fn add(
    plan: &mut FramePlan<'_, MainFrame>,
    features: &Features,
    hdr: TargetId,
    bloom: Option<TargetId>,
    output: TargetId,
) {
    let steps = plan_steps(features.fxaa.is_some(), features.upscale);
    let ldr = vk::Format::R8G8B8A8_UNORM;
    let mut declared = Vec::new();
    let mut id = |plan: &mut FramePlan<'_, MainFrame>, image: Image| {
        if let Some((_, t)) = declared.iter().find(|(i, _)| *i == image) {
            return *t;
        }
        let t = match image {
            Image::Hdr => hdr,
            Image::Ldr => plan.target(TargetDesc::screen("post.ldr", ldr)),
            Image::Smooth => plan.target(TargetDesc::screen("post.fxaa", ldr)),
            Image::Out => plan.target(TargetDesc::screen("post.out", ldr).sized(Size::Screen)),
        };
        declared.push((image, t));
        t
    };
    let output_format = plan.desc(output).format;
    let swizzle = post_copy::swizzles(output_format);
    let mut decl = PassDecl::compute(NAME, &LAYOUT);
    let mut constants = Vec::new();
    for (i, s) in steps.iter().enumerate() {
        if i > 0 {
            decl = decl.next_step();
        }
        let (src, dst) = (id(plan, s.src), id(plan, s.dst));
        // Only the tonemap step reads bloom; the others bind their source in its place, unread.
        let bloom_in = match (s.mode, bloom) {
            (POST_STEP_TONEMAP, Some(b)) => b,
            _ => src,
        };
        decl = decl.sample_linear("src", src).sample_linear("bloom_in", bloom_in).storage("dst", dst);
        constants.push([
            s.mode,
            features.fxaa.unwrap_or(0),
            u32::from(swizzle && s.dst == Image::Out),
            u32::from(features.upscale_bilinear),
        ]);
    }
    // One pipeline per step, post/post.comp specialised to the step's mode (constant 0), FXAA
    // preset (1), swizzle (2) and upscale filter (3).
    let steps: Vec<Vec<(u32, u32)>> =
        constants.iter().map(|c| vec![(0, c[0]), (1, c[1]), (2, c[2]), (3, c[3])]).collect();
    plan.add(decl, move |setup| Ok(Box::new(ComputeDispatch::per_step(setup, &LAYOUT, 0, &steps)?)));
    let out = id(plan, Image::Out);
    post_copy::add(plan, out, output);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_reads_what_an_earlier_one_wrote_and_the_last_writes_the_output_image() {
        for (fxaa, upscale, n) in [(false, false, 1), (true, false, 2), (false, true, 2), (true, true, 3)] {
            let steps = plan_steps(fxaa, upscale);
            assert_eq!(steps.len(), n);
            let mut written = vec![Image::Hdr];
            for s in &steps {
                assert!(written.contains(&s.src), "{s:?}");
                assert_ne!(s.src, s.dst);
                written.push(s.dst);
            }
            assert_eq!(steps.last().map(|s| s.dst), Some(Image::Out));
            assert_eq!(steps.iter().any(|s| s.mode == POST_STEP_FXAA), fxaa);
            assert_eq!(steps.iter().any(|s| s.mode == POST_STEP_UPSCALE), upscale);
        }
    }
}
