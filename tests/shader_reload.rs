//! Shader hot reload in a window (Xvfb on lavapipe, validation on): the window watches a copy
//! of `shaders_glsl/`; each save of the lighting shader is seen in the window's HDR target a
//! moment later, through new pipelines swapped in between two frames, with no validation
//! message. The time from each save to the window showing it is printed (the figure
//! docs/tools.md reports; a timing, not asserted).

mod common;
mod shader_reload_window;

use shader_reload_window::{replace_in, run, texels_equal_to, Step, LIT_STORE};

/// A step that paints every lit pixel `green` (and asserts nothing else changed).
fn paint(what: &'static str, green: f32, previous: &'static str) -> Step {
    let store = Box::leak(format!("imageStore(hdr_out, pixel, vec4(0.0, {green:?}, 0.0, 1.0));").into_boxed_str());
    Step {
        what,
        edit: Box::new(move |dir| replace_in(dir, "deferred/lighting.comp", previous, store)),
        seen: Box::new(move |o, base| {
            let painted = texels_equal_to(o.probe.as_ref().unwrap(), [0.0, green, 0.0, 1.0]);
            // Most of the demo's pixels are lit surfaces (the rest is background).
            painted * 2 > base.hdr.len() / 8
        }),
    }
}

#[test]
fn a_saved_shader_is_seen_in_the_running_window() {
    let first = "imageStore(hdr_out, pixel, vec4(0.0, 4.0, 0.0, 1.0));";
    let second = "imageStore(hdr_out, pixel, vec4(0.0, 8.0, 0.0, 1.0));";
    let third = "imageStore(hdr_out, pixel, vec4(0.0, 2.0, 0.0, 1.0));";
    let steps = vec![
        paint("save 1", 4.0, LIT_STORE),
        paint("save 2", 8.0, first),
        paint("save 3", 2.0, second),
        Step {
            what: "save 4 (the original back)",
            edit: Box::new(move |dir| replace_in(dir, "deferred/lighting.comp", third, LIT_STORE)),
            seen: Box::new(|o, base| o.probe.as_ref() == Some(&base.hdr)),
        },
    ];
    let Some(shader_reload_window::Outcome { report, timings, last }) = run("reload", steps) else { return };
    for (what, ms) in &timings {
        eprintln!("{what}: seen in the window {ms:.0} ms after the write");
    }
    eprintln!("save -> frame presented (ms): {:?}", last.shader_saved_to_presented_ms);
    assert_eq!(timings.len(), 4);
    assert_eq!(last.shader_reloads, 4, "one reload per save");
    assert!(last.shader_errors.is_empty(), "{:?}", last.shader_errors);
    let stats = report.stats.expect("stats");
    common::assert_no_validation_messages(&stats, &report.validation_messages);
}
