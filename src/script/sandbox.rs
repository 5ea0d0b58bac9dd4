//! One sandboxed Lua state (one per script layer: the root's own scripts, and each mod) and
//! the environments its scripts run in (one per kind). What a script sees:
//!
//! - its kind's environment (`_ENV`, also `_G`): a table of its own, holding the safe base
//!   functions and read-only views of the libraries (`string`, `table`, `math`, `utf8`,
//!   `game`). A script may set globals there; the other state files of the same kind in the
//!   same layer see them, nothing else does;
//! - the libraries only through those views: assigning to a field fails with
//!   `path:line: math.random: the math library is read-only ...`, `rawset` refuses them and
//!   their metatables are locked, so no script can change what `math.random` or
//!   `string.format` mean for any other script, nor for itself;
//! - strings' methods (`s:format()`) through the string metatable, which is hidden (locked)
//!   and indexes the real string library, which no script can reach.
//!
//! Separate Lua states give every layer its own heap and memory cap: a mod that fills its
//! memory cannot starve another's scripts. See docs/modding.md, "Isolation".

use std::sync::Arc;

use mlua::{Function, HookTriggers, Lua, LuaOptions, StdLib, Table, Value, VmState};

use super::api::{self, CallData};
use super::budget::{self, AllocHook, Meter, HOOK_EVERY, MAX_CALL_DEPTH};
use super::errors::{here, script_error};
use super::{log_line, LOG_LINE_BYTES, MEMORY_LIMIT};
use crate::game::enemy::Senses;

/// The libraries scripts see through read-only views.
pub const LIBRARIES: [&str; 5] = ["string", "table", "math", "utf8", "game"];

/// Builds the read-only views and returns `make_env()`, which makes one kind's environment.
/// Runs once per state, with the state's real globals, before any script; scripts never see
/// the real library tables (the views' metatables are locked) nor this chunk's locals.
const ENVIRONMENT_SETUP: &str = r#"
local libraries, refuse = ...
local G = _G
local next, type, setmetatable = next, type, setmetatable
local views = {}
for _, name in ipairs(libraries) do
  local lib = G[name]
  local view = {}
  setmetatable(view, {
    __index = lib,
    __newindex = refuse[name],
    -- pairs(math) lists the library without handing out the real table.
    __pairs = function()
      return function(_, k) return next(lib, k) end, view, nil
    end,
    __metatable = "locked",
    __readonly = name,
  })
  views[name] = view
end
local base = {}
for k, v in next, G do
  if type(k) == "string" and views[k] == nil and k ~= "_G" then base[k] = v end
end
return function()
  local env = {}
  for k, v in next, base do env[k] = v end
  for k, v in next, views do env[k] = v end
  env._G = env
  return env
end
"#;

/// A Lua state of the sandbox: the game's globals, the memory cap, the charged library, the
/// budget hook (see `budget/`) and the environment maker.
pub struct Sandbox {
    pub lua: Lua,
    /// The counting allocator in front of mlua's; given back before the state closes.
    alloc: Option<AllocHook>,
    make_env: Function,
    /// Lua's `load`, kept out of the globals: each environment gets its own (text only,
    /// charged, into that environment).
    raw_load: Function,
    meter: Arc<Meter>,
}

impl Sandbox {
    pub fn new(meter: Arc<Meter>) -> mlua::Result<Sandbox> {
        let lua = Lua::new_with(StdLib::TABLE | StdLib::STRING | StdLib::MATH | StdLib::UTF8, LuaOptions::default())?;
        lua.set_memory_limit(MEMORY_LIMIT)?;
        install_globals(&lua, &meter)?;
        let libraries = lua.create_sequence_from(LIBRARIES)?;
        let refuse = lua.create_table()?;
        for name in LIBRARIES {
            refuse.set(name, refusal(&lua, name)?)?;
        }
        let make_env: Function = lua.load(ENVIRONMENT_SETUP).set_name("=sandbox").call((libraries, refuse))?;
        // Scripts reach globals only through their environments; `load` is per environment.
        let raw_load: Function = lua.globals().get("load")?;
        lua.globals().set("load", Value::Nil)?;
        install_hook(&lua, &meter)?;
        // Last: from here on every allocation is charged to the running call.
        let alloc = AllocHook::install(&lua, meter.clone())?;
        Ok(Sandbox { lua, alloc: Some(alloc), make_env, raw_load, meter })
    }

    /// A new environment (one kind's globals), with its own `load` that compiles into it.
    pub fn environment(&self) -> mlua::Result<Table> {
        let env: Table = self.make_env.call(())?;
        let raw_load = self.raw_load.clone();
        let m = self.meter.clone();
        let target = env.clone();
        let load = self.lua.create_function(move |lua, (chunk, name): (Value, Option<String>)| {
            let Value::String(text) = &chunk else {
                return Err(script_error(lua, "load accepts source text only"));
            };
            budget::charge_source(lua, &m, &text.as_bytes())?;
            raw_load.call::<mlua::MultiValue>((chunk, name, "t", target.clone()))
        })?;
        env.raw_set("load", load)?;
        Ok(env)
    }
}

impl Drop for Sandbox {
    fn drop(&mut self) {
        if let Some(a) = self.alloc.take() {
            a.uninstall(&self.lua);
        }
    }
}

/// A library view's `__newindex`: the error, naming where in the script the assignment is.
fn refusal(lua: &Lua, library: &'static str) -> mlua::Result<Function> {
    lua.create_function(move |lua, (_view, key): (Value, Value)| -> mlua::Result<()> {
        let key = match &key {
            Value::String(s) if s.as_bytes().len() <= 64 => s.to_string_lossy(),
            other => format!("[{}]", other.type_name()),
        };
        Err(mlua::Error::RuntimeError(format!(
            "{}: {library}.{key}: the {library} library is read-only (it is shared by every script; keep a \
             changed copy in a local of your own)",
            script_position(lua)
        )))
    })
}

/// `path:line` of the innermost script function on the stack: past the library functions
/// (C) between it and the caller, such as `table.insert` writing into a view.
pub fn script_position(lua: &Lua) -> String {
    for level in 1..=16 {
        let found = lua.inspect_stack(level, |d| {
            (d.source().what != "C").then(|| {
                let src = d.source().short_src.map(|s| s.to_string()).unwrap_or_default();
                format!("{src}:{}", d.current_line().unwrap_or(0))
            })
        });
        match found {
            Some(Some(at)) => return at,
            Some(None) => continue,
            None => break,
        }
    }
    here(lua)
}

/// The real globals: the safe base library, `game`, `print`, the seeded `math.random`, the
/// charged library functions, and `rawset` that refuses the libraries' views.
fn install_globals(lua: &Lua, meter: &Arc<Meter>) -> mlua::Result<()> {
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
    let random = lua.create_function(|lua, (m, n): (Option<i64>, Option<i64>)| {
        let mut data = lua.app_data_mut::<CallData>().ok_or_else(|| {
            mlua::Error::RuntimeError("random numbers exist only while the game calls a script".into())
        })?;
        let u = data.rng.unit() as f64;
        budget::random_value(u, m, n).map_err(|e| script_error(lua, e))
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
        "hero_state",
        lua.create_function(|lua, ()| Ok(lua.app_data_ref::<CallData>().map_or("free", |d| d.senses.hero_state)))?,
    )?;
    game.set(
        "hero_hp",
        lua.create_function(|lua, ()| Ok(lua.app_data_ref::<CallData>().map_or(0.0, |d| d.senses.hero_hp)))?,
    )?;
    game.set(
        "tokens",
        lua.create_function(|lua, pool: String| {
            Ok(lua.app_data_ref::<CallData>().map_or((0, 0), |d| d.world.tokens.usage(&pool)))
        })?,
    )?;
    game.set(
        "spawn",
        lua.create_function(|lua, (kind, x, y, z, yaw): (String, f32, f32, f32, Option<f32>)| {
            let mut data = lua.app_data_mut::<CallData>().ok_or_else(|| {
                mlua::Error::RuntimeError("enemies are spawned only while the game calls a script".into())
            })?;
            data.meter.charge(lua, budget::LIB_CALL_UNITS)?;
            match data.world.request_spawn(&kind, glam::Vec3::new(x, y, z), yaw.unwrap_or(0.0)) {
                Ok(Ok(id)) => Ok((Some(id), None)),
                Ok(Err(why)) => Ok((None, Some(why))),
                Err(m) => Err(script_error(lua, format!("game.spawn: {m}"))),
            }
        })?,
    )?;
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
            // As Lua's print writes them: tab-separated, strings as they are.
            let mut parts = Vec::new();
            let mut len = 0;
            for v in msg.iter() {
                if len > LOG_LINE_BYTES {
                    break;
                }
                let text = match v {
                    Value::String(s) => {
                        let b = s.as_bytes();
                        String::from_utf8_lossy(&b[..b.len().min(LOG_LINE_BYTES + 1)]).into_owned()
                    }
                    Value::Nil => "nil".into(),
                    Value::Boolean(b) => b.to_string(),
                    Value::Integer(i) => i.to_string(),
                    Value::Number(x) => x.to_string(),
                    other => other.type_name().to_string(),
                };
                len += text.len() + 1;
                parts.push(text);
            }
            log_line(lua, &parts.join("\t"));
            Ok(())
        })?,
    )?;
    // rawset would write past a view's __newindex (and shadow the library for everyone who
    // sees that view): it refuses the views.
    let raw_rawset: Function = g.get("rawset")?;
    g.set(
        "rawset",
        lua.create_function(move |lua, (t, k, v): (Value, Value, Value)| {
            if let Value::Table(t) = &t {
                if let Some(mt) = t.metatable() {
                    if let Value::String(name) = mt.raw_get::<Value>("__readonly")? {
                        return Err(mlua::Error::RuntimeError(format!(
                            "{}: rawset: the {} library is read-only",
                            script_position(lua),
                            name.to_string_lossy()
                        )));
                    }
                }
            }
            raw_rawset.call::<Value>((t, k, v))
        })?,
    )?;
    budget::install(lua, meter)
}

/// The budget: the hook runs every HOOK_EVERY instructions and on every call. Once over,
/// every later batch and every call of this call fails, so a pcall cannot swallow it for
/// long. On calls it also bounds the depth (deep recursion costs each tick a huge stack to
/// unwind).
fn install_hook(lua: &Lua, meter: &Arc<Meter>) -> mlua::Result<()> {
    let m = meter.clone();
    // A global hook (mlua keeps its callback at hand) rather than a thread hook, which mlua
    // looks up in the registry by thread on every event: this hook runs on every call,
    // the API's included, and the lookup was most of a script call's cost. There is one
    // thread (no coroutine library), so the two cover the same code.
    lua.set_global_hook(HookTriggers::new().every_nth_instruction(HOOK_EVERY).on_calls(), move |lua, d| {
        // Where the script is: this function, or (inside a C function such as pcall) its caller.
        let at = || {
            let src = d.source().short_src.map(|s| s.to_string()).unwrap_or_default();
            if src.ends_with(".lua") {
                format!("{src}:{}", d.current_line().unwrap_or(0))
            } else {
                here(lua)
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
            return Err(script_error(lua, format!("call depth over {MAX_CALL_DEPTH} levels (runaway recursion?)")));
        }
        Ok(VmState::Continue)
    })
}

/// The order `pairs` visits 64 string keys in, in `lua`: with the fixed hash seed
/// (.cargo/config.toml) the same in every state of every process.
fn pairs_order(lua: &Lua) -> mlua::Result<String> {
    lua.load(
        "local t = {} for i = 1, 64 do t['key' .. i] = i end \
         local o = {} for k in pairs(t) do o[#o + 1] = k end return table.concat(o, ' ')",
    )
    .eval()
}

/// Whether this build's Lua hashes strings with a fixed seed. Lua's own seed mixes in the
/// state's address, so two states alive at once (at two addresses) all but surely order 64
/// keys differently without the fixed seed.
pub fn hash_seed_is_fixed() -> bool {
    static FIXED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *FIXED.get_or_init(|| {
        let plain = || Lua::new_with(StdLib::TABLE | StdLib::STRING, LuaOptions::default());
        let (Ok(a), Ok(b)) = (plain(), plain()) else { return false };
        match (pairs_order(&a), pairs_order(&b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    })
}
