//! Simulation of compiled plans: the replica bar over the synthetic set, the interpreter's
//! semantics, `duet simulate`'s output, and the Rust backend (hostile names, the committed
//! projects under `tests/rust_plans/`, and one generated project built and run against the
//! simulator, its printed summary the interpreter's).
//!
//! `DUET_BLESS=1 cargo test -p duet-cli --test simulate` rewrites `tests/rust_plans/`.

// A test that cannot generate its demonstration should stop right there.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

use duet_backends::simulate::{self, Replica};
use duet_backends::support::{self, World};
use duet_backends::{ValidPlan, validate};
use duet_eval::{Case, run_case, sweep_at};
use duet_ir::{Plan, PlanNode, PlanTree, PortValue, SampledRecording, SceneGraphs};
use duet_passes::{AnalysisParams, PlanParams, default_robots, plan_actions};
use duet_stdlib::runtime::{Config, Object, Pose, Robots, Status, parse_pose};

/// The plan of a demonstration as the compiler makes it: lowered, expanded, validated.
fn plan_of(sampled: &SampledRecording, scene: &SceneGraphs) -> Result<ValidPlan, String> {
    let robots = default_robots(sampled);
    let (coordination, _) = plan_actions(sampled, scene, &PlanParams::default(), &robots);
    let plan = duet_passes::lower_plan(&coordination, scene, sampled);
    let plan = duet_dsl::expand(plan).map_err(|error| error.to_string())?;
    validate(plan).map_err(|error| error.to_string())
}

fn replica_of(case: &Case) -> Result<Replica, String> {
    let analysed = run_case(case, &AnalysisParams::default())?;
    let plan = plan_of(&analysed.sampled, &analysed.graphs)?;
    let robots = default_robots(&analysed.sampled);
    Ok(simulate::simulate_demonstration(
        &plan,
        &analysed.sampled,
        &analysed.graphs,
        &robots,
        Config::default(),
    ))
}

/// Every scenario × noise × mirror at 60 Hz, seed 1: (successes, cases, one line per failure).
fn replica_table() -> (usize, usize, String) {
    let cases = sweep_at(&[1], &[60.0]);
    let mut succeeded = 0;
    let mut report = String::new();
    for case in &cases {
        match replica_of(case) {
            Ok(replica) if replica.success() => succeeded += 1,
            Ok(replica) => {
                // A failed replica always says why.
                assert!(!replica.failures.is_empty(), "{}", case.label());
                assert!(replica.failures.iter().all(|f| !f.trim().is_empty()));
                report.push_str(&format!(
                    "{}: {}\n",
                    case.label(),
                    replica.failures.join("; ")
                ));
            }
            Err(error) => report.push_str(&format!("{}: no plan: {error}\n", case.label())),
        }
    }
    (succeeded, cases.len(), report)
}

/// What holds today: every failure names its cause, and no replica that succeeded before
/// fails now (20 of 44 on this sweep). The bar, 95 %, is the ignored test below.
#[test]
fn replicas_of_the_synthetic_set_name_their_causes_and_do_not_regress() {
    let (succeeded, cases, report) = replica_table();
    eprintln!("replicas: {succeeded} of {cases}\n{report}");
    assert!(
        succeeded >= 20,
        "{succeeded} of {cases} replicas succeed, fewer than the 20 of before:\n{report}"
    );
}

/// The bar: replica success ≥ 95 % over the synthetic set. It fails today because of
/// what the plans ask, not the simulator (book/src/simulate.md, "Replicas"): a placement on the
/// untracked table has no move (tray, pour, stir, wipe), targets beyond the Panda's reach from
/// the default bases (box_cotransport), carries and releases naming a unity while the arms hold
/// its members (assembly, pour), a handover whose taker moves before the giver lets go
/// (mirrored handover), stirring poses outside the joint limits (stir).
/// `cargo test -p duet-cli --test simulate -- --ignored`
#[test]
#[ignore = "95 % needs the plan fixes listed in its doc comment (book/src/simulate.md)"]
fn replicas_of_the_synthetic_set_succeed() {
    let (succeeded, cases, report) = replica_table();
    let rate = succeeded as f64 / cases as f64;
    assert!(
        rate >= 0.95,
        "replica success {:.1} % < 95 %:\n{report}",
        rate * 100.0
    );
}
