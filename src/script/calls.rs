//! Running a script call: one of a state's functions or a timeline's action, with the world
//! lent to it and the budget started; what a failed call leaves (nothing but the enemy's safe
//! state), a state switched off after failing calls in a row, the log lines a call may write,
//! and the heap collected between calls once it has grown.

use std::sync::Arc;

use mlua::{Lua, Table, Value};

use super::api::{self, CallData, EnemyCtx};
use super::errors::{here, parse_error};
use super::{relative, Runtime, ScriptError, StateScript, GC_SLACK, LOG_LINES_PER_CALL, LOG_LINE_BYTES};
use crate::game::enemy::{ClipLengths, Enemy, Senses, StateEvent};
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;

/// What a call runs: one of the state's functions, or one of its timeline's actions.
#[derive(Clone, Copy)]
pub(super) enum Callee<'a> {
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

/// One log line from a script (`print`, `game.log`): at most LOG_LINES_PER_CALL per call,
/// each cut to LOG_LINE_BYTES, so a chatty mod cannot fill the disk.
pub(super) fn log_line(lua: &Lua, text: &str) {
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
    log::info!("script {}: {}{more}", here(lua), &text[..end]);
}

impl Runtime {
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

    /// The top layer's script of `e`'s current state.
    pub(super) fn script_of(&self, e: &Enemy) -> Option<&StateScript> {
        self.scripts.get(e.kind.name()).and_then(|s| s.get(&e.state)).and_then(|v| v.last())
    }

    /// The current state's tags (empty for a state without a script).
    pub(super) fn tags_of(&self, e: &Enemy) -> Arc<[&'static str]> {
        self.script_of(e).map_or_else(|| Arc::new([]) as Arc<[&'static str]>, |s| s.tags.clone())
    }

    /// Runs `callee` of `e`'s current state (in the top layer that has that state). Returns
    /// whether a script handled it: false when the state has no script (for update and
    /// enter, the built-in state then runs). Errors are recorded and the enemy falls back to
    /// `idle` (the safe state).
    pub(super) fn call(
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
    pub(super) fn run_timeline(
        &mut self,
        e: &mut Enemy,
        w: &mut Surroundings,
        rng: &mut Rng,
        durations: &ClipLengths,
        dt: f32,
    ) {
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
    pub(super) fn arm(&self, e: &mut Enemy) {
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
