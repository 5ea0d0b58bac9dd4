//! What crosses between a script and the engine during a call: plain data both ways, and the
//! call's data (the hero, the generator, the world lent to it, the budget).

use glam::Vec3;
use mlua::Value;

use crate::game::enemy::{Datum, Senses, MAX_TEXT_BYTES};
use crate::game::rng::Rng;
use crate::game::surroundings::Surroundings;
use crate::script::errors::script_error;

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

pub(super) fn finite(lua: &mlua::Lua, what: &str, v: f32) -> mlua::Result<f32> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(script_error(lua, format!("{what} must be a finite number, got {v}")))
    }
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
