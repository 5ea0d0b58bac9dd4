//! What crosses between a script and the engine during a call: plain data both ways, the
//! short names the engine keys clips and sounds by (interned), where the calling script is
//! for errors raised on the Rust side, and the call's data (the hero, the generator, the world
//! lent to it, the budget).

use glam::Vec3;
use mlua::Value;

use crate::game::enemy::{Datum, Senses, MAX_NAME_BYTES, MAX_TEXT_BYTES};
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;

/// A Lua value as plain data: nil is None; tables, functions and the rest are errors.
pub fn datum_from_lua(v: &Value) -> Result<Option<Datum>, String> {
    Ok(Some(match v {
        Value::Nil => return Ok(None),
        Value::Boolean(b) => Datum::Bool(*b),
        Value::Integer(i) => Datum::Int(*i),
        Value::Number(x) if x.is_finite() => Datum::Num(*x),
        Value::Number(x) => return Err(format!("{x} is not a finite number")),
        Value::String(s) => {
            let b = s.as_bytes();
            if b.len() > MAX_TEXT_BYTES {
                return Err(format!("a string of {} bytes (the most is {MAX_TEXT_BYTES})", b.len()));
            }
            Datum::Text(s.to_string_lossy())
        }
        other => return Err(format!("a {} (only numbers, strings and booleans are kept)", other.type_name())),
    }))
}

pub fn datum_to_lua(lua: &mlua::Lua, d: Option<&Datum>) -> mlua::Result<Value> {
    Ok(match d {
        None => Value::Nil,
        Some(Datum::Bool(b)) => Value::Boolean(*b),
        Some(Datum::Int(i)) => Value::Integer(*i),
        Some(Datum::Num(x)) => Value::Number(*x),
        Some(Datum::Text(t)) => Value::String(lua.create_string(t)?),
    })
}

/// Where the calling script is (`path:line`), for errors raised on the Rust side.
pub fn here(lua: &mlua::Lua) -> String {
    lua.inspect_stack(1, |d| {
        let src = d.source().short_src.map(|s| s.to_string()).unwrap_or_default();
        format!("{src}:{}", d.current_line().unwrap_or(0))
    })
    .unwrap_or_else(|| "?".into())
}

pub(super) fn finite(lua: &mlua::Lua, what: &str, v: f32) -> mlua::Result<f32> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(script_error(lua, format!("{what} must be a finite number, got {v}")))
    }
}

pub(crate) fn script_error(lua: &mlua::Lua, m: impl std::fmt::Display) -> mlua::Error {
    mlua::Error::RuntimeError(format!("{}: {m}", here(lua)))
}

/// Distinct names `try_intern` keeps (they live as long as the program).
pub const MAX_INTERNED: usize = 1024;

/// Interns a short name (clip, sound, kind) as a `&'static str`: the engine keys clips and
/// sounds by static names; scripts name a small, fixed set of them. Bounded in count
/// (MAX_INTERNED) and length (MAX_NAME_BYTES), so a script inventing names cannot grow it.
pub fn try_intern(s: &str) -> Result<&'static str, String> {
    use std::sync::{Mutex, OnceLock};
    static NAMES: OnceLock<Mutex<Vec<&'static str>>> = OnceLock::new();
    if s.len() > MAX_NAME_BYTES {
        return Err(format!("name of {} bytes (the most is {MAX_NAME_BYTES})", s.len()));
    }
    let names = NAMES.get_or_init(|| Mutex::new(Vec::new()));
    let mut names = names.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(n) = names.iter().find(|n| **n == s) {
        return Ok(n);
    }
    if names.len() >= MAX_INTERNED {
        return Err(format!("more than {MAX_INTERNED} distinct clip and sound names"));
    }
    let leaked: &'static str = Box::leak(s.to_string().into_boxed_str());
    names.push(leaked);
    Ok(leaked)
}

/// The hero as `game.*` reads it, and the generator `game.random` and `math.random` use,
/// set for the duration of a call.
pub struct CallData {
    pub senses: Senses,
    pub rng: Rng,
    /// Log lines written in this call (they are capped).
    pub log_lines: u32,
    /// The world as enemies see it (lent for the call: sight, paths, the others, tokens).
    pub world: Surroundings,
    /// The call's budget: the calls that ask the world for work (rays, paths, lists) are
    /// charged to it, so a loop of them is bounded like any other loop.
    pub meter: std::sync::Arc<crate::script::budget::Meter>,
}

pub fn hero_position(s: &Senses) -> (f32, f32, f32) {
    let p: Vec3 = s.hero_feet;
    (p.x, p.y, p.z)
}
