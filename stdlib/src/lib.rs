//! Duet's standard library: what every backend shares.
//!
//! Today: the [`catalog`] of custom behaviour-tree nodes, the single source of truth for their
//! names, kinds and ports. The DSL prelude and the runtime that generated Rust plans link
//! against will live here too.

pub mod catalog;
pub mod parameters;
pub mod prelude;
pub mod runtime;
