//! The rest of the library, charged by the work it does: functions that touch many elements
//! or build large results are charged (or refused) before they run, `table.concat` is
//! rewritten to charge as it goes, `load` is charged by its source, and metatables with
//! finalizers are refused.

use std::sync::Arc;

use mlua::{Function, Lua, MultiValue, Table, Value};

use super::patterns::install_patterns;
use super::{Meter, LIB_CALL_UNITS, MAX_RESULT};
use crate::script::errors::script_error;
use crate::script::pattern;

/// Wraps `lib.name` so that `cost(lua, args)` runs (and may refuse) before the original.
fn wrap(
    lua: &Lua,
    lib: &Table,
    name: &str,
    cost: impl Fn(&Lua, &MultiValue) -> mlua::Result<()> + 'static,
) -> mlua::Result<()> {
    let original: Function = lib.get(name)?;
    let meter = lua.app_data_ref::<Arc<Meter>>().map(|m| m.clone());
    lib.set(
        name,
        lua.create_function(move |lua, args: MultiValue| {
            if let Some(m) = &meter {
                m.charge(lua, LIB_CALL_UNITS)?;
            }
            cost(lua, &args)?;
            original.call::<MultiValue>(args)
        })?,
    )
}

fn int_arg(args: &MultiValue, i: usize) -> Option<i64> {
    match args.get(i) {
        Some(Value::Integer(n)) => Some(*n),
        Some(Value::Number(n)) if n.fract() == 0.0 && n.is_finite() => Some(*n as i64),
        _ => None,
    }
}

fn str_len(args: &MultiValue, i: usize) -> u64 {
    match args.get(i) {
        Some(Value::String(s)) => s.as_bytes().len() as u64,
        Some(Value::Integer(_) | Value::Number(_)) => 24,
        _ => 0,
    }
}

/// The length `#t` of a table argument (with its __len), 0 for anything else.
fn table_len(args: &MultiValue, i: usize) -> mlua::Result<i64> {
    match args.get(i) {
        Some(Value::Table(t)) => Ok(t.len()?),
        _ => Ok(0),
    }
}

/// Elements in i..=j (Lua's ranges), 0 when empty.
fn span(i: i64, j: i64) -> u64 {
    if j < i {
        0
    } else {
        (j as i128 - i as i128 + 1).min(u64::MAX as i128) as u64
    }
}

fn install_charges(lua: &Lua, meter: &Arc<Meter>) -> mlua::Result<()> {
    let g = lua.globals();
    let string: Table = g.get("string")?;
    let table: Table = g.get("table")?;
    let utf8: Table = g.get("utf8")?;

    let m = meter.clone();
    wrap(lua, &string, "rep", move |lua, a| {
        let n = int_arg(a, 1).unwrap_or(0).max(0) as u128;
        let bytes = n * str_len(a, 0) as u128 + n.saturating_sub(1) * str_len(a, 2) as u128;
        m.afford_bytes(lua, "string.rep", bytes.min(u64::MAX as u128) as u64)?;
        // Lua's loop runs once a copy even when the copies are empty: the count is work too.
        if n > MAX_RESULT as u128 {
            return Err(script_error(lua, format!("string.rep of {n} copies (the cap is {MAX_RESULT})")));
        }
        m.afford_bytes(lua, "string.rep", n as u64)
    })?;
    for name in ["upper", "lower", "reverse"] {
        let m = meter.clone();
        let what = format!("string.{name}");
        wrap(lua, &string, name, move |lua, a| m.afford_bytes(lua, &what, str_len(a, 0)))?;
    }
    let m = meter.clone();
    wrap(lua, &string, "format", move |lua, a| {
        // Every conversion is at most a few hundred bytes (Lua caps widths at two digits);
        // a string or %q may double.
        let bytes: u64 =
            a.iter().map(|v| if let Value::String(s) = v { 2 * s.as_bytes().len() as u64 + 2 } else { 512 }).sum();
        m.afford_bytes(lua, "string.format", bytes)
    })?;
    let m = meter.clone();
    wrap(lua, &string, "byte", move |lua, a| {
        let len = str_len(a, 0) as i64;
        let i = int_arg(a, 1).unwrap_or(1);
        let i = pattern::start_position(i, len as usize) as i64;
        let j = match int_arg(a, 2) {
            Some(j) if j < 0 => len + j + 1,
            Some(j) => j.min(len),
            None => i,
        };
        m.elements(lua, "string.byte", span(i, j.min(len)))
    })?;
    let m = meter.clone();
    wrap(lua, &string, "char", move |lua, a| m.elements(lua, "string.char", a.len() as u64))?;
    let m = meter.clone();
    wrap(lua, &utf8, "char", move |lua, a| m.elements(lua, "utf8.char", a.len() as u64))?;
    for name in ["len", "codepoint", "offset"] {
        let m = meter.clone();
        let what = format!("utf8.{name}");
        // They scan the subject: its length (or the range asked for) in elements.
        wrap(lua, &utf8, name, move |lua, a| m.elements(lua, &what, str_len(a, 0) / 4 + 1))?;
    }
    let m = meter.clone();
    wrap(lua, &table, "unpack", move |lua, a| {
        let i = int_arg(a, 1).unwrap_or(1);
        let j = match int_arg(a, 2) {
            Some(j) => j,
            None => table_len(a, 0)?,
        };
        m.elements(lua, "table.unpack", span(i, j))
    })?;
    for name in ["insert", "remove"] {
        let m = meter.clone();
        let what = format!("table.{name}");
        // Shifts the elements after the position (all of them at worst).
        wrap(lua, &table, name, move |lua, a| m.elements(lua, &what, table_len(a, 0)?.max(0) as u64 + 1))?;
    }
    let m = meter.clone();
    wrap(lua, &table, "move", move |lua, a| {
        m.elements(lua, "table.move", span(int_arg(a, 1).unwrap_or(1), int_arg(a, 2).unwrap_or(0)))
    })?;
    let m = meter.clone();
    wrap(lua, &table, "sort", move |lua, a| {
        let n = table_len(a, 0)?.max(0) as u64;
        // n log2 n comparisons (a comparison function's own instructions count too).
        let log = 64 - n.leading_zeros() as u64;
        m.elements(lua, "table.sort", n.saturating_mul(log.max(1)))
    })?;
    // table.concat in Rust: it charges each element as it goes and stops at the cap, where
    // the original would build any size in one C call.
    let m = meter.clone();
    table.set(
        "concat",
        lua.create_function(move |lua, (t, sep, i, j): (Table, Option<mlua::LuaString>, Option<i64>, Option<i64>)| {
            m.charge(lua, LIB_CALL_UNITS)?;
            let sep = sep.map(|s| s.as_bytes().to_vec()).unwrap_or_default();
            let i = i.unwrap_or(1);
            let j = match j {
                Some(j) => j,
                None => t.len()?,
            };
            let mut out = Vec::new();
            let mut k = i;
            while k <= j {
                m.charge(lua, 1)?;
                let v: Value = t.get(k)?;
                let s = match v {
                    Value::String(_) | Value::Integer(_) | Value::Number(_) => lua.coerce_string(v)?,
                    _ => None,
                };
                let Some(s) = s else {
                    return Err(script_error(lua, format!("invalid value (at index {k}) in table for 'concat'")));
                };
                out.extend_from_slice(&s.as_bytes());
                if k < j {
                    out.extend_from_slice(&sep);
                }
                m.afford_bytes(lua, "table.concat", out.len() as u64)?;
                if k == i64::MAX {
                    break;
                }
                k += 1;
            }
            lua.create_string(&out)
        })?,
    )?;
    install_patterns(lua, &string, meter)?;
    Ok(())
}

/// The sandbox's charged library: patterns in Rust, library functions charged by their
/// work, `load` by its source, and no finalizers.
pub fn install(lua: &Lua, meter: &Arc<Meter>) -> mlua::Result<()> {
    // For `wrap` (the meter as app data while the library is built).
    lua.set_app_data(meter.clone());
    install_charges(lua, meter)?;
    lua.remove_app_data::<Arc<Meter>>();
    let g = lua.globals();
    // Finalizers would run whenever the collector decides, inside some other enemy's call,
    // charged to it: a metatable with __gc is refused (in Lua 5.4 only a __gc present when
    // setmetatable runs marks the object, so adding it later does nothing).
    let raw_setmt: Function = g.get("setmetatable")?;
    g.set(
        "setmetatable",
        lua.create_function(move |lua, (t, mt): (Value, Value)| {
            if let Value::Table(mt) = &mt {
                if !matches!(mt.raw_get::<Value>("__gc")?, Value::Nil) {
                    return Err(script_error(lua, "finalizers (__gc) are not allowed in scripts"));
                }
            }
            raw_setmt.call::<Value>((t, mt))
        })?,
    )?;
    // The string metatable is shared by every script: hidden, so no script can change what
    // `s:find` means for the others.
    let string_mt: Option<Table> = lua.load("return getmetatable('')").eval()?;
    if let Some(mt) = string_mt {
        mt.set("__metatable", "locked")?;
    }
    Ok(())
}

/// `load`'s charge: compiling costs about as much per byte as an instruction.
pub fn charge_source(lua: &Lua, meter: &Meter, text: &[u8]) -> mlua::Result<()> {
    if text.len() > MAX_RESULT {
        return Err(script_error(
            lua,
            format!("load: source of {} bytes (the cap is {} MiB)", text.len(), MAX_RESULT >> 20),
        ));
    }
    meter.charge(lua, text.len() as u64)
}
