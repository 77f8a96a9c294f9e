//! Replicas of synthetic demonstrations: each case compiled exactly as `duet compile` does
//! (lowered, expanded through the prelude, validated) and run on the simulated Pandas. The
//! replica bar of `tests/simulate.rs` and the table of `duet-eval --replicas` come from here.

use duet_backends::simulate::{self, Replica};
use duet_backends::{ValidPlan, validate};
use duet_ir::{SampledRecording, SceneGraphs};
use duet_passes::{AnalysisParams, PlanParams, default_robots, plan_actions};
use duet_stdlib::runtime::Config;

use crate::{Case, run_case};

/// The plan of a demonstration as the compiler makes it with the default parameters:
/// lowered, expanded, validated.
pub fn plan_of(sampled: &SampledRecording, scene: &SceneGraphs) -> Result<ValidPlan, String> {
    plan_with(sampled, scene, &PlanParams::default())
}

/// The plan of a demonstration with `params`.
pub fn plan_with(
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    params: &PlanParams,
) -> Result<ValidPlan, String> {
    let robots = default_robots(sampled);
    let (coordination, _) = plan_actions(sampled, scene, params, &robots);
    let plan = duet_passes::lower_plan(&coordination, scene, sampled);
    let plan = duet_dsl::expand(plan).map_err(|error| error.to_string())?;
    validate(plan).map_err(|error| error.to_string())
}

/// Generates, compiles (with `params`) and simulates one case; `Err` when it has no valid
/// plan.
pub fn replica_of(case: &Case, params: &PlanParams) -> Result<Replica, String> {
    let analysed = run_case(case, &AnalysisParams::default())?;
    let plan = plan_with(&analysed.sampled, &analysed.graphs, params)?;
    let robots = default_robots(&analysed.sampled);
    Ok(simulate::simulate_demonstration(
        &plan,
        &analysed.sampled,
        &analysed.graphs,
        &robots,
        Config::default(),
    ))
}

/// The replicas of `cases` (compiled with `params`): how many succeeded, and one line per
/// failure naming the case and its causes.
pub fn replica_table(cases: &[Case], params: &PlanParams) -> (usize, Vec<String>) {
    let mut succeeded = 0;
    let mut failures = Vec::new();
    for case in cases {
        match replica_of(case, params) {
            Ok(replica) if replica.success() => succeeded += 1,
            Ok(replica) => failures.push(format!(
                "{}: {}",
                case.label(),
                if replica.failures.is_empty() {
                    "failed without a cause".to_owned()
                } else {
                    replica.failures.join("; ")
                }
            )),
            Err(error) => failures.push(format!("{}: no plan: {error}", case.label())),
        }
    }
    (succeeded, failures)
}
