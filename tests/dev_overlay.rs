//! The dev overlay in a real window (Xvfb in CI, lavapipe), driven by its keys: F1 shows the
//! frame profiler (the fly-camera viewer gets a renderer with the overlay pass), F2 the knob
//! panel, whose arrows select `shadow_size` and step it, rebuilding the renderer with the new
//! map; hiding both drops the overlay pass again. Zero validation messages throughout.
//! Needs a display, as tests/window.rs does.

mod common;

use yamidama::app::dev_overlay::row_keys;
use yamidama::app::window::{play, DriverAction, Observation, PlayArgs, WindowDriver, WindowState};
use yamidama::render::frame_data::View;
use yamidama::render::stats::Stats;
use yamidama::settings::Settings;

/// What the driver saw once a step had settled: the renderers made so far and the stats.
struct Seen {
    step: usize,
    renderers: u64,
    stats: Option<Stats>,
    validation: (u32, u32),
}

/// Presses keys one step at a time, each once a few frames went by since the last (a knob
/// change or a toggle in the viewer rebuilds the renderer), and looks before each step.
struct Keys {
    steps: Vec<DriverAction>,
    next: usize,
    frames_at_step: u64,
    ticks_at_step: u64,
    renderers: u64,
    seen: std::sync::Arc<std::sync::Mutex<Vec<Seen>>>,
}

impl Keys {
    fn settled(&self, s: &WindowState) -> bool {
        s.frames_presented >= self.frames_at_step + 3 || s.tick >= self.ticks_at_step + 5000
    }
}

impl WindowDriver for Keys {
    fn next(&mut self, s: &WindowState) -> DriverAction {
        if !self.settled(s) {
            return DriverAction::Continue;
        }
        let Some(a) = self.steps.get(self.next).copied() else { return DriverAction::Exit };
        self.next += 1;
        self.frames_at_step = s.frames_presented;
        self.ticks_at_step = s.tick;
        a
    }

    fn wants_observation(&mut self, s: &WindowState) -> bool {
        self.renderers = s.renderers_created;
        self.settled(s)
    }

    fn observe(&mut self, seen: &Observation) {
        let v = (seen.validation.errors, seen.validation.warnings);
        let mut all = self.seen.lock().unwrap();
        all.push(Seen { step: self.next, renderers: self.renderers, stats: seen.stats.clone(), validation: v });
    }
}

fn tap(key: &'static str) -> [DriverAction; 2] {
    [DriverAction::Key(key, true), DriverAction::Key(key, false)]
}

#[test]
fn f1_shows_the_profiler_and_the_knob_panel_rebuilds_the_renderer_with_a_new_shadow_map() {
    if !common::window_test_can_run() {
        return;
    }
    let to_shadow_size = row_keys().iter().position(|k| *k == "shadow_size").expect("a shadow_size row");
    let mut steps = vec![DriverAction::Continue];
    steps.extend(tap("F1"));
    let profiler_shown = steps.len();
    steps.extend(tap("F2"));
    for _ in 0..to_shadow_size {
        steps.extend(tap("ArrowDown"));
    }
    // Right: 512 -> 1024 texels.
    steps.extend(tap("ArrowRight"));
    let map_changed = steps.len();
    steps.extend(tap("F1"));
    steps.extend(tap("F2"));
    let all_hidden = steps.len();
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let driver = Keys { steps, next: 0, frames_at_step: 0, ticks_at_step: 0, renderers: 0, seen: seen.clone() };
    let pairs = ["effects=shadows", "shadow_size=512", "shadow_filter=pcf2"].map(String::from);
    let args = PlayArgs {
        scene: None,
        width: 200,
        height: 120,
        view: View::Lit,
        settings: Settings::from_pairs(&pairs).unwrap(),
        device: common::validated(),
        game: None,
        cli_pairs: Vec::new(),
    };
    let report = play(args, Some(Box::new(driver))).expect("window run");
    let stats = report.stats.as_ref().expect("stats");
    common::assert_no_validation_messages(stats, &report.validation_messages);

    let seen = seen.lock().unwrap();
    // The observation taken just before step `i` is what step `i - 1` left.
    let at = |i: usize| seen.iter().find(|s| s.step == i).unwrap_or_else(|| panic!("nothing seen at step {i}"));
    let has_overlay = |s: &Seen| s.stats.as_ref().expect("a renderer").passes.iter().any(|p| p.name == "overlay");
    let shadow_width = |s: &Seen| {
        let st = s.stats.as_ref().expect("a renderer");
        st.frame_graph.targets.iter().find(|t| t.name == "shadow.depth").map(|t| t.width)
    };
    let first = at(1);
    assert!(!has_overlay(first), "the viewer has no overlay pass while nothing dev is shown");
    assert_eq!(shadow_width(first), Some(512));
    let shown = at(profiler_shown);
    assert!(has_overlay(shown), "F1 gives the viewer an overlay pass");
    assert!(shown.renderers > first.renderers, "by a new renderer");
    let changed = at(map_changed);
    assert_eq!(shadow_width(changed), Some(1024), "Right on shadow_size stepped 512 to 1024");
    assert!(changed.renderers > shown.renderers, "a shadow map size is planned into the frame: rebuilt");
    assert!(has_overlay(changed));
    let st = changed.stats.as_ref().unwrap();
    assert!(st.profile.passes.iter().any(|p| p.name == "shadow_map" && p.frames > 0), "{:?}", st.profile.passes);
    let hidden = at(all_hidden);
    assert!(!has_overlay(hidden), "with everything hidden the overlay pass goes again");
    assert_eq!(shadow_width(hidden), Some(1024), "and the knob's value stays");
    assert!(seen.iter().all(|s| s.validation == (0, 0)), "validation messages along the way");
    // The window's stats carry the app's CPU rows beside the renderer's.
    assert!(
        stats.profile.cpu.contains_key("input") && stats.profile.cpu.contains_key("record"),
        "{:?}",
        stats.profile.cpu
    );
}
