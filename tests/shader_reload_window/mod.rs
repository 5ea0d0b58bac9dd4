//! What the two shader reload tests share: a window on the demo scene whose shaders are
//! watched in a copy of `shaders_glsl/`, driven by a list of edits, each waiting for what
//! the window then shows.

#![allow(dead_code)] // Each test file uses part of it.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use yamidama::app::window::{
    display_available, play, DriverAction, Observation, PlayArgs, WindowDriver, WindowReport, WindowState,
};
use yamidama::render::frame_data::View;
use yamidama::settings::Settings;

use super::common;

/// The lighting pass's last store: the tests replace it to paint every lit pixel.
pub const LIT_STORE: &str = "imageStore(hdr_out, pixel, vec4(result, 1.0));";

/// One edit and what must be seen after it.
pub struct Step {
    pub what: &'static str,
    /// (file under the copy, its new content), written when the step starts.
    pub edit: Box<dyn FnMut(&Path)>,
    /// True once the window shows the edit's effect.
    pub seen: Box<dyn FnMut(&Observation, &Baseline) -> bool>,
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
    /// (step, ms from the write to the window showing it)
    pub timings: Vec<(&'static str, f64)>,
    last: Option<Observation>,
    give_up: Duration,
    done: bool,
}

impl WindowDriver for Driver {
    fn next(&mut self, s: &WindowState) -> DriverAction {
        if self.done {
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
        let baseline = self.baseline.get_or_insert_with(|| Baseline { hdr }).clone();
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

/// Runs `steps` against a window whose shaders are a copy of the project's; returns the
/// report, each step's time from its write to the window showing it, and the last observation.
pub fn run(tag: &str, steps: Vec<Step>) -> Option<(WindowReport, Vec<(&'static str, f64)>, Observation)> {
    if !display_available() {
        if std::env::var_os("YAMIDAMA_SKIP_WINDOW_TEST").is_some() {
            eprintln!("skipped on request: no display");
            return None;
        }
        panic!("no display: run under xvfb-run (make test does), or set YAMIDAMA_SKIP_WINDOW_TEST=1");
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
    // A debug build compiles shaders slowly: a minute per edit is a failure, not a wait.
    let driver = Driver {
        dir,
        steps,
        next: 0,
        started: None,
        baseline: None,
        timings: Vec::new(),
        last: None,
        give_up: Duration::from_secs(120),
        done: false,
    };
    let shared = std::rc::Rc::new(std::cell::RefCell::new(None));
    let report = play(args, Some(Box::new(Recorder { inner: driver, out: shared.clone() }))).expect("window run");
    let (timings, last) = shared.borrow_mut().take().expect("the driver finished");
    Some((report, timings, last))
}

/// Hands the driver's findings back when the window drops it.
struct Recorder {
    inner: Driver,
    out: std::rc::Rc<std::cell::RefCell<Option<(Vec<(&'static str, f64)>, Observation)>>>,
}

impl WindowDriver for Recorder {
    fn next(&mut self, s: &WindowState) -> DriverAction {
        let a = self.inner.next(s);
        if a == DriverAction::Exit {
            let last = self.inner.last.clone().expect("observed");
            *self.out.borrow_mut() = Some((std::mem::take(&mut self.inner.timings), last));
        }
        a
    }
    fn wants_observation(&mut self, s: &WindowState) -> bool {
        self.inner.wants_observation(s)
    }
    fn probe(&self) -> Option<&'static str> {
        self.inner.probe()
    }
    fn observe(&mut self, seen: &Observation) {
        self.inner.observe(seen)
    }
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
