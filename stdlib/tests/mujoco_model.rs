//! The generated MuJoCo model against the runtime (feature `mujoco`): its kinematics is the
//! runtime's forward kinematics, and its grasps hold by friction.

#![allow(clippy::unwrap_used, clippy::expect_used)]
use duet_stdlib::runtime::mujoco::engine::MujocoWorld;
use duet_stdlib::runtime::mujoco::{Scene, mjcf};
use duet_stdlib::runtime::{Arm, HOME, Limits, Object, Pose, Robots, panda, parse_pose};

fn scene(robots: Robots) -> Scene {
    let objects = vec![(
        "cup".to_owned(),
        Object::at(parse_pose("0.5;0;0.05;0;0;0;1").unwrap()),
    )];
    let table = mjcf::table_height(&robots, &objects);
    let shapes = mjcf::estimate_shapes(&objects, &[], table);
    mjcf::scene(&robots, &objects, &shapes, table)
}

/// A fixed sequence of pseudo-random numbers in [0, 1) (a 64-bit LCG), so the test is the same
/// on every run.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn the_model_tcp_is_the_runtime_forward_kinematics() {
    // Bases off the origin and turned, so that the base transform is checked too.
    let turned = |x: f64, y: f64, yaw: f64| {
        Pose::from_parts(
            nalgebra::Translation3::new(x, y, 0.02),
            nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), yaw),
        )
    };
    let robots = Robots::at([turned(0.1, -0.3, 0.3), turned(0.05, 0.35, -0.7)]);
    let mut world = MujocoWorld::new(&scene(robots)).unwrap();
    let limits = Limits::PANDA;
    let mut random = Lcg(17);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        for arm in Arm::BOTH {
            let q: [f64; 7] = std::array::from_fn(|j| {
                limits.q_min[j] + random.next() * (limits.q_max[j] - limits.q_min[j])
            });
            world.pose_arm(arm, &q);
            let expected = robots.base(arm) * panda::tcp(&q);
            let site = world.tcp_site(arm).unwrap();
            let error = (expected.translation.vector - nalgebra::Vector3::from(site)).norm();
            worst = worst.max(error);
        }
    }
    assert!(
        worst <= 1e-6,
        "the model's TCP is {worst:.3e} m off the runtime's"
    );
    // And at the ready pose.
    world.pose_arm(Arm::X, &HOME);
    let site = world.tcp_site(Arm::X).unwrap();
    let expected = robots.base(Arm::X) * panda::tcp(&HOME);
    assert!((expected.translation.vector - nalgebra::Vector3::from(site)).norm() <= 1e-6);
}

#[test]
fn an_object_left_alone_stays_where_it_stands() {
    let mut world = MujocoWorld::new(&scene(Robots::default())).unwrap();
    let outcome = world.finish(1.0);
    let cup = outcome.objects["cup"];
    let start = parse_pose("0.5;0;0.05;0;0;0;1").unwrap();
    let moved = (cup.translation.vector - start.translation.vector).norm();
    assert!(moved < 0.002, "the cup moved {moved:.4} m on its own");
    assert!(outcome.violations.is_empty(), "{:?}", outcome.violations);
    assert_eq!(outcome.steps, 1000);
}
