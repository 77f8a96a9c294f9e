//! Safety stops: the typed error every node method returns when a check before motion fails,
//! and the distance check between the two arms.
//!
//! A stop names the node (the plan's name string), the arm when one is concerned, and the
//! reason with its figures. The runtime stops both arms when it returns one, and refuses
//! every later node with [`Reason::AfterStop`].
//!
//! The arms are modelled for the distance check as their kinematic skeletons: straight
//! segments between the joint frames' origins, base to TCP ([`super::panda::Chain::link_points`]).
//! The minimum distance is between these centre lines, so it must include the links' radii
//! (the Panda's links are about 0.06 m thick) to mean clearance.

use std::fmt;

use nalgebra::Vector3;

use super::Arm;
use super::panda::Unreachable;
use super::pose::{Pose, pose_text};
use super::trajectory::{Peak, PlanError};

/// Why the runtime stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum Reason {
    /// No configuration within the joint limits puts the TCP at the target.
    Unreachable {
        /// The TCP target (world frame).
        target: Pose,
        /// What inverse kinematics got closest to.
        residual: Unreachable,
    },
    /// A coordinated path leaves an arm's reach part of the way.
    PathUnreachable {
        /// Where along the path (0–1).
        at_fraction: f64,
        /// What inverse kinematics got closest to there.
        residual: Unreachable,
    },
    /// A coordinated path needs a jump of an arm's configuration.
    PathDiscontinuity {
        /// Where along the path (0–1).
        at_fraction: f64,
        /// The joint step between neighbouring samples (rad).
        step_rad: f64,
    },
    /// A trajectory over a joint or Cartesian limit, even slowed down as far as allowed.
    Limit(Peak),
    /// The trajectory generator refused the motion.
    Planner(String),
    /// The two arms would come closer than the minimum distance.
    ArmsTooClose {
        /// Closest distance between the arms' link segments (m).
        distance_m: f64,
        /// The minimum allowed (m).
        minimum_m: f64,
        /// When along the motion (s from its start).
        at_s: f64,
    },
    /// A grasp force outside 0 < force ≤ the gripper's maximum.
    GripperForce {
        /// The force asked for (N).
        force_n: f64,
        /// The gripper's maximum (N).
        maximum_n: f64,
    },
    /// An object wider than the gripper opens.
    GripperWidth {
        /// The object's width (m).
        width_m: f64,
        /// The gripper's widest opening (m).
        maximum_m: f64,
    },
    /// One arm asked to move alone an object that both arms hold.
    SharedGrasp {
        /// The object.
        object: String,
    },
    /// A port value the node cannot use.
    BadPort {
        /// The port.
        port: String,
        /// What was wrong.
        why: String,
    },
    /// The arm's controller or gripper reported an error.
    Backend(String),
    /// The runtime stopped earlier and runs nothing more.
    AfterStop {
        /// The node that stopped it.
        node: String,
    },
}

impl fmt::Display for Reason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Reason::Unreachable { target, residual } => write!(
                f,
                "target {} is out of reach within the joint limits (best attempt {:.4} m and {:.4} rad off; {:.3} m from the shoulder)",
                pose_text(target),
                residual.position_error_m,
                residual.rotation_error_rad,
                residual.shoulder_distance_m
            ),
            Reason::PathUnreachable {
                at_fraction,
                residual,
            } => write!(
                f,
                "the carried object's path leaves the arm's reach at {:.0} % of the way (best attempt {:.4} m and {:.4} rad off)",
                at_fraction * 100.0,
                residual.position_error_m,
                residual.rotation_error_rad
            ),
            Reason::PathDiscontinuity {
                at_fraction,
                step_rad,
            } => write!(
                f,
                "the carried object's path needs a jump of {step_rad:.3} rad in the arm's joints at {:.0} % of the way (a singularity or a joint limit)",
                at_fraction * 100.0
            ),
            Reason::Limit(peak) => write!(f, "trajectory over a limit: {peak}"),
            Reason::Planner(message) => write!(f, "no trajectory: {message}"),
            Reason::ArmsTooClose {
                distance_m,
                minimum_m,
                at_s,
            } => write!(
                f,
                "the arms would come {distance_m:.4} m close (minimum {minimum_m:.4} m) at t = {at_s:.3} s of the motion"
            ),
            Reason::GripperForce { force_n, maximum_n } => write!(
                f,
                "grasp force {force_n} N outside 0 < force ≤ {maximum_n} N"
            ),
            Reason::GripperWidth { width_m, maximum_m } => write!(
                f,
                "object {width_m} m wide, wider than the gripper's {maximum_m} m"
            ),
            Reason::SharedGrasp { object } => write!(
                f,
                "'{}' is held by both arms: only a coordinated trajectory may move it",
                object.escape_debug()
            ),
            Reason::BadPort { port, why } => write!(f, "port '{}': {why}", port.escape_debug()),
            Reason::Backend(message) => write!(f, "arm controller: {message}"),
            Reason::AfterStop { node } => write!(
                f,
                "not run: the runtime stopped at node '{}'",
                node.escape_debug()
            ),
        }
    }
}

/// A violation found before motion: both arms are stopped and nothing more runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SafetyStop {
    /// The node's name in the plan.
    pub node: String,
    /// The arm concerned, if one is.
    pub arm: Option<Arm>,
    /// Why.
    pub reason: Reason,
}

impl fmt::Display for SafetyStop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "safety stop at node '{}'", self.node.escape_debug())?;
        if let Some(arm) = self.arm {
            write!(f, " ({})", arm.as_str())?;
        }
        write!(f, ": {}", self.reason)
    }
}

impl std::error::Error for SafetyStop {}

impl SafetyStop {
    /// A stop of `node` concerning `arm` (the arms of a motion are listed in `arms`).
    pub(crate) fn from_plan(node: &str, arms: &[Arm], error: PlanError) -> SafetyStop {
        let arm_of = |index: usize| arms.get(index).copied();
        let (arm, reason) = match error {
            PlanError::Generator(message) => (arms.first().copied(), Reason::Planner(message)),
            PlanError::Limit { arm, peak } => (arm_of(arm), Reason::Limit(peak)),
            PlanError::PathUnreachable {
                arm,
                at_fraction,
                unreachable,
            } => (
                arm_of(arm),
                Reason::PathUnreachable {
                    at_fraction,
                    residual: unreachable,
                },
            ),
            PlanError::PathDiscontinuity {
                arm,
                at_fraction,
                step_rad,
            } => (
                arm_of(arm),
                Reason::PathDiscontinuity {
                    at_fraction,
                    step_rad,
                },
            ),
        };
        SafetyStop {
            node: node.to_owned(),
            arm,
            reason,
        }
    }
}

/// The shortest distance between segments p1–q1 and p2–q2 (Ericson, Real-Time Collision
/// Detection, 5.1.9), robust to degenerate segments.
pub fn segment_distance(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> f64 {
    const EPSILON: f64 = 1e-12;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.norm_squared();
    let e = d2.norm_squared();
    let f = d2.dot(&r);
    let (s, t) = if a <= EPSILON && e <= EPSILON {
        (0.0, 0.0)
    } else if a <= EPSILON {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= EPSILON {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denominator = a * e - b * b;
            let mut s = if denominator > EPSILON {
                ((b * f - c * e) / denominator).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p1 + d1 * s) - (p2 + d2 * t)).norm()
}

/// The shortest distance between two arms' skeletons (world points, base to TCP).
pub fn arm_distance(x: &[Vector3<f64>; 8], y: &[Vector3<f64>; 8]) -> f64 {
    let mut best = f64::INFINITY;
    for a in x.windows(2) {
        for b in y.windows(2) {
            best = best.min(segment_distance(&a[0], &a[1], &b[0], &b[1]));
        }
    }
    best
}

/// The closest approach of two arms along two sampled skeleton sequences of equal time step
/// (a sequence of one stands still): the distance and the sample index.
pub fn closest_approach(x: &[[Vector3<f64>; 8]], y: &[[Vector3<f64>; 8]]) -> (f64, usize) {
    let n = x.len().max(y.len());
    let mut best = (f64::INFINITY, 0);
    for i in 0..n {
        let (Some(a), Some(b)) = (
            x.get(i.min(x.len().saturating_sub(1))),
            y.get(i.min(y.len().saturating_sub(1))),
        ) else {
            continue;
        };
        let distance = arm_distance(a, b);
        if distance < best.0 {
            best = (distance, i);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distances() {
        let v = Vector3::new;
        // Crossing segments one above the other.
        let d = segment_distance(
            &v(-1.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(0.0, -1.0, 0.5),
            &v(0.0, 1.0, 0.5),
        );
        assert!((d - 0.5).abs() < 1e-12);
        // Parallel, offset.
        let d = segment_distance(
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(0.5, 0.2, 0.0),
            &v(2.0, 0.2, 0.0),
        );
        assert!((d - 0.2).abs() < 1e-12);
        // End to end.
        let d = segment_distance(
            &v(0.0, 0.0, 0.0),
            &v(1.0, 0.0, 0.0),
            &v(2.0, 0.0, 0.0),
            &v(3.0, 0.0, 0.0),
        );
        assert!((d - 1.0).abs() < 1e-12);
        // Degenerate: two points.
        let d = segment_distance(
            &v(0.0, 0.0, 0.0),
            &v(0.0, 0.0, 0.0),
            &v(0.0, 3.0, 4.0),
            &v(0.0, 3.0, 4.0),
        );
        assert!((d - 5.0).abs() < 1e-12);
    }
}
