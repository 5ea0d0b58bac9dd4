//! Enemy and boss AI as Lua state scripts (`scripts/ai/<kind>/<state>.lua`, and mods'
//! `scripts/mods/<mod>/ai/<kind>/<state>.lua` layered over them; Lua 5.4 through `mlua`),
//! sandboxed: only the table, string, math and utf8 libraries; no io, os, package, require,
//! debug, dofile, loadfile, string.dump or string.pack/unpack/packsize; `load` takes text
//! only; `math.random` is the game's seeded generator. Each layer (the root's own scripts,
//! each mod) runs in a Lua state of its own with its own memory cap, and each kind in an
//! environment of its own with read-only libraries (`sandbox.rs`), so no script can change
//! what another runs. A budget per call stops a runaway script within the frame, and a
//! tripped budget stays tripped for the rest of that call even under `pcall`. Errors name
//! `path:line`; the enemy drops to a safe state and the game goes on; a state script whose
//! calls keep failing is switched off until its file changes. See docs/modding.md.

pub mod api;
pub mod budget;
pub mod check;
pub mod fingerprint;
pub mod kinds;
pub mod layers;
pub mod pattern;
pub mod sandbox;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::SystemTime;

use mlua::{Lua, RegistryKey, Table, Value};

use crate::game::enemy::{
    fallback_enter, fallback_event, fallback_update, Brains, ClipLengths, Enemy, Kind, Senses, StateEvent, MAX_TAGS,
};
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;
use api::{CallData, EnemyCtx};
use budget::Meter;
pub use check::check;
use kinds::KindData;
use layers::{Layer, StateFile};
pub use layers::{Sources, API_VERSION};
use sandbox::Sandbox;

/// The largest state script read (the shipped ones are under 2 KiB); a larger file, or one
/// that is not a regular file, is reported with its path and not loaded.
pub const MAX_SCRIPT_BYTES: u64 = 1 << 20;
/// State files one root may hold, all layers and kinds together (the shipped scripts have 14).
pub const MAX_STATE_FILES: usize = 512;
/// The largest `kind.toml` read.
pub const MAX_KIND_FILE_BYTES: u64 = 64 << 10;
/// Bytes one layer's Lua state may hold (each layer has its own state: `layers.rs`).
pub const MEMORY_LIMIT: usize = 32 << 20;
pub use budget::{BYTES_PER_UNIT, CALL_BUDGET, MAX_CALL_DEPTH, MAX_RESULT, WATCHDOG};
/// Log lines (`print`, `game.log`) one call may write, and their length.
pub const LOG_LINES_PER_CALL: u32 = 4;
pub const LOG_LINE_BYTES: usize = 240;

/// A script problem: where, what, and the Lua traceback when there is one.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptError {
    pub path: String,
    pub line: usize,
    pub message: String,
}

impl std::fmt::Display for ScriptError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.path, self.line, self.message)
    }
}

/// `path:line: message` out of a Lua error's text: the first such prefix of its first line,
/// else (an error raised in a library function, without a position) the first line as the
/// message and the traceback's first script position; else the whole first line.
fn parse_error(text: &str, fallback_path: &str) -> ScriptError {
    let first = text.lines().next().unwrap_or("");
    fn position(line: &str) -> Option<(&str, String, usize)> {
        line.split_whitespace().find_map(|token| {
            let t = token.trim_end_matches(':');
            let (path, n) = t.rsplit_once(':')?;
            let n = n.parse().ok().filter(|_| path.ends_with(".lua"))?;
            Some((token, path.to_string(), n))
        })
    }
    if let Some((token, path, line)) = position(first) {
        let message = first.split_once(token).map(|(_, m)| m.trim()).unwrap_or(first).to_string();
        return ScriptError { path, line, message };
    }
    if let Some((_, path, line)) = text.lines().skip(1).find_map(position) {
        return ScriptError { path, line, message: first.trim().to_string() };
    }
    ScriptError { path: fallback_path.to_string(), line: 0, message: first.to_string() }
}

struct StateScript {
    /// The layer (an index into `Runtime::layers`) whose Lua state holds it.
    layer: usize,
    table: RegistryKey,
    path: PathBuf,
    /// Calls in a row that failed; at `MAX_FAILURES_IN_A_ROW` the script is switched off.
    failures: u32,
    /// The state's tags (`tags = {"busy"}`), and its timeline: actions at given seconds into
    /// the state (`timeline = {{0.45, function(self) ... end}}`), sorted by time.
    tags: Arc<[&'static str]>,
    timeline: Vec<(f32, RegistryKey)>,
}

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

/// Messages one script file logs before it is muted: a script that fails on every tick
/// (every enemy, every callback) says so a few times and once more that it is muted, then
/// its failures are only counted (`muted_errors`), until its file changes.
pub const MAX_LOGGED_ERRORS: u32 = 5;

/// What a call runs: one of the state's functions, or one of its timeline's actions.
#[derive(Clone, Copy)]
enum Callee<'a> {
    Update,
    Enter,
    Exit,
    Event(&'a StateEvent),
    Timeline(usize),
}

impl Callee<'_> {
    fn function(&self) -> &'static str {
        match self {
            Callee::Update => "update",
            Callee::Enter => "enter",
            Callee::Exit => "exit",
            Callee::Event(StateEvent::Hit { .. }) => "on_hit",
            Callee::Event(StateEvent::AnimationEnd { .. }) => "on_animation_end",
            Callee::Event(StateEvent::Event { .. }) => "on_event",
            Callee::Timeline(_) => "timeline",
        }
    }
}

/// Failed calls in a row after which a state script is switched off until its file changes:
/// each failed call may have spent a whole budget (or met the memory cap, which costs a full
/// collection), so a script that fails every tick would slow the game for as long as it runs.
/// A switched-off state holds its enemy still, as a failed call does.
pub const MAX_FAILURES_IN_A_ROW: u32 = 3;

/// One layer's Lua state and its kinds' environments.
struct LoadedLayer {
    layer: Layer,
    sandbox: Sandbox,
    /// kind -> its environment in this layer.
    envs: BTreeMap<String, Table>,
    /// Bytes the heap held after the last full collection (`collect_if_grown`).
    live_after_collect: usize,
}

impl LoadedLayer {
    fn env(&mut self, kind: &str) -> mlua::Result<Table> {
        if let Some(e) = self.envs.get(kind) {
            return Ok(e.clone());
        }
        let env = self.sandbox.environment()?;
        self.envs.insert(kind.to_string(), env.clone());
        Ok(env)
    }
}

pub struct Runtime {
    /// The root's own scripts, then each mod's (`layers.rs`), each in its own Lua state.
    layers: Vec<LoadedLayer>,
    root: PathBuf,
    sources: Sources,
    /// Each kind's attacks and settings (`kinds.rs`), merged over the layers.
    kinds: BTreeMap<String, KindData>,
    /// The attack-token pools' budgets (`ai/tokens.toml` of every layer).
    pub token_pools: BTreeMap<&'static str, u32>,
    /// Each kind's spawn slots, as loaded (a hot reload does not change them: the level's
    /// spare figures were made for these).
    pub spawn_slots: BTreeMap<String, u32>,
    /// Every script and data file seen, with its modification time, for hot reload (files
    /// that failed to compile included, so a fixed save is picked up).
    seen: BTreeMap<PathBuf, Option<SystemTime>>,
    /// Errors per file so far (for muting: `MAX_LOGGED_ERRORS`), and those left unshown.
    error_counts: BTreeMap<String, u32>,
    pub muted_errors: u64,
    /// Errors recorded so far, all of them (`errors` keeps the last 256): the screen shows a
    /// new error when this grows.
    pub errors_seen: u64,
    /// Every state and data file's kind and replay-hash key, by path (for hot reload).
    keys: BTreeMap<PathBuf, (String, String)>,
    /// The load order and the conflicts between layers, one line each (`load_report`).
    pub report: Vec<String>,
    /// kind -> state -> the scripts of the layers that have it, lowest layer first; the
    /// last one runs.
    scripts: BTreeMap<String, BTreeMap<String, Vec<StateScript>>>,
    /// kind -> the files its enemies run (root-relative path -> content hash), for replays.
    files: BTreeMap<String, BTreeMap<String, u64>>,
    meter: Arc<Meter>,
    /// Problems so far (compile errors, runtime errors, refused values), newest last.
    pub errors: Vec<ScriptError>,
    /// Microseconds of each script call (the most recent 100 000), for the perf figures.
    pub call_us: Vec<f32>,
    /// Full collections `collect_if_grown` has run.
    pub collections: u64,
}

/// Garbage the heap may hold beyond twice its live size before a full collection runs.
///
/// Why the game collects by itself: every call hands the script a fresh `self` handle (a
/// scoped userdata, so it cannot outlive its call), and mlua gives each one a finalizer.
/// Lua's incremental collector runs only a few pending finalizers per step, fewer than the
/// calls create, so finalized-but-unfreed handles piled up: with the shipped scripts the
/// heap grew by about 200 KiB a game-minute with 40 KiB live. An emergency collection at the
/// memory cap runs no finalizers at all, so after about an hour every call failed with "not
/// enough memory". Two full collections (the first runs the finalizers, the second frees
/// their objects) of such a heap take tens of microseconds and come every few game-minutes;
/// when they run depends only on byte counts, never on time, so replays stay the same.
pub const GC_SLACK: usize = 512 << 10;

/// One log line from a script (`print`, `game.log`): at most LOG_LINES_PER_CALL per call,
/// each cut to LOG_LINE_BYTES, so a chatty mod cannot fill the disk.
fn log_line(lua: &Lua, text: &str) {
    let Some(mut data) = lua.app_data_mut::<CallData>() else { return };
    data.log_lines += 1;
    let n = data.log_lines;
    drop(data);
    if n > LOG_LINES_PER_CALL {
        return;
    }
    let mut end = text.len().min(LOG_LINE_BYTES);
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let more = if n == LOG_LINES_PER_CALL { " (further lines of this call dropped)" } else { "" };
    log::info!("script {}: {}{more}", api::here(lua), &text[..end]);
}

/// `p` as errors name it: relative to the root's parent (`scripts/ai/boss/move.lua`).
fn relative(root: &Path, p: &Path) -> String {
    let base = root.parent().unwrap_or(root);
    p.strip_prefix(base).unwrap_or(p).display().to_string()
}

/// The problem a build without the fixed string-hash seed reports (see `sandbox.rs`).
fn seed_problem() -> ScriptError {
    ScriptError {
        path: "(the Lua library)".into(),
        line: 0,
        message: "built without the fixed string-hash seed (.cargo/config.toml's HOST_CFLAGS): pairs order over \
                  string keys changes between runs and replays of scripts that use it break; rebuild it with \
                  `cargo clean -p mlua-sys` (make test does this by itself)"
            .into(),
    }
}

impl Runtime {
    /// Loads every layer's state scripts of the root `root` (`layers.rs`: `root/ai/` and
    /// `root/mods/*/ai/`).
    pub fn load(root: &Path) -> Result<Runtime, String> {
        Runtime::load_stack(&Sources::root(root))
    }

    /// Loads every layer of `sources` (the root, its mods, the stacked mods): kinds, their
    /// data and their state scripts. Files that fail to compile are reported in `errors`;
    /// their state then runs the layer below's script, or the built-in state of that name.
    pub fn load_stack(sources: &Sources) -> Result<Runtime, String> {
        let root = &sources.root;
        let meter = Meter::new();
        let (layer_dirs, mut problems) = layers::layers(sources);
        let (files, file_problems) = layers::state_files(root, &layer_dirs)?;
        problems.extend(file_problems);
        let (kind_problems, spawn_slots) = kinds::register_kinds_and_slots(sources);
        problems.extend(kind_problems);
        let (kind_data, data_problems) = kinds::kind_data(root, &layer_dirs);
        problems.extend(data_problems);
        let (token_pools, _) = kinds::token_pools(root, &layer_dirs);
        if !sandbox::hash_seed_is_fixed() {
            log::error!("{}", seed_problem());
            problems.push(seed_problem());
        }
        let mut layers = Vec::new();
        for layer in layer_dirs {
            let sandbox = Sandbox::new(meter.clone()).map_err(|e| format!("starting Lua: {e}"))?;
            layers.push(LoadedLayer { layer, sandbox, envs: BTreeMap::new(), live_after_collect: 0 });
        }
        let mut r = Runtime {
            layers,
            root: root.to_path_buf(),
            sources: sources.clone(),
            kinds: kind_data,
            token_pools,
            spawn_slots,
            seen: BTreeMap::new(),
            error_counts: BTreeMap::new(),
            muted_errors: 0,
            errors_seen: 0,
            keys: BTreeMap::new(),
            report: Vec::new(),
            scripts: BTreeMap::new(),
            files: BTreeMap::new(),
            meter,
            errors: problems,
            call_us: Vec::new(),
            collections: 0,
        };
        r.fingerprint_kind_files();
        for f in &files {
            if let Err(e) = r.compile(f) {
                r.push_error(e);
            }
        }
        r.errors_seen = r.errors.len() as u64;
        r.seen = r.snapshot();
        r.report = r.load_report();
        for line in &r.report {
            log::info!("{line}");
        }
        Ok(r)
    }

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
    fn snapshot(&self) -> BTreeMap<PathBuf, Option<SystemTime>> {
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

    /// The data `kind`'s scripts see (attacks, settings); empty for an unknown kind.
    pub fn kind_data(&self, kind: &str) -> KindData {
        self.kinds.get(kind).cloned().unwrap_or_default()
    }

    /// Each kind's `kind.toml`s and `attacks.toml`s (every layer's) into `files`: they change
    /// the fight as much as the scripts do.
    fn fingerprint_kind_files(&mut self) {
        for l in &self.layers {
            for dir in layers::kind_dirs(&l.layer).unwrap_or_default() {
                for data in ["kind.toml", "attacks.toml"] {
                    let path = dir.join(data);
                    if std::fs::symlink_metadata(&path).is_err() {
                        continue;
                    }
                    let kind = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                    let hash = crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES)
                        .map_or(fingerprint::UNREADABLE, |t| fingerprint::content_hash(t.as_bytes()));
                    let key = format!("{}ai/{kind}/{data}", l.layer.prefix());
                    self.keys.insert(path.clone(), (kind.clone(), key.clone()));
                    self.files.entry(kind).or_default().insert(key, hash);
                }
            }
            // The token budgets change the fight of every kind that takes turns.
            let path = l.layer.dir.join("ai").join(kinds::TOKENS_FILE);
            if std::fs::symlink_metadata(&path).is_ok() {
                let hash = crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES)
                    .map_or(fingerprint::UNREADABLE, |t| fingerprint::content_hash(t.as_bytes()));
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
    fn compile(&mut self, f: &StateFile) -> Result<(), ScriptError> {
        let name = relative(&self.root, &f.path);
        let read = crate::bounded_read::read_text(&f.path, MAX_SCRIPT_BYTES);
        let hash = read.as_ref().map_or(fingerprint::UNREADABLE, |t| fingerprint::content_hash(t.as_bytes()));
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

    /// Runs `code` as one script call (the budget, the charged library, `math.random` seeded
    /// with `seed`) in an environment of the root's own layer kept for snippets, for tests
    /// and tools: its results as `type:value` text, comma-separated.
    pub fn run_snippet(&mut self, code: &str, seed: u64) -> Result<String, ScriptError> {
        let senses = Senses::default();
        let layer = &mut self.layers[0];
        // Not a folder name, so no kind shares it.
        let env = layer.env("/snippet").map_err(|e| parse_error(&e.to_string(), "snippet.lua"))?;
        let lua = &layer.sandbox.lua;
        lua.set_app_data(CallData {
            senses,
            rng: Rng::new(seed),
            log_lines: 0,
            world: Surroundings::default(),
            meter: self.meter.clone(),
        });
        self.meter.begin();
        let r = lua.load(code).set_name("@snippet.lua").set_environment(env).eval::<mlua::MultiValue>();
        self.meter.end();
        lua.remove_app_data::<CallData>();
        let values = r.map_err(|e| parse_error(&e.to_string(), "snippet.lua"))?;
        let text: Vec<String> = values
            .iter()
            .map(|v| match v {
                Value::String(s) => format!("string:{}", s.to_string_lossy()),
                Value::Integer(i) => format!("integer:{i}"),
                Value::Number(n) => format!("number:{n}"),
                Value::Boolean(b) => format!("boolean:{b}"),
                Value::Nil => "nil".to_string(),
                other => other.type_name().to_string(),
            })
            .collect();
        Ok(text.join(","))
    }

    /// Bytes all layers' heaps hold after a full collection (for the leak test).
    pub fn heap_after_gc(&self) -> usize {
        for l in &self.layers {
            let _ = l.sandbox.lua.gc_collect();
            let _ = l.sandbox.lua.gc_collect();
        }
        self.heap()
    }

    /// Bytes all layers' heaps hold now.
    pub fn heap(&self) -> usize {
        self.layers.iter().map(|l| l.sandbox.lua.used_memory()).sum()
    }

    /// Each layer's name (`""` for the root's own, `mods/<mod>`) and the bytes its heap
    /// holds now (each has its own `MEMORY_LIMIT`).
    pub fn layer_heaps(&self) -> Vec<(String, usize)> {
        self.layers.iter().map(|l| (l.layer.name.clone(), l.sandbox.lua.used_memory())).collect()
    }

    /// What each kind's enemies run, as a replay records it: kind -> hash of its files.
    pub fn recorded_scripts(&self) -> crate::game::input::RecordedScripts {
        crate::game::input::RecordedScripts::Kinds(
            self.files
                .iter()
                .map(|(kind, files)| (crate::game::input::replay_kind_name(kind), fingerprint::kind_hash(files)))
                .collect(),
        )
    }

    /// The files behind `kind`'s hash (root-relative paths), for messages.
    pub fn kind_files(&self, kind: &str) -> Vec<String> {
        let kind = self.files.keys().find(|k| crate::game::input::replay_kind_name(k) == kind);
        kind.and_then(|k| self.files.get(k)).map(|f| f.keys().cloned().collect()).unwrap_or_default()
    }

    /// A full collection of `layer`'s heap once it holds more than twice what was live after
    /// the last one plus `GC_SLACK` (see there). Runs between calls, outside every budget.
    fn collect_if_grown(&mut self, layer: usize) {
        let l = &mut self.layers[layer];
        let lua = &l.sandbox.lua;
        if lua.used_memory() > 2 * l.live_after_collect + GC_SLACK {
            // Twice: the first cycle runs the handles' finalizers, the second frees them.
            let _ = lua.gc_collect();
            let _ = lua.gc_collect();
            l.live_after_collect = lua.used_memory();
            self.collections += 1;
        }
    }

    /// How many times the wall-clock watchdog stopped a call.
    pub fn watchdog_fired(&self) -> u64 {
        self.meter.watchdog_fired.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Hot reload: compiles the state files that are new or changed since the last look
    /// (files that failed before included), drops the states whose file is gone (the layer
    /// below, or the built-in state, runs again), and reads the kinds' `kind.toml` and
    /// `attacks.toml` again when one changed. A script that fails to compile keeps its
    /// previous version running; the error is recorded. Returns how many files it took in.
    pub fn reload_changed(&mut self) -> usize {
        let now = self.snapshot();
        if now == self.seen {
            return 0;
        }
        let changed = |p: &PathBuf| self.seen.get(p) != now.get(p);
        let layer_list: Vec<Layer> = self.layers.iter().map(|l| l.layer.clone()).collect();
        let (files, _) = layers::state_files(&self.root, &layer_list).unwrap_or_default();
        let to_compile: Vec<StateFile> = files.into_iter().filter(|f| changed(&f.path)).collect();
        let gone: Vec<PathBuf> = self.seen.keys().filter(|p| !now.contains_key(*p)).cloned().collect();
        let data_changed = kinds::data_files(&layer_list).iter().any(&changed) || gone.iter().any(|p| !is_lua(p));
        let mut n = 0;
        if data_changed {
            for p in kinds::register_kinds(&self.sources) {
                log::error!("{p}");
                self.push_error(p);
            }
            let (pools, pool_problems) = kinds::token_pools(&self.root, &layer_list);
            if pool_problems.is_empty() {
                self.token_pools = pools;
            }
            let (data, problems) = kinds::kind_data(&self.root, &layer_list);
            // A kind whose files now have a problem keeps what it had; the others take the
            // new data.
            let failing: Vec<String> =
                data.keys().filter(|k| problems.iter().any(|p| kinds::is_about(p, k))).cloned().collect();
            for p in problems {
                log::error!("{p} (the kind's previous data keeps running)");
                self.push_error(p);
            }
            for (kind, d) in data {
                if !failing.contains(&kind) || !self.kinds.contains_key(&kind) {
                    self.kinds.insert(kind, d);
                }
            }
            self.files.retain(|_, files| {
                files.retain(|k, _| !k.ends_with(".toml"));
                true
            });
            self.fingerprint_kind_files();
            n += 1;
            log::info!("reloaded the kinds' kind.toml and attacks.toml");
        }
        for p in &gone {
            let mut removed = Vec::new();
            for states in self.scripts.values_mut() {
                for versions in states.values_mut() {
                    let (dropped, kept): (Vec<StateScript>, Vec<StateScript>) =
                        std::mem::take(versions).into_iter().partition(|s| &s.path == p);
                    *versions = kept;
                    removed.extend(dropped);
                }
                states.retain(|_, v| !v.is_empty());
            }
            for s in removed {
                let lua = &self.layers[s.layer].sandbox.lua;
                let _ = lua.remove_registry_value(s.table);
                for (_, f) in s.timeline {
                    let _ = lua.remove_registry_value(f);
                }
                n += 1;
                log::info!("{} is gone: its state falls back to the layer below", relative(&self.root, p));
            }
            if let Some((kind, key)) = self.keys.remove(p) {
                if let Some(files) = self.files.get_mut(&kind) {
                    files.remove(&key);
                }
            }
        }
        for f in to_compile {
            match self.compile(&f) {
                Ok(()) => {
                    n += 1;
                    log::info!("reloaded {}", relative(&self.root, &f.path));
                }
                Err(e) => {
                    log::error!("{e} (the previous version, if any, keeps running)");
                    self.push_error(e);
                }
            }
        }
        self.seen = now;
        self.report = self.load_report();
        n
    }

    /// Records a script error (bounded), logging it unless its file has said enough: after
    /// MAX_LOGGED_ERRORS from one file, one message says it is muted, and the rest are
    /// counted in `muted_errors`.
    fn record_error(&mut self, se: ScriptError, detail: &str) {
        let count = self.error_counts.entry(se.path.clone()).or_insert(0);
        *count += 1;
        let count = *count;
        if count > MAX_LOGGED_ERRORS + 1 {
            self.muted_errors += 1;
            return;
        }
        let se = if count == MAX_LOGGED_ERRORS + 1 {
            self.muted_errors += 1;
            ScriptError {
                path: se.path.clone(),
                line: 0,
                message: format!(
                    "{MAX_LOGGED_ERRORS} errors from this file: muted (further errors are counted, not shown, until the file changes)"
                ),
            }
        } else {
            se
        };
        if detail.is_empty() || count > MAX_LOGGED_ERRORS {
            log::error!("{se}");
        } else {
            log::error!("{se}\n{detail}");
        }
        self.push_error(se);
    }

    /// Keeps `e` among the last 256 errors and counts it.
    fn push_error(&mut self, e: ScriptError) {
        self.errors.push(e);
        self.errors_seen += 1;
        if self.errors.len() > 256 {
            self.errors.remove(0);
        }
    }

    /// The top layer's script of `e`'s current state.
    fn script_of(&self, e: &Enemy) -> Option<&StateScript> {
        self.scripts.get(e.kind.name()).and_then(|s| s.get(&e.state)).and_then(|v| v.last())
    }

    /// The current state's tags (empty for a state without a script).
    fn tags_of(&self, e: &Enemy) -> Arc<[&'static str]> {
        self.script_of(e).map_or_else(|| Arc::new([]) as Arc<[&'static str]>, |s| s.tags.clone())
    }

    /// Runs `callee` of `e`'s current state (in the top layer that has that state). Returns
    /// whether a script handled it: false when the state has no script (for update and
    /// enter, the built-in state then runs). Errors are recorded and the enemy falls back to
    /// `idle` (the safe state).
    fn call(
        &mut self,
        callee: Callee,
        e: &mut Enemy,
        w: &mut Surroundings,
        rng: &mut Rng,
        durations: &ClipLengths,
        dt: f32,
    ) -> bool {
        let kind = e.kind.name();
        let Some(script) = self.script_of(e) else { return false };
        if script.failures >= MAX_FAILURES_IN_A_ROW {
            if matches!(callee, Callee::Update) {
                e.velocity = glam::Vec3::ZERO;
                e.attack = None;
            }
            return true;
        }
        let layer = script.layer;
        let lua = &self.layers[layer].sandbox.lua;
        let f = match callee {
            Callee::Timeline(i) => {
                match script.timeline.get(i).and_then(|(_, k)| lua.registry_value::<mlua::Function>(k).ok()) {
                    Some(f) => f,
                    None => return true,
                }
            }
            _ => {
                let Ok(table) = lua.registry_value::<Table>(&script.table) else { return false };
                match table.get::<Value>(callee.function()) {
                    Ok(Value::Function(f)) => f,
                    // A state script without enter runs the built-in enter of its name.
                    _ => return matches!(callee, Callee::Update),
                }
            }
        };
        let t0 = std::time::Instant::now();
        let senses = w.hero;
        let mut ctx = EnemyCtx::new(e.clone(), senses, ClipLengths::clone(durations), dt);
        // The world goes into the call (sight, paths, tokens, spawns) and comes back after
        // it; should the call fail, without what the call did to it.
        let spawns_before = (w.spawns.len(), w.next_id);
        let paths_before = w.paths;
        lua.set_app_data(CallData {
            senses,
            rng: rng.clone(),
            log_lines: 0,
            world: std::mem::take(w),
            meter: self.meter.clone(),
        });
        self.meter.begin();
        let result = lua.scope(|scope| {
            let handle = scope.create_userdata_ref_mut(&mut ctx)?;
            match callee {
                Callee::Update => f.call::<()>((handle, dt)),
                Callee::Enter | Callee::Exit | Callee::Timeline(_) => f.call::<()>(handle),
                Callee::Event(StateEvent::Hit { attacker, damage }) => f.call::<()>((handle, *attacker, *damage)),
                Callee::Event(StateEvent::AnimationEnd { clip }) => f.call::<()>((handle, *clip)),
                Callee::Event(StateEvent::Event { name, data, from }) => {
                    let d = api::datum_to_lua(lua, data.as_ref())?;
                    f.call::<()>((handle, name.as_str(), d, *from))
                }
            }
        });
        self.meter.end();
        // What the script left in `self:memory()` (checked: plain data, bounded).
        let result = result.and_then(|()| ctx.take_memory().map_err(mlua::Error::RuntimeError));
        // A failed call leaves no trace but the enemy's safe state: not even the random
        // numbers it drew, so a broken mod enemy does not change the others' fight.
        if let Some(data) = lua.remove_app_data::<CallData>() {
            *w = data.world;
            if result.is_ok() {
                *rng = data.rng;
            } else {
                w.tokens.restore(e.id, e.token);
                for r in w.spawns.drain(spawns_before.0..) {
                    *w.spawn_room.entry(r.kind.name().to_string()).or_default() += 1;
                }
                w.next_id = spawns_before.1;
                w.paths = paths_before;
            }
        }
        self.collect_if_grown(layer);
        if self.call_us.len() >= 100_000 {
            self.call_us.clear();
        }
        let us = t0.elapsed().as_secs_f32() * 1e6;
        self.call_us.push(us);
        // `e` is still the enemy as the call found it (its state with it).
        let failures =
            self.scripts.get_mut(kind).and_then(|s| s.get_mut(&e.state)).and_then(|v| v.last_mut()).map(|s| {
                s.failures = if result.is_ok() { 0 } else { s.failures + 1 };
                s.failures
            });
        e.script_us += us;
        match result {
            Ok(()) => {
                let spent = e.script_us;
                *e = ctx.e;
                e.script_us = spent;
            }
            Err(err) => {
                // The file's name only now: making it on every call cost more than the rest
                // of the engine's side of a call.
                let path = self.script_of(e).map(|s| relative(&self.root, &s.path)).unwrap_or_default();
                let text = err.to_string();
                let mut se = parse_error(&text, &path);
                if se.line == 0 {
                    se.path = path.clone();
                }
                if !matches!(callee, Callee::Update | Callee::Enter) {
                    se.message = format!("{}: {}", callee.function(), se.message);
                }
                self.record_error(se, &text);
                // The safe state: stand still, idle.
                e.velocity = glam::Vec3::ZERO;
                e.attack = None;
                e.set_state("idle");
                if failures == Some(MAX_FAILURES_IN_A_ROW) {
                    let off = ScriptError {
                        path: path.clone(),
                        line: 0,
                        message: format!(
                            "failed {MAX_FAILURES_IN_A_ROW} calls in a row: switched off until the file changes (its enemies stand still)"
                        ),
                    };
                    log::error!("{off}");
                    self.push_error(off);
                }
            }
        }
        true
    }

    /// Runs the timeline actions of `e`'s state whose time has come (each once per entry
    /// into the state, in time order).
    fn run_timeline(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, durations: &ClipLengths, dt: f32) {
        if self.script_of(e).is_none_or(|s| s.timeline.len() <= e.timeline_next) {
            return;
        }
        loop {
            let Some(script) = self.script_of(e) else { return };
            let Some((at, _)) = script.timeline.get(e.timeline_next) else { return };
            if *at >= e.state_time {
                return;
            }
            let i = e.timeline_next;
            e.timeline_next += 1;
            let state = e.state.clone();
            self.call(Callee::Timeline(i), e, w, rng, durations, dt);
            if e.state != state {
                return;
            }
        }
    }

    /// Gives `e` its kind's attacks and settings as the scripts see them (their data,
    /// layered; hot reload may have changed them).
    fn arm(&self, e: &mut Enemy) {
        if let Some(k) = self.kinds.get(e.kind.name()) {
            if !Arc::ptr_eq(&k.attacks, &e.attacks) {
                e.attacks = k.attacks.clone();
            }
            if !Arc::ptr_eq(&k.settings, &e.settings) {
                e.settings = k.settings.clone();
            }
            e.token_pool = k.token_pool;
        }
    }
}

fn is_lua(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "lua")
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
        out.push(api::try_intern(&s.to_string_lossy()).map_err(|m| format!("tags: {m}"))?);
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

/// The scripts as the world's brains (shared, so the session can hot-reload them). States
/// without a script run the built-in behaviour of that name.
#[derive(Clone)]
pub struct ScriptBrains(pub Rc<RefCell<Runtime>>);

impl Brains for ScriptBrains {
    fn enter(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng) {
        let mut rt = self.0.borrow_mut();
        rt.arm(e);
        e.tags = rt.tags_of(e);
        e.timeline_next = 0;
        if !rt.call(Callee::Enter, e, w, rng, &ClipLengths::default(), 0.0) {
            fallback_enter(e, w, rng);
        }
    }

    fn update(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, durations: &ClipLengths, dt: f32) {
        let mut rt = self.0.borrow_mut();
        rt.arm(e);
        rt.run_timeline(e, w, rng, durations, dt);
        if !rt.call(Callee::Update, e, w, rng, durations, dt) {
            fallback_update(e, w, rng, durations, dt);
        }
    }

    fn exit(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng) {
        self.0.borrow_mut().call(Callee::Exit, e, w, rng, &ClipLengths::default(), 0.0);
    }

    fn event(&mut self, e: &mut Enemy, w: &mut Surroundings, rng: &mut Rng, event: &StateEvent) {
        let mut rt = self.0.borrow_mut();
        // A state without a script hears as the built-in state of its name does.
        if rt.script_of(e).is_none() {
            fallback_event(e, w, rng, event);
            return;
        }
        rt.call(Callee::Event(event), e, w, rng, &ClipLengths::default(), 0.0);
    }

    fn token_budgets(&self) -> BTreeMap<&'static str, u32> {
        self.0.borrow().token_pools.clone()
    }

    fn follow_token_budgets(&self, tokens: &mut crate::game::tokens::Tokens) {
        tokens.follow_budgets(&self.0.borrow().token_pools);
    }

    fn spawn_slots(&self) -> BTreeMap<String, u32> {
        self.0.borrow().spawn_slots.clone()
    }

    /// A state its scripts have, or the built-in behaviour has (a state without a script
    /// runs the built-in one).
    fn has_state(&self, kind: Kind, state: &str) -> bool {
        let rt = self.0.borrow();
        rt.scripts.get(kind.name()).is_some_and(|s| s.contains_key(state))
            || crate::game::enemy::built_in_states(kind).contains(&state)
    }
}

/// The shipped scripts: `scripts/` in the working directory (a packaged game), else the
/// source tree's.
pub fn default_root() -> PathBuf {
    let local = Path::new("scripts");
    if local.join("ai").is_dir() {
        local.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts")
    }
}

/// Loads the scripts under `root` and hands them to `world`; returns the shared runtime (for
/// hot reload) and the compile errors.
pub fn attach(world: &mut crate::game::world::World, root: &Path) -> Result<Rc<RefCell<Runtime>>, String> {
    attach_stack(world, &Sources::root(root))
}

/// `attach` for a root with mods stacked over it.
pub fn attach_stack(world: &mut crate::game::world::World, sources: &Sources) -> Result<Rc<RefCell<Runtime>>, String> {
    let rt = Rc::new(RefCell::new(Runtime::load_stack(sources)?));
    world.set_brains(Box::new(ScriptBrains(rt.clone())));
    Ok(rt)
}

/// Registers the kinds under `root` (`kinds::register_kinds`) before a level places them.
pub fn register_kinds(root: &Path) -> Vec<ScriptError> {
    kinds::register_kinds(&Sources::root(root))
}
