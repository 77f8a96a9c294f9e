//! Replicas of synthetic demonstrations: each case compiled through the driver exactly as
//! `duet compile` does (the rules checked, lowered, expanded through the prelude, validated)
//! and run on the simulated Pandas with the session's runtime, in the kinematic world or (with
//! the `mujoco` feature of duet-backends) in MuJoCo. The replica bars of `tests/simulate.rs`
//! and `tests/physics.rs` and the table of `duet-eval --replicas [--engine mujoco]` come from
//! here.

use duet_backends::ValidPlan;
use duet_backends::simulate::{self, Engine, Replica};
use duet_driver::Session;
use duet_ir::{SampledRecording, SceneGraphs};
use duet_passes::{AnalysisParams, PlanParams};

use crate::{Case, run_case};

/// The plan of a demonstration as the compiler makes it with the default parameters:
/// lowered, expanded, validated.
pub fn plan_of(sampled: &SampledRecording, scene: &SceneGraphs) -> Result<ValidPlan, String> {
    plan_with(sampled, scene, &PlanParams::default())
}

/// The session a demonstration is planned in: the defaults, with `params` for the passes
/// after the analysis.
fn session_with(params: &PlanParams) -> Session {
    let mut session = Session::new("demonstration");
    session.parameters_mut().plan = *params;
    session
}

/// The plan of a demonstration with `params`.
pub fn plan_with(
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    params: &PlanParams,
) -> Result<ValidPlan, String> {
    let session = session_with(params);
    let actions = session.actions(sampled, scene);
    session
        .plan(&actions.coordination, scene, sampled)
        .map_err(|error| error.message)
}

/// Generates, compiles (with `params`) and simulates one case in the kinematic world; `Err`
/// when it has no valid plan.
pub fn replica_of(case: &Case, params: &PlanParams) -> Result<Replica, String> {
    replica_in(Engine::Kinematic, case, params)
}

/// Which shapes physics gives the objects of a synthetic case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShapeSource {
    /// Estimated from the recording and the plan's grasps, as for a recording without
    /// `[objects.NAME]` shapes (what `duet simulate` does today).
    Estimated,
    /// The generator's true extents (boxes about the objects' centres).
    True,
}

/// [`replica_of`] judged by `engine`, physics with estimated shapes; `Err` when it has no
/// valid plan or this build lacks the engine (the error says what to install).
pub fn replica_in(engine: Engine, case: &Case, params: &PlanParams) -> Result<Replica, String> {
    replica_with(engine, case, params, ShapeSource::Estimated)
}

/// [`replica_in`] with the objects' shapes from `shapes`.
pub fn replica_with(
    engine: Engine,
    case: &Case,
    params: &PlanParams,
    shapes: ShapeSource,
) -> Result<Replica, String> {
    let analysed = run_case(case, &AnalysisParams::default())?;
    let session = session_with(params);
    let plan = plan_with(&analysed.sampled, &analysed.graphs, params)?;
    let known: simulate::Shapes = match shapes {
        ShapeSource::Estimated => simulate::Shapes::new(),
        ShapeSource::True => analysed
            .demo
            .names()
            .iter()
            .filter_map(|name| {
                let size = analysed.demo.object_size(name)?;
                Some((
                    name.clone(),
                    duet_stdlib::runtime::mujoco::given_box(size, None),
                ))
            })
            .collect(),
    };
    simulate::simulate_with(
        engine,
        &plan,
        &analysed.sampled,
        &analysed.graphs,
        &session.robots(&analysed.sampled),
        session.parameters().runtime,
        &known,
    )
}

/// The replicas of `cases` (compiled with `params`) in the kinematic world: how many
/// succeeded, and one line per failure naming the case and its causes.
pub fn replica_table(cases: &[Case], params: &PlanParams) -> (usize, Vec<String>) {
    replica_table_in(Engine::Kinematic, cases, params)
}

/// [`replica_table`] judged by `engine`, physics with estimated shapes.
pub fn replica_table_in(
    engine: Engine,
    cases: &[Case],
    params: &PlanParams,
) -> (usize, Vec<String>) {
    replica_table_with(engine, cases, params, ShapeSource::Estimated)
}

/// [`replica_table_in`] with the objects' shapes from `shapes`.
pub fn replica_table_with(
    engine: Engine,
    cases: &[Case],
    params: &PlanParams,
    shapes: ShapeSource,
) -> (usize, Vec<String>) {
    let mut succeeded = 0;
    let mut failures = Vec::new();
    for case in cases {
        match replica_with(engine, case, params, shapes) {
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
