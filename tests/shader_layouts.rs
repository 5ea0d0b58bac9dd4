//! The descriptor set layouts and push constants written by hand in each pass module must
//! match what the compiled SPIR-V declares, and `FrameUniforms` must match the GLSL block.

use yamidama::render::frame_data::FrameUniforms;
use yamidama::render::passes::all_pipeline_layouts;
use yamidama::vk::pipeline::embedded_spirv as shipped;
use yamidama::vk::reflect::reflect;

#[test]
fn hand_written_layouts_match_the_spirv() {
    let mut checked = 0;
    for desc in all_pipeline_layouts() {
        let mut used = std::collections::HashSet::new();
        let mut push_size = None;
        for shader in desc.shaders {
            let r = reflect(&shipped(shader).unwrap()).unwrap_or_else(|e| panic!("{shader}: {e}"));
            if let Err(e) = desc.check_shader(shader, &r) {
                panic!("{e}");
            }
            for b in &r.bindings {
                used.insert((b.set, b.binding));
                checked += 1;
            }
            if let Some(size) = r.push_constant_size {
                push_size = Some(push_size.unwrap_or(0).max(size));
            }
        }
        // Every binding of a pass's own sets is used by one of its shaders (no dead entries).
        for (set, bindings) in desc.sets.iter().enumerate().skip(1) {
            for b in *bindings {
                assert!(
                    used.contains(&(set as u32, b.binding)),
                    "{}: set {set} binding {} is never used",
                    desc.name,
                    b.binding
                );
            }
        }
        assert_eq!(push_size, desc.push_constants.map(|p| p.1), "{}: push-constant size", desc.name);
    }
    assert!(checked >= 8, "only {checked} bindings were checked");
}

#[test]
fn frame_uniforms_match_the_glsl_block() {
    let r = reflect(&shipped("deferred/lighting.comp").unwrap()).unwrap();
    let block = r.blocks.get("FrameUniforms").expect("FrameUniforms block in lighting.comp");
    let rust = FrameUniforms::member_offsets();
    let glsl: Vec<(&str, u32)> = block.iter().map(|(n, o)| (n.as_str(), *o)).collect();
    assert_eq!(glsl, rust, "FrameUniforms: GLSL (left) and Rust (right) differ");
    let last = block.last().unwrap().1 + 16;
    assert_eq!(last as usize, std::mem::size_of::<FrameUniforms>());
}

#[test]
fn reflection_rejects_garbage() {
    assert!(reflect(&[1, 2, 3]).is_err());
    assert!(reflect(&[0x0723_0203, 0, 0, 0, 0, 0xffff_0000]).is_err());
}

#[test]
fn reflection_reads_each_stages_inputs_and_outputs() {
    let frag = reflect(&shipped("post/tonemap.frag").unwrap()).unwrap();
    let out0 = frag.interface.iter().find(|v| v.output && v.location == 0).expect("tonemap's colour output");
    assert_eq!(out0.shape, "vec4<4 bytes>");
    let vert = reflect(&shipped("deferred/gbuffer.vert").unwrap()).unwrap();
    assert!(vert.interface.iter().any(|v| !v.output && v.location == 0), "{:?}", vert.interface);
    assert_eq!(frag.local_size, None);
    assert_eq!(reflect(&shipped("post/bloom.comp").unwrap()).unwrap().local_size, Some([8, 8, 1]));
    // Built-ins (gl_Position) have no location and are not listed.
    assert!(vert.interface.iter().all(|v| v.shape != "?"), "{:?}", vert.interface);
}
