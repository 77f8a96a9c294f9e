//! Duet's passes: plain functions from one IR to the next, named by what they compute.
//!
//! Architecture invariant: passes see only the IR (`duet-ir`) and do no IO (this crate's
//! `clippy.toml` forbids it). Each pass's output can be checked with `duet_ir::validate_*`.

pub mod condition;
pub mod coordination;
pub mod interactions;
pub mod plan;
pub mod primitives;

pub use condition::{ConditioningParams, condition};
pub use coordination::{CoordinationParams, infer_coordination};
pub use duet_ir::pose_text;
pub use interactions::{AnalysisParams, detect_interactions};
pub use plan::lower_plan;
pub use primitives::{PANDA_REACH_M, allocate_arms, default_robots, extract_primitives};
