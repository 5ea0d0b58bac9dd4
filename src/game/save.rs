//! The player's save file (`save.toml` beside the settings): the best time of a won game at
//! each difficulty. A file of its own, so a corrupt or reset settings file never loses it; a
//! corrupt save gives an empty one and is kept aside (`save.toml.bad`), never overwritten.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub const FILE_NAME: &str = "save.toml";
const SAVE_VERSION: u32 = 1;
/// A real save is a few lines.
const MAX_SAVE_BYTES: u64 = 64 << 10;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Save {
    pub version: u32,
    /// Difficulty -> seconds of the fastest victory.
    pub best_seconds: BTreeMap<String, f32>,
}

impl Default for Save {
    fn default() -> Save {
        Save { version: SAVE_VERSION, best_seconds: BTreeMap::new() }
    }
}

impl Save {
    /// Loads `path`: empty when missing; on a bad file, empty and a message, the file moved
    /// aside.
    pub fn load(path: &Path) -> (Save, Option<String>) {
        if std::fs::symlink_metadata(path).is_err() {
            return (Save::default(), None);
        }
        let problem = match crate::bounded_read::read_text(path, MAX_SAVE_BYTES) {
            Err(e) => e.to_string(),
            Ok(text) => match toml::from_str::<Save>(&text) {
                Ok(s) if s.version != SAVE_VERSION => {
                    format!("version {} (this build reads {SAVE_VERSION})", s.version)
                }
                Ok(s) => match s.best_seconds.iter().find(|(d, t)| {
                    !(crate::game::config::DIFFICULTIES.contains(&d.as_str()) && t.is_finite() && **t > 0.0)
                }) {
                    Some((d, t)) => format!("best time {t} for '{d}' is not a time of a known difficulty"),
                    None => return (s, None),
                },
                Err(e) => e.message().to_string(),
            },
        };
        let aside = path.with_extension("toml.bad");
        let kept = std::fs::rename(path, &aside).is_ok();
        let note = if kept { format!("kept as {}", aside.display()) } else { "left as it is".into() };
        (Save::default(), Some(format!("{}: {problem}; best times start afresh (the file was {note})", path.display())))
    }

    /// Keeps `seconds` as the best at `difficulty` if it is; returns whether it was.
    pub fn record(&mut self, difficulty: &str, seconds: f32) -> bool {
        if !seconds.is_finite() || seconds <= 0.0 {
            return false;
        }
        let best = self.best_seconds.get(difficulty).copied().unwrap_or(f32::INFINITY);
        if seconds < best {
            self.best_seconds.insert(difficulty.to_string(), seconds);
        }
        seconds < best
    }

    /// Writes the file (a temporary one first, so a crash never leaves half a file).
    pub fn store(&self, path: &Path) -> std::io::Result<()> {
        super::config::write_toml(path, "YAMIDAMA: best times (written by the game)", self)
    }
}

/// The script layer of `difficulty` under `root` (`root/difficulty/NAME`), if it has one
/// (normal has none: the shipped scripts are normal).
pub fn difficulty_layer(root: &Path, difficulty: &str) -> Option<PathBuf> {
    let dir = root.join("difficulty").join(difficulty);
    (difficulty != "normal" && crate::game::config::DIFFICULTIES.contains(&difficulty) && dir.is_dir()).then_some(dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_times_survive_a_corrupt_settings_file_and_a_corrupt_save_is_kept_aside() {
        let d = std::env::temp_dir().join(format!("yamidama-save-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join(FILE_NAME);
        let mut s = Save::default();
        assert!(s.record("normal", 230.0) && !s.record("normal", 260.0) && s.record("normal", 210.5));
        assert!(s.record("hard", 300.0) && !s.record("hard", f32::NAN));
        s.store(&p).unwrap();
        // The settings beside it go bad and are reset: the best times stay.
        std::fs::write(d.join("settings.toml"), "garbage = = =").unwrap();
        let _ = crate::game::config::Config::load(&d.join("settings.toml"));
        assert_eq!(Save::load(&p), (s.clone(), None));
        assert_eq!(s.best_seconds["normal"], 210.5);
        // A corrupt save: empty, named, moved aside.
        std::fs::write(&p, "version = 1\n[best_seconds]\nnormal = -3.0\n").unwrap();
        let (empty, problem) = Save::load(&p);
        assert_eq!(empty, Save::default());
        assert!(problem.unwrap().contains("not a time"), "named");
        assert!(d.join("save.toml.bad").exists() && !p.exists());
    }

    #[test]
    fn only_the_presets_other_than_normal_are_layers() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts");
        assert!(difficulty_layer(&root, "normal").is_none());
        assert!(difficulty_layer(&root, "hard").is_some() && difficulty_layer(&root, "easy").is_some());
        assert!(difficulty_layer(&root, "../../etc").is_none());
    }
}
