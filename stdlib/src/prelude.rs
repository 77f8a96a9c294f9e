//! The DSL prelude: the standard subtrees of the coordination modes, written in Duet's task
//! DSL (`stdlib/prelude.duet`) and embedded in the binary.
//!
//! Plan lowering emits calls of these subtrees (`reach`, `carry`, `hold_until`, `track`);
//! `duet-dsl` expands each call into its definition before a backend sees the plan, so the
//! shape of every standard subtree is written once, here.

/// The text of `stdlib/prelude.duet`.
pub const PRELUDE: &str = include_str!("../prelude.duet");
