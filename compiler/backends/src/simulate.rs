//! Simulation of a plan: an interpreter of a [`ValidPlan`] on the runtime's simulator, the
//! world it runs in, and the replica check against the demonstration.
//!
//! ```text
//!  demonstration ──world──▶ World (robots, objects at their first poses, unities)
//!  ValidPlan ──────run────▶ Run (status, cause, runtime Summary) ──check_replica──▶ Replica
//! ```
//!
//! - [`world`] is a pure function of the demonstration: every object at its first conditioned
//!   pose, smoothed over its first half second (as the plan's pose text, so a generated plan seeds exactly the same world), the arms
//!   where `duet_ir::Robots` puts them (the compiler's default stands them on the table, the
//!   lowest object's first height), both at the ready pose, and one object per unity.
//! - [`run`] executes a plan with BehaviorTree.CPP's semantics for nodes that finish in one
//!   tick: a sequence until a child fails, a fallback until one succeeds, a parallel node's
//!   branches in order on their arms' own clocks and then both clocks together, retries and
//!   timeouts as [`duet_stdlib::execution`] defines them (shared with the generated Rust).
//! - [`check_replica`]: every manipulated object (a member of what a hand–object interaction
//!   of the scene graphs manipulates) must end within [`POSITION_TOLERANCE_M`] and
//!   [`ANGLE_TOLERANCE_RAD`] of where the demonstration left it (the position alone where the
//!   recording has no orientation), with no safety stop and the plan succeeding. The
//!   demonstration's final pose is smoothed over its last [`REST_WINDOW_S`] (median position,
//!   mean orientation): on markerless recordings even untouched objects jitter by 2 cm and 5°
//!   between single samples.
//! - Engines ([`Engine`]): the kinematic world above, where a grasped object follows the
//!   gripper by construction, or (feature `mujoco`) [`run_mujoco`]: the same interpreter on the
//!   same runtime, whose two arm backends drive two Pandas in one MuJoCo simulation, where
//!   grasps hold by friction alone. The physics verdict ([`check_physics`]) adds its rules to
//!   the replica check: nothing dropped, the arms never touch, no link but a finger touches an
//!   object, nothing deeper than 5 mm in the table; the final poses are physics'.

use std::collections::BTreeMap;

use duet_ir::{InteractionKind, Node, PlanNode, SampledRecording, SceneGraphs};
use duet_stdlib::execution::{Cx, Run, Tick, World};
use duet_stdlib::runtime::mujoco::{PhysicsOutcome, Rule};
use duet_stdlib::runtime::pose::{position_error, rotation_error};
use duet_stdlib::runtime::{
    Config, Object, Pose, Robots, SafetyStop, Status, parse_pose, pose_text,
};
use nalgebra::Translation3;

use crate::ValidPlan;

/// How far an object may end from the demonstration's final position (m).
pub const POSITION_TOLERANCE_M: f64 = 0.02;

/// How far an object's orientation may end from the demonstration's (rad): 10°.
pub const ANGLE_TOLERANCE_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The demonstration's first and final poses of an object are smoothed over at most this
/// stretch of its rest before the first and after the last touch (s): a markerless tracker
/// drifts with a correlation time of tenths of a second, so a short window keeps its error.
pub const REST_WINDOW_S: f64 = 1.5;

/// A pose as the plan's text form would carry it (1 µm, 1e-6 of the quaternion).
fn rounded(pose: &Pose) -> Pose {
    parse_pose(&pose_text(pose)).unwrap_or(*pose)
}

/// The world of a demonstration: the arms where `robots` puts them, at the ready pose; every
/// object (entities of role object with an observation) at its [`first_pose`] (smoothed over
/// its first half second before a hand touches it), in entity order; every unity of the scene
/// graphs as one more object named like the plan names it.
pub fn world(sampled: &SampledRecording, scene: &SceneGraphs, robots: &duet_ir::Robots) -> World {
    let mut objects = Vec::new();
    for (index, entity) in sampled.entities.iter().enumerate() {
        if entity.role != duet_ir::Role::Object {
            continue;
        }
        let Some(first) = first_pose(sampled, scene, duet_ir::EntityId(index as u32)) else {
            continue;
        };
        objects.push((
            entity.name.clone(),
            Object {
                orientation_known: entity.orientation_known,
                ..Object::at(rounded(&first))
            },
        ));
    }
    let unities = (0..scene.unities.len())
        .map(|index| {
            let node = Node::Unity(duet_ir::UnityId(index as u32));
            let members = scene.unities[index]
                .members
                .iter()
                .filter_map(|id| sampled.entities.get(id.index()))
                .map(|entity| entity.name.clone())
                .collect();
            (scene.node_name(node, sampled), members)
        })
        .collect();
    World {
        robots: Robots::at(robots.bases.map(|base| rounded(&base))),
        objects,
        unities,
    }
}

/// The shapes of objects that physics knows, by object name (a manifest's `[objects.NAME]`,
/// the generator's true extents); every other object's shape is estimated.
pub type Shapes = BTreeMap<String, duet_stdlib::runtime::mujoco::Shape>;

/// Which world judges a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Engine {
    /// The runtime's own kinematic world: arms follow their trajectories exactly, a grasped
    /// object follows the gripper by construction.
    Kinematic,
    /// Two Pandas in MuJoCo (feature `mujoco`): grasps hold by friction alone.
    Mujoco,
}

impl Engine {
    /// Its name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Engine::Kinematic => "kinematic",
            Engine::Mujoco => "mujoco",
        }
    }

    /// Whether this build has it.
    pub fn available(self) -> bool {
        match self {
            Engine::Kinematic => true,
            Engine::Mujoco => cfg!(feature = "mujoco"),
        }
    }

    /// The engine `duet simulate` uses without `--engine`: MuJoCo where this build has it.
    pub fn default_engine() -> Engine {
        if Engine::Mujoco.available() {
            Engine::Mujoco
        } else {
            Engine::Kinematic
        }
    }
}

/// What to install to get the MuJoCo engine, for the error of a build without it.
pub const MUJOCO_SETUP: &str = "this duet was built without MuJoCo; to simulate in MuJoCo, install the library and build with it: `python3 -m venv .venv && .venv/bin/pip install mujoco==3.17.0`, `ln -s libmujoco.so.3.17.0 .venv/lib/python3.11/site-packages/mujoco/libmujoco.so`, `export MUJOCO_DYNAMIC_LINK_DIR=$PWD/.venv/lib/python3.11/site-packages/mujoco LD_LIBRARY_PATH=$PWD/.venv/lib/python3.11/site-packages/mujoco`, then `cargo build --release --features mujoco` (or `--engine kinematic`)";

/// Runs `plan` in `world` on two simulated arms with `config` (its `dry_run` decides nothing
/// here: the simulated arms only follow the model).
pub fn run(plan: &ValidPlan, world: &World, config: Config) -> Run {
    interpret(plan, Cx::simulated(world, config))
}

/// The one interpreter: runs the plan's main tree in `cx`, whatever arms it has.
fn interpret(plan: &ValidPlan, mut cx: Cx) -> Run {
    let trees = &plan.plan().trees;
    let result = match trees.first() {
        Some(main) => tree(&mut cx, trees, main),
        None => Ok(Status::Success),
    };
    cx.finish(result)
}

/// Runs `plan` in `world` on two Pandas in MuJoCo: the same interpreter and runtime as [`run`],
/// with the arms' commands executed by physics (`config.dry_run` is ignored: the arms are
/// commanded). Objects have their `known` shapes (a manifest's, the generator's); the others
/// are boxes estimated from the grasps of a kinematic run of the same plan (see
/// `duet_stdlib::runtime::mujoco::shapes_of`), on a table at `mujoco::table_of`. The run's summary then holds physics' final object poses.
#[cfg(feature = "mujoco")]
pub fn run_mujoco(
    plan: &ValidPlan,
    world: &World,
    config: Config,
    known: &Shapes,
) -> Result<(Run, PhysicsOutcome), String> {
    use duet_stdlib::runtime::Runtime;
    use duet_stdlib::runtime::mujoco::{engine::MujocoWorld, mjcf, shapes_of, table_of};
    let kinematic = run(plan, world, config);
    let table = table_of(&world.robots, &world.objects, known);
    let grasps = physical_grasps(world, &kinematic.summary.grasps);
    let shapes = shapes_of(&world.objects, &grasps, table, known, &world.unities);
    let scene = mjcf::scene(&world.robots, &world.objects, &shapes, table);
    let (physics, backends) = MujocoWorld::shared(&scene)?;
    let config = Config {
        dry_run: false,
        ..config
    };
    let runtime = Runtime::new(world.robots, config, backends).map_err(|stop| stop.to_string())?;
    let mut run = interpret(plan, Cx::new(runtime, world));
    let outcome = physics
        .lock()
        .map_err(|_| "the MuJoCo world's lock is poisoned".to_owned())?
        .finish(run.summary.robot_time_s);
    for (name, pose) in &outcome.objects {
        run.summary.objects.insert(name.clone(), *pose);
    }
    Ok((run, outcome))
}

/// The grasps of a kinematic run as physics sees them: a grasp of a unity (a tray with what
/// stands on it) holds its lowest member, the one the others rest on, so it is that member's
/// shape the grasp tells about. A unity's pose is its first member's; the members are taken
/// where they first stand.
#[cfg(feature = "mujoco")]
fn physical_grasps(
    world: &World,
    grasps: &[duet_stdlib::runtime::GraspRecord],
) -> Vec<duet_stdlib::runtime::GraspRecord> {
    let pose_of = |name: &str| {
        world
            .objects
            .iter()
            .find(|(object, _)| object == name)
            .map(|(_, object)| object.pose)
    };
    grasps
        .iter()
        .map(|grasp| {
            let Some((_, members)) = world.unities.iter().find(|(name, _)| *name == grasp.object)
            else {
                return grasp.clone();
            };
            let lowest = duet_stdlib::runtime::mujoco::mjcf::lowest_member(members, pose_of);
            match (members.first().and_then(|first| pose_of(first)), lowest) {
                (Some(whole), Some((member, pose))) => duet_stdlib::runtime::GraspRecord {
                    object: member.clone(),
                    tcp_in_object: pose.inverse() * whole * grasp.tcp_in_object,
                    ..grasp.clone()
                },
                _ => grasp.clone(),
            }
        })
        .collect()
}

fn tree(cx: &mut Cx, trees: &[duet_ir::PlanTree], tree: &duet_ir::PlanTree) -> Tick {
    cx.enter(&tree.id);
    let status = node(cx, trees, &tree.root)?;
    cx.leave();
    Ok(status)
}

fn node(cx: &mut Cx, trees: &[duet_ir::PlanTree], plan_node: &PlanNode) -> Tick {
    match plan_node {
        PlanNode::Sequence(children) => {
            for child in children {
                if node(cx, trees, child)? == Status::Failure {
                    return Ok(Status::Failure);
                }
            }
            Ok(Status::Success)
        }
        PlanNode::Fallback(children) => {
            for child in children {
                if node(cx, trees, child)? == Status::Success {
                    return Ok(Status::Success);
                }
            }
            Ok(Status::Failure)
        }
        PlanNode::Parallel { success, children } => {
            cx.parallel_begin();
            let mut counts = (0, 0);
            let mut decided = None;
            for child in children {
                let branch = node(cx, trees, child)?;
                decided = cx.parallel_step(&mut counts, branch, *success, children.len());
                if decided.is_some() {
                    break;
                }
            }
            cx.parallel_end();
            Ok(decided.unwrap_or(if counts.0 >= *success {
                Status::Success
            } else {
                Status::Failure
            }))
        }
        PlanNode::Retry { attempts, child } => {
            let mut guard = cx.retry_begin(*attempts);
            loop {
                if node(cx, trees, child)? == Status::Success {
                    return Ok(Status::Success);
                }
                if cx.retry_failed(&mut guard) {
                    return Ok(Status::Failure);
                }
            }
        }
        PlanNode::Timeout { msec, child } => {
            let start = cx.timeout_begin();
            let status = node(cx, trees, child)?;
            Ok(cx.timeout_end(start, *msec, status))
        }
        PlanNode::SubTree(id) => match trees.iter().find(|tree| tree.id == *id) {
            Some(called) => tree(cx, trees, called),
            // `validate` refuses undefined subtrees, so a valid plan has none.
            None => Ok(Status::Failure),
        },
        // `validate` refuses unexpanded calls, so a valid plan has none.
        PlanNode::Call { .. } => Ok(Status::Failure),
        PlanNode::Leaf { id, name, ports } => {
            let texts: BTreeMap<String, String> = ports
                .iter()
                .map(|(port, value)| (port.clone(), value.text()))
                .collect();
            cx.leaf(|rt| rt.run_leaf(id, name, &texts))
        }
    }
}

/// One manipulated object: where the simulation left it against the demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectCheck {
    /// Its name.
    pub name: String,
    /// Where the demonstration left it (smoothed over its last [`REST_WINDOW_S`]).
    pub demonstrated: Pose,
    /// Where the simulation left it (`None`: the simulation had no such object).
    pub simulated: Option<Pose>,
    /// Distance between the two (m; infinite without a simulated pose).
    pub distance_m: f64,
    /// Angle between the two (rad); `None` where the recording has no orientation.
    pub angle_rad: Option<f64>,
    /// Within both tolerances.
    pub ok: bool,
}

/// How long the human took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HumanTime {
    /// The whole demonstration (s).
    pub demonstration_s: f64,
    /// From the first grasp to the last release (the first hand–object interaction's start to
    /// the last one's end, s), if a hand grasped anything.
    pub manipulation_s: Option<f64>,
}

/// The replica check of one simulated plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Replica {
    /// The engine that judged it.
    pub engine: Engine,
    /// The run.
    pub run: Run,
    /// Every manipulated object, in entity order.
    pub objects: Vec<ObjectCheck>,
    /// The human's time.
    pub human: HumanTime,
    /// Physics' rules broken, each with the node its arm was running (MuJoCo only).
    pub contacts: Vec<BrokenRule>,
    /// What physics ran (MuJoCo only).
    pub physics: Option<PhysicsOutcome>,
    /// Why the replica fails, one line per cause; empty when it succeeds.
    pub failures: Vec<String>,
}

/// A rule of physics that a replica broke.
#[derive(Debug, Clone, PartialEq)]
pub struct BrokenRule {
    /// The rule.
    pub rule: Rule,
    /// What touched what.
    pub what: String,
    /// When it first and last happened (s, robot time).
    pub first_s: f64,
    /// See `first_s`.
    pub last_s: f64,
    /// The deepest penetration (m).
    pub depth_m: f64,
    /// The arm concerned and the node it was running when it first happened.
    pub arm: Option<duet_stdlib::runtime::Arm>,
    /// See `arm`.
    pub node: Option<String>,
}

impl Replica {
    /// True when the replica succeeds.
    pub fn success(&self) -> bool {
        self.failures.is_empty()
    }
}

/// The entities a hand manipulates at some time (members of unities included), in entity
/// order.
pub fn manipulated(scene: &SceneGraphs) -> Vec<duet_ir::EntityId> {
    let mut ids = Vec::new();
    for interaction in &scene.interactions {
        let InteractionKind::HandObject { object, .. } = interaction.kind else {
            continue;
        };
        match object {
            Node::Object(id) => ids.push(id),
            Node::Unity(unity) => {
                if let Some(unity) = scene.unities.get(unity.0 as usize) {
                    ids.extend(unity.members.iter().copied());
                }
            }
            Node::Hand(_) => {}
        }
    }
    ids.sort_unstable();
    ids.dedup();
    ids
}

/// Where the demonstration leaves an entity: over the observed frames of its final rest (after
/// the last hand–object interaction that manipulates it, at most the last [`REST_WINDOW_S`]),
/// or its last observed frame when none is in that stretch, the median of each coordinate and
/// the mean orientation.
pub fn final_pose(
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    entity: duet_ir::EntityId,
) -> Option<Pose> {
    let track = sampled.tracks.get(entity.index())?;
    let frames = sampled.clock.frames.min(track.poses.len());
    let last = (0..frames).rev().find(|&k| track.pose(k).is_some())?;
    let released = touches(scene, entity)
        .map(|interaction| interaction.end)
        .max()
        .unwrap_or(0);
    let from = frames
        .saturating_sub(window_frames(sampled))
        .max(released)
        .min(last);
    smoothed(track, from..frames)
}

/// Where the demonstration has an entity at its start, smoothed like [`final_pose`]: over the
/// observed frames of its first [`REST_WINDOW_S`], but never into the first hand–object
/// interaction that manipulates it.
pub fn first_pose(
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    entity: duet_ir::EntityId,
) -> Option<Pose> {
    let track = sampled.tracks.get(entity.index())?;
    let frames = sampled.clock.frames.min(track.poses.len());
    let first = (0..frames).find(|&k| track.pose(k).is_some())?;
    let touched = touches(scene, entity)
        .map(|interaction| interaction.start)
        .min()
        .unwrap_or(frames);
    let to = (first + window_frames(sampled))
        .min(touched)
        .min(frames)
        .max(first + 1);
    smoothed(track, first..to)
}

/// The hand–object interactions that manipulate `entity` (alone or in a unity).
fn touches(
    scene: &SceneGraphs,
    entity: duet_ir::EntityId,
) -> impl Iterator<Item = &duet_ir::Interaction> {
    scene
        .interactions
        .iter()
        .filter(move |interaction| match interaction.kind {
            InteractionKind::HandObject { object, .. } => match object {
                Node::Object(id) => id == entity,
                Node::Unity(unity) => scene
                    .unities
                    .get(unity.0 as usize)
                    .is_some_and(|unity| unity.members.contains(&entity)),
                Node::Hand(_) => false,
            },
            InteractionKind::ObjectObject { .. } => false,
        })
}

fn window_frames(sampled: &SampledRecording) -> usize {
    let frames = (REST_WINDOW_S * sampled.clock.rate_hz).round();
    if frames.is_finite() && frames >= 1.0 {
        frames as usize
    } else {
        1
    }
}

/// The median position and mean orientation of a track's observed poses over `frames`.
fn smoothed(track: &duet_ir::SampledTrack, frames: std::ops::Range<usize>) -> Option<Pose> {
    let poses: Vec<&Pose> = frames.filter_map(|k| track.pose(k)).collect();
    let median = |axis: usize| {
        let mut values: Vec<f64> = poses
            .iter()
            .map(|pose| pose.translation.vector[axis])
            .collect();
        values.sort_by(f64::total_cmp);
        let n = values.len();
        if n % 2 == 1 {
            values[n / 2]
        } else {
            (values[n / 2 - 1] + values[n / 2]) / 2.0
        }
    };
    let rotation = duet_ir::mean_rotation(poses.iter().map(|pose| pose.rotation))?;
    Some(Pose::from_parts(
        Translation3::new(median(0), median(1), median(2)),
        rotation,
    ))
}

/// Checks a run against the demonstration it was compiled from.
pub fn check_replica(run: Run, sampled: &SampledRecording, scene: &SceneGraphs) -> Replica {
    let mut failures = Vec::new();
    match &run.result {
        Ok(Status::Success) => {}
        Ok(Status::Failure) => failures.push(match &run.cause {
            Some(cause) => format!(
                "the plan failed at node '{}' in subtree '{}': {}",
                cause.node.escape_debug(),
                cause.tree.escape_debug(),
                cause.why
            ),
            None => "the plan failed".to_owned(),
        }),
        Err(stop) => failures.push(stop.to_string()),
    }
    let mut objects = Vec::new();
    for id in manipulated(scene) {
        let Some(entity) = sampled.entities.get(id.index()) else {
            continue;
        };
        let Some(demonstrated) = final_pose(sampled, scene, id) else {
            continue;
        };
        let simulated = run.summary.objects.get(&entity.name).copied();
        let distance_m =
            simulated.map_or(f64::INFINITY, |pose| position_error(&pose, &demonstrated));
        let angle_rad = entity
            .orientation_known
            .then(|| simulated.map_or(std::f64::consts::PI, |p| rotation_error(&p, &demonstrated)));
        let ok = distance_m <= POSITION_TOLERANCE_M
            && angle_rad.is_none_or(|angle| angle <= ANGLE_TOLERANCE_RAD);
        if !ok {
            failures.push(match simulated {
                None => format!(
                    "'{}' is not in the simulated world",
                    entity.name.escape_debug()
                ),
                Some(_) => format!(
                    "'{}' ended {:.3} m{} from where the demonstration left it (tolerance {POSITION_TOLERANCE_M} m and {:.0}°)",
                    entity.name.escape_debug(),
                    distance_m,
                    angle_rad.map_or(String::new(), |a| format!(" and {:.1}°", a.to_degrees())),
                    ANGLE_TOLERANCE_RAD.to_degrees()
                ),
            });
        }
        objects.push(ObjectCheck {
            name: entity.name.clone(),
            demonstrated,
            simulated,
            distance_m,
            angle_rad,
            ok,
        });
    }
    let hand_object = scene
        .interactions
        .iter()
        .filter(|i| matches!(i.kind, InteractionKind::HandObject { .. }));
    let first = hand_object.clone().map(|i| i.start).min();
    let last = hand_object.map(|i| i.end).max();
    let human = HumanTime {
        demonstration_s: sampled.duration_s(),
        manipulation_s: first
            .zip(last)
            .map(|(first, last)| sampled.clock.time(last.saturating_sub(first))),
    };
    Replica {
        engine: Engine::Kinematic,
        run,
        objects,
        human,
        contacts: Vec::new(),
        physics: None,
        failures,
    }
}

/// The node `arm` was running at `t` (the last to start at or before it), from the run's log.
fn node_at(run: &Run, arm: Option<duet_stdlib::runtime::Arm>, t: f64) -> Option<String> {
    let arm = arm?;
    let mine = run
        .summary
        .log
        .iter()
        .filter(|entry| entry.arms.contains(&arm));
    // The node that takes time and covers `t`, else the last one to end before it (the arm
    // stands still after it).
    mine.clone()
        .rfind(|entry| entry.start_s <= t && t <= entry.end_s && entry.end_s > entry.start_s)
        .or_else(|| {
            mine.filter(|entry| entry.end_s <= t)
                .max_by(|a, b| a.end_s.total_cmp(&b.end_s))
        })
        .map(|entry| entry.node.clone())
}

/// Checks a physics run: the replica check on physics' final poses, and physics' rules (a slip
/// is a drop when the object then ends off its place).
pub fn check_physics(
    run: Run,
    outcome: PhysicsOutcome,
    sampled: &SampledRecording,
    scene: &SceneGraphs,
) -> Replica {
    let mut replica = check_replica(run, sampled, scene);
    replica.engine = Engine::Mujoco;
    for violation in &outcome.violations {
        let off = |name: &str| {
            replica
                .objects
                .iter()
                .find(|object| object.name == name)
                .is_some_and(|object| !object.ok)
        };
        if violation.rule == Rule::Slip && !violation.object.as_deref().is_some_and(off) {
            continue;
        }
        let node = node_at(&replica.run, violation.arm, violation.first_s);
        let at = match &node {
            Some(node) => format!(" (node '{}')", node.escape_debug()),
            None => String::new(),
        };
        replica.failures.push(match violation.rule {
            Rule::ArmsTouch => format!(
                "the arms touched: {} at {:.3}–{:.3} s{at}",
                violation.what, violation.first_s, violation.last_s
            ),
            Rule::LinkTouchesObject => format!(
                "a link other than a finger touched an object: {} at {:.3}–{:.3} s{at}",
                violation.what, violation.first_s, violation.last_s
            ),
            Rule::TablePenetration => format!(
                "{} by {:.1} mm at {:.3}–{:.3} s{at}",
                violation.what,
                violation.depth_m * 1000.0,
                violation.first_s,
                violation.last_s
            ),
            Rule::Slip => format!(
                "dropped: {} at {:.3} s{at}",
                violation.what, violation.first_s
            ),
        });
        replica.contacts.push(BrokenRule {
            rule: violation.rule,
            what: violation.what.clone(),
            first_s: violation.first_s,
            last_s: violation.last_s,
            depth_m: violation.depth_m,
            arm: violation.arm,
            node,
        });
    }
    replica.physics = Some(outcome);
    replica
}

/// Compiles nothing: runs an already valid `plan` of the demonstration `sampled` in the world
/// seeded from it and checks the replica.
pub fn simulate_demonstration(
    plan: &ValidPlan,
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    robots: &duet_ir::Robots,
    config: Config,
) -> Replica {
    let world = world(sampled, scene, robots);
    check_replica(run(plan, &world, config), sampled, scene)
}

/// [`simulate_demonstration`] with `engine` (physics with the `known` shapes): an error when
/// this build does not have it (the error says what to install) or MuJoCo cannot start.
pub fn simulate_with(
    engine: Engine,
    plan: &ValidPlan,
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    robots: &duet_ir::Robots,
    config: Config,
    known: &Shapes,
) -> Result<Replica, String> {
    match engine {
        Engine::Kinematic => Ok(simulate_demonstration(plan, sampled, scene, robots, config)),
        #[cfg(feature = "mujoco")]
        Engine::Mujoco => {
            let world = world(sampled, scene, robots);
            let (run, outcome) = run_mujoco(plan, &world, config, known)?;
            Ok(check_physics(run, outcome, sampled, scene))
        }
        #[cfg(not(feature = "mujoco"))]
        Engine::Mujoco => {
            // Shapes are physics' only.
            let _ = known;
            Err(MUJOCO_SETUP.to_owned())
        }
    }
}

/// The replica as text: per object the final pose against the demonstration's, the robots'
/// time against the human's, the stop or the failure, and the verdict.
pub fn replica_text(replica: &Replica) -> String {
    use std::fmt::Write as _;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{:<24} {:>10} {:>9}  verdict",
        "object", "distance", "angle"
    );
    for object in &replica.objects {
        let name = format!("{:?}", object.name);
        let distance = if object.distance_m.is_finite() {
            format!("{:.4} m", object.distance_m)
        } else {
            "missing".to_owned()
        };
        let angle = object.angle_rad.map_or_else(
            || "(none)".to_owned(),
            |a| format!("{:.2}°", a.to_degrees()),
        );
        let _ = writeln!(
            text,
            "{name:<24} {distance:>10} {angle:>9}  {}",
            if object.ok { "ok" } else { "off" }
        );
    }
    let summary = &replica.run.summary;
    let human = replica.human;
    let _ = write!(
        text,
        "robot time {:.2} s (arm_x {:.2} s, arm_y {:.2} s); the human took ",
        summary.robot_time_s, summary.arm_time_s[0], summary.arm_time_s[1]
    );
    let _ = match human.manipulation_s {
        Some(active) => writeln!(
            text,
            "{active:.2} s from the first grasp to the last release ({:.2} s of demonstration); ratio {:.2}",
            human.demonstration_s,
            if active > 0.0 {
                summary.robot_time_s / active
            } else {
                0.0
            }
        ),
        None => writeln!(text, "{:.2} s of demonstration", human.demonstration_s),
    };
    if let Some(closest) = summary.closest_arms_m {
        let _ = writeln!(text, "closest the arms came: {closest:.3} m");
    }
    let _ = writeln!(
        text,
        "nodes run: {}, safety stop: {}",
        summary.log.len(),
        stop_text(replica.run.result.as_ref().err())
    );
    if let Some(physics) = &replica.physics {
        let _ = writeln!(
            text,
            "physics: MuJoCo, {:.2} s simulated in {} steps of 2 ms (settled 1 s after the plan); {} of {} object shapes estimated",
            physics.simulated_s,
            physics.steps,
            physics.estimated_shapes,
            physics.objects.len()
        );
        let _ = writeln!(
            text,
            "contacts that broke a rule: {}",
            replica.contacts.len()
        );
        for contact in &replica.contacts {
            let _ = writeln!(
                text,
                "  {:<20} {:>8.3} s {:>8.3} s  {}{}",
                contact.rule.as_str(),
                contact.first_s,
                contact.last_s,
                contact
                    .what
                    .chars()
                    .map(|c| if c.is_control() { ' ' } else { c })
                    .collect::<String>(),
                contact.node.as_ref().map_or(String::new(), |node| format!(
                    " (node '{}')",
                    node.escape_debug()
                ))
            );
        }
    }
    if replica.success() {
        let _ = writeln!(text, "replica succeeded");
    } else {
        for failure in &replica.failures {
            let line: String = failure
                .chars()
                .map(|c| if c.is_control() { ' ' } else { c })
                .collect();
            let _ = writeln!(text, "replica failed: {line}");
        }
    }
    text
}

fn stop_text(stop: Option<&SafetyStop>) -> String {
    match stop {
        None => "none".to_owned(),
        Some(stop) => format!(
            "node '{}', {}, {}",
            stop.node.escape_debug(),
            stop.arm.map_or("no arm", |arm| arm.as_str()),
            stop.reason
        ),
    }
}
