//! Kinematics of the Franka Emika Panda (FER): its limits, forward kinematics in modified
//! Denavit–Hartenberg form to the flange and the Franka Hand's TCP, the geometric Jacobian, and
//! inverse kinematics that respects the joint limits.
//!
//! The parameters are Franka's published ones (FCI documentation, "Robot and interface
//! specifications"), as listed in `shared/reference.md`. This is a small module of its own
//! rather than `franka-rs`'s `Model`: that model lives in the optional `franka` feature (it
//! would make every generated plan project build the whole FCI client), and it has no inverse
//! kinematics. Under that feature a test checks this forward kinematics against it.
//!
//! Inverse kinematics is damped least squares with Levenberg–Marquardt step control, projected
//! onto the joint limits after every step (joints held at a limit leave the Jacobian), seeded
//! first from the current configuration, then from fixed restarts (the ready pose turned to the
//! target, wrist and elbow variants) and sixteen pseudo-random ones from a fixed sequence; it
//! is deterministic, and there is no self-collision model. The arm has seven joints for a six-degree
//! task: starting from the current configuration keeps the redundant elbow where it is.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use nalgebra::{Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector3, Vector6};

use super::pose::Pose;

/// A joint configuration (rad), joints 1 to 7.
pub type Joints = [f64; 7];

/// The ready configuration of Franka's examples: elbow up, the hand pointing down.
pub const HOME: Joints = [
    0.0,
    -FRAC_PI_4,
    0.0,
    -3.0 * FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    FRAC_PI_4,
];

/// Modified DH parameters (a_{i-1}, d_i, alpha_{i-1}) of joints 1–7 (m, m, rad): the one table
/// that the forward kinematics and the MuJoCo model (`mujoco::mjcf`) are written from.
pub const DH: [(f64, f64, f64); 7] = [
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -FRAC_PI_2),
    (0.0, 0.316, FRAC_PI_2),
    (0.0825, 0.0, FRAC_PI_2),
    (-0.0825, 0.384, -FRAC_PI_2),
    (0.0, 0.0, FRAC_PI_2),
    (0.088, 0.0, FRAC_PI_2),
];

/// Distance from joint 7's frame to the flange along its z axis (m).
pub const FLANGE_D: f64 = 0.107;
/// Distance from the flange to the Franka Hand's TCP (between the fingertips) (m).
pub const HAND_TCP_D: f64 = 0.1034;
/// Rotation of the Franka Hand about the flange's z axis (rad).
pub const HAND_YAW: f64 = -FRAC_PI_4;

/// The limits of one arm and its gripper. [`Limits::PANDA`] holds Franka's figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Lowest joint angles (rad).
    pub q_min: Joints,
    /// Highest joint angles (rad).
    pub q_max: Joints,
    /// Joint speed (rad/s).
    pub velocity: Joints,
    /// Joint acceleration (rad/s²).
    pub acceleration: Joints,
    /// Joint jerk (rad/s³).
    pub jerk: Joints,
    /// TCP speed (m/s).
    pub cartesian_velocity: f64,
    /// TCP acceleration (m/s²).
    pub cartesian_acceleration: f64,
    /// TCP jerk (m/s³).
    pub cartesian_jerk: f64,
    /// TCP angular speed (rad/s).
    pub rotation_velocity: f64,
    /// Widest gripper opening (m).
    pub gripper_width: f64,
    /// Largest continuous grasp force (N).
    pub gripper_force: f64,
}

impl Limits {
    /// Franka Emika Panda (FER) with the Franka Hand.
    pub const PANDA: Limits = Limits {
        q_min: [
            -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
        ],
        q_max: [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973],
        velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61],
        acceleration: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
        jerk: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0],
        cartesian_velocity: 1.7,
        cartesian_acceleration: 13.0,
        cartesian_jerk: 6500.0,
        rotation_velocity: 2.5,
        gripper_width: 0.08,
        gripper_force: 70.0,
    };

    /// The limits a motion is planned with at speed scale `s` (clamped to 0.001–1): every
    /// velocity × s, acceleration × s², jerk × s³, the angles and the gripper unchanged. This
    /// is what uniform time scaling by 1/s does to a motion.
    pub fn scaled(&self, s: f64) -> Limits {
        let s = if s.is_nan() { 1.0 } else { s.clamp(1e-3, 1.0) };
        let times = |values: Joints, factor: f64| values.map(|value| value * factor);
        Limits {
            velocity: times(self.velocity, s),
            acceleration: times(self.acceleration, s * s),
            jerk: times(self.jerk, s * s * s),
            cartesian_velocity: self.cartesian_velocity * s,
            cartesian_acceleration: self.cartesian_acceleration * s * s,
            cartesian_jerk: self.cartesian_jerk * s * s * s,
            rotation_velocity: self.rotation_velocity * s,
            ..*self
        }
    }

    /// Whether `q` lies within the joint limits (inclusive, with `slack` rad to spare).
    pub fn contains(&self, q: &Joints, slack: f64) -> bool {
        (0..7).all(|i| q[i] >= self.q_min[i] - slack && q[i] <= self.q_max[i] + slack)
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits::PANDA
    }
}

/// The frames of one configuration, in the arm's base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    /// Frames of joints 1–7 (joint i turns about frame i's z axis).
    pub joints: [Pose; 7],
    /// The flange.
    pub flange: Pose,
    /// The Franka Hand's TCP.
    pub tcp: Pose,
}

impl Chain {
    /// The points the arm's links run between, base to TCP: the base, joint frames 1 (the
    /// shoulder, shared with 2), 3, 4, 5 (the wrist, shared with 6), 7, the flange and the TCP.
    /// Straight segments between consecutive points are the link model of the distance check.
    pub fn link_points(&self) -> [Vector3<f64>; 8] {
        let origin = |pose: &Pose| pose.translation.vector;
        [
            Vector3::zeros(),
            origin(&self.joints[0]),
            origin(&self.joints[2]),
            origin(&self.joints[3]),
            origin(&self.joints[4]),
            origin(&self.joints[6]),
            origin(&self.flange),
            origin(&self.tcp),
        ]
    }
}

/// One modified DH step: Rot_x(alpha) · Trans_x(a) · Rot_z(theta) · Trans_z(d).
fn dh(a: f64, d: f64, alpha: f64, theta: f64) -> Pose {
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha)
        * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), theta);
    let (sa, ca) = alpha.sin_cos();
    Pose::from_parts(Translation3::new(a, -sa * d, ca * d), rotation)
}

/// The flange-to-TCP transform of the Franka Hand.
pub fn hand() -> Pose {
    Pose::from_parts(
        Translation3::new(0.0, 0.0, HAND_TCP_D),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), HAND_YAW),
    )
}

/// Forward kinematics of every frame, in the base frame.
pub fn chain(q: &Joints) -> Chain {
    let mut joints = [Pose::identity(); 7];
    let mut frame = Pose::identity();
    for (i, &(a, d, alpha)) in DH.iter().enumerate() {
        frame *= dh(a, d, alpha, q[i]);
        joints[i] = frame;
    }
    let flange = frame
        * Pose::from_parts(
            Translation3::new(0.0, 0.0, FLANGE_D),
            UnitQuaternion::identity(),
        );
    let tcp = flange * hand();
    Chain {
        joints,
        flange,
        tcp,
    }
}

/// The TCP pose in the base frame.
pub fn tcp(q: &Joints) -> Pose {
    chain(q).tcp
}

/// The geometric Jacobian of the TCP in the base frame: rows vx, vy, vz, wx, wy, wz.
pub fn jacobian(chain: &Chain) -> SMatrix<f64, 6, 7> {
    let p = chain.tcp.translation.vector;
    let mut j = SMatrix::<f64, 6, 7>::zeros();
    for (i, frame) in chain.joints.iter().enumerate() {
        let z = frame.rotation * Vector3::z();
        let linear = z.cross(&(p - frame.translation.vector));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&z);
    }
    j
}

/// The parameters of inverse kinematics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkParams {
    /// A solution is within this distance of the target (m).
    pub position_tolerance_m: f64,
    /// … and within this angle (rad).
    pub rotation_tolerance_rad: f64,
    /// Iterations per seed.
    pub max_iterations: usize,
    /// Solutions keep this far inside every joint limit (rad).
    pub joint_margin_rad: f64,
    /// Try the fixed restart seeds when the current configuration does not lead to a
    /// solution (off when tracking a path, where a jump to another branch is not wanted).
    pub restarts: bool,
}

impl Default for IkParams {
    fn default() -> Self {
        IkParams {
            position_tolerance_m: 1e-6,
            rotation_tolerance_rad: 1e-5,
            max_iterations: 200,
            joint_margin_rad: 0.005,
            restarts: true,
        }
    }
}

/// A target inverse kinematics found no configuration for, with the best attempt's residual.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unreachable {
    /// Distance from the best TCP position to the target (m).
    pub position_error_m: f64,
    /// Angle between the best TCP orientation and the target's (rad).
    pub rotation_error_rad: f64,
    /// Distance from the shoulder (joint 2) to the target (m), for the report.
    pub shoulder_distance_m: f64,
}

/// The pose error as a twist: position difference, then rotation vector (base frame).
fn error(target: &Pose, current: &Pose) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

fn clamp(q: &mut Joints, limits: &Limits, margin: f64) {
    for (i, angle) in q.iter_mut().enumerate() {
        *angle = angle.clamp(limits.q_min[i] + margin, limits.q_max[i] - margin);
    }
}

/// The damped least-squares step `Jᵀ (J Jᵀ + λ I)⁻¹ e`, with the joints that sit at a limit
/// and would be pushed past it taken out of the Jacobian (an active set), so that the
/// projection onto the limits does not undo the step.
fn step(
    current: &Chain,
    q: &Joints,
    e: &Vector6<f64>,
    lambda: f64,
    limits: &Limits,
    margin: f64,
) -> Option<SVector<f64, 7>> {
    let mut j = jacobian(current);
    let mut dq = SVector::<f64, 7>::zeros();
    for _ in 0..3 {
        let jjt: Matrix6<f64> = j * j.transpose() + Matrix6::identity() * lambda;
        dq = j.transpose() * jjt.cholesky()?.solve(e);
        let mut changed = false;
        for i in 0..7 {
            let at_low = q[i] <= limits.q_min[i] + margin + 1e-9 && dq[i] < 0.0;
            let at_high = q[i] >= limits.q_max[i] - margin - 1e-9 && dq[i] > 0.0;
            if (at_low || at_high) && j.column(i).amax() > 0.0 {
                j.column_mut(i).fill(0.0);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    Some(dq)
}

/// One Levenberg–Marquardt descent from `seed`: the configuration reached and its error.
fn descend(
    target: &Pose,
    seed: &Joints,
    limits: &Limits,
    params: &IkParams,
) -> (Joints, Vector6<f64>) {
    let mut q = *seed;
    clamp(&mut q, limits, params.joint_margin_rad);
    let mut current = chain(&q);
    let mut e = error(target, &current.tcp);
    let mut cost = e.norm_squared();
    let mut lambda = 1e-4;
    for _ in 0..params.max_iterations {
        let converged = e.fixed_rows::<3>(0).norm() <= params.position_tolerance_m
            && e.fixed_rows::<3>(3).norm() <= params.rotation_tolerance_rad;
        if converged {
            break;
        }
        let Some(dq) = step(&current, &q, &e, lambda, limits, params.joint_margin_rad) else {
            lambda *= 10.0;
            continue;
        };
        // Big steps leave the region where the linear model holds: cap the largest at 0.5 rad.
        let largest = dq.amax();
        let scale = if largest > 0.5 { 0.5 / largest } else { 1.0 };
        let mut next = q;
        for i in 0..7 {
            next[i] += dq[i] * scale;
        }
        clamp(&mut next, limits, params.joint_margin_rad);
        let next_chain = chain(&next);
        let next_e = error(target, &next_chain.tcp);
        let next_cost = next_e.norm_squared();
        if next_cost < cost {
            q = next;
            current = next_chain;
            e = next_e;
            cost = next_cost;
            lambda = (lambda * 0.3).max(1e-9);
        } else {
            lambda *= 8.0;
            if lambda > 1e3 {
                break;
            }
        }
    }
    (q, e)
}

/// How many pseudo-random restarts follow the fixed ones.
const RANDOM_RESTARTS: usize = 16;

/// The farthest the TCP gets from the shoulder (joint 2): upper arm with its offset, forearm
/// with its offset, and wrist to TCP (m), with a little to spare.
const REACH_FROM_SHOULDER_M: f64 = 0.96;

/// Configurations spread over the joint ranges by a fixed SplitMix64 sequence: the same seeds
/// on every call, so inverse kinematics stays deterministic.
fn random_restarts(limits: &Limits) -> impl Iterator<Item = Joints> + '_ {
    let mut state: u64 = 0x5eed_da7a_d0e7_0001;
    let mut next = move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..RANDOM_RESTARTS).map(move |_| {
        let mut q = [0.0; 7];
        for (i, angle) in q.iter_mut().enumerate() {
            // The middle 80 % of each range: seeds at a limit start stuck.
            let (low, high) = (limits.q_min[i], limits.q_max[i]);
            *angle = low + (high - low) * (0.1 + 0.8 * next());
        }
        q
    })
}

/// The fixed restart seeds for a target in the base frame: the ready pose turned towards the
/// target, with the wrist turned both ways, and lower and higher elbows.
fn restarts(target: &Pose) -> [Joints; 7] {
    let p = target.translation.vector;
    let yaw = p.y.atan2(p.x).clamp(-2.8, 2.8);
    let mut seeds = [
        [
            yaw,
            -FRAC_PI_4,
            0.0,
            -3.0 * FRAC_PI_4,
            0.0,
            FRAC_PI_2,
            FRAC_PI_4,
        ],
        [
            yaw,
            -FRAC_PI_4,
            0.0,
            -3.0 * FRAC_PI_4,
            0.0,
            FRAC_PI_2,
            FRAC_PI_4 + FRAC_PI_2,
        ],
        [
            yaw,
            -FRAC_PI_4,
            0.0,
            -3.0 * FRAC_PI_4,
            0.0,
            FRAC_PI_2,
            FRAC_PI_4 - FRAC_PI_2,
        ],
        [yaw, 0.3, 0.0, -1.8, 0.0, 2.1, FRAC_PI_4],
        [yaw, -0.3, 0.0, -2.5, 0.0, 2.3, FRAC_PI_4],
        [yaw, 0.6, 0.0, -1.2, 0.0, 1.8, FRAC_PI_4],
        HOME,
    ];
    // A target behind the base wants the shoulder turned the other way first.
    if p.x < 0.0 {
        seeds.swap(0, 6);
    }
    seeds
}

/// Inverse kinematics of the TCP: a configuration within the limits (less the margin) whose
/// TCP is at `target` (base frame), starting from `seed`.
pub fn solve(
    target: &Pose,
    seed: &Joints,
    limits: &Limits,
    params: &IkParams,
) -> Result<Joints, Unreachable> {
    let ok = |e: &Vector6<f64>| {
        e.fixed_rows::<3>(0).norm() <= params.position_tolerance_m
            && e.fixed_rows::<3>(3).norm() <= params.rotation_tolerance_rad
    };
    let (q, e) = descend(target, seed, limits, params);
    if ok(&e) {
        return Ok(q);
    }
    let mut best = e;
    let shoulder = Vector3::new(0.0, 0.0, DH[0].1);
    let shoulder_distance_m = (target.translation.vector - shoulder).norm();
    if params.restarts && shoulder_distance_m <= REACH_FROM_SHOULDER_M {
        for restart in restarts(target).into_iter().chain(random_restarts(limits)) {
            let (q, e) = descend(target, &restart, limits, params);
            if ok(&e) {
                return Ok(q);
            }
            if e.norm() < best.norm() {
                best = e;
            }
        }
    }
    Err(Unreachable {
        position_error_m: best.fixed_rows::<3>(0).norm(),
        rotation_error_rad: best.fixed_rows::<3>(3).norm().min(PI),
        shoulder_distance_m,
    })
}

/// Other configurations with the TCP at `target` (base frame): one for each restart seed
/// that converges, in the seeds' order, without repeats. A 7-joint arm reaches most poses with
/// its elbow in many places; when the first solution's path comes too close to the other arm,
/// another may pass.
pub fn alternatives(target: &Pose, limits: &Limits, params: &IkParams) -> Vec<Joints> {
    let ok = |e: &Vector6<f64>| {
        e.fixed_rows::<3>(0).norm() <= params.position_tolerance_m
            && e.fixed_rows::<3>(3).norm() <= params.rotation_tolerance_rad
    };
    let mut found: Vec<Joints> = Vec::new();
    for seed in restarts(target).into_iter().chain(random_restarts(limits)) {
        let (q, e) = descend(target, &seed, limits, params);
        let repeat = found
            .iter()
            .any(|other| (0..7).all(|j| (other[j] - q[j]).abs() < 1e-3));
        if ok(&e) && !repeat {
            found.push(q);
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alternatives_reach_the_same_pose_with_the_elbow_elsewhere() {
        let target = tcp(&[0.3, -0.2, 0.4, -2.0, 0.1, 2.0, 0.5]);
        let found = alternatives(&target, &Limits::PANDA, &IkParams::default());
        assert!(found.len() >= 2, "{found:?}");
        for q in &found {
            let reached = tcp(q);
            assert!((reached.translation.vector - target.translation.vector).norm() < 1e-5);
        }
        let elbows: Vec<Vector3<f64>> = found
            .iter()
            .map(|q| chain(q).joints[3].translation.vector)
            .collect();
        let spread = elbows
            .iter()
            .map(|e| (e - elbows[0]).norm())
            .fold(0.0, f64::max);
        assert!(spread > 0.01, "every alternative has the same elbow");
    }

    #[test]
    fn home_points_the_hand_down() {
        let tcp = tcp(&HOME);
        let z = tcp.rotation * Vector3::z();
        assert!((z - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-9, "{z}");
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.9, 0.1];
        let j = jacobian(&chain(&q));
        let h = 1e-7;
        let base = tcp(&q);
        for i in 0..7 {
            let mut dq = q;
            dq[i] += h;
            let moved = tcp(&dq);
            let dp = (moved.translation.vector - base.translation.vector) / h;
            let dr = (moved.rotation * base.rotation.inverse()).scaled_axis() / h;
            for r in 0..3 {
                assert!((j[(r, i)] - dp[r]).abs() < 1e-5);
                assert!((j[(r + 3, i)] - dr[r]).abs() < 1e-5);
            }
        }
    }
}
