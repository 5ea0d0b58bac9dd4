//! The game in a window (under xvfb on lavapipe): the fortress with its figures, driven by
//! the committed victory replay, rendered with validation on; the figures, gates and camera
//! go through the renderer's public calls only and must not upset the validation layer.

mod common;

use yamidama::app::window::{play, DriverAction, GameOptions, PlayArgs, WindowDriver, WindowState};
use yamidama::game::input::Replay;
use yamidama::render::frame_data::View;
use yamidama::settings::Settings;

struct ExitAfter(u64);

impl WindowDriver for ExitAfter {
    fn next(&mut self, s: &WindowState) -> DriverAction {
        if s.frames_presented >= self.0 {
            DriverAction::Exit
        } else {
            DriverAction::Continue
        }
    }
}

#[test]
fn the_game_plays_a_replay_in_a_window_without_validation_messages() {
    if !common::window_test_can_run() {
        return;
    }
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/assets/replays/victory.replay")).unwrap();
    let playback = Replay::parse(&text, "victory.replay").unwrap();
    let args = PlayArgs {
        scene: None,
        width: 128,
        height: 96,
        view: View::Lit,
        settings: Settings::from_pairs(&["shadow_size=512".to_string()]).unwrap(),
        device: common::validated(),
        game: Some(GameOptions {
            level: format!("{root}/assets/scenes/fortress.toml").into(),
            seed: playback.seed,
            record: None,
            playback: Some(playback),
            title: false,
            config: None,
            scripts: Some(yamidama::script::Sources::root(std::path::Path::new(&format!("{root}/scripts")))),
            loop_playback: false,
        }),
        cli_pairs: Vec::new(),
    };
    let report = play(args, Some(Box::new(ExitAfter(12)))).expect("window run");
    let stats = report.stats.expect("stats");
    common::assert_no_validation_messages(&stats, &report.validation_messages);
    assert!(report.frames_presented >= 12);
    let outcome = report.outcome.expect("an outcome line");
    assert!(outcome.starts_with("outcome: "), "{outcome}");
    // Figures are drawn: the hero, five soldiers and the boss are rigs of the scene.
    assert!(stats.joints >= 7 * 16, "{} joints", stats.joints);
}
