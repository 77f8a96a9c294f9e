//! Duet's backends. A plan is first checked against the node catalog ([`validate`]); only a
//! [`ValidPlan`] can be printed ([`btcpp::emit`], [`rust::emit`]) or run ([`simulate::run`]),
//! so no backend ever sees a plan that names a node or a port the catalog does not define.
//!
//! - [`btcpp`]: BehaviorTree.CPP v4 XML;
//! - [`rust`]: a Cargo project that runs the plan on the runtime of `duet-stdlib`;
//! - [`simulate`]: the interpreter of a plan on the simulated arms, the world seeded from a
//!   demonstration, and the replica check.
//!
//! The execution semantics that the interpreter and the generated Rust share are
//! `duet_stdlib::execution`, which a generated project calls as a dependency.

pub mod btcpp;
pub mod rust;
pub mod simulate;
pub mod validate;

pub use validate::{PlanError, ValidPlan, validate};
