//! The [`Runtime`]: the world model of two arms, their grippers, the objects and the grasps,
//! and one method per catalog node, which plans, checks and (unless this is a dry run) executes
//! it.
//!
//! Every node method takes the node's name in the plan first and returns
//! `Result<Status, SafetyStop>`: `Ok(Failure)` is the behaviour tree's failure (not there, not
//! holding, out of the grasp radius) and the tree decides what follows; `Err` is a safety stop,
//! after which both arms are stopped and every later call returns [`Reason::AfterStop`].
//!
//! Poses: node methods take [`Pose`] values. A plan's ports hold either pose text or a
//! blackboard key `{key}`; [`Runtime::resolve_pose`] turns either into a pose, and
//! `DetectObject` writes the object's pose into the runtime's [`Blackboard`] under its key.
//! [`Runtime::run_leaf`] does all of it for a plan interpreter: it takes a leaf's catalog ID,
//! name and port texts, fills in the catalog's defaults and calls the node method.
//!
//! Semantics of the simulated world:
//! - a grasped object follows the TCP with the offset it had when it was grasped (frozen
//!   then); an object held by both arms moves only by a coordinated trajectory;
//! - a released object stays exactly where it is (nothing settles or falls: the simulator has
//!   no physics, and a plan that lets an object go in mid-air is not detected);
//! - `MotionPattern` is logged and does nothing physical: learned motions are not replayed;
//! - `KeepGrasp` succeeds at once while the arm holds the object and takes no time.

use std::collections::BTreeMap;

use nalgebra::{Translation3, Vector3};

use super::backend::{ArmBackend, BackendError, SimArm};
use super::panda::{self, Joints};
use super::pose::{Pose, parse_pose, position_error, rotation_error};
use super::safety::{Reason, SafetyStop, closest_approach};
use super::trajectory::{self, CarryArm, JointMotion, Peak, Planned, Quantity};
use super::world::{Config, GraspRecord, LogEntry, Object, Outcome, Robots, Summary};
use super::{Arm, Status};
use crate::catalog::{NodeId, port};

/// How far an arm's motion first leaves and last arrives along the grasp's axis (m): an empty
/// gripper backs out of and into its TCP's z, a held object is lifted and lowered vertically
/// (see `Runtime::guarded`); 5 cm clears the fingers' 2.5 cm pads with room to spare.
pub const GUARD_M: f64 = 0.05;

/// Poses by blackboard key (the names plans write in `{braces}`), in key order.
pub type Blackboard = BTreeMap<String, Pose>;

/// An arm's grasp.
#[derive(Debug, Clone, PartialEq)]
struct Held {
    object: String,
    /// The object's pose in the TCP's frame, frozen at the grasp.
    offset: Pose,
}

#[derive(Debug, Clone, PartialEq)]
struct ArmState {
    q: Joints,
    width_m: f64,
    held: Option<Held>,
    clock_s: f64,
}

/// What a node body returns: its status and a note for the log.
type Body = Result<(Status, String), SafetyStop>;

/// The runtime of one plan execution.
pub struct Runtime {
    config: Config,
    robots: Robots,
    backends: [Box<dyn ArmBackend>; 2],
    arms: [ArmState; 2],
    objects: BTreeMap<String, Object>,
    /// Objects that move as one (an assembly, a tray with what stands on it): each group's
    /// name and its parts, each of which is an object too.
    groups: BTreeMap<String, Vec<String>>,
    blackboard: Blackboard,
    log: Vec<LogEntry>,
    stop: Option<SafetyStop>,
    closest_m: Option<f64>,
    grasps: Vec<GraspRecord>,
}

impl Runtime {
    /// A runtime over two simulated arms standing at `robots.start`.
    pub fn simulated(robots: Robots, config: Config) -> Runtime {
        let open = config.limits.gripper_width;
        let arm = |index: usize| ArmState {
            q: robots.start[index],
            width_m: open,
            held: None,
            clock_s: 0.0,
        };
        Runtime {
            backends: [
                Box::new(SimArm::new(robots.start[0], open)),
                Box::new(SimArm::new(robots.start[1], open)),
            ],
            arms: [arm(0), arm(1)],
            config,
            robots,
            objects: BTreeMap::new(),
            groups: BTreeMap::new(),
            blackboard: Blackboard::new(),
            log: Vec::new(),
            stop: None,
            closest_m: None,
            grasps: Vec::new(),
        }
    }

    /// A runtime over `backends` (`arm_x`'s first), starting from the configurations they
    /// report; `robots.start` is not used. Fails when an arm cannot be read or stands outside
    /// its joint limits.
    pub fn new(
        robots: Robots,
        config: Config,
        mut backends: [Box<dyn ArmBackend>; 2],
    ) -> Result<Runtime, SafetyStop> {
        let mut start = robots.start;
        for arm in Arm::BOTH {
            let stop = |reason| SafetyStop {
                node: "(start)".into(),
                arm: Some(arm),
                reason,
            };
            let q = backends[arm.index()]
                .joints()
                .map_err(|error| stop(Reason::Backend(error.0)))?;
            if let Some(j) = (0..7)
                .find(|&j| !(q[j] >= config.limits.q_min[j] && q[j] <= config.limits.q_max[j]))
            {
                return Err(stop(Reason::Limit(Peak {
                    quantity: Quantity::JointPosition(j),
                    value: q[j],
                    limit: if q[j] < config.limits.q_min[j] {
                        config.limits.q_min[j]
                    } else {
                        config.limits.q_max[j]
                    },
                    at_s: 0.0,
                })));
            }
            start[arm.index()] = q;
        }
        let mut runtime = Runtime::simulated(
            Robots {
                bases: robots.bases,
                start,
            },
            config,
        );
        runtime.backends = backends;
        Ok(runtime)
    }

    /// Adds (or replaces) an object of the scene.
    pub fn add_object(&mut self, name: impl Into<String>, object: Object) {
        self.objects.insert(name.into(), object);
    }

    /// Declares the object `name` a group of `parts` that move as one: a coordinated trajectory
    /// may then carry it with each arm holding one of its parts (the two halves of an
    /// assembly). Whether the parts are joined is the plan's to check (`ObjectAt`): the
    /// simulator moves each part with the arm that holds it.
    pub fn add_group(&mut self, name: impl Into<String>, parts: Vec<String>) {
        self.groups.insert(name.into(), parts);
    }

    /// Whether `held` is `object` or one of its parts.
    fn holds_part_of(&self, held: &str, object: &str) -> bool {
        held == object
            || self
                .groups
                .get(object)
                .is_some_and(|parts| parts.iter().any(|part| part == held))
    }

    /// The parameters.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Where the robots stand.
    pub fn robots(&self) -> &Robots {
        &self.robots
    }

    /// An object's current pose.
    pub fn object_pose(&self, name: &str) -> Option<Pose> {
        self.objects.get(name).map(|object| object.pose)
    }

    /// The objects of the scene, by name.
    pub fn objects(&self) -> &BTreeMap<String, Object> {
        &self.objects
    }

    /// An arm's joint angles (as planned; after execution, as commanded).
    pub fn joints(&self, arm: Arm) -> Joints {
        self.arms[arm.index()].q
    }

    /// An arm's TCP pose (world frame).
    pub fn tcp_pose(&self, arm: Arm) -> Pose {
        self.robots.bases[arm.index()] * panda::tcp(&self.arms[arm.index()].q)
    }

    /// An arm's gripper pose in the plan's convention: TCP × `tcp_in_hand`⁻¹.
    pub fn gripper_pose(&self, arm: Arm) -> Pose {
        self.tcp_pose(arm) * self.config.tcp_in_hand.inverse()
    }

    /// The object an arm holds.
    pub fn holding(&self, arm: Arm) -> Option<&str> {
        self.arms[arm.index()]
            .held
            .as_ref()
            .map(|held| held.object.as_str())
    }

    /// An arm's gripper opening (m).
    pub fn gripper_width(&self, arm: Arm) -> f64 {
        self.arms[arm.index()].width_m
    }

    /// The robot time: the later arm's clock (s).
    pub fn time_s(&self) -> f64 {
        self.arms[0].clock_s.max(self.arms[1].clock_s)
    }

    /// An arm's clock (s).
    pub fn arm_time_s(&self, arm: Arm) -> f64 {
        self.arms[arm.index()].clock_s
    }

    /// Brings both arms' clocks to the later one: the end of a parallel node.
    pub fn sync(&mut self) {
        let now = self.time_s();
        for arm in &mut self.arms {
            arm.clock_s = now;
        }
    }

    /// The safety stop, if the runtime stopped.
    pub fn stopped(&self) -> Option<&SafetyStop> {
        self.stop.as_ref()
    }

    /// The blackboard of poses.
    pub fn blackboard(&self) -> &Blackboard {
        &self.blackboard
    }

    /// The blackboard, to seed or change.
    pub fn blackboard_mut(&mut self) -> &mut Blackboard {
        &mut self.blackboard
    }

    /// The log so far.
    pub fn log(&self) -> &[LogEntry] {
        &self.log
    }

    /// What the run left: final object poses, clocks, the log, the stop.
    pub fn summary(&self) -> Summary {
        Summary {
            objects: self
                .objects
                .iter()
                .map(|(name, object)| (name.clone(), object.pose))
                .collect(),
            arm_time_s: [self.arms[0].clock_s, self.arms[1].clock_s],
            robot_time_s: self.time_s(),
            closest_arms_m: self.closest_m,
            log: self.log.clone(),
            stop: self.stop.clone(),
            grasps: self.grasps.clone(),
        }
    }

    /// A pose port's value: `{key}` from the blackboard, or pose text.
    pub fn resolve_pose(&self, node: &str, port: &str, text: &str) -> Result<Pose, SafetyStop> {
        let bad = |why: String| SafetyStop {
            node: node.to_owned(),
            arm: None,
            reason: Reason::BadPort {
                port: port.to_owned(),
                why,
            },
        };
        let trimmed = text.trim();
        if let Some(key) = trimmed
            .strip_prefix('{')
            .and_then(|rest| rest.strip_suffix('}'))
        {
            return self.blackboard.get(key).copied().ok_or_else(|| {
                bad(format!(
                    "blackboard key '{}' was never written",
                    key.escape_debug()
                ))
            });
        }
        parse_pose(trimmed).map_err(|error| bad(error.to_string()))
    }

    // ----- the nodes -----

    /// `DetectObject`: writes the object's current pose to the blackboard under `key`;
    /// fails for an object the scene does not have.
    pub fn detect_object(
        &mut self,
        node: &str,
        object: &str,
        key: &str,
    ) -> Result<Status, SafetyStop> {
        self.run(node, NodeId::DetectObject, &[], |runtime| {
            let Some(found) = runtime.objects.get(object) else {
                return Ok((
                    Status::Failure,
                    format!("no object '{}'", object.escape_debug()),
                ));
            };
            runtime.blackboard.insert(key.to_owned(), found.pose);
            Ok((
                Status::Success,
                format!("{} → {{{}}}", object.escape_debug(), key.escape_debug()),
            ))
        })
    }

    /// `AtPose`: succeeds when the arm's gripper is at `target × offset` within `tolerance_m`
    /// and the rotation tolerance.
    pub fn at_pose(
        &mut self,
        node: &str,
        arm: Arm,
        target: &Pose,
        offset: &Pose,
        tolerance_m: f64,
    ) -> Result<Status, SafetyStop> {
        self.run(node, NodeId::AtPose, &[arm], |runtime| {
            runtime.check_tolerance(node, tolerance_m)?;
            let goal = target * offset;
            let here = runtime.gripper_pose(arm);
            let (distance, angle) = (position_error(&here, &goal), rotation_error(&here, &goal));
            let there = distance <= tolerance_m && angle <= runtime.config.rotation_tolerance_rad;
            Ok((
                if there {
                    Status::Success
                } else {
                    Status::Failure
                },
                format!("{distance:.4} m, {angle:.4} rad away"),
            ))
        })
    }

    /// `ExecuteTrajectory`: moves the arm's gripper to `target × offset`; a held object
    /// follows with its grasp offset.
    pub fn execute_trajectory(
        &mut self,
        node: &str,
        arm: Arm,
        target: &Pose,
        offset: &Pose,
    ) -> Result<Status, SafetyStop> {
        let goal = target * offset;
        self.run(node, NodeId::ExecuteTrajectory, &[arm], |runtime| {
            runtime.move_arm(node, arm, &goal)
        })
    }

    /// `ExecCoordinatedTrajectory`: moves `object`, held by both arms, to `target × relative`
    /// along one path with one timing law, each arm keeping its grasp offset. Fails unless each
    /// arm holds the object or a part of it (see [`Runtime::add_group`]).
    pub fn exec_coordinated_trajectory(
        &mut self,
        node: &str,
        arm_a: Arm,
        arm_b: Arm,
        object: &str,
        target: &Pose,
        relative: &Pose,
    ) -> Result<Status, SafetyStop> {
        let goal = target * relative;
        self.run(
            node,
            NodeId::ExecCoordinatedTrajectory,
            &[arm_a, arm_b],
            |runtime| runtime.carry(node, arm_a, arm_b, object, &goal),
        )
    }

    /// `Grasp`: closes the gripper on the object with `force_n`. Fails when the arm holds
    /// another object or its TCP is beyond the grasp radius of the object's origin; a force or
    /// an object width outside the gripper's range is a safety stop.
    pub fn grasp(
        &mut self,
        node: &str,
        arm: Arm,
        object: &str,
        force_n: f64,
    ) -> Result<Status, SafetyStop> {
        self.run(node, NodeId::Grasp, &[arm], |runtime| {
            let limits = runtime.config.limits;
            let stop = |reason| SafetyStop {
                node: node.to_owned(),
                arm: Some(arm),
                reason,
            };
            if !(force_n > 0.0 && force_n <= limits.gripper_force) {
                return Err(stop(Reason::GripperForce {
                    force_n,
                    maximum_n: limits.gripper_force,
                }));
            }
            let Some(found) = runtime.objects.get(object).copied() else {
                return Ok((
                    Status::Failure,
                    format!("no object '{}'", object.escape_debug()),
                ));
            };
            let state = &runtime.arms[arm.index()];
            if let Some(held) = &state.held {
                return Ok(if held.object == object {
                    (Status::Success, "already holding it".into())
                } else {
                    (
                        Status::Failure,
                        format!("holds '{}'", held.object.escape_debug()),
                    )
                });
            }
            if !(found.width_m >= 0.0 && found.width_m <= limits.gripper_width) {
                return Err(stop(Reason::GripperWidth {
                    width_m: found.width_m,
                    maximum_m: limits.gripper_width,
                }));
            }
            let tcp = runtime.tcp_pose(arm);
            let distance = position_error(&tcp, &found.pose);
            if distance > runtime.config.grasp_radius_m {
                return Ok((
                    Status::Failure,
                    format!(
                        "TCP {distance:.3} m from the object's origin (grasp radius {:.3} m)",
                        runtime.config.grasp_radius_m
                    ),
                ));
            }
            let speed = runtime.config.gripper_speed_mps;
            if !runtime.config.dry_run {
                let grasped = runtime.backends[arm.index()]
                    .grasp_at(
                        runtime.arms[arm.index()].clock_s,
                        found.width_m,
                        speed,
                        force_n,
                    )
                    .map_err(|error| stop(Reason::Backend(error.0)))?;
                if !grasped {
                    return Ok((Status::Failure, "the gripper closed on nothing".into()));
                }
            }
            let state = &mut runtime.arms[arm.index()];
            let at_s = state.clock_s;
            state.clock_s += gripper_time(state.width_m, found.width_m, speed);
            state.width_m = found.width_m;
            state.held = Some(Held {
                object: object.to_owned(),
                offset: tcp.inverse() * found.pose,
            });
            runtime.grasps.push(GraspRecord {
                arm,
                object: object.to_owned(),
                at_s,
                tcp_in_object: found.pose.inverse() * tcp,
                width_m: found.width_m,
            });
            Ok((Status::Success, format!("{force_n} N, offset frozen")))
        })
    }

    /// `Release`: opens the gripper fully; the object stays where it is. Fails unless the arm
    /// holds that object.
    pub fn release(&mut self, node: &str, arm: Arm, object: &str) -> Result<Status, SafetyStop> {
        self.run(node, NodeId::Release, &[arm], |runtime| {
            if runtime.holding(arm) != Some(object) {
                return Ok((
                    Status::Failure,
                    format!("does not hold '{}'", object.escape_debug()),
                ));
            }
            let open = runtime.config.limits.gripper_width;
            let speed = runtime.config.gripper_speed_mps;
            if !runtime.config.dry_run {
                runtime.backends[arm.index()]
                    .open_at(runtime.arms[arm.index()].clock_s, open, speed)
                    .map_err(|error| SafetyStop {
                        node: node.to_owned(),
                        arm: Some(arm),
                        reason: Reason::Backend(error.0),
                    })?;
            }
            let state = &mut runtime.arms[arm.index()];
            state.clock_s += gripper_time(state.width_m, open, speed);
            state.width_m = open;
            state.held = None;
            Ok((Status::Success, "opened".into()))
        })
    }

    /// `KeepGrasp`: succeeds at once while the arm holds the object.
    pub fn keep_grasp(&mut self, node: &str, arm: Arm, object: &str) -> Result<Status, SafetyStop> {
        self.run(node, NodeId::KeepGrasp, &[arm], |runtime| {
            Ok(if runtime.holding(arm) == Some(object) {
                (Status::Success, "holding".into())
            } else {
                (
                    Status::Failure,
                    format!("does not hold '{}'", object.escape_debug()),
                )
            })
        })
    }

    /// `ObjectAt`: succeeds when `object` is at `reference × relative` within `tolerance_m`
    /// and, where both orientations are known, the rotation tolerance.
    pub fn object_at(
        &mut self,
        node: &str,
        object: &str,
        reference: &str,
        relative: &Pose,
        tolerance_m: f64,
    ) -> Result<Status, SafetyStop> {
        self.run(node, NodeId::ObjectAt, &[], |runtime| {
            runtime.check_tolerance(node, tolerance_m)?;
            let (Some(moved), Some(base)) =
                (runtime.objects.get(object), runtime.objects.get(reference))
            else {
                return Ok((Status::Failure, "unknown object".into()));
            };
            let expected = base.pose * relative;
            let distance = position_error(&moved.pose, &expected);
            let angle = if moved.orientation_known && base.orientation_known {
                rotation_error(&moved.pose, &expected)
            } else {
                0.0
            };
            let there = distance <= tolerance_m && angle <= runtime.config.rotation_tolerance_rad;
            Ok((
                if there {
                    Status::Success
                } else {
                    Status::Failure
                },
                format!("{distance:.4} m, {angle:.4} rad away"),
            ))
        })
    }

    /// `MotionPattern`: a slot for a learned motion; recorded in the log, nothing moves.
    pub fn motion_pattern(
        &mut self,
        node: &str,
        arm: Arm,
        object: &str,
        pattern: &str,
        reference: &str,
    ) -> Result<Status, SafetyStop> {
        self.run(node, NodeId::MotionPattern, &[arm], |_| {
            Ok((
                Status::Success,
                format!(
                    "'{}' of '{}' on '{}' recorded, not replayed",
                    pattern.escape_debug(),
                    object.escape_debug(),
                    reference.escape_debug()
                ),
            ))
        })
    }

    /// Runs one leaf of a plan by catalog ID, with its port values as the plan writes them
    /// (pose text or `{key}`, numbers as text); missing ports take the catalog's defaults.
    pub fn run_leaf(
        &mut self,
        id: &str,
        name: &str,
        ports: &BTreeMap<String, String>,
    ) -> Result<Status, SafetyStop> {
        let bad = |port: &str, why: String| SafetyStop {
            node: name.to_owned(),
            arm: None,
            reason: Reason::BadPort {
                port: port.to_owned(),
                why,
            },
        };
        if let Some(stop) = &self.stop {
            return Err(self.after_stop(name, stop));
        }
        let Some(which) = NodeId::parse(id) else {
            return Err(bad(
                "ID",
                format!("'{}' is not a catalog node", id.escape_debug()),
            ));
        };
        let entry = which.node();
        if let Some(unknown) = ports.keys().find(|key| entry.port(key).is_none()) {
            return Err(bad(unknown, format!("not a port of {id}")));
        }
        let text = |port: &str| -> Result<String, SafetyStop> {
            ports
                .get(port)
                .cloned()
                .or_else(|| entry.port(port).and_then(|p| p.default).map(str::to_owned))
                .ok_or_else(|| bad(port, "missing".into()))
        };
        let arm = |port: &str| -> Result<Arm, SafetyStop> {
            let value = text(port)?;
            Arm::parse(value.trim()).ok_or_else(|| {
                bad(
                    port,
                    format!("'{}' is not arm_x or arm_y", value.escape_debug()),
                )
            })
        };
        let number = |port: &str| -> Result<f64, SafetyStop> {
            let value = text(port)?;
            value
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(port, format!("'{}' is not a number", value.escape_debug())))
        };
        let pose = |port: &str| -> Result<Pose, SafetyStop> {
            self.resolve_pose(name, port, &text(port)?)
        };
        match which {
            NodeId::DetectObject => {
                let output = text(port::POSE)?;
                let key = output
                    .trim()
                    .strip_prefix('{')
                    .and_then(|rest| rest.strip_suffix('}'))
                    .map(str::to_owned)
                    .ok_or_else(|| {
                        bad(
                            port::POSE,
                            "an output port must be a blackboard key {key}".into(),
                        )
                    })?;
                let object = text(port::OBJECT)?;
                self.detect_object(name, &object, &key)
            }
            NodeId::AtPose => {
                let (a, t, o, tol) = (
                    arm(port::ARM)?,
                    pose(port::TARGET)?,
                    pose(port::OFFSET)?,
                    number(port::TOLERANCE_M)?,
                );
                self.at_pose(name, a, &t, &o, tol)
            }
            NodeId::ExecuteTrajectory => {
                let (a, t, o) = (arm(port::ARM)?, pose(port::TARGET)?, pose(port::OFFSET)?);
                self.execute_trajectory(name, a, &t, &o)
            }
            NodeId::ExecCoordinatedTrajectory => {
                let (a, b) = (arm(port::ARM_A)?, arm(port::ARM_B)?);
                let object = text(port::OBJECT)?;
                let (t, r) = (pose(port::TARGET)?, pose(port::RELATIVE)?);
                self.exec_coordinated_trajectory(name, a, b, &object, &t, &r)
            }
            NodeId::Grasp => {
                let (a, object) = (arm(port::ARM)?, text(port::OBJECT)?);
                let force = number(port::FORCE_N)?;
                self.grasp(name, a, &object, force)
            }
            NodeId::Release => {
                let (a, object) = (arm(port::ARM)?, text(port::OBJECT)?);
                self.release(name, a, &object)
            }
            NodeId::KeepGrasp => {
                let (a, object) = (arm(port::ARM)?, text(port::OBJECT)?);
                self.keep_grasp(name, a, &object)
            }
            NodeId::ObjectAt => {
                let (object, reference) = (text(port::OBJECT)?, text(port::REFERENCE)?);
                let (r, tol) = (pose(port::RELATIVE)?, number(port::TOLERANCE_M)?);
                self.object_at(name, &object, &reference, &r, tol)
            }
            NodeId::MotionPattern => {
                let (a, object) = (arm(port::ARM)?, text(port::OBJECT)?);
                let (pattern, reference) = (text(port::PATTERN)?, text(port::REFERENCE)?);
                self.motion_pattern(name, a, &object, &pattern, &reference)
            }
        }
    }

    // ----- machinery -----

    fn after_stop(&self, node: &str, stop: &SafetyStop) -> SafetyStop {
        SafetyStop {
            node: node.to_owned(),
            arm: None,
            reason: Reason::AfterStop {
                node: stop.node.clone(),
            },
        }
    }

    /// Runs a node body: refuses after a stop, logs, and stops both arms on a safety stop.
    fn run<F>(
        &mut self,
        node: &str,
        id: NodeId,
        arms: &[Arm],
        body: F,
    ) -> Result<Status, SafetyStop>
    where
        F: FnOnce(&mut Runtime) -> Body,
    {
        if let Some(stop) = &self.stop {
            return Err(self.after_stop(node, stop));
        }
        let clock = |runtime: &Runtime| {
            if arms.is_empty() {
                runtime.time_s()
            } else {
                arms.iter()
                    .map(|arm| runtime.arms[arm.index()].clock_s)
                    .fold(0.0, f64::max)
            }
        };
        let start_s = clock(self);
        let result = body(self);
        let end_s = clock(self);
        let (outcome, note) = match &result {
            Ok((status, note)) => (Outcome::Done(*status), note.clone()),
            Err(stop) => (Outcome::Stopped, stop.reason.to_string()),
        };
        self.log.push(LogEntry {
            node: node.to_owned(),
            id,
            arms: arms.to_vec(),
            outcome,
            start_s,
            end_s,
            note,
        });
        match result {
            Ok((status, _)) => Ok(status),
            Err(stop) => {
                self.halt();
                self.stop = Some(stop.clone());
                Err(stop)
            }
        }
    }

    /// Stops both arms (a dry run commanded nothing, so there is nothing to stop).
    fn halt(&mut self) {
        if self.config.dry_run {
            return;
        }
        for backend in &mut self.backends {
            // A failing stop cannot be helped here: the stop is reported either way.
            let _ = backend.stop();
        }
    }

    fn check_tolerance(&self, node: &str, tolerance_m: f64) -> Result<(), SafetyStop> {
        if tolerance_m.is_finite() && tolerance_m >= 0.0 {
            return Ok(());
        }
        Err(SafetyStop {
            node: node.to_owned(),
            arm: None,
            reason: Reason::BadPort {
                port: port::TOLERANCE_M.into(),
                why: format!("{tolerance_m} is not a length"),
            },
        })
    }

    /// The world skeletons of an arm's samples.
    fn skeletons(&self, arm: Arm, planned: &Planned, index: usize) -> Vec<[Vector3<f64>; 8]> {
        let base = self.robots.bases[arm.index()];
        planned.chains[index]
            .iter()
            .map(|chain| {
                chain
                    .link_points()
                    .map(|point| base.transform_point(&point.into()).coords)
            })
            .collect()
    }

    fn still_skeleton(&self, arm: Arm) -> Vec<[Vector3<f64>; 8]> {
        let base = self.robots.bases[arm.index()];
        let chain = panda::chain(&self.arms[arm.index()].q);
        vec![
            chain
                .link_points()
                .map(|point| base.transform_point(&point.into()).coords),
        ]
    }

    /// The arms' closest approach along a motion (the distance and the sample): `moving` lists
    /// the planned arms in the order of `planned`'s motions; an arm not in it stands still.
    fn approach(&self, moving: &[Arm], planned: &Planned) -> (f64, usize) {
        let of = |arm: Arm| match moving.iter().position(|&m| m == arm) {
            Some(index) => self.skeletons(arm, planned, index),
            None => self.still_skeleton(arm),
        };
        closest_approach(&of(Arm::X), &of(Arm::Y))
    }

    /// Checks the arms' distance along a motion (see [`Runtime::approach`]).
    fn check_distance(
        &mut self,
        node: &str,
        moving: &[Arm],
        planned: &Planned,
    ) -> Result<(), SafetyStop> {
        let (distance, index) = self.approach(moving, planned);
        self.closest_m = Some(
            self.closest_m
                .map_or(distance, |closest| closest.min(distance)),
        );
        if distance < self.config.min_arm_distance_m {
            let dt = planned.motions.first().map_or(0.0, |motion| motion.dt_s);
            return Err(SafetyStop {
                node: node.to_owned(),
                arm: moving.first().copied(),
                reason: Reason::ArmsTooClose {
                    distance_m: distance,
                    minimum_m: self.config.min_arm_distance_m,
                    at_s: index as f64 * dt,
                },
            });
        }
        Ok(())
    }

    /// Moves the object an arm holds along with its TCP.
    fn carry_along(&mut self, arm: Arm) {
        let tcp = self.tcp_pose(arm);
        if let Some(held) = &self.arms[arm.index()].held
            && let Some(object) = self.objects.get_mut(&held.object)
        {
            object.pose = tcp * held.offset;
        }
    }

    fn move_arm(&mut self, node: &str, arm: Arm, goal: &Pose) -> Body {
        let stop = |reason| SafetyStop {
            node: node.to_owned(),
            arm: Some(arm),
            reason,
        };
        let index = arm.index();
        if let Some(held) = &self.arms[index].held
            && self.holding(arm.other()) == Some(held.object.as_str())
        {
            return Err(stop(Reason::SharedGrasp {
                object: held.object.clone(),
            }));
        }
        let tcp_goal = goal * self.config.tcp_in_hand;
        let target = self.robots.bases[index].inverse() * tcp_goal;
        let from = self.arms[index].q;
        let to = panda::solve(&target, &from, &self.config.limits, &self.config.ik).map_err(
            |residual| {
                stop(Reason::Unreachable {
                    target: tcp_goal,
                    residual,
                })
            },
        )?;
        let plan = |to: &Joints| {
            trajectory::plan_joint(
                &from,
                to,
                &self.config.limits,
                self.config.speed_scale,
                self.config.sample_dt_s,
            )
        };
        let planned = plan(&to).map_err(|error| SafetyStop::from_plan(node, &[arm], error))?;
        let clear = |runtime: &Runtime, planned: &Planned| {
            runtime.approach(&[arm], planned).0 >= runtime.config.min_arm_distance_m
        };
        let holding = self.arms[index].held.is_some();
        let mut segments = vec![planned];
        let mut via = String::new();
        // Leave and arrive along the grasp's axis where the arm can: a direct joint motion
        // sweeps the open fingers sideways through the object it is about to grasp or has just
        // let go of, and drags a held object over its support (physics sees both).
        if let Some(guarded) = self.guarded(&from, &to, &target, holding)
            && guarded.iter().all(|segment| clear(self, segment))
        {
            segments = guarded;
            via = format!(", guarded {GUARD_M:.2} m");
        }
        if !segments.iter().all(|segment| clear(self, segment)) {
            // Another elbow may pass where this one cannot: the first alternative whose path
            // keeps clear of the other arm, in the seeds' fixed order; else the way round, up
            // from where the TCP is, across above the target, and down to it.
            let other = panda::alternatives(&target, &self.config.limits, &self.config.ik)
                .iter()
                .filter_map(|q| plan(q).ok())
                .find(|other| clear(self, other));
            if let Some(other) = other {
                segments = vec![other];
                via = String::new();
            } else if let Some(round) = self.way_round(&from, &target)
                && round.iter().all(|segment| clear(self, segment))
            {
                segments = round;
                via = format!(", round by {:.2} m up", self.config.via_lift_m);
            }
        }
        for segment in &segments {
            self.check_distance(node, &[arm], segment)?;
        }
        let mut duration = 0.0;
        let mut slowdown: f64 = 1.0;
        for segment in &segments {
            let motion = &segment.motions[0];
            if !self.config.dry_run {
                self.backends[index]
                    .follow_at(self.arms[index].clock_s + duration, motion)
                    .map_err(|error| stop(Reason::Backend(error.0)))?;
            }
            duration += motion.duration_s();
            slowdown = slowdown.max(segment.slowdown);
            self.arms[index].q = motion.last();
        }
        self.arms[index].clock_s += duration;
        self.carry_along(arm);
        Ok((
            Status::Success,
            format!("{duration:.3} s, slowed ×{slowdown:.2}{via}"),
        ))
    }

    /// The guarded path of a motion from `from` to `to` (the joints at `target`, the TCP in the
    /// base frame): out by [`GUARD_M`], across, and in by as much. An empty gripper backs out
    /// along its own approach axis (the TCP's z) and comes in along the target's; a held object
    /// is lifted straight up and lowered straight down. `None` when a waypoint is out of reach
    /// or a segment cannot be planned: the motion then goes direct.
    fn guarded(
        &self,
        from: &Joints,
        to: &Joints,
        target: &Pose,
        holding: bool,
    ) -> Option<Vec<Planned>> {
        let (limits, ik) = (&self.config.limits, &self.config.ik);
        let back = |tcp: &Pose| {
            if holding {
                Translation3::new(0.0, 0.0, GUARD_M) * tcp
            } else {
                tcp * Translation3::new(0.0, 0.0, -GUARD_M)
            }
        };
        let start = panda::tcp(from);
        let out = panda::solve(&back(&start), from, limits, ik).ok()?;
        let before = panda::solve(&back(target), to, limits, ik).ok()?;
        self.through(from, [out, before, *to])
    }

    /// The way round for a motion from `from` to `target` (the TCP in the base frame) whose
    /// direct path would meet the other arm: up by `via_lift_m` from where the TCP is, across
    /// to as high above the target, down to it. `None` when a waypoint is out of reach or a
    /// segment cannot be planned.
    fn way_round(&self, from: &Joints, target: &Pose) -> Option<Vec<Planned>> {
        let lift = Translation3::new(0.0, 0.0, self.config.via_lift_m);
        let (limits, ik) = (&self.config.limits, &self.config.ik);
        let start = panda::tcp(from);
        let up = panda::solve(&(lift * start), from, limits, ik).ok()?;
        let above = panda::solve(&(lift * target), &up, limits, ik).ok()?;
        let down = panda::solve(target, &above, limits, ik).ok()?;
        self.through(from, [up, above, down])
    }

    /// The joint trajectories from `from` through `waypoints`, one segment each; `None` when
    /// a segment cannot be planned.
    fn through(&self, from: &Joints, waypoints: [Joints; 3]) -> Option<Vec<Planned>> {
        let mut segments = Vec::with_capacity(waypoints.len());
        let mut at = *from;
        for next in waypoints {
            segments.push(
                trajectory::plan_joint(
                    &at,
                    &next,
                    &self.config.limits,
                    self.config.speed_scale,
                    self.config.sample_dt_s,
                )
                .ok()?,
            );
            at = next;
        }
        Some(segments)
    }

    fn carry(&mut self, node: &str, arm_a: Arm, arm_b: Arm, object: &str, goal: &Pose) -> Body {
        if arm_a == arm_b {
            return Err(SafetyStop {
                node: node.to_owned(),
                arm: Some(arm_b),
                reason: Reason::BadPort {
                    port: port::ARM_B.into(),
                    why: "the same arm as arm_a".into(),
                },
            });
        }
        let Some(found) = self.objects.get(object).copied() else {
            return Ok((
                Status::Failure,
                format!("no object '{}'", object.escape_debug()),
            ));
        };
        let mut arms = [CarryArm {
            base: Pose::identity(),
            start: [0.0; 7],
            offset: Pose::identity(),
        }; 2];
        for (slot, arm) in [arm_a, arm_b].into_iter().enumerate() {
            let state = &self.arms[arm.index()];
            let Some(held) = state
                .held
                .as_ref()
                .filter(|held| self.holds_part_of(&held.object, object))
            else {
                return Ok((
                    Status::Failure,
                    format!(
                        "{} holds neither '{}' nor a part of it",
                        arm.as_str(),
                        object.escape_debug()
                    ),
                ));
            };
            // A part's grasp holds the whole where it is now.
            let offset = if held.object == object {
                held.offset
            } else {
                self.tcp_pose(arm).inverse() * found.pose
            };
            arms[slot] = CarryArm {
                base: self.robots.bases[arm.index()],
                start: state.q,
                offset,
            };
        }
        let planned = trajectory::plan_carry(
            &found.pose,
            goal,
            &arms,
            &self.config.limits,
            &self.config.ik,
            self.config.speed_scale,
            self.config.sample_dt_s,
        )
        .map_err(|error| SafetyStop::from_plan(node, &[arm_a, arm_b], error))?;
        self.check_distance(node, &[arm_a, arm_b], &planned)?;
        let start = self.arms[0].clock_s.max(self.arms[1].clock_s);
        if !self.config.dry_run {
            let [x, y] = &mut self.backends;
            let (motion_x, motion_y) = if arm_a == Arm::X {
                (&planned.motions[0], &planned.motions[1])
            } else {
                (&planned.motions[1], &planned.motions[0])
            };
            let (result_x, result_y) =
                follow_both(x.as_mut(), y.as_mut(), start, motion_x, motion_y);
            for (arm, result) in [(Arm::X, result_x), (Arm::Y, result_y)] {
                result.map_err(|error| SafetyStop {
                    node: node.to_owned(),
                    arm: Some(arm),
                    reason: Reason::Backend(error.0),
                })?;
            }
        }
        let duration = planned.motions[0].duration_s();
        for (slot, arm) in [arm_a, arm_b].into_iter().enumerate() {
            let state = &mut self.arms[arm.index()];
            state.q = planned.motions[slot].last();
            state.clock_s = start + duration;
        }
        // The object is where the first arm's grasp puts it (the second agrees within the
        // inverse kinematics' tolerance); each part follows the arm that holds it, the whole
        // the first arm.
        self.carry_along(arm_a);
        if self.holding(arm_b) != self.holding(arm_a) {
            self.carry_along(arm_b);
        }
        if self.holding(arm_a) != Some(object)
            && let Some(whole) = self.objects.get_mut(object)
        {
            whole.pose = self.robots.bases[arm_a.index()]
                * panda::tcp(&self.arms[arm_a.index()].q)
                * arms[0].offset;
        }
        Ok((
            Status::Success,
            format!("{duration:.3} s, slowed ×{:.2}", planned.slowdown),
        ))
    }
}

/// Time to move the fingers from one opening to another (s).
fn gripper_time(from_m: f64, to_m: f64, speed_mps: f64) -> f64 {
    if speed_mps > 0.0 {
        (from_m - to_m).abs() / speed_mps
    } else {
        0.0
    }
}

/// Runs the two arms' motions at the same time (both from `start_s` on the arms' clocks), one
/// control loop per arm on its own thread.
fn follow_both(
    x: &mut dyn ArmBackend,
    y: &mut dyn ArmBackend,
    start_s: f64,
    motion_x: &JointMotion,
    motion_y: &JointMotion,
) -> (Result<(), BackendError>, Result<(), BackendError>) {
    std::thread::scope(|scope| {
        let handle = scope.spawn(move || x.follow_at(start_s, motion_x));
        let result_y = y.follow_at(start_s, motion_y);
        let result_x = handle
            .join()
            .unwrap_or_else(|_| Err(BackendError("arm_x's control thread panicked".into())));
        (result_x, result_y)
    })
}
