//! Loading the state files: each compiled in its layer's Lua state, in its kind's
//! environment, checked (an `update`, only known functions, its tags and timeline), and kept
//! over the layer below's; the kinds' data files fingerprinted for replays; the load order and
//! the conflicts between mods reported.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::SystemTime;

use mlua::{Lua, RegistryKey, Table, Value};

use super::errors::parse_error;
use super::layers::{self, Layer, StateFile};
use super::{fingerprint, kinds, relative, Runtime, ScriptError, StateScript};
use super::{MAX_KIND_FILE_BYTES, MAX_SCRIPT_BYTES};
use crate::game::enemy::MAX_TAGS;
use crate::game::hash::content_hash;
use crate::game::names::try_intern;

/// The functions a state table may have; `check-scripts` reports other `on_` names (typos).
pub const STATE_FUNCTIONS: &[(&str, &str, &str)] = &[
    ("update", "self: Enemy, dt: number", "every tick while the state runs (required)"),
    ("enter", "self: Enemy", "when the state starts (after the last state's exit)"),
    ("exit", "self: Enemy", "when the state ends, before the next one's enter; its set_state is ignored"),
    ("on_hit", "self: Enemy, attacker: string, damage: number", "a hit landed (before the engine's damage or death)"),
    ("on_animation_end", "self: Enemy, clip: string", "the one-shot clip playing has reached its end"),
    (
        "on_event",
        "self: Enemy, name: string, data: any, from: integer",
        "a timer ran out (data and from nil) or another enemy sent a message (from: its id)",
    ),
];

/// Entries one timeline may have, and the latest time one may name.
pub const MAX_TIMELINE: usize = 64;
pub const MAX_TIMELINE_SECONDS: f32 = 600.0;

impl Runtime {
    /// The load order (each layer, what it brings) and the conflicts: a state or data file
    /// that more than one mod ships (the later one wins).
    pub fn load_report(&self) -> Vec<String> {
        let mut out = vec!["script layers, lowest first (a later layer's file wins):".to_string()];
        for (i, l) in self.layers.iter().enumerate() {
            let states: Vec<String> = self
                .scripts
                .iter()
                .flat_map(|(kind, states)| {
                    states
                        .iter()
                        .filter(move |(_, v)| v.iter().any(|s| s.layer == i))
                        .map(move |(st, _)| format!("{kind}/{st}"))
                })
                .collect();
            let shown = if states.len() > 12 { format!("{} states", states.len()) } else { states.join(", ") };
            out.push(format!(
                "  {}. {}: {}",
                i + 1,
                l.layer.describe(),
                if shown.is_empty() { "no states".into() } else { shown }
            ));
        }
        for (kind, states) in &self.scripts {
            for (state, versions) in states {
                let mods: Vec<&str> =
                    versions.iter().filter(|s| s.layer > 0).map(|s| self.layers[s.layer].layer.name.as_str()).collect();
                if mods.len() > 1 {
                    out.push(format!(
                        "  conflict: {kind}/{state}.lua is shipped by {}; {} wins",
                        mods.join(" and "),
                        mods[mods.len() - 1]
                    ));
                }
            }
        }
        for (kind, files) in &self.files {
            for data in ["kind.toml", "attacks.toml"] {
                let mods: Vec<&String> = files
                    .keys()
                    .filter(|k| k.ends_with(&format!("ai/{kind}/{data}")) && !k.starts_with("ai/"))
                    .collect();
                if mods.len() > 1 {
                    out.push(format!(
                        "  merged: {kind}/{data} from {} (key by key, the later wins)",
                        mods.iter().map(|m| m.as_str()).collect::<Vec<_>>().join(" and ")
                    ));
                }
            }
        }
        out
    }

    /// Every state and data file of every layer now, with its modification time.
    pub(super) fn snapshot(&self) -> BTreeMap<PathBuf, Option<SystemTime>> {
        let layer_list: Vec<Layer> = self.layers.iter().map(|l| l.layer.clone()).collect();
        let mut paths: Vec<PathBuf> = layers::state_files(&self.root, &layer_list)
            .map(|(f, _)| f.into_iter().map(|f| f.path).collect())
            .unwrap_or_default();
        paths.extend(kinds::data_files(&layer_list));
        paths
            .into_iter()
            .map(|p| {
                let t = std::fs::metadata(&p).and_then(|m| m.modified()).ok();
                (p, t)
            })
            .collect()
    }

    /// Each kind's `kind.toml`s and `attacks.toml`s (every layer's) into `files`: they change
    /// the fight as much as the scripts do.
    pub(super) fn fingerprint_kind_files(&mut self) {
        for l in &self.layers {
            for dir in layers::kind_dirs(&l.layer).unwrap_or_default() {
                for data in ["kind.toml", "attacks.toml"] {
                    let path = dir.join(data);
                    if std::fs::symlink_metadata(&path).is_err() {
                        continue;
                    }
                    let kind = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                    let hash = crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES)
                        .map_or(fingerprint::UNREADABLE, |t| content_hash(t.as_bytes()));
                    let key = format!("{}ai/{kind}/{data}", l.layer.prefix());
                    self.keys.insert(path.clone(), (kind.clone(), key.clone()));
                    self.files.entry(kind).or_default().insert(key, hash);
                }
            }
            // The token budgets change the fight of every kind that takes turns.
            let path = l.layer.dir.join("ai").join(kinds::TOKENS_FILE);
            if std::fs::symlink_metadata(&path).is_ok() {
                let hash = crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES)
                    .map_or(fingerprint::UNREADABLE, |t| content_hash(t.as_bytes()));
                let key = format!("{}ai/{}", l.layer.prefix(), kinds::TOKENS_FILE);
                for (kind, data) in &self.kinds {
                    if data.token_pool.is_some() {
                        self.files.entry(kind.clone()).or_default().insert(key.clone(), hash);
                    }
                }
            }
        }
    }

    /// Compiles one state file in its layer's Lua state, into its kind's environment; on
    /// success it replaces that layer's previous version.
    pub(super) fn compile(&mut self, f: &StateFile) -> Result<(), ScriptError> {
        let name = relative(&self.root, &f.path);
        let read = crate::bounded_read::read_text(&f.path, MAX_SCRIPT_BYTES);
        let hash = read.as_ref().map_or(fingerprint::UNREADABLE, |t| content_hash(t.as_bytes()));
        self.files.entry(f.kind.clone()).or_default().insert(f.key.clone(), hash);
        self.keys.insert(f.path.clone(), (f.kind.clone(), f.key.clone()));
        let text = read.map_err(|message| ScriptError { path: name.clone(), line: 0, message })?;
        let internal = |e: mlua::Error| parse_error(&e.to_string(), &name);
        let layer = &mut self.layers[f.layer];
        let env = layer.env(&f.kind).map_err(internal)?;
        self.meter.begin();
        let value = layer
            .sandbox
            .lua
            .load(text.as_str())
            .set_name(format!("@{name}"))
            .set_mode(mlua::chunk::ChunkMode::Text)
            .set_environment(env)
            .eval::<Value>();
        self.meter.end();
        let table = match value {
            Ok(Value::Table(t)) => t,
            Ok(_) => {
                return Err(ScriptError {
                    path: name,
                    line: 0,
                    message: "the script must return a table with update(self, dt)".into(),
                })
            }
            Err(e) => return Err(parse_error(&e.to_string(), &name)),
        };
        if !matches!(table.get::<Value>("update"), Ok(Value::Function(_))) {
            return Err(ScriptError {
                path: name,
                line: 0,
                message: "the returned table has no update function".into(),
            });
        }
        let lua = &layer.sandbox.lua;
        let problem = |line: usize, message: String| ScriptError { path: name.clone(), line, message };
        for (func, ..) in STATE_FUNCTIONS {
            if !matches!(table.get::<Value>(*func), Ok(Value::Function(_) | Value::Nil)) {
                return Err(problem(0, format!("'{func}' in the returned table must be a function")));
            }
        }
        let tags = state_tags(&table).map_err(|m| problem(0, m))?;
        let timeline = state_timeline(lua, &table).map_err(|(line, m)| problem(line, m))?;
        let key = lua.create_registry_value(table).map_err(internal)?;
        let script =
            StateScript { layer: f.layer, table: key, path: f.path.clone(), failures: 0, tags: tags.into(), timeline };
        self.error_counts.remove(&name);
        let versions = self.scripts.entry(f.kind.clone()).or_default().entry(f.state.clone()).or_default();
        match versions.iter().position(|s| s.layer == f.layer) {
            Some(i) => {
                let old = std::mem::replace(&mut versions[i], script);
                let _ = lua.remove_registry_value(old.table);
                for (_, f) in old.timeline {
                    let _ = lua.remove_registry_value(f);
                }
            }
            None => {
                versions.push(script);
                versions.sort_by_key(|s| s.layer);
            }
        }
        Ok(())
    }
}

/// A state table's `tags`: a list of short strings (at most MAX_TAGS).
fn state_tags(table: &Table) -> Result<Vec<&'static str>, String> {
    let tags = match table.get::<Value>("tags") {
        Ok(Value::Nil) => return Ok(Vec::new()),
        Ok(Value::Table(t)) => t,
        _ => return Err("tags must be a list of names: tags = {\"busy\", \"attack\"}".into()),
    };
    let mut out = Vec::new();
    for v in tags.sequence_values::<Value>() {
        let Ok(Value::String(s)) = v else { return Err("tags must be a list of names (strings)".into()) };
        if out.len() >= MAX_TAGS {
            return Err(format!("more than {MAX_TAGS} tags"));
        }
        out.push(try_intern(&s.to_string_lossy()).map_err(|m| format!("tags: {m}"))?);
    }
    Ok(out)
}

/// A state table's `timeline`: `{ {seconds, function(self) ... end}, ... }`, sorted by time.
/// A problem comes with the line of the entry's function when known.
fn state_timeline(lua: &Lua, table: &Table) -> Result<Vec<(f32, RegistryKey)>, (usize, String)> {
    let entries = match table.get::<Value>("timeline") {
        Ok(Value::Nil) => return Ok(Vec::new()),
        Ok(Value::Table(t)) => t,
        _ => return Err((0, "timeline must be a list of {seconds, function(self) ... end}".into())),
    };
    let mut out: Vec<(f32, mlua::Function)> = Vec::new();
    for (i, v) in entries.sequence_values::<Value>().enumerate() {
        let bad = |line: usize| {
            (line, format!("timeline entry {}: must be {{seconds, function(self) ... end}} with seconds in [0, {MAX_TIMELINE_SECONDS}]", i + 1))
        };
        let Ok(Value::Table(entry)) = v else { return Err(bad(0)) };
        let f = match entry.raw_get::<Value>(2) {
            Ok(Value::Function(f)) => f,
            _ => return Err(bad(0)),
        };
        let line = f.info().line_defined.unwrap_or(0);
        let at = match entry.raw_get::<Value>(1) {
            Ok(Value::Integer(n)) => n as f32,
            Ok(Value::Number(x)) => x as f32,
            _ => return Err(bad(line)),
        };
        if !(at.is_finite() && (0.0..=MAX_TIMELINE_SECONDS).contains(&at)) {
            return Err(bad(line));
        }
        if out.len() >= MAX_TIMELINE {
            return Err((line, format!("more than {MAX_TIMELINE} timeline entries")));
        }
        out.push((at, f));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out.into_iter()
        .map(|(at, f)| lua.create_registry_value(f).map(|k| (at, k)).map_err(|e| (0, e.to_string())))
        .collect()
}
