//! Simulation of compiled plans: the replica bar over the synthetic set, the interpreter's
//! semantics, `duet simulate`'s output, and the Rust backend (hostile names, the committed
//! projects under `tests/rust_plans/`, and one generated project built and run against the
//! simulator, its printed summary the interpreter's).
//!
//! `DUET_BLESS=1 cargo test -p duet-cli --test simulate` rewrites `tests/rust_plans/`.

// A test that cannot generate its demonstration should stop right there.
#![allow(clippy::expect_used, clippy::unwrap_used)]

mod common;

use std::path::Path;
use std::process::Command;

use common::{Run, duet, root, snapshot_name};

use duet_backends::simulate;
use duet_backends::{ValidPlan, validate};
use duet_eval::replica::{plan_of, replica_of};
use duet_eval::{Case, run_case, sweep_at};
use duet_ir::{Plan, PlanNode, PlanTree, PortValue};
use duet_passes::{AnalysisParams, GraspParams, PlanParams, default_robots};
use duet_stdlib::execution::{self, World};
use duet_stdlib::runtime::{Config, Object, Pose, Robots, Status, parse_pose};

/// Every scenario × noise × mirror at 60 Hz, seed 1: (successes, cases, one line per failure).
fn replica_table() -> (usize, usize, String) {
    let cases = sweep_at(&[1], &[60.0]);
    let (succeeded, failures) =
        duet_eval::replica::replica_table(&cases, &duet_passes::PlanParams::default());
    // A failed replica always says why.
    assert!(
        failures
            .iter()
            .all(|f| !f.contains("failed without a cause")),
        "{failures:#?}"
    );
    (succeeded, cases.len(), failures.join("\n"))
}

/// The issue's bar: replica success ≥ 95 % over the synthetic set (every scenario × noise ×
/// mirror at 60 Hz, seed 1), and every failure names its cause. The wider sweep (seeds 1–3 at
/// 30, 60 and 120 Hz) is `cargo run --release -p duet-eval -- --replicas --seeds 3`.
#[test]
fn replicas_of_the_synthetic_set_succeed() {
    let (succeeded, cases, report) = replica_table();
    eprintln!("replicas: {succeeded} of {cases}\n{report}");
    let rate = succeeded as f64 / cases as f64;
    assert!(
        rate >= 0.95,
        "replica success {:.1} % < 95 %:\n{report}",
        rate * 100.0
    );
}

fn case(scenario: &'static str) -> Case {
    Case {
        scenario,
        noise: duet_synth::Noise::Mocap,
        rate_hz: 60.0,
        mirror: false,
        seed: 1,
    }
}

/// The hand on the spoon tilted into the cup, copied as it is, brings the spoon arm through the
/// cup arm: the compiler says so and the replica stops with the arms too close. Swung about its
/// finger-pad line (the default), the grasp keeps the arms apart and the replica succeeds.
#[test]
fn a_grasp_that_brings_the_arms_together_is_swung() {
    let stir = case("stir");
    let unswung = PlanParams {
        grasps: GraspParams {
            max_swing_deg: 0.0,
            ..GraspParams::default()
        },
        ..PlanParams::default()
    };
    let analysed = run_case(&stir, &AnalysisParams::default()).expect("generates");
    let mut session = duet_driver::Session::new(stir.label());
    session.parameters_mut().plan = unswung;
    let warnings = session
        .actions(&analysed.sampled, &analysed.graphs)
        .warnings;
    assert!(
        warnings
            .iter()
            .any(|w| w.code == duet_ir::Code::ArmsTooClose
                && w.message.contains("grasp of spoon")
                && w.message.contains("grasp of cup")),
        "{warnings:?}"
    );
    let copied = replica_of(&stir, &unswung).expect("a plan");
    assert!(
        copied
            .failures
            .iter()
            .any(|f| f.contains("arms would come")),
        "{:?}",
        copied.failures
    );
    let warnings = duet_driver::Session::new(stir.label())
        .actions(&analysed.sampled, &analysed.graphs)
        .warnings;
    assert!(warnings.is_empty(), "{warnings:?}");
    let swung = replica_of(&stir, &PlanParams::default()).expect("a plan");
    assert!(swung.success(), "{:?}", swung.failures);
}

/// Pouring into a cup the other hand lifts: the cup arm takes the cup and brings it where the
/// demonstrator held it before the bottle comes (the grasps are a unit of their own), the
/// bottle is put on the table after the pour and the cup back where it was let go.
#[test]
fn a_moving_reference_is_held_up_before_the_dominant_acts_on_it() {
    let pour = case("pour");
    let analysed = run_case(&pour, &AnalysisParams::default()).expect("generates");
    let plan = plan_of(&analysed.sampled, &analysed.graphs).expect("a plan");
    let ids: Vec<&str> = plan
        .plan()
        .trees
        .iter()
        .map(|tree| tree.id.as_str())
        .collect();
    let grasps = ids
        .iter()
        .position(|id| id.ends_with("_grasps_uncoordinated"))
        .expect("a unit of the grasps");
    assert!(ids[grasps + 1].ends_with("_sequential"), "{ids:?}");
    fn walk<'a>(node: &'a PlanNode, found: &mut Vec<&'a str>) {
        match node {
            PlanNode::Leaf { id, .. } => found.push(id.as_str()),
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => {
                children.iter().for_each(|child| walk(child, found))
            }
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => walk(child, found),
            PlanNode::SubTree(_) | PlanNode::Call { .. } => {}
        }
    }
    fn leaves(tree: &PlanTree) -> Vec<&str> {
        let mut found = Vec::new();
        walk(&tree.root, &mut found);
        found
    }
    // Both grasps, and the cup brought up by its arm (three motions: two reaches, one put),
    // before the sequential unit.
    let prepared = leaves(&plan.plan().trees[grasps]);
    let count = |wanted: &str| prepared.iter().filter(|id| **id == wanted).count();
    assert_eq!(count("Grasp"), 2, "{prepared:?}");
    assert_eq!(count("ExecuteTrajectory"), 3, "{prepared:?}");
    let replica = replica_of(&pour, &PlanParams::default()).expect("a plan");
    assert!(replica.success(), "{:?}", replica.failures);
}

// ----- the interpreter's semantics, on a small world -----

fn pose(text: &str) -> Pose {
    parse_pose(text).expect("a pose")
}

fn small_world() -> World {
    World {
        robots: Robots::side_by_side(0.0),
        objects: vec![
            ("cup".to_owned(), Object::at(pose("0.5;-0.3;0.05;0;0;0;1"))),
            ("mug".to_owned(), Object::at(pose("0.5;0.3;0.05;0;0;0;1"))),
        ],
        unities: Vec::new(),
    }
}

fn leaf(id: &str, name: &str, ports: &[(&str, &str)]) -> PlanNode {
    PlanNode::Leaf {
        id: id.into(),
        name: name.into(),
        ports: ports
            .iter()
            .map(|(port, text)| {
                let value = match text.strip_prefix('{').and_then(|t| t.strip_suffix('}')) {
                    Some(key) => PortValue::Key(key.into()),
                    None => PortValue::Literal((*text).into()),
                };
                ((*port).to_owned(), value)
            })
            .collect(),
    }
}

fn go(name: &str, arm: &str, to: &str) -> PlanNode {
    leaf(
        "ExecuteTrajectory",
        name,
        &[("arm", arm), ("target", to), ("offset", "0;0;0;0;0;0;1")],
    )
}

/// A condition that never holds here: the cup is not 1 m above the mug.
fn never(name: &str) -> PlanNode {
    leaf(
        "ObjectAt",
        name,
        &[
            ("object", "cup"),
            ("reference", "mug"),
            ("relative", "0;0;1;0;0;0;1"),
        ],
    )
}

fn valid(root: PlanNode) -> ValidPlan {
    validate(Plan {
        trees: vec![PlanTree {
            id: "Main".into(),
            root,
        }],
    })
    .expect("valid")
}

fn ran(root: PlanNode) -> execution::Run {
    simulate::run(&valid(root), &small_world(), Config::default())
}

fn logged(run: &execution::Run) -> Vec<&str> {
    run.summary
        .log
        .iter()
        .map(|entry| entry.node.as_str())
        .collect()
}

#[test]
fn a_fallback_stops_at_the_first_success_and_fails_with_its_last_childs_cause() {
    let run = ran(PlanNode::Fallback(vec![
        never("first"),
        leaf(
            "DetectObject",
            "detect",
            &[("object", "cup"), ("pose", "{cup}")],
        ),
        never("not_reached"),
    ]));
    assert_eq!(run.result, Ok(Status::Success));
    assert_eq!(logged(&run), ["first", "detect"]);
    assert_eq!(run.cause, None);
    let run = ran(PlanNode::Fallback(vec![never("a"), never("b")]));
    assert_eq!(run.result, Ok(Status::Failure));
    let cause = run.cause.expect("a cause");
    assert_eq!((cause.node.as_str(), cause.tree.as_str()), ("b", "Main"));
    assert!(cause.why.starts_with("ObjectAt: "), "{}", cause.why);
}

#[test]
fn a_retry_makes_its_attempts_and_one_without_limit_stops_when_nothing_can_change() {
    let run = ran(PlanNode::Retry {
        attempts: Some(3),
        child: Box::new(never("try")),
    });
    assert_eq!(run.result, Ok(Status::Failure));
    assert_eq!(logged(&run), ["try", "try", "try"]);
    // Without limit: the second attempt moves the arm to where the first left it, so the
    // third could change nothing.
    let run = ran(PlanNode::Retry {
        attempts: None,
        child: Box::new(PlanNode::Sequence(vec![
            go("go", "arm_x", "0.4;-0.3;0.3;0;0;0;1"),
            never("there"),
        ])),
    });
    assert_eq!(run.result, Ok(Status::Failure));
    assert_eq!(logged(&run), ["go", "there", "go", "there"]);
    let cause = run.cause.expect("a cause");
    assert_eq!(cause.node, "RetryUntilSuccessful");
    assert!(
        cause.why.contains("cannot progress: attempt 2") && cause.why.contains("'there'"),
        "{}",
        cause.why
    );
}

#[test]
fn parallel_branches_run_on_their_own_clocks_and_end_together() {
    let branches = || {
        vec![
            go("x", "arm_x", "0.45;-0.3;0.25;0;0;0;1"),
            go("y", "arm_y", "0.45;0.3;0.25;0;0;0;1"),
        ]
    };
    let sequential = ran(PlanNode::Sequence(branches()));
    let parallel = ran(PlanNode::Parallel {
        success: 2,
        children: branches(),
    });
    assert_eq!(parallel.result, Ok(Status::Success));
    let [x, y] = parallel.summary.arm_time_s;
    assert_eq!(x, y, "both clocks at the parallel node's end");
    let took = |run: &execution::Run, node: &str| {
        let entry = run
            .summary
            .log
            .iter()
            .find(|e| e.node == node)
            .expect("ran");
        entry.end_s - entry.start_s
    };
    let (dx, dy) = (took(&parallel, "x"), took(&parallel, "y"));
    assert!((x - dx.max(dy)).abs() < 1e-12, "{x} vs {dx}, {dy}");
    // In a sequence the second arm starts when the first is done.
    assert!((sequential.summary.robot_time_s - (dx + dy)).abs() < 1e-9);
    // success_count 1: the first branch decides, the second is not run (BehaviorTree.CPP halts it).
    let one = ran(PlanNode::Parallel {
        success: 1,
        children: branches(),
    });
    assert_eq!(logged(&one), ["x"]);
    // A failing branch fails the node (failure_count 1).
    let failing = ran(PlanNode::Parallel {
        success: 2,
        children: vec![never("no"), go("y", "arm_y", "0.45;0.3;0.25;0;0;0;1")],
    });
    assert_eq!(failing.result, Ok(Status::Failure));
    assert_eq!(logged(&failing), ["no"]);
}

#[test]
fn a_timeout_counts_robot_time_and_a_safety_stop_ends_the_run() {
    let timed = |msec| PlanNode::Timeout {
        msec,
        child: Box::new(go("go", "arm_x", "0.45;-0.3;0.25;0;0;0;1")),
    };
    assert_eq!(ran(timed(60_000)).result, Ok(Status::Success));
    let run = ran(timed(1));
    assert_eq!(run.result, Ok(Status::Failure));
    assert_eq!(run.cause.expect("cause").node, "Timeout");
    let run = ran(PlanNode::Sequence(vec![
        go("far", "arm_x", "1.5;-0.4;0.3;0;0;0;1"),
        never("after"),
    ]));
    let stop = run.result.clone().expect_err("a stop");
    assert_eq!(stop.node, "far");
    assert_eq!(logged(&run), ["far"]);
    let report = execution::report(&run);
    assert!(report.starts_with("outcome: safety stop\nsafety stop at node 'far' (arm_x): target"));
}

// ----- the Rust backend -----

/// The demonstrations of `examples/demos/` with their stems (`cups`, `pour`, …), which name
/// their projects; sorted by stem.
fn demos() -> Vec<(String, String)> {
    let mut demos: Vec<(String, String)> = common::demos()
        .into_iter()
        .filter_map(|path| {
            let stem = path.rsplit('/').next()?.split('.').next()?.to_owned();
            Some((stem, path))
        })
        .collect();
    demos.sort();
    demos
}

/// The files under `dir`, as sorted paths relative to it (none when it does not exist).
fn files_under(dir: &Path) -> Vec<String> {
    fn walk(dir: &Path, prefix: &str, files: &mut Vec<String>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for entry in entries.flatten() {
            let name = format!("{prefix}{}", entry.file_name().to_string_lossy());
            if entry.path().is_dir() {
                walk(&entry.path(), &format!("{name}/"), files);
            } else {
                files.push(name);
            }
        }
    }
    let mut files = Vec::new();
    walk(dir, "", &mut files);
    files.sort();
    files
}

/// The committed generated projects are what the backend writes now, file for file
/// (`DUET_BLESS=1` rewrites them).
#[test]
fn the_committed_rust_plans_are_what_the_backend_writes() {
    let bless = std::env::var_os("DUET_BLESS").is_some();
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR")).join("rust_plans_now");
    let mut stale = Vec::new();
    for (stem, recording) in demos() {
        let committed = root().join("tests/rust_plans").join(&stem);
        let out = scratch.join(&stem);
        let _ = std::fs::remove_dir_all(&out);
        let out_text = out.to_string_lossy().into_owned();
        let Run { status, stderr, .. } = duet(&[
            "compile",
            &recording,
            "--emit",
            "rust",
            "-o",
            &out_text,
            "--stdlib",
            "../../../stdlib",
        ]);
        assert_eq!(status, 0, "{recording}: {stderr}");
        let written = files_under(&out);
        assert_eq!(
            written,
            ["Cargo.toml", "src/main.rs", "src/plan.rs"],
            "{recording}: the files of a project"
        );
        // Sources the backend no longer writes (a build in place leaves `Cargo.lock` and
        // `target/` beside `src/`, which the tree ignores).
        for file in files_under(&committed.join("src")) {
            let file = format!("src/{file}");
            if written.contains(&file) {
                continue;
            }
            if bless {
                std::fs::remove_file(committed.join(&file)).expect("remove");
            } else {
                stale.push(format!(
                    "tests/rust_plans/{stem}/{file} (no longer written)"
                ));
            }
        }
        for file in &written {
            let now = std::fs::read_to_string(out.join(file)).expect("written");
            if bless {
                std::fs::create_dir_all(committed.join("src")).expect("mkdir");
                std::fs::write(committed.join(file), &now).expect("bless");
            } else if std::fs::read_to_string(committed.join(file))
                .ok()
                .as_deref()
                != Some(&now)
            {
                stale.push(format!("tests/rust_plans/{stem}/{file}"));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "stale generated code (DUET_BLESS=1 cargo test -p duet-cli --test simulate rewrites it): {stale:?}"
    );
}

/// A plan full of hostile names: quotes, a code injection, unicode, keywords, control
/// characters, names that sanitise alike.
fn hostile() -> (ValidPlan, World) {
    let injection = "\"); std::process::exit(1); //";
    let objects = [injection, "tasse \u{2615} \"grün\"", "fn", "a\nb\\", "{x}"];
    let mut world = World {
        robots: Robots::side_by_side(0.0),
        objects: Vec::new(),
        unities: vec![(
            format!("{}+fn", objects[0]),
            vec![objects[0].to_owned(), "fn".to_owned()],
        )],
    };
    let spots = [
        "0.5;-0.3;0.05;0;0;0;1",
        "0.5;0.3;0.05;0;0;0;1",
        "0.6;0;0.05;0;0;0;1",
        "0.4;0.1;0.05;0;0;0;1",
        "0.4;-0.1;0.05;0;0;0;1",
    ];
    for (name, spot) in objects.iter().zip(spots) {
        world
            .objects
            .push(((*name).to_owned(), Object::at(pose(spot))));
    }
    let detect = |name: &str, object: &str, key: &str| {
        leaf(
            "DetectObject",
            name,
            &[("object", object), ("pose", &format!("{{{key}}}"))],
        )
    };
    let key = "k\"ey}";
    let trees = vec![
        PlanTree {
            id: "Main".into(),
            root: PlanNode::Sequence(vec![
                PlanNode::SubTree("fn".into()),
                PlanNode::SubTree("F n".into()),
                PlanNode::SubTree("ünï \"cödé\"".into()),
            ]),
        },
        PlanTree {
            id: "fn".into(),
            root: PlanNode::Sequence(vec![
                detect(injection, injection, key),
                PlanNode::Fallback(vec![
                    leaf(
                        "AtPose",
                        "at\"); panic!(); //",
                        &[("arm", "arm_x"), ("target", &format!("{{{key}}}"))],
                    ),
                    leaf(
                        "ExecuteTrajectory",
                        "go\n",
                        &[
                            ("arm", "arm_x"),
                            ("target", &format!("{{{key}}}")),
                            ("offset", "0;0;0.02;0;0;0;1"),
                        ],
                    ),
                ]),
                leaf("Grasp", "self", &[("arm", "arm_x"), ("object", injection)]),
                leaf(
                    "Release",
                    "Self",
                    &[("arm", "arm_x"), ("object", injection)],
                ),
            ]),
        },
        PlanTree {
            id: "F n".into(),
            root: PlanNode::Retry {
                attempts: Some(2),
                child: Box::new(PlanNode::Sequence(vec![
                    leaf("Grasp", "grip", &[("arm", "arm_y"), ("object", "fn")]),
                    leaf("KeepGrasp", "crate", &[("arm", "arm_y"), ("object", "fn")]),
                ])),
            },
        },
        PlanTree {
            id: "ünï \"cödé\"".into(),
            root: PlanNode::Fallback(vec![
                leaf(
                    "MotionPattern",
                    "ρ",
                    &[
                        ("arm", "arm_y"),
                        ("object", objects[1]),
                        ("pattern", "wipe\"}"),
                        ("reference", objects[3]),
                    ],
                ),
                never("unused"),
            ]),
        },
    ];
    (validate(Plan { trees }).expect("valid"), world)
}

fn project(plan: &ValidPlan, world: &World, name: &str, stdlib: &str) -> Vec<(String, String)> {
    duet_backends::rust::emit(
        plan,
        world,
        &duet_backends::rust::RustOptions {
            name: name.to_owned(),
            source: format!("{name}\n// injected?"),
            stdlib: duet_backends::rust::StdlibDependency::Path(stdlib.to_owned()),
        },
    )
    .files
}

#[test]
fn hostile_names_become_escaped_literals_and_valid_unique_identifiers() {
    let (plan, world) = hostile();
    let files = project(&plan, &world, "Ünsafe \"name\"; rm -rf /", "../std\"lib");
    let again = project(&plan, &world, "Ünsafe \"name\"; rm -rf /", "../std\"lib");
    assert_eq!(files, again, "the same bytes every time");
    let file = |path: &str| {
        files
            .iter()
            .find(|(p, _)| p == path)
            .map(|(_, text)| text.as_str())
            .expect(path)
    };
    let cargo = file("Cargo.toml");
    assert!(
        cargo.contains("name = \"duet-plan-nsafe-name-rm-rf\""),
        "{cargo}"
    );
    assert!(cargo.contains("path = \"../std\\\"lib\""), "{cargo}");
    assert!(!cargo.contains("\n// injected?"), "{cargo}");
    let plan_rs = file("src/plan.rs");
    for ident in [
        "fn tree_fn(",
        "fn tree_f_n(",
        "fn tree__n___c_d__(",
        "fn tree_main(",
    ] {
        assert!(plan_rs.contains(ident), "{ident} in\n{plan_rs}");
    }
    assert!(plan_rs.contains(r#"let node = "\"); std::process::exit(1); //";"#));
    assert!(plan_rs.contains(r#"let node = "at\"); panic!(); //";"#));
    assert!(plan_rs.contains(r#"let node = "go\n";"#));
    assert!(plan_rs.contains(r#""{k\"ey}}""#), "{plan_rs}");
    let mut used = Vec::new();
    let idents: Vec<String> = ["a-b", "A b", "a_b", "self", "1st"]
        .iter()
        .map(|id| duet_backends::rust::tree_ident(id, &mut used))
        .collect();
    assert_eq!(
        idents,
        [
            "tree_a_b",
            "tree_a_b_2",
            "tree_a_b_3",
            "tree_self",
            "tree_1st"
        ]
    );
    let main_rs = file("src/main.rs");
    assert!(
        main_rs.contains(r#""tasse ☕ \"grün\"".to_owned()"#),
        "{main_rs}"
    );
    assert!(main_rs.contains(r#""a\nb\\".to_owned()"#));
    // No line of generated code starts with the injected text outside a string literal.
    for (path, text) in &files {
        for line in text.lines() {
            let code = line.trim_start();
            assert!(
                !code.starts_with("std::process::exit") && !code.starts_with("panic!"),
                "{path}: {line}"
            );
        }
    }
}

/// Writes a generated project under the test's scratch folder, with the workspace's lock file
/// so that it builds offline with the same dependencies, builds it in a target folder of its
/// own (kept between runs, so only the first run compiles the dependencies) and runs it.
fn build_and_run(name: &str, files: &[(String, String)]) -> (i32, String) {
    let scratch = Path::new(env!("CARGO_TARGET_TMPDIR"));
    let dir = scratch.join("generated_plans").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("src")).expect("mkdir");
    for (path, text) in files {
        std::fs::write(dir.join(path), text).expect("write");
    }
    std::fs::copy(root().join("Cargo.lock"), dir.join("Cargo.lock")).expect("lock file");
    let target = scratch.join("generated_plans_target");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let build = Command::new(&cargo)
        .args(["build", "--offline", "--quiet", "--manifest-path"])
        .arg(dir.join("Cargo.toml"))
        .arg("--target-dir")
        .arg(&target)
        .env_remove("RUSTFLAGS")
        .output()
        .expect("cargo build");
    assert!(
        build.status.success(),
        "{name} does not build:\n{}",
        String::from_utf8_lossy(&build.stderr)
    );
    let package = duet_backends::rust::package_name(name);
    let run = Command::new(target.join("debug").join(&package))
        .output()
        .expect("run the plan");
    (
        run.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&run.stdout).into_owned(),
    )
}

#[test]
fn generated_plans_build_and_print_what_the_interpreter_prints() {
    let stdlib = root().join("stdlib").to_string_lossy().into_owned();
    // A demonstration with every control node the lowering makes (a handover: parallel
    // branches, a retry without limit, fallbacks).
    let case = Case {
        scenario: "handover",
        noise: duet_synth::Noise::Mocap,
        rate_hz: 60.0,
        mirror: false,
        seed: 1,
    };
    let analysed = run_case(&case, &AnalysisParams::default()).expect("generates");
    let plan = plan_of(&analysed.sampled, &analysed.graphs).expect("a plan");
    let world = simulate::world(
        &analysed.sampled,
        &analysed.graphs,
        &default_robots(&analysed.sampled),
    );
    let (hostile_plan, hostile_world) = hostile();
    for (name, plan, world) in [
        ("handover", &plan, &world),
        ("hostile", &hostile_plan, &hostile_world),
    ] {
        let interpreted = simulate::run(plan, world, Config::default());
        let expected = execution::report(&interpreted);
        let (status, printed) = build_and_run(name, &project(plan, world, name, &stdlib));
        assert_eq!(
            printed, expected,
            "{name}: the generated plan and the interpreter differ"
        );
        let success = interpreted.result == Ok(Status::Success);
        assert_eq!(status, if success { 0 } else { 1 }, "{name}");
    }
}

// ----- `duet simulate` -----

#[test]
fn duet_simulate_prints_the_replica_and_fails_with_its_cause() {
    for demo in ["examples/demos/cups.csv", "examples/demos/tray.mcap"] {
        let Run {
            status,
            stdout,
            stderr,
            ..
        } = duet(&["simulate", demo, "--engine", "kinematic"]);
        let errors: Vec<&str> = stderr
            .lines()
            .filter(|line| line.starts_with("error:"))
            .collect();
        insta::assert_snapshot!(
            format!("simulate_{}", snapshot_name(demo)),
            format!(
                "$ duet simulate {demo} --engine kinematic\nstatus {status}\n{stdout}{}",
                errors.join("\n")
            )
        );
        assert_eq!(status == 0, errors.is_empty(), "{demo}: {stderr}");
    }
}

/// A carry together onto a surface no tracker sees (the co-transport scenarios with their
/// target fixture dropped from the recording) is one coordinated carry of both arms to where
/// the object was put, then both releases, not a one-arm put of a pan or a 60 cm box; and the
/// plan replicates the demonstration.
#[test]
fn a_carry_together_onto_an_untracked_surface_is_put_down_by_both_arms() {
    let scratch = common::scratch_folder("untracked-carry");
    for (scenario, fixture) in [
        ("pan_cotransport", "cooker"),
        ("box_cotransport", "workstation"),
    ] {
        for (seed, mirror) in [("1", false), ("2", true)] {
            let tracked = scratch.join(format!("{scenario}.csv"));
            let tracked_text = tracked.to_string_lossy().into_owned();
            let mut args = vec!["synth", scenario, "--seed", seed, "-o", &tracked_text];
            if mirror {
                args.push("--mirror");
            }
            let made = duet(&args);
            assert_eq!(made.status, 0, "{}", made.stderr);
            let untracked = scratch.join(format!("{scenario}_untracked.csv"));
            let text = std::fs::read_to_string(&tracked).expect("written");
            let kept: String = text
                .lines()
                .filter(|line| !line.contains(&format!(",{fixture},")))
                .map(|line| format!("{line}\n"))
                .collect();
            assert!(kept.len() < text.len(), "{fixture} was in the recording");
            std::fs::write(&untracked, kept).expect("write");
            std::fs::copy(
                scratch.join(format!("{scenario}.scene.toml")),
                scratch.join(format!("{scenario}_untracked.scene.toml")),
            )
            .expect("manifest");
            let untracked = untracked.to_string_lossy().into_owned();
            let dsl = duet(&["compile", &untracked, "--emit", "dsl"]);
            assert_eq!(dsl.status, 0, "{}", dsl.stderr);
            let label = format!("{scenario} seed {seed} mirrored {mirror}");
            assert_eq!(
                dsl.stdout.matches("carry_to(").count(),
                1,
                "{label}: one carry of both arms:\n{}",
                dsl.stdout
            );
            assert!(
                !dsl.stdout.contains("put("),
                "{label}: no one-arm put:\n{}",
                dsl.stdout
            );
            let releases = dsl.stdout.matches("Release(").count();
            assert_eq!(releases, 2, "{label}: both arms let go:\n{}", dsl.stdout);
            let run = duet(&["simulate", &untracked, "--engine", "kinematic"]);
            assert_eq!(run.status, 0, "{label}: {}{}", run.stdout, run.stderr);
            assert!(
                run.stdout.contains("replica succeeded"),
                "{label}: {}",
                run.stdout
            );
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
}

/// Takes cut mid-hold compile with a warning, and their plans replicate the demonstration: one
/// that starts with a hand holding begins with a grasp of the object where it first appears;
/// one that ends with a hand holding ends with that arm holding the object at its last pose.
#[test]
fn takes_cut_mid_hold_compile_with_a_warning_and_replicate() {
    let scratch = common::scratch_folder("cut-takes");
    for (scenario, warning) in [
        ("cut_start", "already holds"),
        (
            "cut_end",
            "the plan ends with its arm holding it at its last pose",
        ),
    ] {
        for seed in ["1", "2"] {
            let recording = scratch.join(format!("{scenario}_{seed}.csv"));
            let recording = recording.to_string_lossy().into_owned();
            let made = duet(&["synth", scenario, "--seed", seed, "-o", &recording]);
            assert_eq!(made.status, 0, "{}", made.stderr);
            let compiled = duet(&["compile", &recording]);
            assert_eq!(compiled.status, 0, "{scenario} {seed}: {}", compiled.stderr);
            assert!(
                compiled.stderr.contains(warning),
                "{scenario} {seed}: {}",
                compiled.stderr
            );
            let run = duet(&["simulate", &recording, "--engine", "kinematic"]);
            assert_eq!(
                run.status, 0,
                "{scenario} {seed}: {}{}",
                run.stdout, run.stderr
            );
            assert!(run.stdout.contains("replica succeeded"), "{}", run.stdout);
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
}
