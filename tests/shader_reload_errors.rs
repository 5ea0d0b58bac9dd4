//! Shader hot reload refuses what would break the frame (Xvfb, lavapipe, validation on): a
//! syntax error saved in an include, a shader that compiles but no longer fits its pass's
//! declared layout, and a compute shader whose workgroup size changed (its dispatches were
//! counted for the old one; a fragment shader's changed outputs are refused alike,
//! src/app/shader_watch.rs's tests), each keep the old pipeline (the window goes on showing the same image)
//! and report `path:line: error` until fixed; fixing them reloads cleanly.

mod common;
mod shader_reload_window;

use shader_reload_window::{replace_in, run, Step};

/// The include's text the first step breaks, and the line it sits on.
const BRDF_ANCHOR: &str = "#ifndef BRDF_GLSL";

fn line_of(file: &str, text: &str) -> usize {
    let src = std::fs::read_to_string(format!("{}/shaders_glsl/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    src.lines().position(|l| l.contains(text)).expect("anchor in the file") + 1
}

#[test]
fn a_broken_shader_keeps_the_old_pipeline_and_says_where() {
    let brdf_line = line_of("include/brdf.glsl", BRDF_ANCHOR);
    // Shown from the watched folder's name on, as a user reads it in the tree.
    let expect_at = format!("shaders_glsl/include/brdf.glsl:{}: error", brdf_line + 1);
    let steps = vec![
        Step {
            what: "a syntax error in an include",
            // A line after the anchor that is not GLSL: every shader including brdf.glsl fails.
            edit: Box::new(|dir| {
                replace_in(dir, "include/brdf.glsl", BRDF_ANCHOR, "#ifndef BRDF_GLSL\nthis is not glsl")
            }),
            seen: Box::new(move |o, base| {
                let named = o.shader_errors.iter().any(|l| l.starts_with(&expect_at));
                // The old pipelines still draw the same image.
                named && o.probe.as_ref() == Some(&base.hdr)
            }),
        },
        Step {
            what: "the include fixed",
            edit: Box::new(|dir| {
                replace_in(dir, "include/brdf.glsl", "#ifndef BRDF_GLSL\nthis is not glsl", BRDF_ANCHOR)
            }),
            seen: Box::new(|o, base| o.shader_errors.is_empty() && o.probe.as_ref() == Some(&base.hdr)),
        },
        Step {
            what: "a binding the layout does not have",
            edit: Box::new(|dir| {
                // The lighting pass's inputs (its HDR target's binding), shared by both forms.
                replace_in(dir, "include/lighting_inputs.glsl", "binding = 4", "binding = 9");
            }),
            seen: Box::new(|o, base| {
                let refused = o.shader_errors.iter().any(|l| l.contains("lighting.comp") && l.contains("does not fit"));
                refused && o.probe.as_ref() == Some(&base.hdr)
            }),
        },
        Step {
            what: "the binding put back",
            edit: Box::new(|dir| replace_in(dir, "include/lighting_inputs.glsl", "binding = 9", "binding = 4")),
            seen: Box::new(|o, base| o.shader_errors.is_empty() && o.probe.as_ref() == Some(&base.hdr)),
        },
        Step {
            what: "a workgroup size the dispatches were not counted for",
            edit: Box::new(|dir| {
                replace_in(dir, "post/post.comp", "local_size_x = 8,", "local_size_x = 4,");
            }),
            seen: Box::new(|o, base| {
                let refused =
                    o.shader_errors.iter().any(|l| l.contains("post.comp") && l.contains("workgroup size changed"));
                refused && o.probe.as_ref() == Some(&base.hdr)
            }),
        },
        Step {
            what: "the workgroup size put back",
            edit: Box::new(|dir| replace_in(dir, "post/post.comp", "local_size_x = 4,", "local_size_x = 8,")),
            seen: Box::new(|o, _| o.shader_errors.is_empty()),
        },
    ];
    let Some(shader_reload_window::Outcome { report, timings, last }) = run("reload-errors", steps) else { return };
    for (what, ms) in &timings {
        eprintln!("{what}: seen {ms:.0} ms after the write");
    }
    assert_eq!(timings.len(), 6);
    // The three fixes reloaded; the three broken saves did not.
    assert!(last.shader_reloads >= 3, "{} reloads", last.shader_reloads);
    let stats = report.stats.expect("stats");
    common::assert_no_validation_messages(&stats, &report.validation_messages);
}
