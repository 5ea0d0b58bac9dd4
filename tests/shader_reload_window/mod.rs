//! What the two shader reload tests share: a window on the demo scene whose shaders are
//! watched in a copy of `shaders_glsl/`, driven by a list of edits, each waiting for what
//! the window then shows.

#![allow(dead_code)] // Each test file uses part of it.

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use yamidama::app::window::{play, DriverAction, Observation, PlayArgs, WindowDriver, WindowReport, WindowState};
use yamidama::render::frame_data::View;
use yamidama::settings::Settings;

use super::common;

/// The lighting pass's last store: the tests replace it to paint every lit pixel.
pub const LIT_STORE: &str = "imageStore(hdr_out, pixel, vec4(result, 1.0));";

/// Writes an edit into the copy of the sources (its folder).
pub type Edit = Box<dyn FnMut(&Path)>;
/// True once the window shows an edit's effect.
pub type Seen = Box<dyn FnMut(&Observation, &Baseline) -> bool>;
/// Each step's time from its write to the window showing it (ms).
pub type Timings = Vec<(&'static str, f64)>;

/// One edit and what must be seen after it.
pub struct Step {
    pub what: &'static str,
    pub edit: Edit,
    pub seen: Seen,
}

/// What a run gives the test.
pub struct Outcome {
    pub report: WindowReport,
    pub timings: Timings,
    /// The last observation of the window.
    pub last: Observation,
}

/// What the window showed before any edit.
#[derive(Clone, Default)]
pub struct Baseline {
    pub hdr: Vec<u8>,
}

struct Driver {
    dir: PathBuf,
    steps: Vec<Step>,
    next: usize,
    started: Option<Instant>,
    baseline: Option<Baseline>,
    timings: Timings,
    last: Option<Observation>,
    give_up: Duration,
    done: bool,
    /// Where the timings and the last observation go when the driver says exit.
    out: Rc<RefCell<Option<(Timings, Observation)>>>,
}

impl WindowDriver for Driver {
    fn next(&mut self, s: &WindowState) -> DriverAction {
        if self.done {
            let last = self.last.clone().expect("observed");
            *self.out.borrow_mut() = Some((std::mem::take(&mut self.timings), last));
            return DriverAction::Exit;
        }
        if let Some(started) = self.started {
            assert!(
                started.elapsed() < self.give_up,
                "step '{}' not seen within {:?}; last errors: {:?}",
                self.steps[self.next].what,
                self.give_up,
                self.last.as_ref().map(|o| o.shader_errors.clone())
            );
        }
        let _ = s;
        DriverAction::Continue
    }

    fn wants_observation(&mut self, s: &WindowState) -> bool {
        s.frames_presented >= 3
    }

    fn probe(&self) -> Option<&'static str> {
        Some("hdr")
    }

    fn observe(&mut self, seen: &Observation) {
        let Some(hdr) = seen.probe.clone() else { return };
        let baseline = self.baseline.get_or_insert(Baseline { hdr }).clone();
        match self.started {
            None => {
                if self.next == self.steps.len() {
                    self.done = true;
                    return;
                }
                (self.steps[self.next].edit)(&self.dir);
                self.started = Some(Instant::now());
            }
            Some(started) => {
                if (self.steps[self.next].seen)(seen, &baseline) {
                    let ms = started.elapsed().as_secs_f64() * 1e3;
                    self.timings.push((self.steps[self.next].what, ms));
                    self.started = None;
                    self.next += 1;
                }
            }
        }
        self.last = Some(seen.clone());
    }
}

/// Runs `steps` against a window whose shaders are a copy of the project's; None when the
/// test is skipped for want of a display.
pub fn run(tag: &str, steps: Vec<Step>) -> Option<Outcome> {
    if !super::common::window_test_can_run() {
        return None;
    }
    let copy = common::TempDir::new(tag);
    let dir = copy.0.join("shaders_glsl");
    common::copy_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders_glsl"), &dir);
    let pairs = ["shader_reload=on".to_string(), format!("shader_dir={}", dir.display())];
    let args = PlayArgs {
        scene: None,
        width: 96,
        height: 64,
        view: View::Lit,
        settings: Settings::from_pairs(&pairs).unwrap(),
        device: common::validated(),
        game: None,
        cli_pairs: Vec::new(),
    };
    let out = Rc::new(RefCell::new(None));
    let driver = Driver {
        dir,
        steps,
        next: 0,
        started: None,
        baseline: None,
        timings: Vec::new(),
        last: None,
        // A debug build compiles shaders slowly, but two minutes for one edit is a failure.
        give_up: Duration::from_secs(120),
        done: false,
        out: out.clone(),
    };
    let report = play(args, Some(Box::new(driver))).expect("window run");
    let (timings, last) = out.borrow_mut().take().expect("the driver finished");
    Some(Outcome { report, timings, last })
}

/// Replaces `from` with `to` in a file of the copy (the text must be there).
pub fn replace_in(dir: &Path, file: &str, from: &str, to: &str) {
    let path = dir.join(file);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains(from), "{file} has no '{from}'");
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
}

/// The RGBA16F texels of the hdr target equal to `rgba` (as half floats).
pub fn texels_equal_to(hdr: &[u8], rgba: [f32; 4]) -> usize {
    hdr.chunks_exact(8)
        .filter(|t| (0..4).all(|c| common::f16_to_f32(u16::from_le_bytes([t[2 * c], t[2 * c + 1]])) == rgba[c]))
        .count()
}
