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
pub mod fingerprint;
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

use crate::game::enemy::{fallback_enter, fallback_update, Brains, ClipLengths, Enemy, Senses};
use crate::game::rng::Rng;
use api::{CallData, EnemyCtx, API};
use budget::Meter;
use layers::{Layer, StateFile};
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
    /// Its path relative to the root, `/`-separated (the replay hash's name for it).
    key: String,
    modified: Option<SystemTime>,
    /// Calls in a row that failed; at `MAX_FAILURES_IN_A_ROW` the script is switched off.
    failures: u32,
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
    /// Loads every layer's state scripts (`layers.rs`: `root/ai/` and `root/mods/*/ai/`).
    /// Files that fail to compile are reported in `errors`; their state then runs the layer
    /// below's script, or the built-in state of that name.
    pub fn load(root: &Path) -> Result<Runtime, String> {
        let meter = Meter::new();
        let (layer_dirs, mut problems) = layers::layers(root);
        let (files, file_problems) = layers::state_files(root, &layer_dirs)?;
        problems.extend(file_problems);
        problems.extend(register_kinds(root));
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
            scripts: BTreeMap::new(),
            files: BTreeMap::new(),
            meter,
            errors: problems,
            call_us: Vec::new(),
            collections: 0,
        };
        r.fingerprint_kind_files();
        for f in files {
            if let Err(e) = r.compile(&f) {
                r.errors.push(e);
            }
        }
        Ok(r)
    }

    /// Each kind's `kind.toml`s (every layer's) into `files`.
    fn fingerprint_kind_files(&mut self) {
        for l in &self.layers {
            for dir in layers::kind_dirs(&l.layer).unwrap_or_default() {
                let path = dir.join("kind.toml");
                if std::fs::symlink_metadata(&path).is_err() {
                    continue;
                }
                let kind = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                let hash = crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES)
                    .map_or(fingerprint::UNREADABLE, |t| fingerprint::content_hash(t.as_bytes()));
                let key = format!("{}ai/{kind}/kind.toml", l.layer.prefix());
                self.files.entry(kind).or_default().insert(key, hash);
            }
        }
    }

    /// Compiles one state file in its layer's Lua state, into its kind's environment; on
    /// success it replaces that layer's previous version.
    fn compile(&mut self, f: &StateFile) -> Result<(), ScriptError> {
        let name = relative(&self.root, &f.path);
        let modified = std::fs::metadata(&f.path).and_then(|m| m.modified()).ok();
        let read = crate::bounded_read::read_text(&f.path, MAX_SCRIPT_BYTES);
        let hash = read.as_ref().map_or(fingerprint::UNREADABLE, |t| fingerprint::content_hash(t.as_bytes()));
        self.files.entry(f.kind.clone()).or_default().insert(f.key.clone(), hash);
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
        let key = lua.create_registry_value(table).map_err(internal)?;
        let script =
            StateScript { layer: f.layer, table: key, path: f.path.clone(), key: f.key.clone(), modified, failures: 0 };
        let versions = self.scripts.entry(f.kind.clone()).or_default().entry(f.state.clone()).or_default();
        match versions.iter().position(|s| s.layer == f.layer) {
            Some(i) => {
                let old = std::mem::replace(&mut versions[i], script);
                let _ = lua.remove_registry_value(old.table);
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
        let senses =
            Senses { hero_feet: glam::Vec3::ZERO, hero_alive: true, hero_rolling: false, hero_attacking: false };
        let layer = &mut self.layers[0];
        // Not a folder name, so no kind shares it.
        let env = layer.env("/snippet").map_err(|e| parse_error(&e.to_string(), "snippet.lua"))?;
        let lua = &layer.sandbox.lua;
        lua.set_app_data(CallData { senses, rng: Rng::new(seed), log_lines: 0 });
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

    /// Re-compiles the scripts whose files changed since they were loaded. A script that
    /// fails keeps its previous version running; the error is recorded. Returns how many
    /// were reloaded.
    pub fn reload_changed(&mut self) -> usize {
        let mut changed = Vec::new();
        for (kind, states) in &self.scripts {
            for (state, versions) in states {
                for s in versions {
                    let now = std::fs::metadata(&s.path).and_then(|m| m.modified()).ok();
                    if now != s.modified {
                        let f = StateFile {
                            layer: s.layer,
                            kind: kind.clone(),
                            state: state.clone(),
                            path: s.path.clone(),
                            key: s.key.clone(),
                        };
                        changed.push((f, now));
                    }
                }
            }
        }
        let mut n = 0;
        for (f, now) in changed {
            match self.compile(&f) {
                Ok(()) => {
                    n += 1;
                    log::info!("reloaded {}", relative(&self.root, &f.path));
                }
                Err(e) => {
                    log::error!("{e} (the previous version keeps running)");
                    self.errors.push(e);
                    // Do not retry the same broken file every poll.
                    let versions = self.scripts.get_mut(&f.kind).and_then(|m| m.get_mut(&f.state));
                    if let Some(s) = versions.and_then(|v| v.iter_mut().find(|s| s.layer == f.layer)) {
                        s.modified = now;
                    }
                }
            }
        }
        n
    }

    /// Runs `kind/state`'s `func` (update, enter, exit) for `e`, in the top layer that has
    /// that state. Errors are recorded and the enemy falls back to `idle` (the safe state).
    fn call(
        &mut self,
        func: &str,
        e: &mut Enemy,
        senses: &Senses,
        rng: &mut Rng,
        durations: &ClipLengths,
        dt: f32,
    ) -> bool {
        let kind = e.kind.name();
        let state = e.state.clone();
        let Some(script) = self.scripts.get(kind).and_then(|s| s.get(&state)).and_then(|v| v.last()) else {
            return false;
        };
        if script.failures >= MAX_FAILURES_IN_A_ROW {
            e.velocity = glam::Vec3::ZERO;
            e.attack = None;
            return true;
        }
        let layer = script.layer;
        let path = relative(&self.root, &script.path);
        let lua = &self.layers[layer].sandbox.lua;
        let Ok(table) = lua.registry_value::<Table>(&script.table) else { return false };
        let Ok(Value::Function(f)) = table.get::<Value>(func) else { return func == "update" };
        let t0 = std::time::Instant::now();
        let mut ctx = EnemyCtx { e: e.clone(), senses: *senses, durations: ClipLengths::clone(durations), dt };
        lua.set_app_data(CallData { senses: *senses, rng: rng.clone(), log_lines: 0 });
        self.meter.begin();
        let result = lua.scope(|scope| {
            let handle = scope.create_userdata_ref_mut(&mut ctx)?;
            f.call::<()>((handle, dt))
        });
        self.meter.end();
        // A failed call leaves no trace but the enemy's safe state: not even the random
        // numbers it drew, so a broken mod enemy does not change the others' fight.
        if let Some(data) = lua.remove_app_data::<CallData>() {
            if result.is_ok() {
                *rng = data.rng;
            }
        }
        self.collect_if_grown(layer);
        if self.call_us.len() >= 100_000 {
            self.call_us.clear();
        }
        self.call_us.push(t0.elapsed().as_secs_f32() * 1e6);
        let failures = self.scripts.get_mut(kind).and_then(|s| s.get_mut(&state)).and_then(|v| v.last_mut()).map(|s| {
            s.failures = if result.is_ok() { 0 } else { s.failures + 1 };
            s.failures
        });
        match result {
            Ok(()) => {
                *e = ctx.e;
            }
            Err(err) => {
                let text = err.to_string();
                let mut se = parse_error(&text, &path);
                if se.line == 0 {
                    se.path = path.clone();
                }
                log::error!("{se}\n{text}");
                self.errors.push(se);
                if self.errors.len() > 256 {
                    self.errors.remove(0);
                }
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
                    self.errors.push(off);
                }
            }
        }
        true
    }
}

/// The scripts as the world's brains (shared, so the session can hot-reload them). States
/// without a script run the built-in behaviour of that name.
#[derive(Clone)]
pub struct ScriptBrains(pub Rc<RefCell<Runtime>>);

impl Brains for ScriptBrains {
    fn enter(&mut self, e: &mut Enemy, s: &Senses, rng: &mut Rng) {
        let ran = self.0.borrow_mut().call("enter", e, s, rng, &ClipLengths::default(), 0.0);
        if !ran {
            fallback_enter(e, rng);
        }
    }

    fn update(&mut self, e: &mut Enemy, s: &Senses, rng: &mut Rng, durations: &ClipLengths, dt: f32) {
        let ran = self.0.borrow_mut().call("update", e, s, rng, durations, dt);
        if !ran {
            fallback_update(e, s, rng, durations, dt);
        }
    }
}

/// `yamidama check-scripts`: compiles every script and reports syntax errors, missing
/// `update` functions, and calls of `self:` or `game.` names the API does not have.
pub fn check(root: &Path) -> Vec<ScriptError> {
    let mut problems = match Runtime::load(root) {
        Ok(mut r) => std::mem::take(&mut r.errors),
        Err(e) => vec![ScriptError { path: root.display().to_string(), line: 0, message: e }],
    };
    // The files `load` read, every layer's.
    let (layer_dirs, _) = layers::layers(root);
    let files: Vec<PathBuf> = layers::state_files(root, &layer_dirs)
        .map(|(f, _)| f.into_iter().map(|f| f.path).collect())
        .unwrap_or_default();
    for f in files {
        // Unreadable files were reported by `load` already.
        let Ok(text) = crate::bounded_read::read_text(&f, MAX_SCRIPT_BYTES) else { continue };
        for (n, line) in text.lines().enumerate() {
            let code = line.split("--").next().unwrap_or("");
            for (prefix, table) in [("self:", "self"), ("game.", "game")] {
                let mut rest = code;
                while let Some(i) = rest.find(prefix) {
                    let after = &rest[i + prefix.len()..];
                    let name: String = after.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                    let boundary = i == 0 || !rest.as_bytes()[i - 1].is_ascii_alphanumeric();
                    if boundary && !name.is_empty() && !API.iter().any(|(t, n, ..)| *t == table && *n == name) {
                        problems.push(ScriptError {
                            path: relative(root, &f),
                            line: n + 1,
                            message: format!(
                                "{table}{}{name} is not part of the API (see docs/modding.md)",
                                &prefix[4..]
                            ),
                        });
                    }
                    rest = &after[name.len()..];
                }
            }
        }
    }
    problems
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
    let rt = Rc::new(RefCell::new(Runtime::load(root)?));
    world.set_brains(Box::new(ScriptBrains(rt.clone())));
    Ok(rt)
}

/// `ai/<kind>/kind.toml`: what a modded kind is (the shipped soldier and boss need none).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct KindFile {
    hp: f32,
    #[serde(default = "default_radius")]
    radius: f32,
    #[serde(default = "default_height")]
    height: f32,
    #[serde(default = "default_figure")]
    figure: String,
    #[serde(default = "default_first")]
    first_state: String,
    #[serde(default = "default_true")]
    staggers: bool,
}

fn default_radius() -> f32 {
    0.38
}
fn default_height() -> f32 {
    1.84
}
fn default_figure() -> String {
    "soldier.glb".into()
}
fn default_first() -> String {
    "idle".into()
}
fn default_true() -> bool {
    true
}

/// Registers every kind folder of every layer (`root/ai/`, `root/mods/*/ai/`) that has a
/// `kind.toml`, so scenes can spawn it by its folder's name; a later layer's `kind.toml`
/// replaces an earlier one's. Returns the problems (a bad file names itself and its line).
pub fn register_kinds(root: &Path) -> Vec<ScriptError> {
    use crate::game::enemy::{register_kind, KindDef};
    let mut problems = Vec::new();
    let (layer_dirs, _) = layers::layers(root);
    let dirs: Vec<PathBuf> = layer_dirs
        .iter()
        .flat_map(|l| layers::kind_dirs(l).unwrap_or_default())
        .filter(|p| std::fs::symlink_metadata(p.join("kind.toml")).is_ok())
        .collect();
    for dir in dirs {
        let path = dir.join("kind.toml");
        let name = relative(root, &path);
        let kind = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // Kind, figure and first state become program-long names: bounded like a script's.
        if let Err(message) = api::try_intern(&kind) {
            problems.push(ScriptError { path: name, line: 0, message });
            continue;
        }
        let text = match crate::bounded_read::read_text(&path, MAX_KIND_FILE_BYTES) {
            Ok(t) => t,
            Err(message) => {
                problems.push(ScriptError { path: name, line: 0, message });
                continue;
            }
        };
        let file: KindFile = match toml::from_str(&text) {
            Ok(f) => f,
            Err(e) => {
                let line = e.span().map(|s| text[..s.start].lines().count().max(1)).unwrap_or(0);
                problems.push(ScriptError { path: name, line, message: e.message().to_string() });
                continue;
            }
        };
        let figures = ["soldier.glb", "boss.glb", "hero.glb"];
        let bad = if ["soldier", "boss", "player", "potion", "arena_gate"].contains(&kind.as_str()) {
            Some(format!("'{kind}' is a built-in name; a new kind needs a folder of its own name"))
        } else if !(file.hp.is_finite() && file.hp > 0.0 && file.hp <= 100_000.0) {
            Some(format!("hp {} must be a number in (0, 100000]", file.hp))
        } else if !(file.radius > 0.05 && file.radius <= 3.0 && file.height > 2.0 * file.radius && file.height <= 12.0)
        {
            Some(format!(
                "radius {} and height {} do not make a capsule (0.05 < radius <= 3, height > 2 radius, <= 12)",
                file.radius, file.height
            ))
        } else if !figures.contains(&file.figure.as_str()) {
            Some(format!("figure '{}' (expected one of {})", file.figure, figures.join(", ")))
        } else if let Err(m) = api::try_intern(&file.first_state) {
            Some(format!("first_state: {m}"))
        } else {
            None
        };
        if let Some(message) = bad {
            problems.push(ScriptError { path: name, line: 0, message });
            continue;
        }
        let (Ok(kind), Ok(figure), Ok(first_state)) =
            (api::try_intern(&kind), api::try_intern(&file.figure), api::try_intern(&file.first_state))
        else {
            problems.push(ScriptError { path: name, line: 0, message: "too many names".into() });
            continue;
        };
        register_kind(KindDef {
            name: kind,
            hp: file.hp,
            radius: file.radius,
            height: file.height,
            figure,
            first_state,
            staggers: file.staggers,
        });
    }
    problems
}
