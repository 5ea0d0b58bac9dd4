//! The allocator: every byte Lua allocates during a call is charged, through a counting
//! allocator put in front of mlua's (which keeps the memory cap and its count).

use std::ffi::c_void;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use mlua::Lua;

use super::Meter;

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
