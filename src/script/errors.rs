//! The problems scripts have: the errors raised on the Rust side (naming where the calling
//! script is), and as the game keeps them: `path:line: message` out of Lua's error text, the
//! errors kept (the last 256) and logged, and a file that keeps failing muted.

use super::{Runtime, ScriptError};

/// Where the calling script is (`path:line`), for errors raised on the Rust side.
pub fn here(lua: &mlua::Lua) -> String {
    lua.inspect_stack(1, |d| {
        let src = d.source().short_src.map(|s| s.to_string()).unwrap_or_default();
        format!("{src}:{}", d.current_line().unwrap_or(0))
    })
    .unwrap_or_else(|| "?".into())
}

/// An error raised on the Rust side (an API or library function), prefixed with `here`.
pub(crate) fn script_error(lua: &mlua::Lua, m: impl std::fmt::Display) -> mlua::Error {
    mlua::Error::RuntimeError(format!("{}: {m}", here(lua)))
}

/// Messages one script file logs before it is muted: a script that fails on every tick
/// (every enemy, every callback) says so a few times and once more that it is muted, then
/// its failures are only counted (`muted_errors`), until its file changes.
pub const MAX_LOGGED_ERRORS: u32 = 5;

/// `path:line: message` out of a Lua error's text: the first such prefix of its first line,
/// else (an error raised in a library function, without a position) the first line as the
/// message and the traceback's first script position; else the whole first line.
pub(super) fn parse_error(text: &str, fallback_path: &str) -> ScriptError {
    let first = text.lines().next().unwrap_or("");
    fn position(line: &str) -> Option<(&str, String, usize)> {
        line.split_whitespace().find_map(|token| {
            let t = token.trim_end_matches(':');
            let (path, n) = t.rsplit_once(':')?;
            let n = n.parse().ok().filter(|_| path.ends_with(".lua"))?;
            Some((token, path.to_string(), n))
        })
    }
    if let Some((token, path, line)) = position(first) {
        let message = first.split_once(token).map(|(_, m)| m.trim()).unwrap_or(first).to_string();
        return ScriptError { path, line, message };
    }
    if let Some((_, path, line)) = text.lines().skip(1).find_map(position) {
        return ScriptError { path, line, message: first.trim().to_string() };
    }
    ScriptError { path: fallback_path.to_string(), line: 0, message: first.to_string() }
}

/// The problem a build without the fixed string-hash seed reports (see `sandbox.rs`).
pub(super) fn seed_problem() -> ScriptError {
    ScriptError {
        path: "(the Lua library)".into(),
        line: 0,
        message: "built without the fixed string-hash seed (.cargo/config.toml's HOST_CFLAGS): pairs order over \
                  string keys changes between runs and replays of scripts that use it break; rebuild it with \
                  `cargo clean -p mlua-sys` (make test does this by itself)"
            .into(),
    }
}

impl Runtime {
    /// Records a script error (bounded), logging it unless its file has said enough: after
    /// MAX_LOGGED_ERRORS from one file, one message says it is muted, and the rest are
    /// counted in `muted_errors`.
    pub(super) fn record_error(&mut self, se: ScriptError, detail: &str) {
        let count = self.error_counts.entry(se.path.clone()).or_insert(0);
        *count += 1;
        let count = *count;
        if count > MAX_LOGGED_ERRORS + 1 {
            self.muted_errors += 1;
            return;
        }
        let se = if count == MAX_LOGGED_ERRORS + 1 {
            self.muted_errors += 1;
            ScriptError {
                path: se.path.clone(),
                line: 0,
                message: format!(
                    "{MAX_LOGGED_ERRORS} errors from this file: muted (further errors are counted, not shown, until the file changes)"
                ),
            }
        } else {
            se
        };
        if detail.is_empty() || count > MAX_LOGGED_ERRORS {
            log::error!("{se}");
        } else {
            log::error!("{se}\n{detail}");
        }
        self.push_error(se);
    }

    /// Keeps `e` among the last 256 errors and counts it.
    pub(super) fn push_error(&mut self, e: ScriptError) {
        self.errors.push(e);
        self.errors_seen += 1;
        if self.errors.len() > 256 {
            self.errors.remove(0);
        }
    }
}
