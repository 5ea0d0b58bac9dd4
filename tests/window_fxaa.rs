//! As tests/window.rs, with the `fxaa` effect: tonemapping into FXAA's LDR target, FXAA into
//! the swapchain, through resizes, minimising and zero size.

mod common;
mod window_script;

#[test]
fn window_with_fxaa_resizes_minimises_restores_and_closes_cleanly() {
    window_script::run("sky,fxaa");
}
