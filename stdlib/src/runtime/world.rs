//! The setup of a run (where the robots stand, the objects, the parameters) and what a run
//! leaves (the log and the summary).
//!
//! The convention for the robots is the compiler's: two Pandas, `arm_x` (the demonstrator's
//! right-hand arm) and `arm_y`, bases in the recording's fixed frame; by default side by side
//! 0.6 m apart on the table (the lowest object's first height), at y = −0.3 m (`arm_x`) and
//! y = +0.3 m (`arm_y`), both facing +x, the workspace. Objects are seeded by the caller,
//! usually from the demonstration's first observed poses.

use std::collections::BTreeMap;
use std::f64::consts::PI;

use nalgebra::{Translation3, UnitQuaternion, Vector3};

use crate::catalog::NodeId;

use super::panda::{HOME, IkParams, Joints, Limits};
use super::pose::Pose;
use super::safety::SafetyStop;
use super::{Arm, Status};

/// Where the two arms stand and how they start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robots {
    /// Base poses of `arm_x` and `arm_y` (world frame).
    pub bases: [Pose; 2],
    /// Their configurations at the start (the simulator's; real arms report their own).
    pub start: [Joints; 2],
}

impl Robots {
    /// How far a Franka Panda reaches from its base (m): Franka's datasheet figure, which the
    /// compiler's arm allocation and reach warnings use.
    pub const REACH_M: f64 = 0.855;

    /// Two Pandas with their bases at `bases` (`arm_x`, `arm_y`), starting at the ready pose.
    pub fn at(bases: [Pose; 2]) -> Robots {
        Robots {
            bases,
            start: [HOME, HOME],
        }
    }

    /// Two Pandas 0.6 m apart on a table at height `table_z`, facing +x, at the ready pose.
    pub fn side_by_side(table_z: f64) -> Robots {
        let base = |y: f64| {
            Pose::from_parts(
                Translation3::new(0.0, y, table_z),
                UnitQuaternion::identity(),
            )
        };
        Robots::at([base(-0.3), base(0.3)])
    }

    /// How far each arm reaches from its base (m).
    pub fn reach_m(&self) -> f64 {
        Robots::REACH_M
    }

    /// The base pose of `arm`.
    pub fn base(&self, arm: Arm) -> &Pose {
        &self.bases[arm.index()]
    }
}

impl Default for Robots {
    fn default() -> Self {
        Robots::side_by_side(0.0)
    }
}

/// An object of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Object {
    /// Its pose (world frame).
    pub pose: Pose,
    /// How wide the gripper closes on it (m).
    pub width_m: f64,
    /// False when the recording gives its position only (KIT boxes): comparisons of its pose
    /// then ignore orientation.
    pub orientation_known: bool,
}

impl Object {
    /// An object at `pose`, 4 cm wide where it is grasped, with a known orientation.
    pub fn at(pose: Pose) -> Object {
        Object {
            pose,
            width_m: 0.04,
            orientation_known: true,
        }
    }
}

crate::declare_parameters! {
    /// The parameters of the runtime. Every one is in physical units; the defaults are the ones
    /// the book lists.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Config {
        /// Plan and check everything but command no arm (default true).
        pub dry_run: bool = true;
        /// Joint, Cartesian and gripper limits (default the Panda's).
        pub limits: Limits = Limits::PANDA;
        /// Inverse kinematics.
        pub ik: IkParams = IkParams::default();
        /// The TCP's pose in the frame of the gripper poses that plans give (the demonstrator's
        /// hand frame). Default: a half turn about x, so that a hand frame with z up (back of the
        /// hand up) is a Franka Hand pointing down, the Panda's ready orientation.
        pub tcp_in_hand: Pose = Pose::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
        );
        /// The two arms' link segments never come closer than this (m, default 0.05).
        pub min_arm_distance_m: f64 = 0.05, unit "m";
        /// When a motion's direct path (with every elbow the arm has there) would bring the arms
        /// closer than that, it goes round: up this far from where the TCP is, across above the
        /// target, down (m, default 0.15).
        pub via_lift_m: f64 = 0.15, unit "m";
        /// Time between the samples that the checks see (s, default 0.004).
        pub sample_dt_s: f64 = 0.004, unit "s";
        /// Scales the joint limits that trajectories are planned with: velocity × s,
        /// acceleration × s², jerk × s³ (default 1; 0.1–0.3 for a first run on real arms).
        pub speed_scale: f64 = 1.0, unit "1";
        /// How close in orientation counts as there for `AtPose` and `ObjectAt` (rad, default
        /// 10°); the positional tolerance is the node's `tolerance_m`.
        pub rotation_tolerance_rad: f64 = 10f64.to_radians(), unit "rad";
        /// A grasp needs the gripper within this distance of the object's origin (m, default
        /// 0.35: the origin of a large object is far from its handle).
        pub grasp_radius_m: f64 = 0.35, unit "m";
        /// Finger speed (m/s, default 0.1, Franka's default).
        pub gripper_speed_mps: f64 = 0.1, unit "m/s";
    }
}

/// How a node ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// It returned this status.
    Done(Status),
    /// It stopped the runtime.
    Stopped,
}

/// One executed node.
#[derive(Debug, Clone, PartialEq)]
pub struct LogEntry {
    /// The node's name in the plan.
    pub node: String,
    /// Its catalog node.
    pub id: NodeId,
    /// The arms it used.
    pub arms: Vec<Arm>,
    /// How it ended.
    pub outcome: Outcome,
    /// Robot time at its start and end (s; the clock of its arms, or the latest arm's).
    pub start_s: f64,
    /// See `start_s`.
    pub end_s: f64,
    /// What happened, in a few words.
    pub note: String,
}

/// A grasp that closed: which arm, on what, when, and where the TCP was in the object's frame
/// (what a physics model needs to size an object the world knows no shape of).
#[derive(Debug, Clone, PartialEq)]
pub struct GraspRecord {
    /// The arm that grasped.
    pub arm: Arm,
    /// The object it grasped.
    pub object: String,
    /// The arm's clock at the grasp (s).
    pub at_s: f64,
    /// The TCP's pose in the object's frame at the grasp.
    pub tcp_in_object: Pose,
    /// How wide the gripper closed (m).
    pub width_m: f64,
}

/// What a run leaves.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Every object's final pose, by name.
    pub objects: BTreeMap<String, Pose>,
    /// Each arm's clock at the end (s).
    pub arm_time_s: [f64; 2],
    /// The robots' time: the later arm's clock (s).
    pub robot_time_s: f64,
    /// The closest the arms came during motions (m), if anything moved.
    pub closest_arms_m: Option<f64>,
    /// The executed nodes in order.
    pub log: Vec<LogEntry>,
    /// The safety stop, if there was one.
    pub stop: Option<SafetyStop>,
    /// Every grasp that closed, in order.
    pub grasps: Vec<GraspRecord>,
}
