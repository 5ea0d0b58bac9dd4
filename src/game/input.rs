//! What the player asks for on one tick, independent of the device (keyboard, mouse,
//! gamepad or a replay file), and the replay file that records it.
//!
//! Replay files are text: a header, then one line per change of input,
//! `TICK MOVE_X MOVE_Y LOOK_X LOOK_Y BUTTONS`, holding until the next line:
//! ```text
//! yamidama-replay 1
//! sim 1
//! seed 42
//! 0 0 1 0 0 -
//! 90 0.5 1 0 0 D
//! 120 0 0 0 0 A
//! end 3600
//! ```
//! Buttons are letters (`-` for none): R roll, D dash, A attack, H potion, P pause,
//! C confirm. `end` is the tick the replay stops at if the game has not ended by then.
//! `sim` is the simulation's version: a change to the rules (speeds, timings, physics
//! settings) bumps `SIM_VERSION`, and older replays are refused with a clear message rather
//! than played into a different game.

use std::fmt::Write as _;

use glam::Vec2;

/// The version of the game's rules that replays are recorded against.
pub const SIM_VERSION: u32 = 1;

pub const ROLL: u8 = 1;
pub const DASH: u8 = 2;
pub const ATTACK: u8 = 4;
pub const POTION: u8 = 8;
pub const PAUSE: u8 = 16;
pub const CONFIRM: u8 = 32;
const LETTERS: [(u8, char); 6] = [(ROLL, 'R'), (DASH, 'D'), (ATTACK, 'A'), (POTION, 'H'), (PAUSE, 'P'), (CONFIRM, 'C')];

/// One tick's input. `movement` and `look` are in [-1, 1] per axis (look: radians per
/// tick's worth of stick, scaled by the camera); buttons are held flags.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputFrame {
    /// x: right, y: forward, relative to the camera.
    pub movement: Vec2,
    /// x: turn right, y: look up.
    pub look: Vec2,
    pub buttons: u8,
}

impl InputFrame {
    pub fn held(&self, b: u8) -> bool {
        self.buttons & b != 0
    }

    /// Clamps axes into [-1, 1] and replaces NaN by 0: no device can push a NaN into the
    /// simulation.
    pub fn sanitized(self) -> InputFrame {
        let c = |v: f32| if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 };
        InputFrame {
            movement: Vec2::new(c(self.movement.x), c(self.movement.y)),
            look: Vec2::new(c(self.look.x), c(self.look.y)),
            buttons: self.buttons & 63,
        }
    }
}

/// Buttons pressed this tick that were not held on the last one.
pub fn pressed(now: &InputFrame, before: &InputFrame) -> u8 {
    now.buttons & !before.buttons
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Replay {
    pub seed: u64,
    /// (first tick, input from then on), ticks increasing.
    pub changes: Vec<(u64, InputFrame)>,
    /// The tick the replay stops at.
    pub end: u64,
}

/// A replay that cannot be played: its file, the line (0: the file as a whole) and why.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {}{message}", if *line > 0 { format!("line {line}: ") } else { String::new() })]
pub struct ReplayError {
    pub file: String,
    pub line: usize,
    pub message: String,
}

/// The longest replay: four hours of ticks. Playing one headless takes well under a minute,
/// and tick arithmetic never comes near overflowing.
pub const MAX_REPLAY_TICKS: u64 = 4 * 60 * 60 * 60;
/// The largest replay file: four hours with the input changing every tick is about 40 MiB.
pub const MAX_REPLAY_BYTES: u64 = 64 << 20;

impl Replay {
    /// Reads and parses the replay file at `path` (a regular file of at most
    /// `MAX_REPLAY_BYTES`); errors name the file and, past reading, the line.
    pub fn load(path: &std::path::Path) -> Result<Replay, ReplayError> {
        let file = path.display().to_string();
        let text = crate::bounded_read::read_text(path, MAX_REPLAY_BYTES).map_err(|message| ReplayError {
            file: file.clone(),
            line: 0,
            message,
        })?;
        Replay::parse(&text, &file)
    }

    /// The input at `tick`.
    pub fn input_at(&self, tick: u64) -> InputFrame {
        match self.changes.partition_point(|(t, _)| *t <= tick) {
            0 => InputFrame::default(),
            i => self.changes[i - 1].1,
        }
    }

    /// Appends `input` for `tick` if it differs from the input in force.
    pub fn record(&mut self, tick: u64, input: InputFrame) {
        if self.changes.last().is_none_or(|(_, last)| *last != input) {
            self.changes.push((tick, input));
        }
        self.end = self.end.max(tick + 1);
    }

    pub fn to_text(&self) -> String {
        let mut s = format!("yamidama-replay 1\nsim {SIM_VERSION}\nseed {}\n", self.seed);
        for (t, i) in &self.changes {
            let mut b: String = LETTERS.iter().filter(|(f, _)| i.buttons & f != 0).map(|(_, c)| *c).collect();
            if b.is_empty() {
                b.push('-');
            }
            let _ = writeln!(s, "{t} {} {} {} {} {b}", i.movement.x, i.movement.y, i.look.x, i.look.y);
        }
        let _ = writeln!(s, "end {}", self.end);
        s
    }

    /// Parses a replay file's text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Replay, ReplayError> {
        let err = |line: usize, message: String| ReplayError { file: file.to_string(), line, message };
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty());
        match lines.next() {
            Some((_, "yamidama-replay 1")) => {}
            Some((n, l)) => return Err(err(n, format!("expected 'yamidama-replay 1', found '{}'", excerpt(l)))),
            None => return Err(err(1, "the file is empty".into())),
        }
        let mut r = Replay::default();
        let mut end = None;
        for (n, l) in lines {
            if l.starts_with('#') {
                continue;
            }
            let f: Vec<&str> = l.split_whitespace().collect();
            match f[0] {
                "sim" if f.len() == 2 => {
                    let v: u32 =
                        f[1].parse().map_err(|_| err(n, format!("sim '{}' is not a version", excerpt(f[1]))))?;
                    if v != SIM_VERSION {
                        return Err(err(
                            n,
                            format!("recorded with simulation version {v}; this build plays version {SIM_VERSION}"),
                        ));
                    }
                }
                "seed" if f.len() == 2 => {
                    r.seed =
                        f[1].parse().map_err(|_| err(n, format!("seed '{}' is not a whole number", excerpt(f[1]))))?
                }
                "end" if f.len() == 2 => {
                    end = Some(tick_number(f[1]).map_err(|m| err(n, format!("end: {m}")))?);
                }
                _ if f.len() == 6 => {
                    let tick = tick_number(f[0]).map_err(|m| err(n, m))?;
                    if r.changes.last().is_some_and(|(t, _)| *t >= tick) {
                        return Err(err(n, format!("tick {tick} does not come after the line before")));
                    }
                    let mut axes = [0.0f32; 4];
                    for (k, a) in axes.iter_mut().enumerate() {
                        *a = f[1 + k].parse().ok().filter(|v: &f32| v.is_finite() && v.abs() <= 1.0).ok_or_else(
                            || err(n, format!("axis '{}' must be a number in [-1, 1]", excerpt(f[1 + k]))),
                        )?;
                    }
                    let mut buttons = 0;
                    for c in f[5].chars().filter(|c| *c != '-') {
                        let (b, _) = LETTERS
                            .iter()
                            .find(|(_, l)| *l == c)
                            .ok_or_else(|| err(n, format!("unknown button '{c}' (known: R D A H P C)")))?;
                        buttons |= b;
                    }
                    let input = InputFrame {
                        movement: Vec2::new(axes[0], axes[1]),
                        look: Vec2::new(axes[2], axes[3]),
                        buttons,
                    };
                    r.changes.push((tick, input));
                }
                _ => return Err(err(n, format!("cannot read '{}' (expected TICK MX MY LX LY BUTTONS)", excerpt(l)))),
            }
        }
        r.end = end.ok_or_else(|| err(text.lines().count(), "no 'end TICK' line".into()))?;
        if let Some((t, _)) = r.changes.last().filter(|(t, _)| *t >= r.end) {
            return Err(err(text.lines().count(), format!("input at tick {t} comes at or after the end ({})", r.end)));
        }
        Ok(r)
    }
}

/// At most 60 characters of `text` for an error message (a bad line may be megabytes long).
fn excerpt(text: &str) -> String {
    match text.char_indices().nth(60) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text.to_string(),
    }
}

/// A tick number of a replay file: a whole number of at most `MAX_REPLAY_TICKS`.
fn tick_number(word: &str) -> Result<u64, String> {
    match word.parse::<u64>() {
        Ok(t) if t <= MAX_REPLAY_TICKS => Ok(t),
        Ok(t) => Err(format!("tick {t} is past the longest replay ({MAX_REPLAY_TICKS} ticks, four hours)")),
        Err(_) if !word.is_empty() && word.bytes().all(|b| b.is_ascii_digit()) => {
            Err(format!("tick {} is past the longest replay ({MAX_REPLAY_TICKS} ticks, four hours)", excerpt(word)))
        }
        Err(_) => Err(format!("'{}' is not a tick (a whole number)", excerpt(word))),
    }
}

/// The fixed step: wall-clock time in, whole 60 Hz ticks out. A long frame (a debugger
/// stop, a slow load) adds at most `MAX_FRAME` seconds, so the simulation never spirals
/// into ever more ticks per frame; the game just runs slower for that frame.
#[derive(Clone, Debug, Default)]
pub struct FixedStep {
    accumulator: f64,
}

pub const TICK: f32 = 1.0 / 60.0;
pub const MAX_FRAME: f64 = 0.25;

impl FixedStep {
    /// Ticks to run for `elapsed` seconds of wall time.
    pub fn advance(&mut self, elapsed: f64) -> u32 {
        let e = if elapsed.is_finite() { elapsed.clamp(0.0, MAX_FRAME) } else { 0.0 };
        self.accumulator += e;
        let n = (self.accumulator / TICK as f64).floor();
        self.accumulator -= n * TICK as f64;
        n as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replay_text_round_trips_and_holds_input() {
        let mut r = Replay { seed: 9, ..Default::default() };
        let a = InputFrame { movement: Vec2::new(0.0, 1.0), look: Vec2::ZERO, buttons: 0 };
        let b = InputFrame { movement: Vec2::new(-0.5, 0.25), look: Vec2::new(0.125, 0.0), buttons: ROLL | ATTACK };
        r.record(0, a);
        r.record(1, a);
        r.record(30, b);
        r.record(31, b);
        let back = Replay::parse(&r.to_text(), "t.replay").unwrap();
        assert_eq!(back, r);
        assert_eq!(back.changes.len(), 2);
        assert_eq!(back.input_at(29), a);
        assert_eq!(back.input_at(30), b);
        assert_eq!(back.end, 32);
    }

    #[test]
    fn bad_replays_name_file_and_line() {
        let e = Replay::parse("yamidama-replay 1\nseed 1\n0 0 NaN 0 0 -\nend 5\n", "x.replay").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(e.to_string().starts_with("x.replay: line 3"), "{e}");
        let e = Replay::parse("yamidama-replay 1\nsim 999\nend 5\n", "x").unwrap_err();
        assert!(e.message.contains("simulation version 999"), "{e}");
        let e = Replay::parse("yamidama-replay 1\n0 0 0 0 0 Q\nend 5\n", "x").unwrap_err();
        assert!(e.message.contains("unknown button"), "{e}");
        let e = Replay::parse("yamidama-replay 1\n5 0 0 0 0 -\n5 0 0 0 0 -\nend 9\n", "x").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(Replay::parse("", "x").is_err());
        // Ticks past four hours (or past u64) are refused, not played for ever.
        let e = Replay::parse("yamidama-replay 1\nend 18446744073709551615\n", "x").unwrap_err();
        assert!(e.message.contains("past the longest replay"), "{e}");
        let e = Replay::parse("yamidama-replay 1\nend 99999999999999999999999\n", "x").unwrap_err();
        assert!(e.message.contains("past the longest replay"), "{e}");
        let e = Replay::parse("yamidama-replay 1\n18446744073709551614 0 0 0 0 -\nend 5\n", "x").unwrap_err();
        assert_eq!(e.line, 2, "{e}");
        let e = Replay::parse("yamidama-replay 1\n9 0 0 0 0 -\nend 5\n", "x").unwrap_err();
        assert!(e.message.contains("at or after the end"), "{e}");
        assert!(Replay::parse(&format!("yamidama-replay 1\nend {MAX_REPLAY_TICKS}\n"), "x").is_ok());
        // A megabyte-long bad line is quoted in part, not echoed whole.
        let e = Replay::parse(&format!("yamidama-replay 1\n{}\nend 5\n", "x".repeat(1 << 20)), "x").unwrap_err();
        assert!(e.to_string().len() < 200, "{} bytes of error", e.to_string().len());
        let e = Replay::parse(&format!("yamidama-replay 1\nend {}\n", "9".repeat(1 << 20)), "x").unwrap_err();
        assert!(e.to_string().len() < 200, "{} bytes of error", e.to_string().len());
        assert!(Replay::parse("yamidama-replay 1\n", "x").unwrap_err().message.contains("end"));
    }

    #[test]
    fn fixed_step_clamps_long_frames() {
        let mut s = FixedStep::default();
        assert_eq!(s.advance(1.0 / 60.0 + 1e-6), 1);
        assert_eq!(s.advance(10.0), 15, "a 10 s frame runs 0.25 s of ticks");
        assert_eq!(s.advance(f64::NAN), 0);
        assert_eq!(s.advance(-1.0), 0);
        let total: u32 = (0..600).map(|_| s.advance(1.0 / 120.0)).sum();
        assert!((299..=301).contains(&total), "{total}");
    }

    #[test]
    fn sanitized_input_is_finite_and_bounded() {
        let i = InputFrame { movement: Vec2::new(f32::NAN, 5.0), look: Vec2::new(f32::INFINITY, -3.0), buttons: 255 };
        let s = i.sanitized();
        assert_eq!(s.movement, Vec2::new(0.0, 1.0));
        assert_eq!(s.look, Vec2::new(0.0, -1.0));
        assert_eq!(s.buttons, 63);
    }
}
