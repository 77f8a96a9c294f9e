//! The runtime's node semantics on the simulator: pick and place, grasp and release, the
//! coordinated carry, safety stops (unreachable, arms too close, gripper bounds, shared
//! grasps), dry runs, clocks, and plan leaves run by catalog ID.

use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

use duet_stdlib::runtime::pose::{position_error, rotation_error};
use duet_stdlib::runtime::trajectory::JointMotion;
use duet_stdlib::runtime::{
    Arm, ArmBackend, BackendError, Config, HOME, Joints, Object, Outcome, Pose, Reason, Robots,
    Runtime, SimArm, Status, parse_pose, pose_text,
};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

fn at(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(Translation3::new(x, y, z), UnitQuaternion::identity())
}

fn turned(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    )
}

/// A cup on the table in front of arm_x and a plate beside it.
fn kitchen(config: Config) -> Runtime {
    let mut runtime = Runtime::simulated(Robots::side_by_side(0.0), config);
    runtime.add_object("cup", Object::at(turned(0.45, -0.35, 0.05, 0.3)));
    runtime.add_object("plate", Object::at(at(0.40, -0.10, 0.0)));
    runtime
}

/// The gripper in the cup's frame (2 cm above its origin) and the cup on the plate.
fn grip() -> Pose {
    at(0.0, 0.0, 0.02)
}

fn on_plate() -> Pose {
    turned(0.0, 0.0, 0.05, -0.2)
}

/// Pick the cup and place it on the plate, as a compiled plan does.
fn pick_and_place(runtime: &mut Runtime) {
    assert_eq!(
        runtime.detect_object("detect_cup", "cup", "cup_pose"),
        Ok(Status::Success)
    );
    let cup = runtime.blackboard()["cup_pose"];
    assert_eq!(
        runtime.at_pose("at_cup", Arm::X, &cup, &grip(), 0.01),
        Ok(Status::Failure)
    );
    assert_eq!(
        runtime.execute_trajectory("go_cup", Arm::X, &cup, &grip()),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.at_pose("at_cup_2", Arm::X, &cup, &grip(), 0.001),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.grasp("grasp_cup", Arm::X, "cup", 20.0),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.detect_object("detect_plate", "plate", "plate_pose"),
        Ok(Status::Success)
    );
    let plate = runtime.blackboard()["plate_pose"];
    assert_eq!(
        runtime.execute_trajectory("go_plate", Arm::X, &plate, &(on_plate() * grip())),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.release("release_cup", Arm::X, "cup"),
        Ok(Status::Success)
    );
}

#[test]
fn pick_and_place_ends_with_the_object_at_its_target() {
    let mut runtime = kitchen(Config::default());
    pick_and_place(&mut runtime);
    let cup = runtime.object_pose("cup").unwrap();
    let expected = runtime.object_pose("plate").unwrap() * on_plate();
    assert!(
        position_error(&cup, &expected) < 1e-4,
        "{}",
        pose_text(&cup)
    );
    assert!(rotation_error(&cup, &expected) < 1e-3);
    assert_eq!(
        runtime.object_at("cup_on_plate", "cup", "plate", &on_plate(), 0.005),
        Ok(Status::Success)
    );
    // The released cup stays where it was put while the arm leaves.
    let away = at(0.3, -0.3, 0.4);
    assert_eq!(
        runtime.execute_trajectory("leave", Arm::X, &away, &Pose::identity()),
        Ok(Status::Success)
    );
    assert_eq!(runtime.object_pose("cup"), Some(cup));
    let summary = runtime.summary();
    assert_eq!(summary.stop, None);
    assert_eq!(summary.objects["cup"], cup);
    assert!(
        summary.robot_time_s > 1.0 && summary.robot_time_s < 10.0,
        "{}",
        summary.robot_time_s
    );
    assert_eq!(summary.arm_time_s[1], 0.0, "arm_y did nothing");
    let names: Vec<&str> = summary
        .log
        .iter()
        .map(|entry| entry.node.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "detect_cup",
            "at_cup",
            "go_cup",
            "at_cup_2",
            "grasp_cup",
            "detect_plate",
            "go_plate",
            "release_cup",
            "cup_on_plate",
            "leave"
        ]
    );
    // The log's clock adds up: each entry starts where arm_x's previous one ended.
    let moves: Vec<_> = summary
        .log
        .iter()
        .filter(|entry| entry.arms == [Arm::X])
        .collect();
    for pair in moves.windows(2) {
        assert_eq!(pair[0].end_s, pair[1].start_s);
    }
}

#[test]
fn a_grasped_object_follows_with_its_frozen_offset() {
    let mut runtime = kitchen(Config::default());
    let cup = runtime.object_pose("cup").unwrap();
    // Grasp from 3 cm to the side and rotated: whatever the offset, it is kept.
    let offset = turned(0.03, 0.0, 0.02, 0.5);
    runtime
        .execute_trajectory("go", Arm::X, &cup, &offset)
        .unwrap();
    runtime.grasp("grasp", Arm::X, "cup", 30.0).unwrap();
    let before = runtime.tcp_pose(Arm::X).inverse() * runtime.object_pose("cup").unwrap();
    runtime
        .execute_trajectory("lift", Arm::X, &at(0.5, -0.2, 0.3), &Pose::identity())
        .unwrap();
    let after = runtime.tcp_pose(Arm::X).inverse() * runtime.object_pose("cup").unwrap();
    assert!(position_error(&before, &after) < 1e-9);
    assert!(rotation_error(&before, &after) < 1e-9);
    assert!(
        position_error(&runtime.object_pose("cup").unwrap(), &cup) > 0.1,
        "it moved"
    );
    assert_eq!(
        runtime.keep_grasp("keep", Arm::X, "cup"),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.keep_grasp("keep_other", Arm::Y, "cup"),
        Ok(Status::Failure)
    );
}

#[test]
fn grasp_and_release_fail_where_the_tree_decides() {
    let mut runtime = kitchen(Config::default());
    // The ready pose is 0.5 m from the cup: beyond the grasp radius.
    assert_eq!(
        runtime.grasp("too_far", Arm::X, "cup", 20.0),
        Ok(Status::Failure)
    );
    assert_eq!(
        runtime.release("not_holding", Arm::X, "cup"),
        Ok(Status::Failure)
    );
    assert_eq!(
        runtime.grasp("no_such", Arm::X, "teapot", 20.0),
        Ok(Status::Failure)
    );
    assert_eq!(
        runtime.detect_object("no_such_2", "teapot", "k"),
        Ok(Status::Failure)
    );
    let cup = runtime.object_pose("cup").unwrap();
    runtime
        .execute_trajectory("go", Arm::X, &cup, &grip())
        .unwrap();
    assert_eq!(
        runtime.grasp("grasp", Arm::X, "cup", 20.0),
        Ok(Status::Success)
    );
    assert_eq!(runtime.gripper_width(Arm::X), 0.04);
    assert_eq!(runtime.holding(Arm::X), Some("cup"));
    // Holding the cup, the arm cannot take the plate, nor let go of it.
    runtime.add_object("spoon", Object::at(cup * at(0.0, 0.05, 0.0)));
    assert_eq!(
        runtime.grasp("second", Arm::X, "spoon", 20.0),
        Ok(Status::Failure)
    );
    assert_eq!(
        runtime.release("wrong", Arm::X, "spoon"),
        Ok(Status::Failure)
    );
    // Closing from 0.08 to 0.04 m at 0.1 m/s took 0.4 s of arm_x's clock.
    let log = runtime.log();
    let grasp = log.iter().find(|entry| entry.node == "grasp").unwrap();
    assert!((grasp.end_s - grasp.start_s - 0.4).abs() < 1e-12);
    assert_eq!(
        runtime.release("release", Arm::X, "cup"),
        Ok(Status::Success)
    );
    assert_eq!(runtime.gripper_width(Arm::X), 0.08);
    assert_eq!(runtime.holding(Arm::X), None);
    assert_eq!(runtime.stopped(), None, "failures are not stops");
}

#[test]
fn gripper_bounds_are_safety_stops() {
    let mut runtime = kitchen(Config::default());
    let cup = runtime.object_pose("cup").unwrap();
    runtime
        .execute_trajectory("go", Arm::X, &cup, &grip())
        .unwrap();
    let stop = runtime.grasp("crush", Arm::X, "cup", 100.0).unwrap_err();
    assert_eq!(stop.node, "crush");
    assert_eq!(stop.arm, Some(Arm::X));
    assert!(
        matches!(stop.reason, Reason::GripperForce { force_n, maximum_n } if force_n == 100.0 && maximum_n == 70.0)
    );
    assert_eq!(
        stop.to_string(),
        "safety stop at node 'crush' (arm_x): grasp force 100 N outside 0 < force ≤ 70 N"
    );
    let mut wide = kitchen(Config::default());
    let mut object = Object::at(cup);
    object.width_m = 0.12;
    wide.add_object("pot", object);
    wide.execute_trajectory("go", Arm::X, &cup, &grip())
        .unwrap();
    let stop = wide.grasp("pot_grasp", Arm::X, "pot", 20.0).unwrap_err();
    assert!(matches!(stop.reason, Reason::GripperWidth { .. }), "{stop}");
    let stop = wide.grasp("nan", Arm::X, "cup", f64::NAN).unwrap_err();
    assert!(
        matches!(stop.reason, Reason::AfterStop { ref node } if node == "pot_grasp"),
        "{stop}"
    );
}

#[test]
fn an_unreachable_target_stops_before_moving() {
    let mut runtime = kitchen(Config::default());
    let far = at(1.5, -0.4, 0.3);
    let stop = runtime
        .execute_trajectory("ExecuteTrajectory_far_3", Arm::X, &far, &Pose::identity())
        .unwrap_err();
    assert_eq!(stop.node, "ExecuteTrajectory_far_3");
    assert_eq!(stop.arm, Some(Arm::X));
    assert!(matches!(stop.reason, Reason::Unreachable { .. }), "{stop}");
    assert!(stop.to_string().contains("out of reach"), "{stop}");
    assert_eq!(runtime.joints(Arm::X), HOME, "nothing moved");
    assert_eq!(runtime.time_s(), 0.0);
    let summary = runtime.summary();
    assert_eq!(summary.stop, Some(stop));
    assert_eq!(
        summary.log.last().map(|entry| entry.outcome),
        Some(Outcome::Stopped)
    );
}

/// A backend that records the commands it gets, shared with the test.
struct Recorder {
    q: Joints,
    commands: Arc<Mutex<Vec<String>>>,
}

fn record(commands: &Mutex<Vec<String>>, what: &str) {
    if let Ok(mut commands) = commands.lock() {
        commands.push(what.to_owned());
    }
}

impl ArmBackend for Recorder {
    fn joints(&mut self) -> Result<Joints, BackendError> {
        Ok(self.q)
    }
    fn follow(&mut self, motion: &JointMotion) -> Result<(), BackendError> {
        record(&self.commands, "follow");
        self.q = motion.last();
        Ok(())
    }
    fn grasp(&mut self, _: f64, _: f64, _: f64) -> Result<bool, BackendError> {
        record(&self.commands, "grasp");
        Ok(true)
    }
    fn open(&mut self, _: f64, _: f64) -> Result<(), BackendError> {
        record(&self.commands, "open");
        Ok(())
    }
    fn stop(&mut self) -> Result<(), BackendError> {
        record(&self.commands, "stop");
        Ok(())
    }
}

fn recorded(config: Config) -> (Runtime, [Arc<Mutex<Vec<String>>>; 2]) {
    let logs = [
        Arc::new(Mutex::new(Vec::new())),
        Arc::new(Mutex::new(Vec::new())),
    ];
    let backends: [Box<dyn ArmBackend>; 2] = [
        Box::new(Recorder {
            q: HOME,
            commands: logs[0].clone(),
        }),
        Box::new(Recorder {
            q: HOME,
            commands: logs[1].clone(),
        }),
    ];
    let Ok(mut runtime) = Runtime::new(Robots::side_by_side(0.0), config, backends) else {
        panic!("the recorded arms start within their limits");
    };
    runtime.add_object("cup", Object::at(turned(0.45, -0.35, 0.05, 0.3)));
    runtime.add_object("plate", Object::at(at(0.40, -0.10, 0.0)));
    (runtime, logs)
}

#[test]
fn arms_too_close_stop_both_arms_and_name_the_node() {
    let config = Config {
        dry_run: false,
        ..Config::default()
    };
    let (mut runtime, logs) = recorded(config);
    runtime
        .execute_trajectory(
            "y_to_middle",
            Arm::Y,
            &at(0.45, 0.03, 0.25),
            &Pose::identity(),
        )
        .unwrap();
    let stop = runtime
        .execute_trajectory(
            "x_to_middle",
            Arm::X,
            &at(0.45, -0.01, 0.25),
            &Pose::identity(),
        )
        .unwrap_err();
    assert_eq!(stop.node, "x_to_middle");
    assert_eq!(stop.arm, Some(Arm::X));
    let Reason::ArmsTooClose {
        distance_m,
        minimum_m,
        ..
    } = stop.reason
    else {
        panic!("{stop}");
    };
    assert!(distance_m < minimum_m && minimum_m == 0.05);
    // Both arms were stopped; arm_x never moved.
    assert_eq!(*logs[0].lock().unwrap(), ["stop"]);
    // arm_y's motion was guarded: out, across, in (three segments).
    assert_eq!(
        *logs[1].lock().unwrap(),
        ["follow", "follow", "follow", "stop"]
    );
    assert_eq!(runtime.joints(Arm::X), HOME);
    // Nothing runs after a stop.
    let after = runtime.grasp("later", Arm::Y, "cup", 20.0).unwrap_err();
    assert_eq!(after.node, "later");
    assert!(matches!(after.reason, Reason::AfterStop { ref node } if node == "x_to_middle"));
    assert_eq!(logs[1].lock().unwrap().len(), 4);
}

/// arm_y stands low in front of arm_x; arm_x's direct path to the far target (with every
/// elbow it has there) sweeps through it, so the motion goes round, over it, instead of
/// stopping; with no way round (`via_lift_m` 0) it is the stop it was.
#[test]
fn a_motion_whose_direct_path_meets_the_other_arm_goes_round() {
    let run = |config: Config| {
        let mut runtime = Runtime::simulated(Robots::side_by_side(0.0), config);
        for (node, arm, place) in [
            ("park", Arm::Y, at(0.35, -0.1, 0.15)),
            ("start", Arm::X, at(0.3, -0.2, 0.1)),
        ] {
            assert_eq!(
                runtime.execute_trajectory(node, arm, &place, &Pose::identity()),
                Ok(Status::Success)
            );
        }
        let result =
            runtime.execute_trajectory("far", Arm::X, &at(0.6, 0.0, 0.05), &Pose::identity());
        (runtime, result)
    };
    let (runtime, result) = run(Config::default());
    assert_eq!(result, Ok(Status::Success));
    let note = &runtime.log().last().unwrap().note;
    assert!(note.contains("round by 0.15 m up"), "{note}");
    assert!(
        position_error(
            &runtime.tcp_pose(Arm::X),
            &(at(0.6, 0.0, 0.05) * Config::default().tcp_in_hand)
        ) < 1e-5
    );
    assert!(runtime.summary().closest_arms_m.unwrap() >= 0.05);
    let (_, direct) = run(Config {
        via_lift_m: 0.0,
        ..Config::default()
    });
    let stop = direct.unwrap_err();
    assert!(matches!(stop.reason, Reason::ArmsTooClose { .. }), "{stop}");
}

#[test]
fn a_dry_run_commands_nothing_and_matches_the_executed_run() {
    let (mut dry, logs) = recorded(Config::default());
    pick_and_place(&mut dry);
    assert!(
        logs.iter().all(|log| log.lock().unwrap().is_empty()),
        "dry run by default"
    );

    let config = Config {
        dry_run: false,
        ..Config::default()
    };
    let (mut real, logs) = recorded(config);
    pick_and_place(&mut real);
    // Each motion is guarded: out along the grasp's axis, across, and in (three segments).
    assert_eq!(
        *logs[0].lock().unwrap(),
        [
            "follow", "follow", "follow", "grasp", "follow", "follow", "follow", "open"
        ]
    );
    assert!(logs[1].lock().unwrap().is_empty());
    assert_eq!(dry.summary(), real.summary());

    // The simulated backend executes the same plan to the same end.
    let mut simulated = kitchen(config);
    pick_and_place(&mut simulated);
    assert_eq!(simulated.summary(), dry.summary());
    // And everything is deterministic.
    let mut again = kitchen(Config::default());
    pick_and_place(&mut again);
    assert_eq!(again.summary(), dry.summary());
}

/// A box in the middle, held by both arms at its ends, gripper pointing down.
fn box_held_by_both(config: Config) -> Runtime {
    let mut runtime = Runtime::simulated(Robots::side_by_side(0.0), config);
    runtime.add_object("box", Object::at(at(0.55, 0.0, 0.1)));
    let held = at(0.55, 0.0, 0.1);
    assert_eq!(
        runtime.execute_trajectory("x_to_box", Arm::X, &held, &at(0.0, -0.15, 0.0)),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.execute_trajectory("y_to_box", Arm::Y, &held, &at(0.0, 0.15, 0.0)),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.grasp("x_grasp", Arm::X, "box", 30.0),
        Ok(Status::Success)
    );
    assert_eq!(
        runtime.grasp("y_grasp", Arm::Y, "box", 30.0),
        Ok(Status::Success)
    );
    runtime
}

#[test]
fn a_coordinated_carry_keeps_the_grasp_rigid_and_starts_both_arms_together() {
    for config in [
        Config::default(),
        Config {
            dry_run: false,
            ..Config::default()
        },
    ] {
        let mut runtime = box_held_by_both(config);
        let relative_before = runtime.tcp_pose(Arm::X).inverse() * runtime.tcp_pose(Arm::Y);
        let (clock_x, clock_y) = (runtime.arm_time_s(Arm::X), runtime.arm_time_s(Arm::Y));
        let shelf = at(0.5, 0.0, 0.2);
        let relative = turned(0.0, 0.0, 0.1, 0.3);
        assert_eq!(
            runtime.exec_coordinated_trajectory("carry", Arm::X, Arm::Y, "box", &shelf, &relative),
            Ok(Status::Success)
        );
        let relative_after = runtime.tcp_pose(Arm::X).inverse() * runtime.tcp_pose(Arm::Y);
        assert!(position_error(&relative_before, &relative_after) < 1e-3);
        assert!(rotation_error(&relative_before, &relative_after) < 1e-3);
        let moved = runtime.object_pose("box").unwrap();
        let expected = shelf * relative;
        assert!(
            position_error(&moved, &expected) < 1e-4,
            "{}",
            pose_text(&moved)
        );
        assert!(rotation_error(&moved, &expected) < 1e-3);
        // Both arms started at the later clock and ended together.
        let carry = runtime
            .log()
            .iter()
            .find(|entry| entry.node == "carry")
            .unwrap();
        assert_eq!(carry.start_s, clock_x.max(clock_y));
        assert_eq!(runtime.arm_time_s(Arm::X), runtime.arm_time_s(Arm::Y));
        // Neither arm may now move the box alone.
        let stop = runtime
            .execute_trajectory("alone", Arm::X, &at(0.4, -0.2, 0.3), &Pose::identity())
            .unwrap_err();
        assert!(
            matches!(stop.reason, Reason::SharedGrasp { ref object } if object == "box"),
            "{stop}"
        );
    }
}

#[test]
fn a_carry_needs_both_arms_to_hold_the_object() {
    let mut runtime = box_held_by_both(Config::default());
    runtime.release("y_lets_go", Arm::Y, "box").unwrap();
    let status = runtime.exec_coordinated_trajectory(
        "carry",
        Arm::X,
        Arm::Y,
        "box",
        &at(0.5, 0.0, 0.2),
        &Pose::identity(),
    );
    assert_eq!(status, Ok(Status::Failure));
    let stop = runtime
        .exec_coordinated_trajectory(
            "same",
            Arm::X,
            Arm::X,
            "box",
            &at(0.5, 0.0, 0.2),
            &Pose::identity(),
        )
        .unwrap_err();
    assert!(
        matches!(stop.reason, Reason::BadPort { ref port, .. } if port == "arm_b"),
        "{stop}"
    );
}

/// Two parts of an assembly, each held by one arm, and the assembly as one more object.
fn assembly_held_by_its_parts(grouped: bool) -> Runtime {
    let mut runtime = Runtime::simulated(Robots::side_by_side(0.0), Config::default());
    runtime.add_object("joint", Object::at(at(0.55, 0.05, 0.1)));
    runtime.add_object("profile", Object::at(at(0.55, -0.1, 0.1)));
    runtime.add_object("joint+profile", Object::at(at(0.55, 0.05, 0.1)));
    if grouped {
        runtime.add_group("joint+profile", vec!["joint".into(), "profile".into()]);
    }
    for (arm, part, place) in [
        (Arm::X, "profile", at(0.55, -0.1, 0.1)),
        (Arm::Y, "joint", at(0.55, 0.05, 0.1)),
    ] {
        assert_eq!(
            runtime.execute_trajectory("reach", arm, &place, &Pose::identity()),
            Ok(Status::Success)
        );
        assert_eq!(runtime.grasp("grasp", arm, part, 30.0), Ok(Status::Success));
    }
    runtime
}

#[test]
fn an_assembly_is_carried_by_its_parts() {
    let mut runtime = assembly_held_by_its_parts(true);
    let target = turned(0.5, 0.1, 0.25, 0.2);
    assert_eq!(
        runtime.exec_coordinated_trajectory(
            "carry",
            Arm::X,
            Arm::Y,
            "joint+profile",
            &target,
            &Pose::identity()
        ),
        Ok(Status::Success)
    );
    // The whole is at the target and each part moved with it, rigidly.
    let whole = runtime.object_pose("joint+profile").unwrap();
    assert!(
        position_error(&whole, &target) < 1e-4,
        "{}",
        pose_text(&whole)
    );
    let joint = runtime.object_pose("joint").unwrap();
    let profile = runtime.object_pose("profile").unwrap();
    assert!(position_error(&joint, &target) < 1e-4);
    let fitted = target * at(0.0, -0.15, 0.0);
    assert!(
        position_error(&profile, &fitted) < 1e-4,
        "{}",
        pose_text(&profile)
    );
    assert!(rotation_error(&profile, &fitted) < 1e-3);

    // Without the group, neither arm holds what the carry names.
    let mut apart = assembly_held_by_its_parts(false);
    assert_eq!(
        apart.exec_coordinated_trajectory(
            "carry",
            Arm::X,
            Arm::Y,
            "joint+profile",
            &target,
            &Pose::identity()
        ),
        Ok(Status::Failure)
    );
    assert!(
        apart.log().last().unwrap().note.contains("holds neither"),
        "{:?}",
        apart.log().last()
    );
}

#[test]
fn each_arm_keeps_its_own_clock_until_they_sync() {
    let mut runtime = kitchen(Config::default());
    runtime
        .execute_trajectory("x", Arm::X, &at(0.4, -0.3, 0.3), &Pose::identity())
        .unwrap();
    runtime
        .execute_trajectory("y", Arm::Y, &at(0.4, 0.3, 0.3), &Pose::identity())
        .unwrap();
    runtime
        .execute_trajectory("y2", Arm::Y, &at(0.5, 0.3, 0.2), &Pose::identity())
        .unwrap();
    let (x, y) = (runtime.arm_time_s(Arm::X), runtime.arm_time_s(Arm::Y));
    assert!(x > 0.0 && y > x, "{x} {y}");
    // Branches of a parallel node run one after the other and overlap in robot time.
    assert_eq!(runtime.time_s(), y);
    runtime.sync();
    assert_eq!(runtime.arm_time_s(Arm::X), y);
}

#[test]
fn motion_patterns_are_recorded_not_replayed() {
    let mut runtime = kitchen(Config::default());
    let before = runtime.summary();
    assert_eq!(
        runtime.motion_pattern("wipe_1", Arm::Y, "sponge", "wipe", "plate"),
        Ok(Status::Success)
    );
    let after = runtime.summary();
    assert_eq!(after.objects, before.objects);
    assert_eq!(after.robot_time_s, 0.0);
    assert!(
        after.log[0].note.contains("not replayed"),
        "{}",
        after.log[0].note
    );
}

fn ports(pairs: &[(&str, &str)]) -> BTreeMap<String, String> {
    pairs
        .iter()
        .map(|(key, value)| ((*key).to_owned(), (*value).to_owned()))
        .collect()
}

#[test]
fn plan_leaves_run_by_catalog_id_with_port_texts() {
    let mut runtime = kitchen(Config::default());
    let g = pose_text(&grip());
    let placed = pose_text(&(on_plate() * grip()));
    let leaves: Vec<(&str, &str, BTreeMap<String, String>)> = vec![
        (
            "DetectObject",
            "DetectObject_cup_1",
            ports(&[("object", "cup"), ("pose", "{cup_pose}")]),
        ),
        (
            "AtPose",
            "AtPose_cup_2",
            ports(&[("arm", "arm_x"), ("target", "{cup_pose}"), ("offset", &g)]),
        ),
        (
            "ExecuteTrajectory",
            "ExecuteTrajectory_cup_3",
            ports(&[("arm", "arm_x"), ("target", "{cup_pose}"), ("offset", &g)]),
        ),
        (
            "Grasp",
            "Grasp_cup_4",
            ports(&[("arm", "arm_x"), ("object", "cup")]),
        ),
        (
            "DetectObject",
            "DetectObject_plate_5",
            ports(&[("object", "plate"), ("pose", "{plate_pose}")]),
        ),
        (
            "ExecuteTrajectory",
            "ExecuteTrajectory_plate_6",
            ports(&[
                ("arm", "arm_x"),
                ("target", "{plate_pose}"),
                ("offset", &placed),
            ]),
        ),
        (
            "Release",
            "Release_cup_7",
            ports(&[("arm", "arm_x"), ("object", "cup")]),
        ),
        (
            "ObjectAt",
            "ObjectAt_cup_8",
            ports(&[
                ("object", "cup"),
                ("reference", "plate"),
                ("relative", &pose_text(&on_plate())),
            ]),
        ),
        (
            "MotionPattern",
            "MotionPattern_cup_9",
            ports(&[
                ("arm", "arm_y"),
                ("object", "cup"),
                ("pattern", "stir"),
                ("reference", "plate"),
            ]),
        ),
    ];
    let statuses: Vec<Status> = leaves
        .iter()
        .map(|(id, name, ports)| runtime.run_leaf(id, name, ports).unwrap())
        .collect();
    assert_eq!(statuses[1], Status::Failure, "not there yet");
    assert!(
        statuses
            .iter()
            .enumerate()
            .all(|(i, status)| i == 1 || *status == Status::Success),
        "{statuses:?}"
    );
    // The default force (20 N) and tolerance (0.01 m) came from the catalog.
    let mut direct = kitchen(Config::default());
    pick_and_place(&mut direct);
    let cup = runtime.object_pose("cup").unwrap();
    assert!(position_error(&cup, &direct.object_pose("cup").unwrap()) < 1e-9);
}

#[test]
fn bad_ports_are_stops_naming_the_node_and_port() {
    let cases: [(&str, BTreeMap<String, String>, &str); 6] = [
        (
            "ExecuteTrajectory",
            ports(&[("arm", "arm_z"), ("target", "0;0;0;0;0;0;1")]),
            "arm",
        ),
        (
            "ExecuteTrajectory",
            ports(&[("arm", "arm_x"), ("target", "{never_written}")]),
            "target",
        ),
        (
            "ExecuteTrajectory",
            ports(&[("arm", "arm_x"), ("target", "1;2;3")]),
            "target",
        ),
        ("ExecuteTrajectory", ports(&[("arm", "arm_x")]), "target"),
        (
            "Grasp",
            ports(&[("arm", "arm_x"), ("object", "cup"), ("colour", "red")]),
            "colour",
        ),
        (
            "Grasp",
            ports(&[("arm", "arm_x"), ("object", "cup"), ("force_n", "lots")]),
            "force_n",
        ),
    ];
    for (id, ports, bad) in cases {
        let mut runtime = kitchen(Config::default());
        let stop = runtime
            .run_leaf(id, "leaf\"); exit(1); //", &ports)
            .unwrap_err();
        assert_eq!(stop.node, "leaf\"); exit(1); //");
        assert!(
            matches!(stop.reason, Reason::BadPort { ref port, .. } if port == bad),
            "{stop}"
        );
        assert!(
            stop.to_string()
                .starts_with("safety stop at node 'leaf\\\"); exit(1); //'"),
            "{stop}"
        );
    }
    let mut runtime = kitchen(Config::default());
    let stop = runtime
        .run_leaf("Teleport", "t", &BTreeMap::new())
        .unwrap_err();
    assert!(
        matches!(stop.reason, Reason::BadPort { ref port, .. } if port == "ID"),
        "{stop}"
    );
}

#[test]
fn pose_text_is_read_as_plans_write_it() {
    let pose =
        parse_pose("0.008243;0.231433;-0.013593;-0.000544;-0.014975;-0.722646;0.691056").unwrap();
    assert_eq!(
        pose_text(&pose),
        "0.008243;0.231433;-0.013593;-0.000544;-0.014975;-0.722646;0.691056"
    );
    let runtime = kitchen(Config::default());
    assert!(runtime.resolve_pose("n", "offset", "0;0;0;0;0;0;1").is_ok());
    let _ = SimArm::new(HOME, 0.08);
}

/// Every catalog node runs through `run_leaf` to its own node method: the log names it by its
/// typed ID, which spells the catalog's.
#[test]
fn every_catalog_node_has_a_runtime_implementation() {
    use duet_stdlib::catalog::{NODES, NodeId, PortType, port};
    assert_eq!(NodeId::ALL.len(), NODES.len());
    for &node in NodeId::ALL {
        let entry = node.node();
        let given: Vec<(&str, String)> = entry
            .ports
            .iter()
            .filter(|p| p.default.is_none())
            .map(|p| {
                let value = match p.kind {
                    PortType::Arm if p.name == port::ARM_B => "arm_y".to_owned(),
                    PortType::Arm => "arm_x".to_owned(),
                    PortType::Object if p.name == port::REFERENCE => "plate".to_owned(),
                    PortType::Object => "cup".to_owned(),
                    PortType::Pattern => "wipe".to_owned(),
                    PortType::Metres => "0.01".to_owned(),
                    PortType::Newtons => "20".to_owned(),
                    PortType::Pose if p.name == port::POSE => "{cup_pose}".to_owned(),
                    PortType::Pose => pose_text(&at(0.45, -0.3, 0.25)),
                };
                (p.name, value)
            })
            .collect();
        let given: Vec<(&str, &str)> = given.iter().map(|(p, v)| (*p, v.as_str())).collect();
        let mut runtime = kitchen(Config::default());
        let name = format!("{node}_1");
        let ran = runtime.run_leaf(node.as_str(), &name, &ports(&given));
        assert!(ran.is_ok(), "{node}: {ran:?}");
        let logged = runtime.log().last().expect("logged");
        assert_eq!((logged.id, logged.node.as_str()), (node, name.as_str()));
        assert_eq!(logged.id.as_str(), entry.id);
    }
}
