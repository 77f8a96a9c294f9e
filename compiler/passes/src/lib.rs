//! Duet's passes: plain functions from one IR to the next, named by what they compute.
//!
//! Architecture invariant: passes see only the IR (`duet-ir`) and do no IO (this crate's
//! `clippy.toml` forbids it). The one other crate they use is `duet-stdlib`'s robot model
//! (the Panda's kinematics and limits), so that the compiler and the runtime agree on what an
//! arm can reach. Each pass's output can be checked with `duet_ir::validate_*`.

pub mod condition;
pub mod coordination;
pub mod grasps;
pub mod interactions;
pub mod patterns;
pub mod plan;
pub mod primitives;

pub use condition::{ConditioningParams, condition};
pub use coordination::{CoordinationParams, infer_coordination};
pub use duet_ir::pose_text;
pub use grasps::{GraspParams, retarget_grasps};
pub use interactions::{AnalysisParams, detect_interactions};
pub use patterns::{PatternParams, recognise_patterns};
pub use plan::lower_plan;
pub use primitives::{allocate_arms, default_robots, extract_primitives};

/// Parameters of the passes after interaction detection: coordination, motion patterns and
/// grasp retargeting. Every one can be overridden in the manifest's `[analysis]` table.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanParams {
    /// Segmentation into units.
    pub coordination: CoordinationParams,
    /// Recognition of learned motions.
    pub patterns: PatternParams,
    /// Retargeting of human grasps to the Franka Hand.
    pub grasps: GraspParams,
}

impl PlanParams {
    /// Every parameter, with its name as the manifest's `[analysis]` table spells it.
    pub fn parameters() -> Vec<duet_stdlib::parameters::Parameter> {
        let mut parameters = CoordinationParams::parameters();
        parameters.extend(PatternParams::parameters());
        parameters.extend(GraspParams::parameters());
        parameters
    }

    /// Sets the parameter `name`; `false` when there is no such parameter.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        self.coordination.set(name, value)
            || self.patterns.set(name, value)
            || self.grasps.set(name, value)
    }

    /// The value of the parameter `name`.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.coordination
            .get(name)
            .or_else(|| self.patterns.get(name))
            .or_else(|| self.grasps.get(name))
    }
}

/// One warning per stretch in which an object is in the air, not falling, and no hand holds
/// it ([`duet_ir::SceneGraphs::airborne`]): "`cup` is in the air 2.41–5.05 s and no hand
/// holds it".
pub fn unheld_warnings(
    scene: &duet_ir::SceneGraphs,
    sampled: &duet_ir::SampledRecording,
) -> Vec<duet_ir::Diagnostic> {
    let time = |frame: usize| {
        sampled
            .clock
            .time(frame.min(sampled.clock.frames.saturating_sub(1)))
    };
    scene
        .airborne
        .iter()
        .flat_map(|airborne| {
            airborne.unheld.iter().map(move |&(start, end)| {
                duet_ir::Diagnostic::warning(
                    duet_ir::Code::Unheld,
                    format!(
                        "`{}` is in the air {:.2}–{:.2} s and no hand holds it",
                        sampled.entity_name(airborne.object),
                        time(start),
                        time(end)
                    ),
                )
            })
        })
        .collect()
}

/// The passes from scene graphs to robot actions, in order: coordination inference and
/// segmentation, primitive extraction, learned motion patterns, role allocation, grasp
/// retargeting. Returns the units with their primitives (arms allocated) and a warning for
/// every pose no arm reaches and every object in the air that no hand holds. `runtime` is the runtime the plan will run on: grasps are
/// retargeted to keep clear of its stop distance.
pub fn plan_actions(
    sampled: &duet_ir::SampledRecording,
    scene: &duet_ir::SceneGraphs,
    params: &PlanParams,
    robots: &duet_ir::Robots,
    runtime: &duet_stdlib::runtime::Config,
) -> (duet_ir::Coordination, Vec<duet_ir::Diagnostic>) {
    let mut coordination = infer_coordination(sampled, scene, &params.coordination);
    let mut actions = extract_primitives(&coordination, scene, sampled);
    let patterns = recognise_patterns(scene, sampled, &params.patterns);
    actions.extend(patterns::pattern_primitives(
        &coordination,
        &patterns,
        scene,
        sampled,
    ));
    actions.sort_by_key(|primitive| {
        (
            primitive.frame,
            primitive.unit,
            primitive.hand,
            primitive.action,
        )
    });
    coordination.primitives = actions;
    let mut warnings = unheld_warnings(scene, sampled);
    warnings.extend(allocate_arms(
        &mut coordination.primitives,
        robots,
        scene,
        sampled,
    ));
    warnings.extend(retarget_grasps(
        &mut coordination,
        scene,
        sampled,
        robots,
        runtime,
        &params.grasps,
    ));
    (coordination, warnings)
}
