//! Panda kinematics: forward kinematics against a pose derived by hand, inverse kinematics
//! round trips on random reachable poses (fixed seed), joint limits, unreachable targets.

use std::f64::consts::FRAC_1_SQRT_2;

use duet_stdlib::runtime::panda::{self, IkParams, Limits};
use duet_stdlib::runtime::pose::{Pose, position_error, rotation_error};
use duet_stdlib::runtime::{HOME, Joints};
use nalgebra::{Matrix3, Translation3, UnitQuaternion, Vector3};

/// SplitMix64: a tiny deterministic generator, so the test needs no random-number crate.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn random_configuration(random: &mut SplitMix, inset: f64) -> Joints {
    let limits = Limits::PANDA;
    let mut q = [0.0; 7];
    for (j, angle) in q.iter_mut().enumerate() {
        let (low, high) = (limits.q_min[j] + inset, limits.q_max[j] - inset);
        *angle = low + (high - low) * random.next();
    }
    q
}

/// The ready pose q = [0, −π/4, 0, −3π/4, 0, π/2, π/4] by hand. With q1 = q3 = q5 = 0 the
/// arm lies in the x–z plane: the shoulder at z = 0.333; the upper arm (0.316) leans back by
/// 45°, then the 0.0825 offset goes forward-up at 45°; the elbow at −3π/4 makes the forearm
/// (0.384, offset −0.0825) horizontal pointing +x and 0.0825 higher; 0.088 further along x is
/// joint 7, and joint 6 at π/2 turns flange (0.107) and hand (0.1034) straight down:
///   x = −0.316/√2 + 0.0825/√2 + 0.384 + 0.088            = 0.306891 m
///   z = 0.333 + 0.316/√2 + 0.0825/√2 + 0.0825 − 0.107 − 0.1034 = 0.486882 m
/// the figure libfranka reports as `O_T_EE` in the ready pose (0.307, 0, 0.487), with the
/// rotation diag(1, −1, −1): q7 = π/4 and the hand's −π/4 cancel.
#[test]
fn the_ready_pose_is_where_it_is_derived() {
    let x = (-0.316 + 0.0825) * FRAC_1_SQRT_2 + 0.384 + 0.088;
    let z = 0.333 + (0.316 + 0.0825) * FRAC_1_SQRT_2 + 0.0825 - 0.107 - 0.1034;
    let tcp = panda::tcp(&HOME);
    let t = tcp.translation.vector;
    assert!((t - Vector3::new(x, 0.0, z)).norm() < 1e-12, "{t}");
    assert!((x - 0.306891).abs() < 1e-6 && (z - 0.486882).abs() < 1e-6);
    let expected = Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
    assert!((tcp.rotation.to_rotation_matrix().matrix() - expected).norm() < 1e-12);
    // The flange is one hand length (0.1034 m) above the TCP.
    let flange = panda::chain(&HOME).flange.translation.vector;
    assert!((flange - Vector3::new(x, 0.0, z + 0.1034)).norm() < 1e-12);
}

#[test]
fn the_zero_configuration_stands_straight_up() {
    // All joints at zero is not within joint 4's limits but its geometry is simple: the
    // column is 0.333 + 0.316 + 0.384 high, 0.088 forward, with flange and hand pointing down
    // from joint 7.
    let tcp = panda::tcp(&[0.0; 7]);
    let t = tcp.translation.vector;
    assert!(
        (t - Vector3::new(0.088, 0.0, 0.333 + 0.316 + 0.384 - 0.107 - 0.1034)).norm() < 1e-12,
        "{t}"
    );
}

#[test]
fn inverse_kinematics_round_trips_random_reachable_poses() {
    let limits = Limits::PANDA;
    let params = IkParams::default();
    let mut random = SplitMix(8);
    let mut failures = Vec::new();
    let count = 300;
    for case in 0..count {
        let q = random_configuration(&mut random, 0.1);
        let target = panda::tcp(&q);
        match panda::solve(&target, &HOME, &limits, &params) {
            Ok(solution) => {
                let reached = panda::tcp(&solution);
                assert!(position_error(&reached, &target) < 1e-4, "case {case}");
                assert!(rotation_error(&reached, &target) < 1e-3, "case {case}");
                assert!(limits.contains(&solution, 0.0), "case {case}: {solution:?}");
            }
            Err(unreachable) => failures.push((case, unreachable)),
        }
    }
    // Seeded from the ready pose with the fixed restarts, every random reachable pose is found.
    assert!(
        failures.is_empty(),
        "{} of {count} failed: {failures:?}",
        failures.len()
    );
}

#[test]
fn inverse_kinematics_stays_near_its_seed() {
    // A small move of the TCP is a small move of the joints: the redundant elbow stays put.
    let limits = Limits::PANDA;
    let start = [0.2, -0.3, 0.1, -2.2, 0.05, 1.9, 0.9];
    let here = panda::tcp(&start);
    let target = Pose::from_parts(
        Translation3::new(0.01, -0.01, 0.02),
        UnitQuaternion::identity(),
    ) * here;
    let solution = panda::solve(&target, &start, &limits, &IkParams::default()).unwrap();
    let moved = (0..7)
        .map(|j| (solution[j] - start[j]).abs())
        .fold(0.0, f64::max);
    assert!(moved < 0.1, "{solution:?}");
}

#[test]
fn unreachable_targets_are_reported_with_their_residual() {
    let limits = Limits::PANDA;
    let far = Pose::from_parts(Translation3::new(1.2, 0.3, 0.4), UnitQuaternion::identity());
    let error = panda::solve(&far, &HOME, &limits, &IkParams::default()).unwrap_err();
    assert!(error.position_error_m > 0.2, "{error:?}");
    assert!(error.shoulder_distance_m > 1.2);
    // Deterministic: the same answer twice.
    assert_eq!(
        panda::solve(&far, &HOME, &limits, &IkParams::default()).unwrap_err(),
        error
    );
    // Within the reach sphere but not at that orientation: 0.9 m straight up from the shoulder
    // leaves no length for the wrist to point the hand sideways.
    let sideways = Pose::from_parts(
        Translation3::new(0.0, 0.0, 0.333 + 0.9),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2),
    );
    let error = panda::solve(&sideways, &HOME, &limits, &IkParams::default()).unwrap_err();
    assert!(error.shoulder_distance_m < 0.96, "{error:?}");
}
