//! The real arms: a Panda and its Franka Hand over FCI through `franka-rs` (feature `franka`).
//!
//! [`FrankaArm`] executes what the runtime planned and checked: a sampled joint motion is
//! streamed to the robot's joint position controller at 1 kHz (cubic interpolation between the
//! runtime's samples, Franka's rate limiter on), the gripper's grasp and move commands run as
//! they are. It plans nothing itself. This cannot be exercised here without hardware; it is
//! compiled and linted in CI.

use franka::{
    ControllerMode, DEFAULT_CUTOFF_FREQUENCY, Gripper, JointPositions, RealtimeConfig, Robot,
    motion_finished,
};

use super::backend::{ArmBackend, BackendError};
use super::panda::Joints;
use super::trajectory::JointMotion;

/// How far the measured start may be from a motion's first sample (rad): further means the
/// runtime's model and the arm disagree, and the arm must not jump.
const START_TOLERANCE_RAD: f64 = 0.01;

/// One real Panda with its gripper.
pub struct FrankaArm {
    robot: Robot,
    gripper: Gripper,
    /// A grasp succeeds when the fingers stop within this of the expected width (m).
    pub grasp_epsilon_m: f64,
}

fn error(what: &str, error: impl std::fmt::Display) -> BackendError {
    BackendError(format!("{what}: {error}"))
}

impl FrankaArm {
    /// Connects to the robot and its gripper at `address` (host name or IP). `realtime`
    /// requires a realtime kernel and priority, as libfranka does by default.
    pub fn connect(address: &str, realtime: bool) -> Result<FrankaArm, BackendError> {
        let config = if realtime {
            RealtimeConfig::Enforce
        } else {
            RealtimeConfig::Ignore
        };
        let robot = Robot::new(address, config).map_err(|e| error("connecting to the robot", e))?;
        let gripper = Gripper::new(address).map_err(|e| error("connecting to the gripper", e))?;
        Ok(FrankaArm {
            robot,
            gripper,
            grasp_epsilon_m: 0.01,
        })
    }
}

impl ArmBackend for FrankaArm {
    fn joints(&mut self) -> Result<Joints, BackendError> {
        let state = self
            .robot
            .read_once()
            .map_err(|e| error("reading the robot state", e))?;
        Ok(state.q)
    }

    fn follow(&mut self, motion: &JointMotion) -> Result<(), BackendError> {
        let here = self.joints()?;
        let start = motion.first();
        let off = (0..7)
            .map(|j| (start[j] - here[j]).abs())
            .fold(0.0, f64::max);
        if off > START_TOLERANCE_RAD {
            return Err(BackendError(format!(
                "the motion starts {off:.4} rad away from where the arm stands"
            )));
        }
        let duration = motion.duration_s();
        let mut time = 0.0;
        self.robot
            .control_joint_positions(
                |_state, period| {
                    time += period.as_secs_f64();
                    let command = JointPositions::new(motion.at(time));
                    if time >= duration {
                        motion_finished(command)
                    } else {
                        command
                    }
                },
                ControllerMode::JointImpedance,
                true,
                DEFAULT_CUTOFF_FREQUENCY,
            )
            .map_err(|e| error("joint motion", e))
    }

    fn grasp(&mut self, width_m: f64, speed_mps: f64, force_n: f64) -> Result<bool, BackendError> {
        self.gripper
            .grasp(
                width_m,
                speed_mps,
                force_n,
                self.grasp_epsilon_m,
                self.grasp_epsilon_m,
            )
            .map_err(|e| error("grasp", e))
    }

    fn open(&mut self, width_m: f64, speed_mps: f64) -> Result<(), BackendError> {
        let moved = self
            .gripper
            .move_gripper(width_m, speed_mps)
            .map_err(|e| error("opening the gripper", e))?;
        if moved {
            Ok(())
        } else {
            Err(BackendError("the gripper did not open".into()))
        }
    }

    fn stop(&mut self) -> Result<(), BackendError> {
        let robot = self
            .robot
            .stop()
            .map_err(|e| error("stopping the robot", e));
        let gripper = self
            .gripper
            .stop()
            .map_err(|e| error("stopping the gripper", e));
        robot.and(gripper.map(|_| ()))
    }
}
