//! A real window under X11 (Xvfb in CI): create, resize several times, minimise, go to zero
//! size, restore, close; zero validation messages, none at device destruction either.
//! Needs a display: `make test` runs the suite under xvfb-run. Without one this test fails
//! unless YAMIDAMA_SKIP_WINDOW_TEST=1 says to skip it on purpose.

mod common;
mod window_script;

#[test]
fn window_resizes_minimises_restores_and_closes_cleanly() {
    window_script::run("sky");
}
