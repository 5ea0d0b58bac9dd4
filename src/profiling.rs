//! CPU profiling hooks: spans and frame marks for the Tracy profiler, with `--features profile`
//! (docs/tools.md). Without the feature every hook compiles to nothing: the guard is zero-sized
//! with no `Drop`, and no clock is read.
//!
//! ```ignore
//! let _span = crate::profiling::span!("render.prepare"); // ends when `_span` is dropped
//! let mut phase = crate::profiling::span!("tick.hero");
//! // ...
//! crate::profiling::phase!(phase, "tick.enemies"); // ends "tick.hero", starts "tick.enemies"
//! ```
//!
//! Tracy nests a thread's zones as a stack, so spans must end in the reverse order they began:
//! a later `let` of a guard in the same scope is dropped first, which nests correctly, while
//! assigning a new guard over an old one would begin the new zone before ending the old. Phases
//! one after another in one function use `phase!`, which ends the old zone first.

#[cfg(feature = "profile")]
#[doc(hidden)]
pub use tracy_client as tracy;

/// An open span; it ends when dropped. Zero-sized without the `profile` feature.
#[must_use = "a span ends when its guard is dropped: bind it to a named variable"]
pub struct Span {
    #[cfg(feature = "profile")]
    zone: Option<tracy_client::Span>,
}

impl Span {
    /// Begins a zone at `location` (what `span!` expands to).
    #[cfg(feature = "profile")]
    #[doc(hidden)]
    #[inline]
    pub fn enter(location: &'static tracy_client::SpanLocation) -> Span {
        // The client starts before `main` (no `manual-lifetime`), so this is always Some.
        Span { zone: tracy_client::Client::running().map(|c| c.span(location, 0)) }
    }

    /// Ends this zone, then begins one at `location` (what `phase!` expands to).
    #[cfg(feature = "profile")]
    #[doc(hidden)]
    #[inline]
    pub fn next(&mut self, location: &'static tracy_client::SpanLocation) {
        self.zone = None;
        *self = Span::enter(location);
    }

    /// The span without the profiler: nothing.
    #[cfg(not(feature = "profile"))]
    #[doc(hidden)]
    #[inline(always)]
    pub const fn off() -> Span {
        Span {}
    }

    #[cfg(not(feature = "profile"))]
    #[doc(hidden)]
    #[inline(always)]
    pub fn next_off(&mut self) {}
}

/// Begins a span named by a string literal; it ends when the returned guard is dropped.
#[cfg(feature = "profile")]
macro_rules! span {
    ($name:literal) => {
        $crate::profiling::Span::enter($crate::profiling::tracy::span_location!($name))
    };
}

#[cfg(not(feature = "profile"))]
macro_rules! span {
    ($name:literal) => {
        $crate::profiling::Span::off()
    };
}

/// Ends the span in `$guard` (a `let mut` from `span!`) and begins `$name` in its place.
#[cfg(feature = "profile")]
macro_rules! phase {
    ($guard:ident, $name:literal) => {
        $guard.next($crate::profiling::tracy::span_location!($name))
    };
}

#[cfg(not(feature = "profile"))]
macro_rules! phase {
    ($guard:ident, $name:literal) => {
        $guard.next_off()
    };
}

pub(crate) use {phase, span};

/// Marks the end of a frame (one per presented or offscreen frame): Tracy's frame timeline.
#[inline(always)]
pub fn frame_mark() {
    #[cfg(feature = "profile")]
    if let Some(c) = tracy_client::Client::running() {
        c.frame_mark();
    }
}

/// Whether the profiler's client is compiled in (`--features profile`).
pub const ENABLED: bool = cfg!(feature = "profile");

#[cfg(test)]
mod tests {
    #[test]
    fn spans_nest_and_phases_follow_each_other() {
        let _outer = super::span!("test.outer");
        let mut phase = super::span!("test.first");
        super::phase!(phase, "test.second");
        super::frame_mark();
        drop(phase);
        if !super::ENABLED {
            // Off, a guard is nothing at all.
            assert_eq!(std::mem::size_of::<super::Span>(), 0);
            assert!(!std::mem::needs_drop::<super::Span>());
        }
    }
}
