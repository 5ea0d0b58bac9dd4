//! The dev overlay over the game's title menu, in a real window (Xvfb in CI, lavapipe): the
//! arrows move the menu while the knob panel is hidden, and only the panel while it shows;
//! F1 shows the profiler over the HUD without a new renderer (the game has the overlay pass);
//! a quality chosen in the panel rebuilds the renderer. Zero validation messages.
//! Needs a display, as tests/window.rs does.

mod common;

use yamidama::app::window::{play, DriverAction, GameOptions, PlayArgs, WindowDriver, WindowState};
use yamidama::game::menu::Screen;
use yamidama::render::frame_data::View;
use yamidama::settings::Settings;

type Log = std::sync::Arc<std::sync::Mutex<Vec<(usize, Option<(Screen, usize)>, u64)>>>;

/// Presses keys one step at a time, a few frames apart, noting before each step the menu on
/// screen and the renderers made so far.
struct Keys {
    steps: Vec<DriverAction>,
    next: usize,
    frames_at_step: u64,
    ticks_at_step: u64,
    log: Log,
}

impl WindowDriver for Keys {
    fn next(&mut self, s: &WindowState) -> DriverAction {
        if s.frames_presented < self.frames_at_step + 3 && s.tick < self.ticks_at_step + 5000 {
            return DriverAction::Continue;
        }
        self.log.lock().unwrap().push((self.next, s.menu, s.renderers_created));
        let Some(a) = self.steps.get(self.next).copied() else { return DriverAction::Exit };
        self.next += 1;
        self.frames_at_step = s.frames_presented;
        self.ticks_at_step = s.tick;
        a
    }
}

fn tap(key: &'static str) -> [DriverAction; 2] {
    [DriverAction::Key(key, true), DriverAction::Key(key, false)]
}

#[test]
fn the_panel_takes_the_arrows_from_the_games_menu_only_while_it_shows() {
    if !common::window_test_can_run() {
        return;
    }
    let mut steps = vec![DriverAction::Continue];
    steps.extend(tap("ArrowDown"));
    let menu_moved = steps.len();
    steps.extend(tap("F1"));
    let profiler_shown = steps.len();
    steps.extend(tap("F2"));
    steps.extend(tap("ArrowDown"));
    steps.extend(tap("ArrowUp"));
    let panel_moved = steps.len();
    // Back on the panel's first row, the quality: Right picks a preset, a new renderer.
    steps.extend(tap("ArrowRight"));
    let quality_chosen = steps.len();
    steps.extend(tap("F2"));
    steps.extend(tap("ArrowUp"));
    let menu_back = steps.len();
    steps.extend(tap("F1"));
    let log: Log = Default::default();
    let driver = Keys { steps, next: 0, frames_at_step: 0, ticks_at_step: 0, log: log.clone() };
    let root = env!("CARGO_MANIFEST_DIR");
    let args = PlayArgs {
        scene: None,
        width: 160,
        height: 100,
        view: View::Lit,
        settings: Settings::from_pairs(&["shadow_size=512".to_string()]).unwrap(),
        device: common::validated(),
        game: Some(GameOptions {
            level: format!("{root}/assets/scenes/fortress.toml").into(),
            seed: 1,
            record: None,
            playback: None,
            title: true,
            config: None,
            scripts: None,
            loop_playback: false,
        }),
        cli_pairs: Vec::new(),
    };
    let report = play(args, Some(Box::new(driver))).expect("window run");
    let stats = report.stats.as_ref().expect("stats");
    common::assert_no_validation_messages(stats, &report.validation_messages);
    let log = log.lock().unwrap();
    let at = |i: usize| *log.iter().find(|(step, ..)| *step == i).unwrap_or_else(|| panic!("no step {i}"));
    let (_, menu, first_renderers) = at(1);
    assert_eq!(menu, Some((Screen::Title, 0)));
    assert_eq!(at(menu_moved).1, Some((Screen::Title, 1)), "the arrows reach the menu while the panel is hidden");
    assert_eq!(at(profiler_shown).2, first_renderers, "the game has the overlay pass: F1 needs no new renderer");
    assert_eq!(at(profiler_shown).1, Some((Screen::Title, 1)), "F1 is not the game's");
    assert_eq!(at(panel_moved).1, Some((Screen::Title, 1)), "the panel took the arrows");
    assert!(at(quality_chosen).2 > first_renderers, "a quality preset rebuilt the renderer");
    assert_eq!(at(menu_back).1, Some((Screen::Title, 0)), "the panel hidden, the arrows are the menu's again");
    assert!(stats.passes.iter().any(|p| p.name == "overlay"));
}
