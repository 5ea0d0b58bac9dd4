//! What one script call may cost, in deterministic units, and the library functions charged
//! by the work they do. The instruction hook alone bounds VM instructions only: one C call
//! (a backtracking pattern, `string.rep`, `table.concat` over a huge table, a long `..`)
//! could run for seconds inside a single instruction. So:
//!
//! - every VM instruction costs 1 unit (counted by the hook in batches of `HOOK_EVERY`);
//! - every `BYTES_PER_UNIT` bytes the Lua allocator hands out during the call cost 1 unit
//!   (strings built by `..`, `tostring`, `string.*`, tables, closures: all of it);
//! - every pattern-matcher step costs 1 unit (`pattern.rs` replaces Lua's matcher);
//! - library functions that touch many elements without allocating (`table.concat`,
//!   `table.unpack`, `table.sort`, `table.insert`/`remove`/`move`, `string.byte`/`char`,
//!   `utf8.*`) cost 1 unit per element, charged before they run; results over `MAX_RESULT`
//!   bytes are refused before they are built;
//! - `load` costs 1 unit per byte of source.
//!
//! Units never depend on time, so a replay with a mod is the same on any machine. Behind
//! them stands a wall-clock watchdog (`WATCHDOG`), logged when it fires, as a last fuse.

use std::ffi::c_void;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use mlua::{Function, Lua, MultiValue, Table, Value};

use super::api::here;
use super::pattern::{self, Cap, Matcher, PatError};

/// Units one call (one enemy's `update` or `enter`, or a file's top level) may spend.
pub const CALL_BUDGET: u64 = 200_000;
/// Bytes allocated per unit.
pub const BYTES_PER_UNIT: u64 = 32;
/// The instruction hook's batch.
pub const HOOK_EVERY: u32 = 1000;
/// Lua call depth (frames, Lua and library) a call may reach.
pub const MAX_CALL_DEPTH: usize = 200;
/// The largest string or element count one library call may produce.
pub const MAX_RESULT: usize = 4 << 20;
/// The last fuse: a call running this long (whatever its units) is stopped and logged. A
/// full budget takes about a millisecond in a release build; debug builds run the Rust
/// matcher some ten times slower, so their fuse is longer.
pub const WATCHDOG: Duration = Duration::from_millis(if cfg!(debug_assertions) { 500 } else { 50 });
/// Units every call of a charged library function costs up front, besides its work: a call
/// into Rust (arguments, results, the hook) costs about as much as this many instructions.
pub const LIB_CALL_UNITS: u64 = 20;
/// Nested pattern functions (a gsub replacement function calling gsub ...): each level holds
/// a matcher on the Rust stack.
const MAX_PATTERN_NESTING: u32 = 8;

/// The running call's account, shared by the hook, the allocator and the library wrappers.
pub struct Meter {
    units: AtomicU64,
    allocated: AtomicU64,
    tripped: AtomicBool,
    nesting: AtomicU64,
    started: Mutex<Option<Instant>>,
    /// How many times the watchdog fired (it should never, the units fire first).
    pub watchdog_fired: AtomicU64,
}

impl Meter {
    pub fn new() -> Arc<Meter> {
        Arc::new(Meter {
            units: AtomicU64::new(0),
            allocated: AtomicU64::new(0),
            tripped: AtomicBool::new(false),
            nesting: AtomicU64::new(0),
            started: Mutex::new(None),
            watchdog_fired: AtomicU64::new(0),
        })
    }

    /// A new call: a full budget and the watchdog's clock started.
    pub fn begin(&self) {
        self.units.store(0, Ordering::Relaxed);
        self.allocated.store(0, Ordering::Relaxed);
        self.tripped.store(false, Ordering::Relaxed);
        self.nesting.store(0, Ordering::Relaxed);
        *self.started.lock().unwrap_or_else(|p| p.into_inner()) = Some(Instant::now());
    }

    pub fn end(&self) {
        self.tripped.store(false, Ordering::Relaxed);
        *self.started.lock().unwrap_or_else(|p| p.into_inner()) = None;
    }

    /// Units spent so far in this call.
    pub fn spent(&self) -> u64 {
        self.units.load(Ordering::Relaxed) + self.allocated.load(Ordering::Relaxed) / BYTES_PER_UNIT
    }

    pub fn left(&self) -> u64 {
        CALL_BUDGET.saturating_sub(self.spent())
    }

    pub fn tripped(&self) -> bool {
        self.tripped.load(Ordering::Relaxed)
    }

    fn add(&self, units: u64) {
        self.units.fetch_add(units, Ordering::Relaxed);
    }

    fn elapsed(&self) -> Option<Duration> {
        self.started.lock().unwrap_or_else(|p| p.into_inner()).map(|t| t.elapsed())
    }

    /// The error a script gets once the budget is spent (and for the rest of the call).
    fn exceeded(&self, at: &str) -> mlua::Error {
        self.tripped.store(true, Ordering::Relaxed);
        mlua::Error::RuntimeError(format!(
            "{at}: budget exceeded ({CALL_BUDGET} units in one call: 1 per instruction, pattern step or \
             element, 1 per {BYTES_PER_UNIT} bytes allocated; the limit stays for this call)"
        ))
    }

    /// The hook's check: `instructions` more were run; errors once over budget or time.
    pub fn check(&self, at: &dyn Fn() -> String, instructions: u64) -> mlua::Result<()> {
        if self.tripped() {
            return Err(self.exceeded(&at()));
        }
        self.add(instructions);
        if self.spent() > CALL_BUDGET {
            return Err(self.exceeded(&at()));
        }
        if instructions > 0 && self.elapsed().is_some_and(|t| t > WATCHDOG) {
            self.watchdog_fired.fetch_add(1, Ordering::Relaxed);
            let at = at();
            log::error!("{at}: watchdog fired: a script call ran past {} ms of wall time", WATCHDOG.as_millis());
            self.tripped.store(true, Ordering::Relaxed);
            return Err(mlua::Error::RuntimeError(format!(
                "{at}: watchdog: the call ran past {} ms of wall time",
                WATCHDOG.as_millis()
            )));
        }
        Ok(())
    }

    /// Charges `units` from a library function (before its work), or refuses it.
    pub fn charge(&self, lua: &Lua, units: u64) -> mlua::Result<()> {
        if self.tripped() || units > self.left() {
            return Err(self.exceeded(&here(lua)));
        }
        self.add(units);
        Ok(())
    }

    /// Refuses a result of `bytes` bytes that is over the cap or that the budget cannot pay
    /// for (the allocator charges it when it is made).
    pub fn afford_bytes(&self, lua: &Lua, what: &str, bytes: u64) -> mlua::Result<()> {
        if bytes > MAX_RESULT as u64 {
            return Err(mlua::Error::RuntimeError(format!(
                "{}: {what} would make {bytes} bytes (the cap is {} MiB)",
                here(lua),
                MAX_RESULT >> 20
            )));
        }
        if self.tripped() || bytes / BYTES_PER_UNIT > self.left() {
            return Err(self.exceeded(&here(lua)));
        }
        Ok(())
    }

    /// Refuses `count` elements over the cap, else charges them.
    pub fn elements(&self, lua: &Lua, what: &str, count: u64) -> mlua::Result<()> {
        if count > MAX_RESULT as u64 {
            return Err(mlua::Error::RuntimeError(format!(
                "{}: {what} would touch {count} elements (the cap is {MAX_RESULT})",
                here(lua)
            )));
        }
        self.charge(lua, count)
    }
}

// ---- The allocator: every byte Lua allocates during a call is charged ----

struct Counting {
    inner: mlua::ffi::lua_Alloc,
    inner_ud: *mut c_void,
    meter: Arc<Meter>,
}

unsafe extern "C" fn counting_alloc(ud: *mut c_void, ptr: *mut c_void, osize: usize, nsize: usize) -> *mut c_void {
    // SAFETY: `ud` is the `Counting` that `AllocHook::install` made; it outlives the state
    // (it is uninstalled before the state closes).
    let c = unsafe { &*(ud as *const Counting) };
    // With no block, `osize` is the object's type, not a size.
    let old = if ptr.is_null() { 0 } else { osize };
    if nsize > old {
        c.meter.allocated.fetch_add((nsize - old) as u64, Ordering::Relaxed);
    }
    // SAFETY: the allocator mlua installed, called as Lua would.
    unsafe { (c.inner)(c.inner_ud, ptr, osize, nsize) }
}

/// The counting allocator in front of mlua's (which keeps the memory cap and its count).
pub struct AllocHook {
    counting: *mut Counting,
}

impl AllocHook {
    /// Puts the counting allocator in front of the state's. The memory limit must be set
    /// before (mlua decides then that memory errors are possible and protects its calls).
    pub fn install(lua: &Lua, meter: Arc<Meter>) -> mlua::Result<AllocHook> {
        let mut counting = std::ptr::null_mut();
        // SAFETY: swaps the allocator function of a live state; the old one is kept and
        // every call goes through to it.
        unsafe {
            lua.exec_raw::<()>((), |state| {
                let mut inner_ud = std::ptr::null_mut();
                let inner = mlua::ffi::lua_getallocf(state, &mut inner_ud);
                counting = Box::into_raw(Box::new(Counting { inner, inner_ud, meter }));
                mlua::ffi::lua_setallocf(state, counting_alloc, counting as *mut c_void);
            })?;
        }
        Ok(AllocHook { counting })
    }

    /// Gives the state its own allocator back (before it closes, so mlua frees its own).
    pub fn uninstall(self, lua: &Lua) {
        let counting = self.counting;
        // SAFETY: `counting` came from `install`; after the swap nothing refers to it.
        unsafe {
            let (inner, inner_ud) = ((*counting).inner, (*counting).inner_ud);
            if lua
                .exec_raw::<()>((), |state| {
                    mlua::ffi::lua_setallocf(state, inner, inner_ud);
                })
                .is_ok()
            {
                drop(Box::from_raw(counting));
            }
        }
    }
}

// ---- The library, charged ----

fn rt_err(lua: &Lua, m: impl std::fmt::Display) -> mlua::Error {
    mlua::Error::RuntimeError(format!("{}: {m}", here(lua)))
}

fn pat_err(lua: &Lua, meter: &Meter, e: PatError) -> mlua::Error {
    match e {
        PatError::Bad(m) => rt_err(lua, m),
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
        return Err(rt_err(lua, format!("pattern functions nested over {MAX_PATTERN_NESTING} deep")));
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
fn install_patterns(lua: &Lua, string: &Table, meter: &Arc<Meter>) -> mlua::Result<()> {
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
                    return Err(rt_err(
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
                            v => Err(rt_err(lua, format!("invalid replacement value (a {})", v.type_name()))),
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
            return Err(rt_err(lua, format!("string.rep of {n} copies (the cap is {MAX_RESULT})")));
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
                    return Err(rt_err(lua, format!("invalid value (at index {k}) in table for 'concat'")));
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
                    return Err(rt_err(lua, "finalizers (__gc) are not allowed in scripts"));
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
        return Err(rt_err(lua, format!("load: source of {} bytes (the cap is {} MiB)", text.len(), MAX_RESULT >> 20)));
    }
    meter.charge(lua, text.len() as u64)
}

/// `math.random` on the game's generator: `u` in [0, 1). `(m)` is [1, m], `(m, n)` is
/// [m, n], over the full integer range (computed in 128 bits, so it never overflows).
pub fn random_value(u: f64, m: Option<i64>, n: Option<i64>) -> Result<Value, &'static str> {
    let (lo, hi) = match (m, n) {
        (None, None) => return Ok(Value::Number(u)),
        // Lua's random(0): an integer with every bit random.
        (Some(0), None) => (i64::MIN, i64::MAX),
        (Some(m), None) => (1, m),
        (Some(m), Some(n)) => (m, n),
        (None, Some(_)) => return Err("bad argument #1 to 'random' (number expected, got nil)"),
    };
    if lo > hi {
        return Err("bad argument to 'random' (interval is empty)");
    }
    let width = hi as i128 - lo as i128 + 1;
    // u < 1, so the offset is below width; the min guards against rounding up at 2^64.
    let offset = ((u * width as f64) as i128).min(width - 1);
    Ok(Value::Integer((lo as i128 + offset) as i64))
}
