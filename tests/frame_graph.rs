//! Adding a pass, as a test: everything a new pass is, is its declaration (the targets it
//! makes, what it binds by the shader's names, what else it uses) and what it records; the
//! graph makes its pipeline layout, its descriptor set, its targets and every barrier. The pass
//! here fills a table with the environment's split-sum shader into a target of its own, in a
//! one-off frame; it must come out identical to the renderer's own table, with no validation
//! message (synchronization validation included).

mod common;

use ash::vk;
use yamidama::app::create_context;
use yamidama::render::environment::{EnvMap, Environment};
use yamidama::render::graph::{Bind, Filter, FramePlan, Graph, PassDecl, Size, TargetDesc};
use yamidama::render::passes::compute::ComputeDispatch;
use yamidama::render::passes::environment::{BRDF_LUT_SIZE, LAYOUT};
use yamidama::vk::pipeline::PipelineCache;

#[test]
fn a_pass_declared_outside_the_renderer_runs_through_the_graph() {
    let ctx = create_context(&common::validated(), Vec::new(), false).expect("a Vulkan device");
    let cache = PipelineCache::load(&ctx.gpu).expect("pipeline cache");

    // 1. The targets: the table, and a one-texel cube for the shader's unused `src`.
    let mut plan = FramePlan::<()>::default();
    let size = Size::Fixed(BRDF_LUT_SIZE, BRDF_LUT_SIZE);
    let table = plan.target(TargetDesc::screen("example table", vk::Format::R16G16B16A16_SFLOAT).sized(size));
    let unused = plan
        .target(TargetDesc::screen("example sky", vk::Format::R16G16B16A16_SFLOAT).sized(Size::Fixed(1, 1)).cube(1));
    // 2. The pass: bindings by the layout's names; the graph checks them against the layout.
    let decl = PassDecl::compute("example", &LAYOUT)
        .without_frame_set()
        .bind("src", Bind::SampledGeneral(unused, Filter::Trilinear))
        .bind("dst", Bind::Storage(table, None));
    // 3. What it records: the layout's fifth shader (the BRDF table), 4096 samples a texel,
    // as the environment makes it.
    let mut push = 4096.0f32.to_le_bytes().to_vec();
    push.resize(32, 0);
    plan.add(decl, move |setup| Ok(Box::new(ComputeDispatch::new(setup, &LAYOUT, 4, &[])?.with_push(vec![push]))));

    let description = plan.describe(vk::Extent2D { width: 1, height: 1 }, false);
    assert_eq!(description.passes.len(), 1);
    assert_eq!(description.passes[0].writes, vec!["example table".to_string()]);
    assert!(description.passes[0].barriers.iter().any(|b| b.starts_with("example table: UNDEFINED -> GENERAL")));

    let mut graph = Graph::build(&ctx.gpu, &cache, None, plan, vk::Extent2D { width: 1, height: 1 }, false)
        .expect("the graph builds the example");
    graph.bind(&[]).expect("bind");
    ctx.gpu.one_shot("example frame", |cmd| graph.record(cmd, &(), None, 0, None)).expect("record");
    let ours = graph.copy_to_host(table, 0, None).expect("read back");
    assert_eq!(ours.len(), (BRDF_LUT_SIZE * BRDF_LUT_SIZE * 8) as usize);

    // The same table as the renderer's environment makes.
    let mut env = Environment::new(&ctx.gpu, &cache, glam::Vec3::Y, 32, false, true).expect("environment");
    let theirs = env.read_level(EnvMap::BrdfLut, 0).expect("read back");
    assert!(ours == theirs, "the example pass's table differs from the environment's");
    let texels: Vec<f32> = ours.chunks_exact(2).map(|c| common::f16_to_f32(u16::from_le_bytes([c[0], c[1]]))).collect();
    assert!(texels
        .chunks_exact(4)
        .all(|t| t[0].is_finite() && (0.0..=1.0).contains(&t[0]) && (0.0..=1.0).contains(&t[1])));
    drop((graph, env, cache));
    common::assert_context_clean(ctx);
}
