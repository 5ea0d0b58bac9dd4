//! The short names the engine keys things by (clips, sounds, kinds, states, tags, token
//! pools), interned as `&'static str`: the built-in data (`attacks`, `tokens`) and the
//! scripts' (`script::kinds`, the `self` handle) intern theirs here.

use super::enemy::MAX_NAME_BYTES;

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
