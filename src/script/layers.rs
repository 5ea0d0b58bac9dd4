//! Where the state scripts come from. A script root holds the game's own scripts,
//! `ROOT/ai/<kind>/<state>.lua`, and any number of mods (at most `MAX_MODS`),
//! `ROOT/mods/<mod>/ai/<kind>/<state>.lua`. Each of these is a *layer*: the root's own first,
//! then the mods in the order of their folder names. A layer's state file replaces the same
//! kind's same state of the layers before it; a state no layer has runs the built-in
//! behaviour. Each layer runs in a Lua state of its own (`sandbox.rs`).

use std::path::{Path, PathBuf};

use super::{relative, ScriptError, MAX_STATE_FILES};

/// Mods one root may hold.
pub const MAX_MODS: usize = 16;

/// One layer: the root's own scripts (`name` empty) or a mod (`name` = `mods/<mod>`).
#[derive(Clone, Debug)]
pub struct Layer {
    pub name: String,
    /// The folder holding this layer's `ai/`.
    pub dir: PathBuf,
}

impl Layer {
    /// `what/` before a path inside the layer: empty for the root's own, `mods/<mod>/`.
    pub fn prefix(&self) -> String {
        if self.name.is_empty() {
            String::new()
        } else {
            format!("{}/", self.name)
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

/// The root's layers: its own, then its mods by folder name. Problems (too many mods, a mod
/// without `ai/`) are reported; such mods are left out.
pub fn layers(root: &Path) -> (Vec<Layer>, Vec<ScriptError>) {
    let mut out = vec![Layer { name: String::new(), dir: root.to_path_buf() }];
    let mut problems = Vec::new();
    let mods = root.join("mods");
    let Ok(entries) = std::fs::read_dir(&mods) else { return (out, problems) };
    let mut dirs: Vec<PathBuf> = entries.flatten().map(|e| e.path()).filter(|p| p.is_dir()).collect();
    dirs.sort();
    for dir in dirs {
        let name = format!("mods/{}", dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default());
        if !dir.join("ai").is_dir() {
            problems.push(ScriptError {
                path: relative(root, &dir),
                line: 0,
                message: "a mod folder needs an ai/ folder (ai/<kind>/<state>.lua): not loaded".into(),
            });
            continue;
        }
        if out.len() > MAX_MODS {
            problems.push(ScriptError {
                path: relative(root, &dir),
                line: 0,
                message: format!("more than {MAX_MODS} mods: this one and the rest are not loaded"),
            });
            break;
        }
        out.push(Layer { name, dir });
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
