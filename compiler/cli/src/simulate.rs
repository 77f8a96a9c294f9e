//! `duet simulate`: compiles a demonstration, runs its plan on two simulated Pandas in the world
//! seeded from the demonstration, and checks the replica (every manipulated object within 2 cm
//! and 10° of where the demonstration left it, no safety stop). Also `duet compile --emit
//! rust` (`emit_rust.rs`), which writes the same plan and world as a Cargo project.
//!
//! The simulation takes a plan and a demonstration to seed the world from
//! ([`simulate_plan`]): the demonstration's own plan, or a DSL plan or a BehaviorTree.CPP
//! document with the recording given by `--demo`.

use std::path::Path;

use duet_backends::ValidPlan;
use duet_backends::simulate::{Replica, replica_text, simulate_demonstration};
use duet_frontend::{Place, ReadError};
use duet_ir::Code;

use crate::RecordingArgs;
use crate::plan_file::{Demonstration, demonstration_and_plan};

/// Runs `plan` in the world of `demonstration` and checks the replica against it, on the
/// session's runtime.
pub fn simulate_plan(plan: &ValidPlan, demonstration: &Demonstration) -> Replica {
    simulate_demonstration(
        plan,
        &demonstration.sampled,
        &demonstration.scene,
        &demonstration.robots,
        demonstration.session.parameters().runtime,
    )
}

/// Runs `duet simulate`: prints the replica; an error (exit status 1) when it fails.
pub fn run(args: &RecordingArgs, demo: Option<&Path>) -> Result<(), ReadError> {
    let (demonstration, plan) = demonstration_and_plan(args, demo)?;
    let replica = simulate_plan(&plan, &demonstration);
    let text = format!(
        "{}: the plan simulated on two Pandas\n{}",
        demonstration.session.source(),
        replica_text(&replica)
    );
    {
        use std::io::Write as _;
        // A closed pipe is not an error of the simulation.
        let _ = std::io::stdout().write_all(text.as_bytes());
    }
    match replica.failures.as_slice() {
        [] => Ok(()),
        [first, rest @ ..] => Err(ReadError::error(
            Code::ReplicaFailed,
            demonstration.session.source(),
            Place::File,
            format!(
                "the replica failed: {first}{}",
                if rest.is_empty() {
                    String::new()
                } else {
                    format!(" (and {} more causes above)", rest.len())
                }
            ),
        )),
    }
}
