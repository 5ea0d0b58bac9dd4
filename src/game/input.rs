//! What the player asks for on one tick, independent of the device (keyboard, mouse,
//! gamepad or a replay file), and the replay file that records it.
//!
//! Replay files are text: a header, then one line per change of input,
//! `TICK MOVE_X MOVE_Y LOOK_X LOOK_Y BUTTONS`, holding until the next line:
//! ```text
//! yamidama-replay 1
//! sim 3
//! seed 42
//! scripts boss 3f1c0a2b9d8e7f60
//! scripts soldier 0a1b2c3d4e5f6789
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
//!
//! `scripts KIND HASH` says which enemy scripts made the replay: one line per kind, the hash
//! of that kind's files (`script::fingerprint`); `scripts builtin`: the built-in brains;
//! `scripts none`: scripts, but no kind had any. A replay played with other scripts still
//! plays, with a warning (`RecordedScripts::notes`); one without the lines (older files)
//! plays with a note.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glam::Vec2;

/// The version of the game's rules that replays are recorded against.
pub const SIM_VERSION: u32 = 4;

/// What each version changed, for the message that refuses an older replay.
pub const SIM_CHANGES: &[(u32, &str)] = &[
    (1, "the first rules"),
    (
        2,
        "an enemy's death and stagger now happen on the tick of the hit, before any script runs again, and hits \
         carry knockback",
    ),
    (
        3,
        "soldiers see only with line of sight, shout to each other, path around pillars, and take turns \
         (attack tokens), circling while they wait",
    ),
    (
        4,
        "the shield (block, parry), stamina that gates every action, poise, hit-stop and knockback; the sentinel \
         guards the arena's way; the boss reads the hero and has a second phase; lock-on; a death in the boss \
         fight starts it again at the checkpoint",
    ),
];

pub const ROLL: u16 = 1;
pub const DASH: u16 = 2;
pub const ATTACK: u16 = 4;
pub const POTION: u16 = 8;
pub const PAUSE: u16 = 16;
pub const CONFIRM: u16 = 32;
/// The shield, held.
pub const BLOCK: u16 = 64;
/// Lock on to the nearest enemy in view (pressed again: let go).
pub const LOCK: u16 = 128;
/// Locked on: to the next enemy in view.
pub const SWITCH: u16 = 256;
const ALL_BUTTONS: u16 = 511;
const LETTERS: [(u16, char); 9] = [
    (ROLL, 'R'),
    (DASH, 'D'),
    (ATTACK, 'A'),
    (POTION, 'H'),
    (PAUSE, 'P'),
    (CONFIRM, 'C'),
    (BLOCK, 'B'),
    (LOCK, 'L'),
    (SWITCH, 'T'),
];

/// One tick's input. `movement` and `look` are in [-1, 1] per axis (look: radians per
/// tick's worth of stick, scaled by the camera); buttons are held flags.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InputFrame {
    /// x: right, y: forward, relative to the camera.
    pub movement: Vec2,
    /// x: turn right, y: look up.
    pub look: Vec2,
    pub buttons: u16,
}

impl InputFrame {
    pub fn held(&self, b: u16) -> bool {
        self.buttons & b != 0
    }

    /// Clamps axes into [-1, 1] and replaces NaN by 0: no device can push a NaN into the
    /// simulation.
    pub fn sanitized(self) -> InputFrame {
        let c = |v: f32| if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 };
        InputFrame {
            movement: Vec2::new(c(self.movement.x), c(self.movement.y)),
            look: Vec2::new(c(self.look.x), c(self.look.y)),
            buttons: self.buttons & ALL_BUTTONS,
        }
    }
}

/// Buttons pressed this tick that were not held on the last one.
pub fn pressed(now: &InputFrame, before: &InputFrame) -> u16 {
    now.buttons & !before.buttons
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Replay {
    pub seed: u64,
    /// (first tick, input from then on), ticks increasing.
    pub changes: Vec<(u64, InputFrame)>,
    /// The tick the replay stops at.
    pub end: u64,
    /// What drove the enemies when it was recorded.
    pub scripts: RecordedScripts,
    /// The level it was played on: a scene file's name in the game's scenes folder (None:
    /// the fortress).
    pub scene: Option<String>,
    /// It begins at the boss arena's checkpoint (`start checkpoint`), not the level's start.
    pub at_checkpoint: bool,
}

/// Whether `name` may be a replay's `scene`: a plain `.toml` file name (no folders, so a
/// replay cannot point the game anywhere but its own scenes).
pub fn scene_name_ok(name: &str) -> bool {
    name.len() <= 64
        && name.ends_with(".toml")
        && name.len() > 5
        && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-' || b == b'.')
        && !name.starts_with('.')
}

/// What drove the enemies of a recorded game (a replay's `scripts` lines).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum RecordedScripts {
    /// The file does not say (recorded before replays named their scripts).
    #[default]
    Unknown,
    /// The built-in Rust brains (`--builtin-ai`).
    Builtin,
    /// State scripts: each kind's name (`replay_kind_name`) and the hash of its files.
    Kinds(BTreeMap<String, u64>),
}

/// Kinds one replay may name (the script loader holds at most 512 state files).
pub const MAX_RECORDED_KINDS: usize = 512;
/// The longest kind name in a replay (names are at most 64 bytes; escaping triples them).
const MAX_KIND_NAME: usize = 3 * 64;

/// A kind's name as replays write it: bytes other than ASCII letters, digits, `_`, `-` and
/// `.` as `%XX`, so that a folder name with spaces stays one word.
pub fn replay_kind_name(kind: &str) -> String {
    let mut out = String::new();
    for b in kind.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.') {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    out
}

impl RecordedScripts {
    /// What to tell someone who plays a replay recorded with `self` against `now`: nothing
    /// when they are the same. `files(kind)` lists the files behind a kind's hash now.
    pub fn notes(&self, now: &RecordedScripts, file: &str, files: &dyn Fn(&str) -> Vec<String>) -> Vec<String> {
        let differ = "its outcome may differ from the recorded game's";
        match (self, now) {
            (RecordedScripts::Unknown, _) => vec![format!(
                "note: {file} does not say which enemy scripts it was recorded with (an older replay); {differ} \
                 if they were not these"
            )],
            (a, b) if a == b => Vec::new(),
            (RecordedScripts::Builtin, _) => {
                vec![format!(
                    "warning: {file} was recorded with the built-in enemy brains, and plays with scripts; {differ}"
                )]
            }
            (_, RecordedScripts::Builtin) => {
                vec![format!(
                    "warning: {file} was recorded with enemy scripts, and plays with the built-in brains; {differ}"
                )]
            }
            (RecordedScripts::Kinds(then), RecordedScripts::Kinds(now)) => {
                let mut out = Vec::new();
                let kinds: std::collections::BTreeSet<&String> = then.keys().chain(now.keys()).collect();
                for k in kinds {
                    let list = || {
                        let f = files(k);
                        if f.is_empty() {
                            "no files".to_string()
                        } else {
                            f.join(", ")
                        }
                    };
                    match (then.get(k), now.get(k)) {
                        (Some(a), Some(b)) if a != b => out.push(format!(
                            "warning: {file}: the {k} scripts differ from the recording's (recorded {a:016x}, now \
                             {b:016x} from {})",
                            list()
                        )),
                        (Some(a), None) => out
                            .push(format!("warning: {file}: recorded with {k} scripts ({a:016x}); there are none now")),
                        (None, Some(b)) => out.push(format!(
                            "warning: {file}: the {k} scripts ({b:016x} from {}) were not in the recording",
                            list()
                        )),
                        _ => {}
                    }
                }
                if !out.is_empty() {
                    out.push(format!("warning: {file} plays on with these scripts; {differ}"));
                }
                out
            }
            (RecordedScripts::Kinds(_), RecordedScripts::Unknown) => Vec::new(),
        }
    }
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
        if let Some(scene) = &self.scene {
            let _ = writeln!(s, "scene {scene}");
        }
        if self.at_checkpoint {
            s.push_str("start checkpoint\n");
        }
        match &self.scripts {
            RecordedScripts::Unknown => {}
            RecordedScripts::Builtin => s.push_str("scripts builtin\n"),
            RecordedScripts::Kinds(k) if k.is_empty() => s.push_str("scripts none\n"),
            RecordedScripts::Kinds(k) => {
                for (kind, hash) in k {
                    let _ = writeln!(s, "scripts {kind} {hash:016x}");
                }
            }
        }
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
                        let since: Vec<String> = SIM_CHANGES
                            .iter()
                            .filter(|(k, _)| *k > v && *k <= SIM_VERSION)
                            .map(|(k, what)| format!("{k}: {what}"))
                            .collect();
                        let why = if since.is_empty() {
                            String::new()
                        } else {
                            format!(" (since then: {})", since.join("; "))
                        };
                        return Err(err(
                            n,
                            format!(
                                "recorded with simulation version {v}; this build plays version {SIM_VERSION}{why}, so it would play a different game: record it again"
                            ),
                        ));
                    }
                }
                "seed" if f.len() == 2 => {
                    r.seed =
                        f[1].parse().map_err(|_| err(n, format!("seed '{}' is not a whole number", excerpt(f[1]))))?
                }
                "start" if f.len() == 2 => {
                    if f[1] != "checkpoint" {
                        return Err(err(n, format!("start '{}': the only start is 'checkpoint'", excerpt(f[1]))));
                    }
                    r.at_checkpoint = true;
                }
                "scene" if f.len() == 2 => {
                    if !scene_name_ok(f[1]) {
                        return Err(err(
                            n,
                            format!(
                                "scene '{}' must be a scene file's name in assets/scenes (letters, digits, _ - ., ending .toml)",
                                excerpt(f[1])
                            ),
                        ));
                    }
                    r.scene = Some(f[1].to_string());
                }
                "scripts" if f.len() == 2 || f.len() == 3 => {
                    r.scripts = scripts_line(&r.scripts, &f[1..]).map_err(|m| err(n, m))?;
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
                            .ok_or_else(|| err(n, format!("unknown button '{c}' (known: R D A H P C B L T)")))?;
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

/// `scripts` after the lines before (`before`): `builtin`, `none` or `KIND HASH`.
fn scripts_line(before: &RecordedScripts, words: &[&str]) -> Result<RecordedScripts, String> {
    let mixed = || "scripts: builtin, none and kind lines do not mix".to_string();
    match (words, before) {
        (["builtin"], RecordedScripts::Unknown) => Ok(RecordedScripts::Builtin),
        (["none"], RecordedScripts::Unknown) => Ok(RecordedScripts::Kinds(BTreeMap::new())),
        ([w], _) if *w == "builtin" || *w == "none" => Err(mixed()),
        ([w], _) => Err(format!("scripts '{}': expected builtin, none or KIND HASH", excerpt(w))),
        ([kind, hash], RecordedScripts::Unknown | RecordedScripts::Kinds(_)) => {
            let mut kinds = match before {
                RecordedScripts::Kinds(k) if k.is_empty() => return Err(mixed()),
                RecordedScripts::Kinds(k) => k.clone(),
                _ => BTreeMap::new(),
            };
            let name_ok = kind.len() <= MAX_KIND_NAME
                && kind.bytes().all(|b| b.is_ascii_alphanumeric() || matches!(b, b'_' | b'-' | b'.' | b'%'));
            if !name_ok {
                return Err(format!(
                    "scripts: '{}' is not a kind name (letters, digits, _ - . and %XX, at most {MAX_KIND_NAME})",
                    excerpt(kind)
                ));
            }
            if hash.len() != 16 || !hash.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(format!("scripts {kind}: '{}' is not a hash (16 hex digits)", excerpt(hash)));
            }
            let value = u64::from_str_radix(hash, 16).map_err(|e| format!("scripts {kind}: {e}"))?;
            if kinds.len() >= MAX_RECORDED_KINDS {
                return Err(format!("scripts: more than {MAX_RECORDED_KINDS} kinds"));
            }
            if kinds.insert(kind.to_string(), value).is_some() {
                return Err(format!("scripts: {kind} is named twice"));
            }
            Ok(RecordedScripts::Kinds(kinds))
        }
        _ => Err(mixed()),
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
    fn scripts_lines_round_trip_and_bad_ones_name_their_line() {
        let mut kinds = BTreeMap::new();
        kinds.insert("boss".to_string(), 0x0123_4567_89ab_cdef);
        kinds.insert(replay_kind_name("my ghoul"), u64::MAX);
        for scripts in
            [RecordedScripts::Builtin, RecordedScripts::Kinds(BTreeMap::new()), RecordedScripts::Kinds(kinds)]
        {
            let r = Replay { seed: 2, end: 5, scripts, ..Default::default() };
            assert_eq!(Replay::parse(&r.to_text(), "x").unwrap(), r, "{}", r.to_text());
        }
        assert_eq!(replay_kind_name("my ghoul"), "my%20ghoul");
        let bad = |lines: &str| Replay::parse(&format!("yamidama-replay 1\n{lines}\nend 5\n"), "x").unwrap_err();
        for (lines, line, what) in [
            ("scripts boss 0123", 2, "not a hash"),
            ("scripts boss 0123456789abcdeg", 2, "not a hash"),
            ("scripts boss 0123456789abcdef\nscripts boss 0123456789abcdef", 3, "named twice"),
            ("scripts builtin\nscripts boss 0123456789abcdef", 3, "do not mix"),
            ("scripts boss 0123456789abcdef\nscripts none", 3, "do not mix"),
            ("scripts b/o/ss 0123456789abcdef", 2, "not a kind name"),
            ("scripts whatever", 2, "expected builtin, none or KIND HASH"),
        ] {
            let e = bad(lines);
            assert_eq!(e.line, line, "{lines}: {e}");
            assert!(e.message.contains(what), "{lines}: {e}");
        }
        // A kind name of a megabyte is quoted in part; the kinds are bounded.
        let e = bad(&format!("scripts {} 0123456789abcdef", "k".repeat(1 << 20)));
        assert!(e.to_string().len() < 300, "{} bytes of error", e.to_string().len());
        let many: String = (0..=MAX_RECORDED_KINDS).map(|i| format!("scripts k{i} 0123456789abcdef\n")).collect();
        assert!(bad(many.trim_end()).message.contains("more than"));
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
        let i =
            InputFrame { movement: Vec2::new(f32::NAN, 5.0), look: Vec2::new(f32::INFINITY, -3.0), buttons: u16::MAX };
        let s = i.sanitized();
        assert_eq!(s.movement, Vec2::new(0.0, 1.0));
        assert_eq!(s.look, Vec2::new(0.0, -1.0));
        assert_eq!(s.buttons, 511, "only the buttons there are");
    }
}
