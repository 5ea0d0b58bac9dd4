//! As tests/window.rs, with compute post presenting through its copy into the swapchain while
//! `render_scale=auto` (with a target no frame meets) makes the scaled targets again between
//! frames, through resizes, minimising and zero size; bloom and FXAA on.

mod common;
mod window_script;

#[test]
fn window_with_compute_post_and_auto_render_scale_resizes_and_closes_cleanly() {
    window_script::run_with("sky,bloom,fxaa", &["post=compute", "render_scale=auto", "frame_target_ms=0.001"]);
}
