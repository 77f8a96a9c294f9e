//! Trajectories at every sample: joint motions between random configurations start and end at
//! rest within every joint and Cartesian limit; a coordinated carry keeps both TCPs rigidly
//! together along its whole path and shares one timing law.

use duet_stdlib::runtime::panda::{self, IkParams, Limits};
use duet_stdlib::runtime::pose::{position_error, rotation_error};
use duet_stdlib::runtime::trajectory::{self, CarryArm, Quantity, peaks};
use duet_stdlib::runtime::{HOME, Joints, Pose};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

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

fn random_configuration(random: &mut SplitMix) -> Joints {
    let limits = Limits::PANDA;
    let mut q = [0.0; 7];
    for (j, angle) in q.iter_mut().enumerate() {
        *angle = limits.q_min[j] + (limits.q_max[j] - limits.q_min[j]) * random.next();
    }
    q
}

#[test]
fn joint_motions_are_at_rest_at_both_ends_and_within_every_limit() {
    let limits = Limits::PANDA;
    let mut random = SplitMix(3);
    let mut slowed = 0;
    for case in 0..12 {
        let (from, to) = (
            random_configuration(&mut random),
            random_configuration(&mut random),
        );
        let planned = trajectory::plan_joint(&from, &to, &limits, 1.0, 0.004).unwrap();
        let motion = &planned.motions[0];
        assert_eq!((motion.first(), motion.last()), (from, to), "case {case}");
        let measured = peaks(motion, &planned.chains[0], &limits);
        // The padded finite differences include the step from rest and back to rest.
        assert_eq!(measured.violation(), None, "case {case}: {measured:?}");
        assert!(motion.samples.iter().all(|q| limits.contains(q, 1e-9)));
        if planned.slowdown > 1.0 {
            slowed += 1;
            // Slowed for a Cartesian limit, which it then meets closely.
            let cartesian = [measured.velocity, measured.acceleration, measured.jerk]
                .into_iter()
                .filter(|peak| {
                    matches!(
                        peak.quantity,
                        Quantity::TcpSpeed
                            | Quantity::TcpAcceleration
                            | Quantity::TcpJerk
                            | Quantity::TcpRotationSpeed
                    )
                })
                .map(|peak| peak.ratio())
                .fold(0.0, f64::max);
            assert!(cartesian > 0.9, "case {case}: {measured:?}");
        }
    }
    // Long random motions at full joint speed swing the TCP faster than 1.7 m/s.
    assert!(slowed > 0);
}

#[test]
fn a_coordinated_carry_is_rigid_at_every_sample() {
    let limits = Limits::PANDA;
    let ik = IkParams::default();
    let bases = [
        Pose::from_parts(
            Translation3::new(0.0, -0.4, 0.0),
            UnitQuaternion::identity(),
        ),
        Pose::from_parts(Translation3::new(0.0, 0.4, 0.0), UnitQuaternion::identity()),
    ];
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let object = Pose::from_parts(
        Translation3::new(0.55, 0.0, 0.1),
        UnitQuaternion::identity(),
    );
    let hands = [
        object * Pose::from_parts(Translation3::new(0.0, -0.15, 0.0), down),
        object * Pose::from_parts(Translation3::new(0.0, 0.15, 0.0), down),
    ];
    let mut arms = [CarryArm {
        base: bases[0],
        start: HOME,
        offset: Pose::identity(),
    }; 2];
    for i in 0..2 {
        let start = panda::solve(&(bases[i].inverse() * hands[i]), &HOME, &limits, &ik).unwrap();
        let tcp = bases[i] * panda::tcp(&start);
        arms[i] = CarryArm {
            base: bases[i],
            start,
            offset: tcp.inverse() * object,
        };
    }
    let goal = Pose::from_parts(
        Translation3::new(0.45, 0.05, 0.35),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.4),
    );
    let planned = trajectory::plan_carry(&object, &goal, &arms, &limits, &ik, 1.0, 0.004).unwrap();
    let [x, y] = [&planned.motions[0], &planned.motions[1]];
    assert_eq!(x.samples.len(), y.samples.len(), "one timing law");
    assert_eq!(x.dt_s, y.dt_s);
    let tcp = |arm: usize, q: &Joints| bases[arm] * panda::tcp(q);
    let relative = tcp(0, &x.first()).inverse() * tcp(1, &y.first());
    for (k, (qx, qy)) in x.samples.iter().zip(&y.samples).enumerate() {
        let now = tcp(0, qx).inverse() * tcp(1, qy);
        assert!(position_error(&now, &relative) < 1e-3, "sample {k}");
        assert!(rotation_error(&now, &relative) < 1e-3, "sample {k}");
    }
    // The object ends at the goal, as both grasps see it.
    for (arm, motion) in [&x, &y].into_iter().enumerate() {
        let carried = tcp(arm, &motion.last()) * arms[arm].offset;
        assert!(position_error(&carried, &goal) < 1e-4);
        assert!(rotation_error(&carried, &goal) < 1e-3);
        let measured = peaks(motion, &planned.chains[arm], &limits);
        assert_eq!(measured.violation(), None, "arm {arm}: {measured:?}");
    }
    // Slower limits make a slower carry of the same path.
    let slow = trajectory::plan_carry(&object, &goal, &arms, &limits, &ik, 0.3, 0.004).unwrap();
    assert!(slow.motions[0].duration_s() > 2.0 * x.duration_s());
}

/// An arm at y = `y` holding, from above with its TCP at the object's origin, an object at
/// (0.5, y, 0.2).
fn holding_from_above(y: f64) -> Result<(CarryArm, Pose), panda::Unreachable> {
    let base = Pose::from_parts(Translation3::new(0.0, y, 0.0), UnitQuaternion::identity());
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let object = Pose::from_parts(Translation3::new(0.5, y, 0.2), UnitQuaternion::identity());
    let start = panda::solve(
        &(base.inverse() * object * Pose::from_parts(Translation3::identity(), down)),
        &HOME,
        &Limits::PANDA,
        &IkParams::default(),
    )?;
    let offset = (base * panda::tcp(&start)).inverse() * object;
    Ok((
        CarryArm {
            base,
            start,
            offset,
        },
        object,
    ))
}

#[test]
fn a_carry_out_of_reach_is_reported_where_it_leaves() {
    let limits = Limits::PANDA;
    let ik = IkParams::default();
    let (arm, object) = holding_from_above(-0.4).unwrap();
    let far = Pose::from_parts(
        Translation3::new(1.6, -0.4, 0.2),
        UnitQuaternion::identity(),
    );
    let error =
        trajectory::plan_carry(&object, &far, &[arm, arm], &limits, &ik, 1.0, 0.004).unwrap_err();
    let trajectory::PlanError::PathUnreachable {
        arm, at_fraction, ..
    } = error
    else {
        panic!("{error:?}");
    };
    assert_eq!(arm, 0);
    assert!(at_fraction > 0.1 && at_fraction < 0.9, "{at_fraction}");
}

/// A carry of a fraction of a millimetre (the last nudge of an assembly onto its support)
/// plans like any other and ends at its goal.
#[test]
fn a_sub_millimetre_carry_plans() {
    let limits = Limits::PANDA;
    let ik = IkParams::default();
    let (arm, object) = holding_from_above(-0.3).unwrap();
    // From a micrometre to a few millimetres.
    for nudge in (0..60).map(|i| 1e-6 * 1.15f64.powi(i)) {
        let goal = object
            * Pose::from_parts(
                Translation3::new(nudge, 0.0, 0.0),
                UnitQuaternion::identity(),
            );
        let planned = trajectory::plan_carry(&object, &goal, &[arm, arm], &limits, &ik, 1.0, 0.004)
            .unwrap_or_else(|error| panic!("a {nudge} m carry: {error:?}"));
        let carried = arm.base * panda::tcp(&planned.motions[0].last()) * arm.offset;
        assert!(position_error(&carried, &goal) < 1e-4);
    }
}
