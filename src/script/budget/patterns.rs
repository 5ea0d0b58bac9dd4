//! The pattern functions, charged: `string.find`, `match`, `gmatch` and `gsub` on the Rust
//! matcher (`pattern.rs`), which gets the call's units left and charges each step.

use std::sync::atomic::Ordering;
use std::sync::Arc;

use mlua::{Lua, MultiValue, Table, Value};

use super::{Meter, LIB_CALL_UNITS, MAX_RESULT};
use crate::script::errors::{here, script_error};
use crate::script::pattern::{self, Cap, Matcher, PatError};

/// Nested pattern functions (a gsub replacement function calling gsub ...): each level holds
/// a matcher on the Rust stack.
const MAX_PATTERN_NESTING: u32 = 8;

fn pat_err(lua: &Lua, meter: &Meter, e: PatError) -> mlua::Error {
    match e {
        PatError::Bad(m) => script_error(lua, m),
        PatError::Budget => meter.exceeded(&here(lua)),
    }
}

/// A pattern function's run: the matcher gets the call's units left; what it used is charged
/// when it is done (also when it fails).
fn with_matcher<T>(
    lua: &Lua,
    meter: &Meter,
    src: &[u8],
    pat: &[u8],
    f: impl FnOnce(&mut Matcher) -> mlua::Result<T>,
) -> mlua::Result<T> {
    if meter.tripped() {
        return Err(meter.exceeded(&here(lua)));
    }
    meter.charge(lua, LIB_CALL_UNITS)?;
    if meter.nesting.load(Ordering::Relaxed) >= MAX_PATTERN_NESTING as u64 {
        return Err(script_error(lua, format!("pattern functions nested over {MAX_PATTERN_NESTING} deep")));
    }
    meter.nesting.fetch_add(1, Ordering::Relaxed);
    let mut m = Matcher::new(src, pat, meter.left());
    let r = f(&mut m);
    meter.nesting.fetch_sub(1, Ordering::Relaxed);
    // The matcher's own steps (the Lua code a gsub function runs charged itself).
    meter.add(m.steps);
    r
}

fn push_cap(lua: &Lua, src: &[u8], c: Cap, out: &mut MultiValue) -> mlua::Result<()> {
    out.push_back(match c {
        Cap::Pos(p) => Value::Integer(p as i64),
        Cap::Str(a, b) => Value::String(lua.create_string(&src[a..b])?),
    });
    Ok(())
}

fn caps_to_values(lua: &Lua, src: &[u8], caps: &[Cap]) -> mlua::Result<MultiValue> {
    let mut out = MultiValue::new();
    for c in caps {
        push_cap(lua, src, *c, &mut out)?;
    }
    Ok(out)
}

fn find_or_match(
    lua: &Lua,
    meter: &Meter,
    args: (mlua::LuaString, mlua::LuaString, Option<i64>, Value),
    find: bool,
) -> mlua::Result<MultiValue> {
    let (s, p, init, plain) = args;
    let (src, pat) = (s.as_bytes(), p.as_bytes());
    let plain = !matches!(plain, Value::Nil | Value::Boolean(false));
    with_matcher(lua, meter, &src, &pat, |m| {
        let found = pattern::find(m, init, plain, find).map_err(|e| pat_err(lua, meter, e))?;
        let Some(f) = found else { return Ok(MultiValue::from_vec(vec![Value::Nil])) };
        let mut out = MultiValue::new();
        if find {
            out.push_back(Value::Integer(f.start as i64 + 1));
            out.push_back(Value::Integer(f.end as i64));
        }
        for c in f.caps {
            push_cap(lua, &src, c, &mut out)?;
        }
        Ok(out)
    })
}

/// Replaces `string.find`, `match`, `gmatch` and `gsub` with the charged matcher.
pub(super) fn install_patterns(lua: &Lua, string: &Table, meter: &Arc<Meter>) -> mlua::Result<()> {
    let m = meter.clone();
    string.set("find", lua.create_function(move |lua, a| find_or_match(lua, &m, a, true))?)?;
    let m = meter.clone();
    string.set(
        "match",
        lua.create_function(move |lua, (s, p, init): (mlua::LuaString, mlua::LuaString, Option<i64>)| {
            find_or_match(lua, &m, (s, p, init, Value::Nil), false)
        })?,
    )?;
    let m = meter.clone();
    string.set(
        "gmatch",
        lua.create_function(move |lua, (s, p, init): (mlua::LuaString, mlua::LuaString, Option<i64>)| {
            let len = s.as_bytes().len();
            let start = pattern::start_position(init.unwrap_or(1), len) - 1;
            // Past the end: an iterator that finds nothing (Lua's gmatch does the same).
            let mut from = start.min(len + 1);
            let mut last: Option<usize> = None;
            let meter = m.clone();
            lua.create_function_mut(move |lua, ()| {
                let (src, pat) = (s.as_bytes(), p.as_bytes());
                if from > src.len() {
                    return Ok(MultiValue::new());
                }
                with_matcher(lua, &meter, &src, &pat, |mt| {
                    match pattern::gmatch_next(mt, &mut from, &mut last).map_err(|e| pat_err(lua, &meter, e))? {
                        Some(caps) => caps_to_values(lua, &src, &caps),
                        None => Ok(MultiValue::new()),
                    }
                })
            })
        })?,
    )?;
    let m = meter.clone();
    string.set(
        "gsub",
        lua.create_function(move |lua, (s, p, repl, max): (mlua::LuaString, mlua::LuaString, Value, Option<i64>)| {
            let (src, pat) = (s.as_bytes(), p.as_bytes());
            let text = match &repl {
                Value::String(t) => Some(t.as_bytes().to_vec()),
                Value::Integer(_) | Value::Number(_) => lua.coerce_string(repl.clone())?.map(|t| t.as_bytes().to_vec()),
                Value::Table(_) | Value::Function(_) => None,
                other => {
                    return Err(script_error(
                        lua,
                        format!(
                            "bad argument #3 to 'gsub' (string/function/table expected, got {})",
                            other.type_name()
                        ),
                    ))
                }
            };
            let meter = &m;
            let (out, n) = with_matcher(lua, meter, &src, &pat, |mt| {
                let pe = |e: PatError| pat_err(lua, meter, e);
                pattern::gsub::<mlua::Error>(
                    mt,
                    max,
                    |mt, a, b, out| {
                        if let Some(t) = &text {
                            pattern::add_replacement(mt, t, a, b, out).map_err(pe)?;
                            return Ok(true);
                        }
                        let value: Value = match &repl {
                            Value::Function(f) => {
                                let caps = mt.captures(a, b, true).map_err(pe)?;
                                f.call(caps_to_values(lua, &src, &caps)?)?
                            }
                            Value::Table(t) => {
                                let mut key = MultiValue::new();
                                push_cap(lua, &src, mt.capture(0, a, b).map_err(pe)?, &mut key)?;
                                t.get(key.pop_front().unwrap_or(Value::Nil))?
                            }
                            _ => Value::Nil,
                        };
                        // Lua code ran (and charged itself): the matcher may only use what
                        // is left now.
                        mt.left = meter.left().saturating_sub(mt.steps);
                        match value {
                            Value::Nil | Value::Boolean(false) => {
                                out.extend_from_slice(&src[a..b]);
                                Ok(false)
                            }
                            v @ (Value::String(_) | Value::Integer(_) | Value::Number(_)) => {
                                let t = lua.coerce_string(v)?.map(|t| t.as_bytes().to_vec()).unwrap_or_default();
                                mt.bytes(t.len()).map_err(pe)?;
                                out.extend_from_slice(&t);
                                Ok(true)
                            }
                            v => Err(script_error(lua, format!("invalid replacement value (a {})", v.type_name()))),
                        }
                    },
                    MAX_RESULT,
                    pe,
                )
            })?;
            let result = match out {
                Some(bytes) => lua.create_string(&bytes)?,
                None => s.clone(),
            };
            Ok((result, n))
        })?,
    )?;
    Ok(())
}
