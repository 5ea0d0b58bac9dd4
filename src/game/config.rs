//! The player's settings file (`settings.toml` in the user's config directory): resolution,
//! fullscreen, vsync, quality preset, volumes, difficulty, key and gamepad bindings. A
//! missing file means the defaults; a version 1 file (before the shield and the lock-on) is
//! migrated: its choices kept, the new actions bound to their default keys where those are
//! free; a corrupt or unknown one gives a warning and the defaults, and is kept aside as
//! `settings.toml.bad` (never overwritten silently). Best times live in a file of their own
//! (`save.rs`), so losing this one never loses them; both files are written by `write_toml`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub const CONFIG_VERSION: u32 = 2;
/// The difficulty presets: each but `normal` is a script layer (scripts/difficulty/NAME)
/// stacked over the shipped scripts.
pub const DIFFICULTIES: [&str; 3] = ["easy", "normal", "hard"];
pub const QUALITIES: [&str; 4] = ["low", "medium", "high", "ultra"];
pub const RESOLUTIONS: [(u32, u32); 5] = [(1280, 720), (1600, 900), (1920, 1080), (2560, 1440), (3840, 2160)];

/// The actions keys are bound to, in the settings menu's order, with their default keys
/// (winit's key names).
pub const ACTIONS: [(&str, &str); 16] = [
    ("move_forward", "KeyW"),
    ("move_back", "KeyS"),
    ("move_left", "KeyA"),
    ("move_right", "KeyD"),
    ("camera_left", "ArrowLeft"),
    ("camera_right", "ArrowRight"),
    ("camera_up", "ArrowUp"),
    ("camera_down", "ArrowDown"),
    ("roll", "KeyJ"),
    ("dash", "KeyK"),
    ("attack", "KeyL"),
    ("potion", "KeyE"),
    ("block", "KeyI"),
    ("lock_on", "KeyQ"),
    ("switch_target", "KeyR"),
    ("pause", "Escape"),
];

/// The actions a gamepad button does, with their default buttons (the window's names:
/// `Pad` and gilrs's button name). A stick moves and turns the camera; locked on, a flick
/// of the right stick switches targets too.
pub const PAD_ACTIONS: [(&str, &str); 8] = [
    ("roll", "PadSouth"),
    ("dash", "PadEast"),
    ("attack", "PadRightTrigger"),
    ("potion", "PadNorth"),
    ("block", "PadLeftTrigger"),
    ("lock_on", "PadRightThumb"),
    ("switch_target", "PadDPadRight"),
    ("pause", "PadStart"),
];

/// Keys a migrated file's new actions may take when their default key is already bound to
/// something else, in order.
const SPARE_KEYS: [&str; 6] = ["KeyU", "KeyO", "KeyY", "KeyH", "KeyN", "KeyM"];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub version: u32,
    pub width: u32,
    pub height: u32,
    pub fullscreen: bool,
    pub vsync: bool,
    pub quality: String,
    /// Volumes in [0, 1].
    pub master_volume: f32,
    pub music_volume: f32,
    pub effects_volume: f32,
    /// `easy`, `normal` or `hard` (DIFFICULTIES).
    #[serde(default = "normal")]
    pub difficulty: String,
    /// Action -> key name.
    pub bindings: BTreeMap<String, String>,
    /// Action -> gamepad button name (a file without them: the defaults, filled in on load).
    #[serde(default)]
    pub pad_bindings: BTreeMap<String, String>,
}

fn normal() -> String {
    "normal".into()
}

impl Default for Config {
    fn default() -> Self {
        Config {
            version: CONFIG_VERSION,
            width: 1280,
            height: 720,
            fullscreen: false,
            vsync: true,
            quality: "high".into(),
            master_volume: 0.8,
            music_volume: 0.6,
            effects_volume: 0.9,
            difficulty: "normal".into(),
            bindings: ACTIONS.iter().map(|(a, k)| (a.to_string(), k.to_string())).collect(),
            pad_bindings: PAD_ACTIONS.iter().map(|(a, k)| (a.to_string(), k.to_string())).collect(),
        }
    }
}

/// Where the settings live: `$YAMIDAMA_CONFIG_DIR`, else `$XDG_CONFIG_HOME/yamidama`, else
/// `~/.config/yamidama`.
pub fn default_path() -> PathBuf {
    let dir = std::env::var_os("YAMIDAMA_CONFIG_DIR").map(PathBuf::from).unwrap_or_else(|| {
        let base = std::env::var_os("XDG_CONFIG_HOME")
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".config")))
            .unwrap_or_else(|| PathBuf::from("."));
        base.join("yamidama")
    });
    dir.join("settings.toml")
}

/// The largest settings file read (a real one is under 1 KiB); a larger one, or one that is
/// not a regular file, gives the defaults and a warning.
pub const MAX_SETTINGS_BYTES: u64 = 1 << 20;

impl Config {
    /// Checks what a file could get wrong beyond its syntax.
    fn validate(&self) -> Result<(), String> {
        if self.version != CONFIG_VERSION {
            return Err(format!("version {} (this build reads version {CONFIG_VERSION})", self.version));
        }
        if !(320..=16384).contains(&self.width) || !(200..=16384).contains(&self.height) {
            return Err(format!("resolution {}x{} is out of range", self.width, self.height));
        }
        if !QUALITIES.contains(&self.quality.as_str()) {
            return Err(format!("quality '{}' (expected one of {})", self.quality, QUALITIES.join(", ")));
        }
        for (name, v) in
            [("master", self.master_volume), ("music", self.music_volume), ("effects", self.effects_volume)]
        {
            if !(0.0..=1.0).contains(&v) {
                return Err(format!("{name}_volume {v} is not in [0, 1]"));
            }
        }
        if !DIFFICULTIES.contains(&self.difficulty.as_str()) {
            return Err(format!("difficulty '{}' (expected one of {})", self.difficulty, DIFFICULTIES.join(", ")));
        }
        for (action, key) in &self.bindings {
            if !ACTIONS.iter().any(|(a, _)| a == action) {
                return Err(format!("unknown action '{action}' in bindings"));
            }
            if key.is_empty() || key.len() > 32 || !key.chars().all(|c| c.is_ascii_alphanumeric()) {
                return Err(format!("binding {action} = '{key}' is not a key name"));
            }
        }
        for (action, button) in &self.pad_bindings {
            if !PAD_ACTIONS.iter().any(|(a, _)| a == action) {
                return Err(format!("unknown action '{action}' in pad_bindings"));
            }
            let ok =
                button.starts_with("Pad") && button.len() <= 32 && button.chars().all(|c| c.is_ascii_alphanumeric());
            if !ok {
                return Err(format!("pad binding {action} = '{button}' is not a gamepad button name"));
            }
        }
        Ok(())
    }

    /// Loads `path` (a regular file of at most `MAX_SETTINGS_BYTES`): the defaults when it does not exist; on a bad file, the defaults and a
    /// warning, with the file moved aside (`.bad`, `.bad.1`, ...).
    pub fn load(path: &Path) -> (Config, Option<String>) {
        if std::fs::symlink_metadata(path).is_err() {
            return (Config::default(), None);
        }
        let text = match crate::bounded_read::read_text(path, MAX_SETTINGS_BYTES) {
            Ok(t) => t,
            Err(e) => return (Config::default(), Some(format!("{}: {e}; using defaults", path.display()))),
        };
        let (text, migrated) = match migrate(&text) {
            Some(t) => (t, true),
            None => (text, false),
        };
        let parsed = toml::from_str::<Config>(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start].lines().count().max(1));
            match line {
                Some(l) => format!("line {l}: {}", e.message()),
                None => e.message().to_string(),
            }
        });
        let problem = match parsed {
            Ok(c) => match c.validate() {
                Ok(()) => {
                    let mut c = c;
                    // Actions the file does not bind keep their default keys.
                    for (a, k) in ACTIONS {
                        c.bindings.entry(a.to_string()).or_insert_with(|| k.to_string());
                    }
                    for (a, k) in PAD_ACTIONS {
                        c.pad_bindings.entry(a.to_string()).or_insert_with(|| k.to_string());
                    }
                    if migrated {
                        // The older file stays beside the new one.
                        let old = path.with_extension("toml.v1");
                        let kept = std::fs::copy(path, &old).is_ok() && c.save(path).is_ok();
                        let note = if kept {
                            format!("{}: migrated from version 1 (the old file is {})", path.display(), old.display())
                        } else {
                            format!("{}: read as version 1; could not write it back as version 2", path.display())
                        };
                        log::info!("{note}");
                    }
                    return (c, None);
                }
                Err(m) => m,
            },
            Err(m) => m,
        };
        let aside = keep_aside(path);
        let kept = match &aside {
            Some(p) => format!("the file was kept as {}", p.display()),
            None => "the file could not be moved aside and was left as it is".into(),
        };
        (Config::default(), Some(format!("{}: {problem}; using the defaults ({kept})", path.display())))
    }

    /// Loads `path` for a quick look (the window's size before the game starts): a bad file
    /// gives the defaults and is left alone; `load` deals with it when the game starts.
    pub fn load_quiet(path: &Path) -> (Config, bool) {
        match crate::bounded_read::read_text(path, MAX_SETTINGS_BYTES)
            .ok()
            .map(|t| migrate(&t).unwrap_or(t))
            .and_then(|t| toml::from_str::<Config>(&t).ok())
        {
            Some(c) if c.validate().is_ok() => (c, true),
            _ => (Config::default(), false),
        }
    }

    /// Writes the settings (to a temporary file first, so a crash never leaves half a file).
    pub fn save(&self, path: &Path) -> std::io::Result<()> {
        write_toml(path, "YAMIDAMA settings (written by the game's settings menu)", self)
    }

    /// The gamepad button bound to `action` ("" when none).
    pub fn pad_of(&self, action: &str) -> &str {
        self.pad_bindings.get(action).map(String::as_str).unwrap_or("")
    }

    pub fn key_of(&self, action: &str) -> &str {
        self.bindings.get(action).map(String::as_str).unwrap_or("")
    }

    /// The actions bound to the key named `key`.
    pub fn actions_of<'a>(&'a self, key: &'a str) -> impl Iterator<Item = &'a str> + 'a {
        self.bindings.iter().filter(move |(_, k)| k.as_str() == key).map(|(a, _)| a.as_str())
    }
}

/// A version 1 file as version 2: its own choices kept, `normal` difficulty, and the actions
/// added since (block, lock on, switch target) on their default keys, or on a spare key when
/// the file bound that key to something else. None for anything but a version 1 file.
fn migrate(text: &str) -> Option<String> {
    let mut table: toml::Table = toml::from_str(text).ok()?;
    if table.get("version")?.as_integer()? != 1 {
        return None;
    }
    table.insert("version".into(), toml::Value::Integer(CONFIG_VERSION as i64));
    table.entry("difficulty").or_insert_with(|| toml::Value::String("normal".into()));
    let bindings = table.entry("bindings").or_insert_with(|| toml::Value::Table(toml::Table::new()));
    let toml::Value::Table(b) = bindings else { return None };
    for (action, key) in ACTIONS.iter().filter(|(a, _)| ["block", "lock_on", "switch_target"].contains(a)) {
        if b.contains_key(*action) {
            continue;
        }
        let taken = |k: &str| b.values().any(|v| v.as_str() == Some(k));
        let free = std::iter::once(*key).chain(SPARE_KEYS).find(|k| !taken(k));
        if let Some(k) = free {
            b.insert(action.to_string(), toml::Value::String(k.to_string()));
        }
    }
    toml::to_string(&table).ok()
}

fn keep_aside(path: &Path) -> Option<PathBuf> {
    for n in 0..100 {
        let name = if n == 0 { "toml.bad".to_string() } else { format!("toml.bad.{n}") };
        let aside = path.with_extension(name);
        if !aside.exists() {
            return std::fs::rename(path, &aside).ok().map(|_| aside);
        }
    }
    None
}

/// Writes `value` to `path` as TOML under a `# header` line: to a temporary file first, then
/// renamed over the old one, so a crash never leaves half a file (the save, the settings).
pub(crate) fn write_toml<T: Serialize>(path: &Path, header: &str, value: &T) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let text = toml::to_string(value).map_err(std::io::Error::other)?;
    let tmp = path.with_extension("toml.tmp");
    std::fs::write(&tmp, format!("# {header}\n{text}"))?;
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("yamidama-config-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn settings_round_trip() {
        let p = dir("round").join("settings.toml");
        let mut c = Config { quality: "low".into(), fullscreen: true, music_volume: 0.25, ..Default::default() };
        c.bindings.insert("attack".into(), "KeyF".into());
        c.save(&p).unwrap();
        let (back, warning) = Config::load(&p);
        assert_eq!(warning, None);
        assert_eq!(back, c);
        assert_eq!(back.actions_of("KeyF").collect::<Vec<_>>(), vec!["attack"]);
    }

    #[test]
    fn a_missing_file_is_the_defaults_without_a_warning() {
        let p = dir("missing").join("settings.toml");
        assert_eq!(Config::load(&p), (Config::default(), None));
    }

    #[test]
    fn corrupt_and_old_files_give_defaults_and_are_kept_aside() {
        let d = dir("corrupt");
        let p = d.join("settings.toml");
        for (bad, expect) in [
            ("this is = = not toml", "line 1"),
            ("version = 0\n", "missing field"),
            ("version = 7\nwidth = 1280\nheight = 720\nfullscreen = false\nvsync = true\nquality = \"high\"\nmaster_volume = 1.0\nmusic_volume = 1.0\neffects_volume = 1.0\n[bindings]\n", "version 7"),
            ("version = 1\nwidth = 1280\nheight = 720\nfullscreen = false\nvsync = true\nquality = \"epic\"\nmaster_volume = 1.0\nmusic_volume = 1.0\neffects_volume = 1.0\n[bindings]\n", "quality 'epic'"),
        ] {
            std::fs::write(&p, bad).unwrap();
            let (c, warning) = Config::load(&p);
            let w = warning.expect("a warning");
            assert_eq!(c, Config::default());
            assert!(w.contains(expect) && w.contains("kept as"), "{w}");
            assert!(!p.exists(), "the bad file was moved, not overwritten");
        }
        // Every bad file is still there, side by side.
        let kept: Vec<_> = std::fs::read_dir(&d).unwrap().filter_map(|e| e.ok()).collect();
        assert_eq!(kept.len(), 4);
        assert!(std::fs::read_to_string(d.join("settings.toml.bad")).unwrap().contains("not toml"));
    }

    #[test]
    fn a_version_1_file_migrates_keeping_its_choices_and_binding_the_new_actions_where_free() {
        let d = dir("migrate");
        let p = d.join("settings.toml");
        // The player had put the potion on I (block's default) and attack on F.
        let v1 = "version = 1\nwidth = 1600\nheight = 900\nfullscreen = true\nvsync = false\nquality = \"low\"\nmaster_volume = 0.5\nmusic_volume = 0.2\neffects_volume = 0.7\n[bindings]\npotion = \"KeyI\"\nattack = \"KeyF\"\n";
        std::fs::write(&p, v1).unwrap();
        let (c, warning) = Config::load(&p);
        assert_eq!(warning, None, "a migration is not a problem");
        assert_eq!(
            (c.width, c.height, c.fullscreen, c.quality.as_str(), c.music_volume),
            (1600, 900, true, "low", 0.2)
        );
        assert_eq!((c.key_of("potion"), c.key_of("attack")), ("KeyI", "KeyF"));
        assert_eq!(c.key_of("block"), "KeyU", "block's default key was the potion's: a spare one");
        assert_eq!((c.key_of("lock_on"), c.key_of("switch_target")), ("KeyQ", "KeyR"));
        assert_eq!((c.pad_of("block"), c.difficulty.as_str()), ("PadLeftTrigger", "normal"));
        // Written back as version 2, the old file kept beside it.
        assert!(std::fs::read_to_string(&p).unwrap().contains("version = 2"));
        assert_eq!(std::fs::read_to_string(d.join("settings.toml.v1")).unwrap(), v1);
        assert_eq!(Config::load(&p), (c, None));
    }

    #[test]
    fn bad_difficulties_and_pad_bindings_are_named() {
        let d = dir("pad");
        let p = d.join("settings.toml");
        let mut c = Config::default();
        c.pad_bindings.insert("block".into(), "KeyZ".into());
        c.save(&p).unwrap();
        assert!(Config::load(&p).1.unwrap().contains("pad binding block = 'KeyZ'"));
        let c = Config { difficulty: "nightmare".into(), ..Default::default() };
        c.save(&p).unwrap();
        assert!(Config::load(&p).1.unwrap().contains("difficulty 'nightmare'"));
    }
}
