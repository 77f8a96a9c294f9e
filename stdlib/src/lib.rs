//! Duet's standard library: what every backend shares.
//!
//! - [`catalog`]: the custom behaviour-tree nodes, the single source of truth for their names,
//!   kinds and ports;
//! - [`prelude`]: the standard subtrees, written in the DSL;
//! - [`runtime`]: the world model and one method per catalog node, on simulated or real arms;
//! - [`execution`]: the control-node semantics of a run on the runtime, which `duet simulate`'s
//!   interpreter and every generated Rust plan share;
//! - [`parameters`]: named parameters declared once (field, default, unit, doc), for the
//!   passes' parameter structs and the runtime's `Config`.

pub mod catalog;
pub mod execution;
pub mod parameters;
pub mod prelude;
pub mod runtime;
