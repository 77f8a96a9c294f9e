//! The arm interface: what the runtime asks of one arm and its gripper once every check has
//! passed, and the simulated backend.
//!
//! The runtime plans and checks every motion itself, then hands a backend a finished,
//! sampled [`JointMotion`] that starts where the arm stands and ends at rest. A backend only
//! executes: [`SimArm`] jumps to the motion's end (the runtime keeps the clock), the `franka`
//! feature's `FrankaArm` streams it to the robot's 1 kHz joint position controller. In a dry
//! run (the default) the runtime calls no backend at all, except to read where the arms stand
//! when it starts.

use std::fmt;

use super::panda::Joints;
use super::trajectory::JointMotion;

/// An error of an arm's controller or gripper.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BackendError(pub String);

impl fmt::Display for BackendError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BackendError {}

/// One arm with its gripper. `Send`, so that the two arms of a coordinated motion can run
/// their control loops at the same time on two threads.
pub trait ArmBackend: Send {
    /// The arm's measured joint angles (rad).
    fn joints(&mut self) -> Result<Joints, BackendError>;

    /// Executes `motion` and returns when the arm is at rest at its end. The motion starts at
    /// the arm's current configuration.
    fn follow(&mut self, motion: &JointMotion) -> Result<(), BackendError>;

    /// Closes the gripper to `width_m` at `speed_mps` with `force_n`; `Ok(false)` when no
    /// object was grasped.
    fn grasp(&mut self, width_m: f64, speed_mps: f64, force_n: f64) -> Result<bool, BackendError>;

    /// Opens the gripper to `width_m` at `speed_mps`.
    fn open(&mut self, width_m: f64, speed_mps: f64) -> Result<(), BackendError>;

    /// Stops the arm and the gripper now.
    fn stop(&mut self) -> Result<(), BackendError>;

    /// [`ArmBackend::follow`] with the arm's clock at the motion's start (s): a simulated world
    /// that runs both arms in one model needs to know when each command begins, since the
    /// runtime plans the two arms' branches of a parallel node one after the other. Real arms
    /// and [`SimArm`] execute at once and ignore it.
    fn follow_at(&mut self, start_s: f64, motion: &JointMotion) -> Result<(), BackendError> {
        let _ = start_s;
        self.follow(motion)
    }

    /// [`ArmBackend::grasp`] with the arm's clock at its start (s); see
    /// [`ArmBackend::follow_at`].
    fn grasp_at(
        &mut self,
        start_s: f64,
        width_m: f64,
        speed_mps: f64,
        force_n: f64,
    ) -> Result<bool, BackendError> {
        let _ = start_s;
        self.grasp(width_m, speed_mps, force_n)
    }

    /// [`ArmBackend::open`] with the arm's clock at its start (s); see
    /// [`ArmBackend::follow_at`].
    fn open_at(&mut self, start_s: f64, width_m: f64, speed_mps: f64) -> Result<(), BackendError> {
        let _ = start_s;
        self.open(width_m, speed_mps)
    }
}

/// The simulated arm: exact, instantaneous, deterministic. It keeps its configuration and
/// gripper width, refuses a motion that does not start where it stands, and counts the
/// commands it was sent (a dry run sends none).
#[derive(Debug, Clone, PartialEq)]
pub struct SimArm {
    /// Current configuration.
    pub q: Joints,
    /// Current gripper opening (m).
    pub width_m: f64,
    /// Commands received (motions, grasps, openings, stops).
    pub commands: usize,
}

impl SimArm {
    /// An arm standing at `q` with the gripper open at `width_m`.
    pub fn new(q: Joints, width_m: f64) -> SimArm {
        SimArm {
            q,
            width_m,
            commands: 0,
        }
    }
}

impl ArmBackend for SimArm {
    fn joints(&mut self) -> Result<Joints, BackendError> {
        Ok(self.q)
    }

    fn follow(&mut self, motion: &JointMotion) -> Result<(), BackendError> {
        self.commands += 1;
        let start = motion.first();
        let off = (0..7)
            .map(|j| (start[j] - self.q[j]).abs())
            .fold(0.0, f64::max);
        if off > 1e-6 {
            return Err(BackendError(format!(
                "the motion starts {off:.6} rad away from where the arm stands"
            )));
        }
        self.q = motion.last();
        Ok(())
    }

    fn grasp(
        &mut self,
        width_m: f64,
        _speed_mps: f64,
        _force_n: f64,
    ) -> Result<bool, BackendError> {
        self.commands += 1;
        self.width_m = width_m;
        Ok(true)
    }

    fn open(&mut self, width_m: f64, _speed_mps: f64) -> Result<(), BackendError> {
        self.commands += 1;
        self.width_m = width_m;
        Ok(())
    }

    fn stop(&mut self) -> Result<(), BackendError> {
        self.commands += 1;
        Ok(())
    }
}
