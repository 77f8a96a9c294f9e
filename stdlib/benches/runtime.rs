//! Speed of the runtime: simulating (a dry run: plan and check everything) a plan of 60 s of
//! robot time, made of one-arm pick-and-places on both sides and two-arm carries of a box,
//! every motion through inverse kinematics, Ruckig, the limit checks and the distance check.
//! The target is 1 s for a 60-second plan.
//!
//! With the `mujoco` feature the same plan also runs on two Pandas in MuJoCo (2 ms steps, and
//! the second of settling after it); the target is 10 s of wall time for a 60 s plan on
//! one core, and the benchmark prints the rate, simulated seconds per wall second.
//!
//! `cargo bench -p duet-stdlib --bench runtime [--features mujoco]`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use duet_stdlib::runtime::{Arm, Config, Object, Pose, Robots, Runtime, Status};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

fn turned(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

fn ok(status: Result<Status, duet_stdlib::runtime::SafetyStop>) {
    match status {
        Ok(Status::Success) => {}
        other => panic!("the benchmark plan failed: {other:?}"),
    }
}

/// One arm takes `object` from where it is to `to` and backs off.
fn pick_and_place(runtime: &mut Runtime, arm: Arm, object: &str, to: &Pose, retreat: &Pose) {
    let grip = turned(0.0, 0.0, 0.02, 0.0);
    let Some(from) = runtime.object_pose(object) else {
        panic!("no {object}");
    };
    ok(runtime.execute_trajectory("reach", arm, &from, &grip));
    ok(runtime.grasp("grasp", arm, object, 20.0));
    ok(runtime.execute_trajectory("place", arm, to, &grip));
    ok(runtime.release("release", arm, object));
    ok(runtime.execute_trajectory("retreat", arm, retreat, &Pose::identity()));
}

/// Both arms take the box at its ends, carry it to `to` and let it go.
fn carry(runtime: &mut Runtime, to: &Pose) {
    let Some(at) = runtime.object_pose("box") else {
        panic!("no box");
    };
    let ends = [turned(0.0, -0.15, 0.0, 0.0), turned(0.0, 0.15, 0.0, 0.0)];
    for (arm, end) in Arm::BOTH.into_iter().zip(&ends) {
        ok(runtime.execute_trajectory("reach_box", arm, &at, end));
        ok(runtime.grasp("grasp_box", arm, "box", 30.0));
    }
    ok(runtime.exec_coordinated_trajectory("carry", Arm::X, Arm::Y, "box", to, &Pose::identity()));
    for arm in Arm::BOTH {
        ok(runtime.release("release_box", arm, "box"));
    }
}

/// The benchmark's objects where they start.
fn objects() -> Vec<(String, Object)> {
    vec![
        ("cup".into(), Object::at(turned(0.45, -0.35, 0.05, 0.3))),
        ("mug".into(), Object::at(turned(0.45, 0.35, 0.05, -0.3))),
        ("box".into(), Object::at(turned(0.55, 0.0, 0.1, 0.0))),
    ]
}

/// Runs cycles until the robots' time passes 60 s on the simulated arms: (robot time, nodes
/// run).
fn sixty_seconds() -> (f64, usize) {
    sixty_seconds_on(Runtime::simulated(
        Robots::side_by_side(0.0),
        Config::default(),
    ))
}

/// The same plan on two Pandas in MuJoCo, then the settling: (simulated time, physics steps).
#[cfg(feature = "mujoco")]
fn sixty_seconds_in_mujoco() -> (f64, u64) {
    use duet_stdlib::runtime::mujoco::{engine::MujocoWorld, estimate_shapes, mjcf, table_height};
    let robots = Robots::side_by_side(0.0);
    let objects = objects();
    let table = table_height(&robots, &objects);
    let shapes = estimate_shapes(&objects, &[], table);
    let scene = mjcf::scene(&robots, &objects, &shapes, table);
    let Ok((world, backends)) = MujocoWorld::shared(&scene) else {
        panic!("MuJoCo rejected the benchmark scene");
    };
    let config = Config {
        dry_run: false,
        ..Config::default()
    };
    let Ok(runtime) = Runtime::new(robots, config, backends) else {
        panic!("no runtime on MuJoCo");
    };
    let (robot_s, _) = sixty_seconds_on(runtime);
    let Ok(mut world) = world.lock() else {
        panic!("the MuJoCo world's lock is poisoned");
    };
    let outcome = world.finish(robot_s);
    (outcome.simulated_s, outcome.steps)
}

/// Runs cycles on `runtime` until the robots' time passes 60 s: (robot time, nodes run).
fn sixty_seconds_on(mut runtime: Runtime) -> (f64, usize) {
    for (name, object) in objects() {
        runtime.add_object(name, object);
    }
    let cup_spots = [
        turned(0.35, -0.2, 0.05, 0.0),
        turned(0.45, -0.35, 0.05, 0.3),
    ];
    let mug_spots = [turned(0.35, 0.2, 0.05, 0.0), turned(0.45, 0.35, 0.05, -0.3)];
    let box_spots = [turned(0.5, 0.0, 0.25, 0.3), turned(0.55, 0.0, 0.1, 0.0)];
    let retreat = [turned(0.3, -0.4, 0.4, 0.0), turned(0.3, 0.4, 0.4, 0.0)];
    let mut cycle = 0;
    while runtime.time_s() < 60.0 {
        let k = cycle % 2;
        // An uncoordinated unit: each arm its own branch, then the parallel node's end.
        pick_and_place(&mut runtime, Arm::X, "cup", &cup_spots[k], &retreat[0]);
        pick_and_place(&mut runtime, Arm::Y, "mug", &mug_spots[k], &retreat[1]);
        runtime.sync();
        carry(&mut runtime, &box_spots[k]);
        for (arm, away) in Arm::BOTH.into_iter().zip(&retreat) {
            ok(runtime.execute_trajectory("leave_box", arm, away, &Pose::identity()));
        }
        runtime.sync();
        cycle += 1;
    }
    (runtime.time_s(), runtime.log().len())
}

fn bench(c: &mut Criterion) {
    let (robot_s, nodes) = sixty_seconds();
    eprintln!("benchmark plan: {robot_s:.1} s of robot time, {nodes} nodes");
    let mut group = c.benchmark_group("runtime");
    group.sample_size(10);
    group.bench_function("simulate_60s_plan", |b| {
        b.iter(|| black_box(sixty_seconds()))
    });
    #[cfg(feature = "mujoco")]
    {
        let started = std::time::Instant::now();
        let (simulated_s, steps) = sixty_seconds_in_mujoco();
        let wall_s = started.elapsed().as_secs_f64();
        eprintln!(
            "MuJoCo: {simulated_s:.1} s simulated in {steps} steps of 2 ms, {wall_s:.2} s of wall time: {:.1} simulated s per wall s",
            simulated_s / wall_s
        );
        group.bench_function("mujoco_60s_plan", |b| {
            b.iter(|| black_box(sixty_seconds_in_mujoco()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
