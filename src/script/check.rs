//! `yamidama check-scripts`: everything loading reports (syntax errors, bad tables, bad
//! `kind.toml`, `attacks.toml` and `mod.toml`), and what a static read of the files can
//! find before a player does, each with `path:line`: calls the API does not have, a
//! `set_state` to a state the kind does not have, unknown clip, sound, attack and setting
//! names, a misspelt `on_` handler, a mod without a manifest, and states a kind needs but
//! lacks (`death`, its first state, `damage` for a kind that staggers).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::game::enemy::{built_in_states, Kind};

use super::layers::{self, Sources};
use super::{api::API, relative, Runtime, ScriptError, MAX_SCRIPT_BYTES, STATE_FUNCTIONS};

/// Checks the root `root` (with its own mods).
pub fn check(root: &Path) -> Vec<ScriptError> {
    check_stack(&Sources::root(root))
}

/// The string literal arguments of every `:method(` call in `code` (one line, comments cut).
fn literal_args<'a>(code: &'a str, method: &str) -> Vec<&'a str> {
    let pat = format!(":{method}(");
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(&pat) {
        let after = rest[i + pat.len()..].trim_start();
        if let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') {
            if let Some(end) = after[1..].find(q) {
                out.push(&after[1..1 + end]);
            }
        }
        rest = &rest[i + pat.len()..];
    }
    out
}

/// The clip names of a figure model (cached per figure), or None when it cannot be read.
fn figure_clips(figure: &str, cache: &mut BTreeMap<String, Option<BTreeSet<String>>>) -> Option<BTreeSet<String>> {
    cache
        .entry(figure.to_string())
        .or_insert_with(|| {
            let path = crate::game::level::models_dir().join(figure);
            crate::assets::gltf_scene::load_clips(&path).ok().map(|c| c.into_iter().map(|c| c.name).collect())
        })
        .clone()
}

/// Checks `sources` (a root and the mods stacked over it).
pub fn check_stack(sources: &Sources) -> Vec<ScriptError> {
    let root = &sources.root;
    let runtime = Runtime::load_stack(sources);
    let mut problems = match &runtime {
        Ok(r) => r.errors.clone(),
        Err(e) => return vec![ScriptError { path: root.display().to_string(), line: 0, message: e.clone() }],
    };
    let Ok(rt) = runtime else { return problems };
    let (layer_dirs, _) = layers::layers(sources);
    for l in layer_dirs.iter().skip(1).filter(|l| l.manifest.is_none()) {
        problems.push(ScriptError {
            path: relative(root, &l.dir),
            line: 0,
            message: format!(
                "no mod.toml: write one (name = \"...\", version = \"1.0\", api_version = {}) so players see what it is",
                layers::API_VERSION
            ),
        });
    }
    let files = layers::state_files(root, &layer_dirs).map(|(f, _)| f).unwrap_or_default();
    // kind -> every state some layer (or the built-in brains) has.
    let mut states: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        states.entry(f.kind.clone()).or_default().insert(f.state.clone());
    }
    // A kind folder with a kind.toml and no state files yet needs its states too.
    for l in &layer_dirs {
        for dir in layers::kind_dirs(l).unwrap_or_default() {
            if dir.join("kind.toml").is_file() {
                let kind = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                states.entry(kind).or_default();
            }
        }
    }
    for (kind, set) in states.iter_mut() {
        if let Some(k) = Kind::from_spawn(kind) {
            set.extend(built_in_states(k).iter().map(|s| s.to_string()));
        }
    }
    let mut clip_cache = BTreeMap::new();
    for f in &files {
        // Unreadable files were reported by `load` already.
        let Ok(text) = crate::bounded_read::read_text(&f.path, MAX_SCRIPT_BYTES) else { continue };
        let shown = relative(root, &f.path);
        let kind = Kind::from_spawn(&f.kind);
        let data = rt.kind_data(&f.kind);
        let clips = kind.and_then(|k| figure_clips(k.figure(), &mut clip_cache));
        let kind_states = states.get(&f.kind).cloned().unwrap_or_default();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("--").next().unwrap_or("");
            let mut report = |message: String| problems.push(ScriptError { path: shown.clone(), line: n + 1, message });
            for (prefix, table) in [("self:", "self"), ("game.", "game")] {
                let mut rest = code;
                while let Some(i) = rest.find(prefix) {
                    let after = &rest[i + prefix.len()..];
                    let name: String = after.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                    let boundary = i == 0 || !rest.as_bytes()[i - 1].is_ascii_alphanumeric();
                    if boundary && !name.is_empty() && !API.iter().any(|(t, n, ..)| *t == table && *n == name) {
                        report(format!("{table}{}{name} is not part of the API (see docs/modding.md)", &prefix[4..]));
                    }
                    rest = &after[name.len()..];
                }
            }
            for s in literal_args(code, "set_state") {
                if !kind_states.contains(s) {
                    report(format!(
                        "set_state(\"{s}\"): {} has no state '{s}' (its states: {})",
                        f.kind,
                        kind_states.iter().cloned().collect::<Vec<_>>().join(", ")
                    ));
                }
            }
            for s in literal_args(code, "sound") {
                if !crate::audio::SOUNDS.contains(&s) {
                    report(format!("sound(\"{s}\"): no such sound (the sounds: {})", crate::audio::SOUNDS.join(", ")));
                }
            }
            for a in literal_args(code, "attack") {
                if !data.attacks.contains_key(a) {
                    let known: Vec<&str> = data.attacks.keys().copied().collect();
                    report(format!(
                        "attack(\"{a}\"): {} has no attack '{a}' (its attacks.toml has: {})",
                        f.kind,
                        if known.is_empty() { "none".to_string() } else { known.join(", ") }
                    ));
                }
            }
            for a in literal_args(code, "setting") {
                if !data.settings.contains_key(a) {
                    report(format!("setting(\"{a}\"): {}'s kind.toml [settings] has no '{a}'", f.kind));
                }
            }
            if let Some(clips) = &clips {
                for c in literal_args(code, "play") {
                    if !clips.contains(c) {
                        report(format!(
                            "play(\"{c}\"): the figure has no clip '{c}' (its clips: {})",
                            clips.iter().cloned().collect::<Vec<_>>().join(", ")
                        ));
                    }
                }
            }
            // A handler whose name is not one the engine calls never runs: a typo.
            let t = code.trim_start();
            if let Some(name) = t
                .strip_prefix("on_")
                .map(|r| r.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).next().unwrap_or(""))
            {
                let full = format!("on_{name}");
                let is_field = t[full.len()..].trim_start().starts_with('=');
                if is_field && !STATE_FUNCTIONS.iter().any(|(n, ..)| *n == full) {
                    let known: Vec<&str> =
                        STATE_FUNCTIONS.iter().map(|(n, ..)| *n).filter(|n| n.starts_with("on_")).collect();
                    report(format!(
                        "'{full}' is not a handler the engine calls ({}), so it never runs",
                        known.join(", ")
                    ));
                }
            }
        }
    }
    // States a kind needs: the engine sends every kind to `death`, and a kind that staggers
    // to `damage`; its first state starts it. Built-in kinds have them all built in.
    for (kind, set) in &states {
        let Some(k) = Kind::from_spawn(kind) else { continue };
        if !built_in_states(k).is_empty() {
            continue;
        }
        let mut needed = vec![("death", "the engine sends it there at 0 HP"), (k.first_state(), "its first_state")];
        if k.staggers() {
            needed.push(("damage", "it staggers (staggers = true), so hits send it there"));
        }
        for (state, why) in needed {
            if !set.contains(state) {
                let at: PathBuf = layer_dirs.last().map(|l| l.dir.join("ai").join(kind)).unwrap_or_default();
                problems.push(ScriptError {
                    path: relative(root, &at.join("kind.toml")),
                    line: 0,
                    message: format!("{kind} has no '{state}' state ({state}.lua): {why}"),
                });
            }
        }
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn literal_arguments_are_found_with_either_quote() {
        let line = r#"self:set_state("move") if x then self:set_state('idle') end self:set_state(name)"#;
        assert_eq!(literal_args(line, "set_state"), vec!["move", "idle"]);
        assert!(literal_args("self:play( \"run\", true)", "play") == vec!["run"]);
    }
}
