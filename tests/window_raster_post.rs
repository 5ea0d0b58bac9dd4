//! As tests/window.rs, with the raster post passes (the reference and the fallback for
//! surfaces whose images take no transfers) drawing into the swapchain: tonemap and FXAA.

mod common;
mod window_script;

#[test]
fn window_with_raster_post_resizes_minimises_restores_and_closes_cleanly() {
    window_script::run_with("sky,fxaa", &["post=raster"]);
}
