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
//!
//! The runtime and what it holds are here; loading the state files (`loading`), running a
//! call (`calls`), hot reload (`reload`), the errors it keeps (`errors`) and the scripts as the
//! world's brains (`brains`) have modules of their own.

pub mod api;
mod brains;
pub mod budget;
mod calls;
pub mod check;
mod errors;
pub mod fingerprint;
pub mod kinds;
pub mod layers;
mod loading;
pub mod pattern;
mod reload;
pub mod sandbox;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::SystemTime;

use mlua::{RegistryKey, Table};

pub use brains::ScriptBrains;
use budget::Meter;
use calls::log_line;
pub use calls::MAX_FAILURES_IN_A_ROW;
pub use check::check;
use errors::seed_problem;
pub use errors::MAX_LOGGED_ERRORS;
use kinds::KindData;
use layers::Layer;
pub use layers::{Sources, API_VERSION};
pub use loading::{MAX_TIMELINE, MAX_TIMELINE_SECONDS, STATE_FUNCTIONS};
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

/// `p` as errors name it: relative to the root's parent (`scripts/ai/boss/move.lua`).
fn relative(root: &Path, p: &Path) -> String {
    let base = root.parent().unwrap_or(root);
    p.strip_prefix(base).unwrap_or(p).display().to_string()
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

    /// The data `kind`'s scripts see (attacks, settings); empty for an unknown kind.
    pub fn kind_data(&self, kind: &str) -> KindData {
        self.kinds.get(kind).cloned().unwrap_or_default()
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

    /// How many times the wall-clock watchdog stopped a call.
    pub fn watchdog_fired(&self) -> u64 {
        self.meter.watchdog_fired.load(std::sync::atomic::Ordering::Relaxed)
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
