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
//!
//! The meter (units, the watchdog) is here; the counting allocator is in `alloc`, the charged
//! pattern functions in `patterns`, and the rest of the charged library in `library`.

mod alloc;
mod library;
mod patterns;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use mlua::{Lua, Value};

use super::errors::{here, script_error};
pub use alloc::AllocHook;
pub use library::{charge_source, install};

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
            return Err(script_error(
                lua,
                format!("{what} would make {bytes} bytes (the cap is {} MiB)", MAX_RESULT >> 20),
            ));
        }
        if self.tripped() || bytes / BYTES_PER_UNIT > self.left() {
            return Err(self.exceeded(&here(lua)));
        }
        Ok(())
    }

    /// Refuses `count` elements over the cap, else charges them.
    pub fn elements(&self, lua: &Lua, what: &str, count: u64) -> mlua::Result<()> {
        if count > MAX_RESULT as u64 {
            return Err(script_error(lua, format!("{what} would touch {count} elements (the cap is {MAX_RESULT})")));
        }
        self.charge(lua, count)
    }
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
