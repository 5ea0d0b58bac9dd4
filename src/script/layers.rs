//! Where the state scripts come from. A script root holds the game's own scripts,
//! `ROOT/ai/<kind>/<state>.lua`, and any number of mods, `ROOT/mods/<mod>/ai/<kind>/...`;
//! more mods may live anywhere and be stacked on the command line (`--scripts DIR`, in
//! order: `Sources`). Each of these is a *layer*: the root's own first, then the root's mods
//! in the order of their folder names, then the stacked mods in command-line order (at most
//! `MAX_MODS` mods in all). A layer's state file replaces the same kind's same state of the
//! layers before it; a state no layer has runs the built-in behaviour. Each layer runs in a
//! Lua state of its own (`sandbox.rs`). A mod carries a manifest, `mod.toml` (`Manifest`).

use std::path::{Path, PathBuf};

use super::{relative, ScriptError, MAX_STATE_FILES};

/// Mods one run may stack, a root's own and the command line's together.
pub const MAX_MODS: usize = 16;

/// The version of the script API this game offers (docs/modding.md, "Mods and their
/// manifest"). 1: states with enter and update; 2: exit, events, timelines, tags, memory,
/// attacks as data, kind settings; 3: sight, paths and steering, attack tokens, messages to
/// one enemy or a kind, spawning. A mod written for a newer API is not loaded.
pub const API_VERSION: u32 = 3;

/// What the game runs: a script root, and mods stacked over it in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Sources {
    pub root: PathBuf,
    pub mods: Vec<PathBuf>,
}

impl Sources {
    /// A root alone (with its own `mods/`).
    pub fn root(root: &Path) -> Sources {
        Sources { root: root.to_path_buf(), mods: Vec::new() }
    }

    /// The command line's `--scripts` folders: each folder with a `mod.toml` is a mod stacked
    /// over the shipped scripts (`default`); a folder without one is a whole script root that
    /// replaces them, and may only come first.
    pub fn from_folders(folders: &[PathBuf], default: &Path) -> Result<Sources, String> {
        let mut sources = Sources::root(default);
        for (i, f) in folders.iter().enumerate() {
            if f.join("mod.toml").is_file() {
                sources.mods.push(f.clone());
            } else if !f.join("ai").is_dir() {
                return Err(format!(
                    "--scripts {}: neither a mod (no mod.toml) nor a script root (no ai/ folder)",
                    f.display()
                ));
            } else if i == 0 {
                sources.root = f.clone();
            } else {
                return Err(format!(
                    "--scripts {}: a script root (it has no mod.toml) replaces the shipped scripts, so it can only \
                     come first; give a mod a mod.toml to stack it",
                    f.display()
                ));
            }
        }
        Ok(sources)
    }
}

/// A mod's `mod.toml`: who it is and which API it was written for.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub name: String,
    pub version: String,
    pub api_version: u32,
    #[serde(default)]
    pub description: String,
}

/// The largest `mod.toml` read.
const MAX_MANIFEST_BYTES: u64 = 16 << 10;

/// Reads and checks `dir/mod.toml`; a problem names the file and its line.
pub fn read_manifest(dir: &Path, shown: &str) -> Result<Manifest, ScriptError> {
    let path = dir.join("mod.toml");
    let err = |line: usize, message: String| ScriptError { path: format!("{shown}/mod.toml"), line, message };
    let text = crate::bounded_read::read_text(&path, MAX_MANIFEST_BYTES).map_err(|m| err(0, m))?;
    let m: Manifest = toml::from_str(&text).map_err(|e| {
        let line = e.span().map_or(0, |s| text[..s.start].matches('\n').count() + 1);
        err(line, e.message().to_string())
    })?;
    let line_of = |key: &str| text.lines().position(|l| l.trim_start().starts_with(key)).map_or(0, |i| i + 1);
    if m.name.trim().is_empty() || m.name.len() > 64 || m.version.is_empty() || m.version.len() > 32 {
        return Err(err(line_of("name"), "name (1 to 64 bytes) and version (1 to 32 bytes) are needed".into()));
    }
    if m.api_version == 0 || m.api_version > API_VERSION {
        return Err(err(
            line_of("api_version"),
            format!(
                "written for script API {}, and this game has API {API_VERSION}: not loaded (update the game, or the mod)",
                m.api_version
            ),
        ));
    }
    Ok(m)
}

/// One layer: the root's own scripts (`name` empty) or a mod (`name` = `mods/<mod>` for a
/// root's mod, the folder as given for a stacked one).
#[derive(Clone, Debug)]
pub struct Layer {
    pub name: String,
    /// The folder holding this layer's `ai/`.
    pub dir: PathBuf,
    /// A mod's manifest (None for the root's own scripts, or a mod without a readable one).
    pub manifest: Option<Manifest>,
    /// A stacked mod (from the command line) rather than one of the root's `mods/`.
    pub stacked: bool,
}

impl Layer {
    /// `what/` before a path inside the layer: empty for the root's own, `mods/<mod>/`.
    pub fn prefix(&self) -> String {
        if self.name.is_empty() {
            String::new()
        } else if self.stacked {
            // A stacked mod is named by its folder's name in replay hashes, wherever it lies.
            let folder = self.dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            format!("stacked/{folder}/")
        } else {
            format!("{}/", self.name)
        }
    }

    /// How the load report names it: `scripts (the root's own)`, `mods/x "X" 1.0 (API 2)`.
    pub fn describe(&self) -> String {
        match (&self.manifest, self.name.is_empty()) {
            (_, true) => format!("{} (the root's own scripts)", self.dir.display()),
            (Some(m), _) => format!("{} \"{}\" {} (API {})", self.name, m.name, m.version, m.api_version),
            (None, _) => format!("{} (no mod.toml)", self.name),
        }
    }
}

/// One state file: its layer (an index into the layers), kind, state and path, and `key`,
/// its path relative to the root with `/` between the parts (what replays hash).
#[derive(Clone, Debug)]
pub struct StateFile {
    pub layer: usize,
    pub kind: String,
    pub state: String,
    pub path: PathBuf,
    pub key: String,
}

/// The layers of `sources`: the root's own, its mods by folder name, then the stacked mods.
/// Problems (too many mods, a mod without `ai/`, a bad manifest) are reported; such mods are
/// left out. A root's mod without a `mod.toml` is still loaded (as before manifests), and
/// `check-scripts` reports the missing manifest.
pub fn layers(sources: &Sources) -> (Vec<Layer>, Vec<ScriptError>) {
    let root = &sources.root;
    let mut out = vec![Layer { name: String::new(), dir: root.to_path_buf(), manifest: None, stacked: false }];
    let mut problems = Vec::new();
    let mut candidates: Vec<(PathBuf, String, bool)> = Vec::new();
    if let Ok(entries) = std::fs::read_dir(root.join("mods")) {
        let mut dirs: Vec<PathBuf> = entries.flatten().map(|e| e.path()).filter(|p| p.is_dir()).collect();
        dirs.sort();
        for dir in dirs {
            let name =
                format!("mods/{}", dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());
            candidates.push((dir, name, false));
        }
    }
    for dir in &sources.mods {
        candidates.push((dir.clone(), dir.display().to_string(), true));
    }
    for (dir, name, stacked) in candidates {
        let shown = if stacked { name.clone() } else { relative(root, &dir) };
        if !dir.join("ai").is_dir() {
            problems.push(ScriptError {
                path: shown,
                line: 0,
                message: "a mod folder needs an ai/ folder (ai/<kind>/<state>.lua): not loaded".into(),
            });
            continue;
        }
        let manifest = if stacked || dir.join("mod.toml").exists() {
            match read_manifest(&dir, &shown) {
                Ok(m) => Some(m),
                Err(e) => {
                    problems.push(ScriptError { message: format!("{} - the mod is not loaded", e.message), ..e });
                    continue;
                }
            }
        } else {
            None
        };
        if out.len() > MAX_MODS {
            problems.push(ScriptError {
                path: shown,
                line: 0,
                message: format!("more than {MAX_MODS} mods: this one and the rest are not loaded"),
            });
            break;
        }
        out.push(Layer { name, dir, manifest, stacked });
    }
    (out, problems)
}

/// The kind folders of one layer (`ai/<kind>/`), sorted.
pub fn kind_dirs(layer: &Layer) -> std::io::Result<Vec<PathBuf>> {
    let mut dirs: Vec<PathBuf> =
        std::fs::read_dir(layer.dir.join("ai"))?.flatten().map(|e| e.path()).filter(|p| p.is_dir()).collect();
    dirs.sort();
    Ok(dirs)
}

fn name_of(p: &Path) -> String {
    p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// Every layer's state files, layer by layer, each kind's sorted; at most `MAX_STATE_FILES`
/// in all (the rest are reported and left out). A root without `ai/` is an error (it is not
/// a script root); a mod's unreadable folder is a problem.
pub fn state_files(root: &Path, layers: &[Layer]) -> Result<(Vec<StateFile>, Vec<ScriptError>), String> {
    let mut files = Vec::new();
    let mut problems = Vec::new();
    for (i, layer) in layers.iter().enumerate() {
        let kinds = match kind_dirs(layer) {
            Ok(k) => k,
            Err(e) if i == 0 => return Err(format!("{}: {e}", layer.dir.join("ai").display())),
            Err(e) => {
                problems.push(ScriptError { path: relative(root, &layer.dir), line: 0, message: e.to_string() });
                continue;
            }
        };
        for dir in kinds {
            let kind = name_of(&dir);
            let mut lua: Vec<PathBuf> =
                std::fs::read_dir(&dir).map(|d| d.flatten().map(|e| e.path()).collect()).unwrap_or_default();
            lua.retain(|f| f.extension().is_some_and(|e| e == "lua"));
            lua.sort();
            for path in lua {
                if files.len() >= MAX_STATE_FILES {
                    problems.push(ScriptError {
                        path: relative(root, &path),
                        line: 0,
                        message: format!(
                            "more than {MAX_STATE_FILES} state files (all layers together): this one and the rest are not loaded"
                        ),
                    });
                    return Ok((files, problems));
                }
                let file = name_of(&path);
                let state = path.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let key = format!("{}ai/{kind}/{file}", layer.prefix());
                files.push(StateFile { layer: i, kind: kind.clone(), state, path, key });
            }
        }
    }
    Ok((files, problems))
}
