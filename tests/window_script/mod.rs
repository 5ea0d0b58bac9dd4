//! Shared by tests/window.rs and tests/window_fxaa.rs.
#![allow(dead_code)]

use yamidama::app::window::{play, DriverAction, PlayArgs, WindowDriver, WindowState};
use yamidama::render::frame_data::View;
use yamidama::settings::Settings;

use crate::common;

/// Steps through a script; each step waits until a few frames were presented since the last
/// one (or, while paused, a few ticks) so every state is really rendered through.
struct Script {
    steps: Vec<DriverAction>,
    next: usize,
    frames_at_step: u64,
    ticks_at_step: u64,
    paused_ticks_seen: u64,
}

impl WindowDriver for Script {
    fn next(&mut self, s: &WindowState) -> DriverAction {
        if s.paused {
            self.paused_ticks_seen += 1;
        }
        let settled =
            if s.paused { s.tick >= self.ticks_at_step + 20 } else { s.frames_presented >= self.frames_at_step + 3 };
        // Safety net: a window manager-less X server may ignore a request; move on after a while.
        let stuck = s.tick >= self.ticks_at_step + 2000;
        if !(settled || stuck) || self.next >= self.steps.len() {
            return if self.next >= self.steps.len() { DriverAction::Exit } else { DriverAction::Continue };
        }
        let a = self.steps[self.next];
        self.next += 1;
        self.frames_at_step = s.frames_presented;
        self.ticks_at_step = s.tick;
        a
    }
}

/// The scripted run, with `effects` as the scene's effects (so each post chain reaches the
/// swapchain). One per test binary: winit makes one event loop per process.
pub fn run(effects: &str) {
    run_with(effects, &[]);
}

/// As `run`, with knobs besides (`post=raster`, `render_scale=...`).
pub fn run_with(effects: &str, pairs: &[&str]) {
    if !super::common::window_test_can_run() {
        return;
    }
    let steps = vec![
        DriverAction::Continue,
        DriverAction::Resize(200, 120),
        DriverAction::Resize(64, 256),
        DriverAction::Resize(321, 123),
        DriverAction::Minimize,
        DriverAction::Restore,
        DriverAction::ZeroSize,
        DriverAction::Restore,
        DriverAction::Resize(160, 100),
        DriverAction::Exit,
    ];
    let script = Script { steps, next: 0, frames_at_step: 0, ticks_at_step: 0, paused_ticks_seen: 0 };
    let mut all = vec![format!("effects={effects}")];
    all.extend(pairs.iter().map(|p| p.to_string()));
    let settings = Settings::from_pairs(&all).unwrap();
    let args = PlayArgs {
        scene: None,
        width: 128,
        height: 96,
        view: View::Lit,
        settings: settings.clone(),
        device: common::validated(),
        game: None,
        cli_pairs: Vec::new(),
    };
    let report = play(args, Some(Box::new(script))).expect("window run");
    eprintln!(
        "presented {} frames, {} swapchain creations, {} paused ticks",
        report.frames_presented, report.swapchain_recreations, report.ticks_paused
    );
    let stats = report.stats.expect("stats from the window's renderer");
    common::assert_no_validation_messages(&stats, &report.validation_messages);
    assert!(report.frames_presented >= 20, "only {} frames presented", report.frames_presented);
    // The first swapchain plus at least one recreation per resize and the restore.
    assert!(report.swapchain_recreations >= 4, "{} swapchain creations", report.swapchain_recreations);
    assert!(report.ticks_paused >= 10, "the zero-size state was never held");
    assert_eq!(stats.size, [160, 100], "the renderer follows the last resize");
    assert!(!stats.passes.iter().any(|p| p.name == "readback"), "a window frame has no read-back pass");
    assert!(!stats.targets.iter().any(|t| t == "readback" || t == "output"), "{:?}", stats.targets);
    // Raster post draws into the swapchain image; compute post copies its result in.
    let raster = settings.post == yamidama::settings::PostMode::Raster;
    assert_eq!(stats.passes.iter().any(|p| p.name == "fxaa"), raster && effects.contains("fxaa"));
    assert_eq!(stats.passes.iter().any(|p| p.name == "post_copy"), !raster, "{:?}", stats.passes);
    assert!((0.5..=1.0).contains(&stats.render_scale), "{}", stats.render_scale);
}
