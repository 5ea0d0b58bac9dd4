//! Enemy and boss AI as Lua state scripts (`scripts/ai/<kind>/<state>.lua`, Lua 5.4 through
//! `mlua`), sandboxed: only the table, string, math and utf8 libraries; no io, os, package,
//! require, debug, dofile, loadfile, string.dump or string.pack/unpack/packsize; `load` takes
//! text only; `math.random` is the game's seeded generator. A memory cap for the whole Lua
//! state and a budget per call stop a runaway script within the frame, and a tripped budget
//! stays tripped for the rest of that call even under `pcall`. Errors name `path:line`; the
//! enemy drops to a safe state and the game goes on; a state script whose calls keep failing
//! is switched off until its file changes. See docs/modding.md.

pub mod api;
pub mod budget;
pub mod pattern;

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;
use std::time::SystemTime;

use mlua::{Function, HookTriggers, Lua, LuaOptions, RegistryKey, StdLib, Table, Value, VmState};

use crate::game::enemy::{fallback_enter, fallback_update, Brains, ClipLengths, Enemy, Senses};
use crate::game::rng::Rng;
use api::{CallData, EnemyCtx, API};
use budget::{AllocHook, Meter, HOOK_EVERY};

/// The largest state script read (the shipped ones are under 2 KiB); a larger file, or one
/// that is not a regular file, is reported with its path and not loaded.
pub const MAX_SCRIPT_BYTES: u64 = 1 << 20;
/// State files one mod may hold, all kinds together (the shipped scripts have 14).
pub const MAX_STATE_FILES: usize = 512;
/// The largest `kind.toml` read.
pub const MAX_KIND_FILE_BYTES: u64 = 64 << 10;
/// Bytes the whole Lua state may hold.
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

/// `path:line: message` out of a Lua error's text (the first such prefix), else the whole.
fn parse_error(text: &str, fallback_path: &str) -> ScriptError {
    for token in text.split_whitespace() {
        let t = token.trim_end_matches(':');
        if let Some((path, line)) = t.rsplit_once(':') {
            if path.ends_with(".lua") {
                if let Ok(line) = line.parse() {
                    let message = text.split_once(token).map(|(_, m)| m.trim()).unwrap_or(text).to_string();
                    let message = message.lines().next().unwrap_or("").to_string();
                    return ScriptError { path: path.to_string(), line, message };
                }
            }
        }
    }
    ScriptError { path: fallback_path.to_string(), line: 0, message: text.lines().next().unwrap_or("").to_string() }
}

struct StateScript {
    table: RegistryKey,
    path: PathBuf,
    modified: Option<SystemTime>,
    /// Calls in a row that failed; at `MAX_FAILURES_IN_A_ROW` the script is switched off.
    failures: u32,
}

/// Failed calls in a row after which a state script is switched off until its file changes:
/// each failed call may have spent a whole budget (or met the memory cap, which costs a full
/// collection), so a script that fails every tick would slow the game for as long as it runs.
/// A switched-off state holds its enemy still, as a failed call does.
pub const MAX_FAILURES_IN_A_ROW: u32 = 3;

pub struct Runtime {
    lua: Lua,
    /// The counting allocator in front of mlua's; given back before the state closes.
    alloc: Option<AllocHook>,
    root: PathBuf,
    /// kind -> state -> script.
    scripts: BTreeMap<String, BTreeMap<String, StateScript>>,
    meter: Arc<Meter>,
    /// Problems so far (compile errors, runtime errors, refused values), newest last.
    pub errors: Vec<ScriptError>,
    /// Microseconds of each script call (the most recent 100 000), for the perf figures.
    pub call_us: Vec<f32>,
    /// Bytes the heap held after the last full collection (`collect_if_grown`).
    live_after_collect: usize,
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

/// The sandboxed Lua state with the game's globals, the memory cap, the charged library and
/// the budget hook (see `budget.rs`).
fn new_lua(meter: Arc<Meter>) -> mlua::Result<(Lua, AllocHook)> {
    let lua = Lua::new_with(StdLib::TABLE | StdLib::STRING | StdLib::MATH | StdLib::UTF8, LuaOptions::default())?;
    lua.set_memory_limit(MEMORY_LIMIT)?;
    let g = lua.globals();
    for name in ["dofile", "loadfile", "require", "collectgarbage", "io", "os", "package", "debug"] {
        g.set(name, Value::Nil)?;
    }
    let string: Table = g.get("string")?;
    // dump makes bytecode; pack pads and unpacks byte by byte in C, where no budget reaches
    // (a single `string.pack("c1073741824", "")` runs until the memory cap), and AI has no
    // use for binary formats.
    for name in ["dump", "pack", "unpack", "packsize"] {
        string.set(name, Value::Nil)?;
    }
    // load: text only, into the sandbox, charged by its length.
    let raw_load: Function = g.get("load")?;
    let m = meter.clone();
    let load = lua.create_function(move |lua, (chunk, name): (Value, Option<String>)| {
        let Value::String(text) = &chunk else {
            return Err(mlua::Error::RuntimeError(format!("{}: load accepts source text only", api::here(lua))));
        };
        budget::charge_source(lua, &m, &text.as_bytes())?;
        raw_load.call::<mlua::MultiValue>((chunk, name, "t"))
    })?;
    g.set("load", load)?;
    let random = lua.create_function(|lua, (m, n): (Option<i64>, Option<i64>)| {
        let mut data = lua.app_data_mut::<CallData>().ok_or_else(|| {
            mlua::Error::RuntimeError("random numbers exist only while the game calls a script".into())
        })?;
        let u = data.rng.unit() as f64;
        budget::random_value(u, m, n).map_err(|e| mlua::Error::RuntimeError(format!("{}: {e}", api::here(lua))))
    })?;
    let math: Table = g.get("math")?;
    math.set("random", random.clone())?;
    math.set("randomseed", Value::Nil)?;
    let game = lua.create_table()?;
    game.set("random", random)?;
    game.set(
        "log",
        lua.create_function(|lua, msg: mlua::LuaString| {
            log_line(lua, &msg.to_string_lossy());
            Ok(())
        })?,
    )?;
    let senses = |f: fn(&Senses) -> bool| {
        move |lua: &Lua, ()| Ok(lua.app_data_ref::<CallData>().map(|d| f(&d.senses)).unwrap_or(false))
    };
    game.set("hero_alive", lua.create_function(senses(|s| s.hero_alive))?)?;
    game.set("hero_rolling", lua.create_function(senses(|s| s.hero_rolling))?)?;
    game.set("hero_attacking", lua.create_function(senses(|s| s.hero_attacking))?)?;
    game.set(
        "hero_position",
        lua.create_function(|lua, ()| {
            Ok(lua.app_data_ref::<CallData>().map(|d| api::hero_position(&d.senses)).unwrap_or((0.0, 0.0, 0.0)))
        })?,
    )?;
    g.set("game", game)?;
    g.set(
        "print",
        lua.create_function(|lua, msg: mlua::Variadic<Value>| {
            let mut line = String::new();
            for v in msg.iter() {
                if line.len() > LOG_LINE_BYTES {
                    break;
                }
                line.push_str(&format!("{v:?} "));
            }
            log_line(lua, line.trim_end());
            Ok(())
        })?,
    )?;
    budget::install(&lua, &meter)?;
    // The budget: the hook runs every HOOK_EVERY instructions and on every call. Once over,
    // every later batch and every call of this call fails, so a pcall cannot swallow it for
    // long. On calls it also bounds the depth (deep recursion costs each tick a huge stack
    // to unwind).
    let m = meter.clone();
    lua.set_hook(HookTriggers::new().every_nth_instruction(HOOK_EVERY).on_calls(), move |lua, d| {
        // Where the script is: this function, or (inside a C function such as pcall) its caller.
        let at = || {
            let src = d.source().short_src.map(|s| s.to_string()).unwrap_or_default();
            if src.ends_with(".lua") {
                format!("{src}:{}", d.current_line().unwrap_or(0))
            } else {
                api::here(lua)
            }
        };
        let count = d.event() == mlua::debug::DebugEvent::Count;
        // Calls of C functions pass: Lua calls the error handler as one, and failing that
        // call would replace the error's message; C recursion is bounded by Lua itself.
        if !count && d.source().what == "C" {
            return Ok(VmState::Continue);
        }
        m.check(&at, if count { HOOK_EVERY as u64 } else { 0 })?;
        if !count && lua.inspect_stack(MAX_CALL_DEPTH, |_| ()).is_some() {
            return Err(mlua::Error::RuntimeError(format!(
                "{}: call depth over {MAX_CALL_DEPTH} levels (runaway recursion?)",
                api::here(lua)
            )));
        }
        Ok(VmState::Continue)
    })?;
    // Last: from here on every allocation is charged to the running call.
    let alloc = AllocHook::install(&lua, meter)?;
    Ok((lua, alloc))
}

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

fn relative(root: &Path, p: &Path) -> String {
    let base = root.parent().unwrap_or(root);
    p.strip_prefix(base).unwrap_or(p).display().to_string()
}

impl Runtime {
    /// Loads every state script under `root/ai/`. Files that fail to compile are reported in
    /// `errors` (their kind then falls back to the built-in state of that name).
    pub fn load(root: &Path) -> Result<Runtime, String> {
        let meter = Meter::new();
        let (lua, alloc) = new_lua(meter.clone()).map_err(|e| format!("starting Lua: {e}"))?;
        let kind_problems = register_kinds(root);
        let mut r = Runtime {
            lua,
            alloc: Some(alloc),
            root: root.to_path_buf(),
            scripts: BTreeMap::new(),
            meter,
            errors: Vec::new(),
            call_us: Vec::new(),
            live_after_collect: 0,
            collections: 0,
        };
        r.errors.extend(kind_problems);
        let ai = root.join("ai");
        let kinds = std::fs::read_dir(&ai).map_err(|e| format!("{}: {e}", ai.display()))?;
        let mut dirs: Vec<PathBuf> = kinds.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.is_dir()).collect();
        dirs.sort();
        let mut compiled = 0;
        for dir in dirs {
            let kind = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
                .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect())
                .unwrap_or_default();
            files.sort();
            files.retain(|f| f.extension().is_some_and(|e| e == "lua"));
            for f in files {
                let state = f.file_stem().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                compiled += 1;
                if compiled > MAX_STATE_FILES {
                    r.errors.push(ScriptError {
                        path: relative(root, &f),
                        line: 0,
                        message: format!(
                            "more than {MAX_STATE_FILES} state files: this one and the rest are not loaded"
                        ),
                    });
                    break;
                }
                if let Err(e) = r.compile(&kind, &state, &f) {
                    r.errors.push(e);
                }
            }
        }
        Ok(r)
    }

    /// Compiles one state file; on success it replaces the previous version.
    fn compile(&mut self, kind: &str, state: &str, path: &Path) -> Result<(), ScriptError> {
        let name = relative(&self.root, path);
        let modified = std::fs::metadata(path).and_then(|m| m.modified()).ok();
        let text = crate::bounded_read::read_text(path, MAX_SCRIPT_BYTES).map_err(|message| ScriptError {
            path: name.clone(),
            line: 0,
            message,
        })?;
        self.begin_call();
        let value = self
            .lua
            .load(text.as_str())
            .set_name(format!("@{name}"))
            .set_mode(mlua::chunk::ChunkMode::Text)
            .eval::<Value>();
        self.end_call();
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
        let key = self.lua.create_registry_value(table).map_err(|e| parse_error(&e.to_string(), &name))?;
        let states = self.scripts.entry(kind.to_string()).or_default();
        if let Some(old) = states
            .insert(state.to_string(), StateScript { table: key, path: path.to_path_buf(), modified, failures: 0 })
        {
            let _ = self.lua.remove_registry_value(old.table);
        }
        Ok(())
    }

    /// Runs `code` as one script call (the budget, the charged library, `math.random` seeded
    /// with `seed`), for tests and tools: its results as `type:value` text, comma-separated.
    pub fn run_snippet(&mut self, code: &str, seed: u64) -> Result<String, ScriptError> {
        let senses =
            Senses { hero_feet: glam::Vec3::ZERO, hero_alive: true, hero_rolling: false, hero_attacking: false };
        self.lua.set_app_data(CallData { senses, rng: Rng::new(seed), log_lines: 0 });
        self.begin_call();
        let r = self.lua.load(code).set_name("@snippet.lua").eval::<mlua::MultiValue>();
        self.end_call();
        self.lua.remove_app_data::<CallData>();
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

    /// Bytes the Lua heap holds after a full collection (for the leak test).
    pub fn heap_after_gc(&self) -> usize {
        let _ = self.lua.gc_collect();
        let _ = self.lua.gc_collect();
        self.lua.used_memory()
    }

    /// Bytes the Lua heap holds now.
    pub fn heap(&self) -> usize {
        self.lua.used_memory()
    }

    fn begin_call(&self) {
        self.meter.begin();
    }

    fn end_call(&self) {
        self.meter.end();
    }

    /// A full collection once the heap holds more than twice what was live after the last one
    /// plus `GC_SLACK` (see there). Runs between calls, outside every budget.
    fn collect_if_grown(&mut self) {
        if self.lua.used_memory() > 2 * self.live_after_collect + GC_SLACK {
            // Twice: the first cycle runs the handles' finalizers, the second frees them.
            let _ = self.lua.gc_collect();
            let _ = self.lua.gc_collect();
            self.live_after_collect = self.lua.used_memory();
            self.collections += 1;
        }
    }

    /// How many times the wall-clock watchdog stopped a call.
    pub fn watchdog_fired(&self) -> u64 {
        self.meter.watchdog_fired.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Re-compiles the scripts whose files changed since they were loaded (and new ones). A
    /// script that fails keeps its previous version running; the error is recorded. Returns
    /// how many were reloaded.
    pub fn reload_changed(&mut self) -> usize {
        let mut changed = Vec::new();
        for (kind, states) in &self.scripts {
            for (state, s) in states {
                let now = std::fs::metadata(&s.path).and_then(|m| m.modified()).ok();
                if now != s.modified {
                    changed.push((kind.clone(), state.clone(), s.path.clone(), now));
                }
            }
        }
        let mut n = 0;
        for (kind, state, path, now) in changed {
            match self.compile(&kind, &state, &path) {
                Ok(()) => {
                    n += 1;
                    log::info!("reloaded {}", relative(&self.root, &path));
                }
                Err(e) => {
                    log::error!("{e} (the previous version keeps running)");
                    self.errors.push(e);
                    // Do not retry the same broken file every poll.
                    if let Some(s) = self.scripts.get_mut(&kind).and_then(|m| m.get_mut(&state)) {
                        s.modified = now;
                    }
                }
            }
        }
        n
    }

    /// Runs `kind/state`'s `func` (update, enter, exit) for `e`. Errors are recorded and the
    /// enemy falls back to `idle` (the safe state).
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
        let Some(script) = self.scripts.get(kind).and_then(|s| s.get(&state)) else { return false };
        if script.failures >= MAX_FAILURES_IN_A_ROW {
            e.velocity = glam::Vec3::ZERO;
            e.attack = None;
            return true;
        }
        let path = relative(&self.root, &script.path);
        let Ok(table) = self.lua.registry_value::<Table>(&script.table) else { return false };
        let Ok(Value::Function(f)) = table.get::<Value>(func) else { return func == "update" };
        let t0 = std::time::Instant::now();
        let mut ctx = EnemyCtx { e: e.clone(), senses: *senses, durations: ClipLengths::clone(durations), dt };
        self.lua.set_app_data(CallData { senses: *senses, rng: rng.clone(), log_lines: 0 });
        self.begin_call();
        let result = self.lua.scope(|scope| {
            let handle = scope.create_userdata_ref_mut(&mut ctx)?;
            f.call::<()>((handle, dt))
        });
        self.end_call();
        self.collect_if_grown();
        // A failed call leaves no trace but the enemy's safe state: not even the random
        // numbers it drew, so a broken mod enemy does not change the others' fight.
        if let Some(data) = self.lua.remove_app_data::<CallData>() {
            if result.is_ok() {
                *rng = data.rng;
            }
        }
        if self.call_us.len() >= 100_000 {
            self.call_us.clear();
        }
        self.call_us.push(t0.elapsed().as_secs_f32() * 1e6);
        let failures = self.scripts.get_mut(kind).and_then(|s| s.get_mut(&state)).map(|s| {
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

impl Drop for Runtime {
    fn drop(&mut self) {
        if let Some(a) = self.alloc.take() {
            a.uninstall(&self.lua);
        }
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
    let mut files = Vec::new();
    // ai/<kind>/<state>.lua, as `load` reads them: two levels, so a symlink loop cannot
    // make the walk endless.
    let mut stack = vec![(root.join("ai"), 0)];
    while let Some((d, depth)) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                if depth == 0 {
                    stack.push((p, 1));
                }
            } else if p.extension().is_some_and(|x| x == "lua") {
                files.push(p);
            }
        }
    }
    files.sort();
    files.truncate(MAX_STATE_FILES);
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

/// Registers every kind folder under `root/ai/` that has a `kind.toml`, so scenes can spawn it
/// by its folder's name. Returns the problems (a bad file names itself and its line).
pub fn register_kinds(root: &Path) -> Vec<ScriptError> {
    use crate::game::enemy::{register_kind, KindDef};
    let mut problems = Vec::new();
    let Ok(dirs) = std::fs::read_dir(root.join("ai")) else { return problems };
    let mut dirs: Vec<PathBuf> =
        dirs.flatten().map(|e| e.path()).filter(|p| std::fs::symlink_metadata(p.join("kind.toml")).is_ok()).collect();
    dirs.sort();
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
