//! stack: room for the recursion of the front end on any caller's thread. Every walk of
//! the syntax tree (parse, resolve, desugar, elaborate, and the drop of a tree) recurses
//! as deep as the tree, which the language bounds (nesting 256, chains of 100 000
//! operands: E0105, E0106); that bound needs more stack than a spawned thread's 2 MiB
//! in a debug build. The public entry points ([`crate::Model`]'s methods) run on a
//! fresh, lazily committed 1 GiB segment (stacker) unless the current stack has
//! [`RED_ZONE`] left, as the `lmi` command's own worker thread has.

/// Below this much remaining stack, an entry point switches to a fresh segment.
pub const RED_ZONE: usize = 64 << 20;

/// The size of that segment (reserved, committed only as deep as the run recurses).
pub const SEGMENT: usize = 1 << 30;

/// Run `f` with at least [`RED_ZONE`] of stack.
pub fn deep<R>(f: impl FnOnce() -> R) -> R {
    stacker::maybe_grow(RED_ZONE, SEGMENT, f)
}
