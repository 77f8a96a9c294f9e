//! The runtime that executes a plan's nodes on two Franka Emika Pandas: simulated by default,
//! real through `franka-rs` with the `franka` feature. Generated Rust plans and `duet
//! simulate` call it, one method per catalog node.
//!
//! ```text
//!  node call ──▶ Runtime ──plan──▶ IK, trajectory ──check──▶ limits, reach, arm distance ──▶ ArmBackend
//!  (by name)     (world model:      (panda, trajectory)      (safety)                       (SimArm, FrankaArm;
//!                 arms, objects,                                                              none in a dry run)
//!                 grasps, clocks)
//! ```
//!
//! - [`pose`]: the `Pose` type and the text form `x;y;z;qx;qy;qz;qw`.
//! - [`panda`]: limits, forward and inverse kinematics.
//! - [`trajectory`]: joint motions and coordinated carries within the limits.
//! - [`safety`]: the [`SafetyStop`] error and the distance between the arms.
//! - [`backend`]: the [`ArmBackend`] trait and the simulated [`SimArm`].
//! - [`world`]: [`Robots`], [`Object`], [`Config`], the log and the [`Summary`].
//! - [`nodes`]: the [`Runtime`] and its node methods.
//! - `franka` (feature `franka`): the real arms.
//! - [`mujoco`]: the scene as a MuJoCo model, and (feature `mujoco`) the physics engine behind
//!   the arm backends.
//!
//! Time: each arm has its own clock, advanced by its motions and gripper actions; a carry
//! starts both arms together at the later clock. A plan's parallel node therefore needs no
//! threads: run its branches one after the other, and each arm's clock says when its branch
//! ends; [`Runtime::sync`] then brings both clocks to the later one (the end of the parallel
//! node), and the robot time is the later clock. A node that uses no arm takes no time.

pub mod backend;
#[cfg(feature = "franka")]
pub mod franka;
pub mod mujoco;
pub mod nodes;
pub mod panda;
pub mod pose;
pub mod safety;
pub mod trajectory;
pub mod world;

pub use backend::{ArmBackend, BackendError, SimArm};
pub use nodes::{Blackboard, Runtime};
pub use panda::{HOME, Joints, Limits};
pub use pose::{Pose, PoseError, parse_pose, pose_text};
pub use safety::{Reason, SafetyStop};
pub use world::{Config, GraspRecord, LogEntry, Object, Outcome, Robots, Summary};

/// One of the two arms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Arm {
    /// `arm_x`, by default the one on the demonstrator's right.
    X,
    /// `arm_y`.
    Y,
}

impl Arm {
    /// Both arms, `arm_x` first.
    pub const BOTH: [Arm; 2] = [Arm::X, Arm::Y];

    /// The name plans use.
    pub fn as_str(self) -> &'static str {
        match self {
            Arm::X => "arm_x",
            Arm::Y => "arm_y",
        }
    }

    /// The arm a plan names (`arm_x` or `arm_y`).
    pub fn parse(text: &str) -> Option<Arm> {
        match text {
            "arm_x" => Some(Arm::X),
            "arm_y" => Some(Arm::Y),
            _ => None,
        }
    }

    /// 0 for `arm_x`, 1 for `arm_y`.
    pub fn index(self) -> usize {
        match self {
            Arm::X => 0,
            Arm::Y => 1,
        }
    }

    /// The other arm.
    pub fn other(self) -> Arm {
        match self {
            Arm::X => Arm::Y,
            Arm::Y => Arm::X,
        }
    }
}

/// What a node returns to the behaviour tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// It did what it says, or its condition holds.
    Success,
    /// It could not, or its condition does not hold; the tree decides what follows.
    Failure,
}
