//! End-to-end tests of the `duet` binary, driven by data.
//!
//! - Every recording under `examples/` is inspected (text and JSON); the output is an insta
//!   snapshot, and a second run must give the same bytes.
//! - Every input under `tests/data/<format>/` is inspected and its exit status, stdout and
//!   stderr are a snapshot; inputs named `bad_*` must fail with status 1, and no input may
//!   make the program panic.
//! - Every example recording is compiled to each stage's output, and each is a snapshot:
//!   its scene graphs (`--emit scene`, summarised: `scene_*`), its Interaction-Unit timeline
//!   (`--emit timeline`, whole: `timeline_*`), and for the demos the behaviour tree (`bt_*`).
//!
//! - `examples/demos/` is what `examples/demos/generate.sh` makes now, byte for byte.
//! - `duet synth` and `duet score` work end to end and reject bad input.
//!
//! Paths are relative to the repository root so that snapshots read like a user's terminal.

// A test that cannot run its command should stop right there.
#![allow(clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};

use common::{duet, duet_in, recordings, root, scratch_folder, snapshot_name};

#[test]
fn inspect_every_example() {
    let examples = recordings("examples");
    assert!(
        examples.len() >= 4,
        "examples in every format, found {examples:?}"
    );
    for example in examples {
        let text = duet(&["inspect", &example]);
        assert_eq!(text.status, 0, "{example}: {}", text.stderr);
        let json = duet(&["inspect", &example, "--json"]);
        assert_eq!(json.status, 0, "{example}: {}", json.stderr);
        let again = duet(&["inspect", &example, "--json"]);
        assert_eq!(
            json.stdout, again.stdout,
            "{example}: output must be deterministic"
        );

        let value: serde_json::Value =
            serde_json::from_str(&json.stdout).expect("inspect --json prints JSON");
        for key in [
            "format",
            "frame",
            "rate_hz",
            "duration_s",
            "entities",
            "warnings",
        ] {
            assert!(value.get(key).is_some(), "{example}: --json lacks '{key}'");
        }
        for entity in value["entities"].as_array().expect("entities") {
            for key in ["name", "role", "samples", "first", "last", "coverage"] {
                assert!(entity.get(key).is_some(), "{example}: entity lacks '{key}'");
            }
        }
        insta::assert_snapshot!(
            format!("inspect_{}", snapshot_name(&example)),
            format!(
                "$ duet inspect {example}\n{}\n$ duet inspect {example} --json\n{}",
                text.stdout, json.stdout
            )
        );
    }
}

#[test]
fn inspect_every_test_input() {
    let inputs = recordings("tests/data");
    assert!(
        inputs.len() >= 20,
        "a corpus of bad inputs, found {}",
        inputs.len()
    );
    for input in inputs {
        let run = duet(&["inspect", &input]);
        assert!(
            !run.stderr.contains("panicked"),
            "{input} made duet panic:\n{}",
            run.stderr
        );
        let name = Path::new(&input)
            .file_name()
            .map(|name| name.to_string_lossy().into_owned())
            .unwrap_or_default();
        if name.starts_with("bad_") {
            assert_eq!(
                run.status, 1,
                "{input} must be rejected with status 1:\n{}{}",
                run.stdout, run.stderr
            );
            assert!(run.stderr.starts_with("error: "), "{input}: {}", run.stderr);
            assert!(
                run.stderr.contains(&input) || run.stderr.contains(input.trim_end_matches(".csv")),
                "{input}: the error names the file: {}",
                run.stderr
            );
        } else {
            assert_eq!(run.status, 0, "{input} is valid:\n{}", run.stderr);
        }
        insta::assert_snapshot!(format!("input_{}", snapshot_name(&input)), run.document());
    }
}

/// The hostile recordings (`tests/data/hostile/`: one-sample entities by the hundred, a stray
/// timestamp 100 000 s on, a 1e300 s timestamp, samples 1000 s apart, subnormal steps,
/// extreme coordinates, a 2 s gap) under `inspect`, `compile` and `simulate`, each within a
/// 1 GiB address space: a located error with exit status 1 for the `bad_` ones, and never a
/// panic, an internal error or an out-of-memory abort. Before the clock checks, the stray
/// timestamp took 1.7 GB and the three-row file gave an internal error.
#[test]
fn hostile_recordings_get_located_errors_within_a_gigabyte() {
    let mut inputs = recordings("tests/data/hostile");
    assert!(
        inputs.len() >= 10,
        "the hostile corpus, found {}",
        inputs.len()
    );
    // The largest case, 200 000 one-sample entities (7 MB), is written here rather than
    // committed: it took 1.7 GB at 10 000 entities, and the reader 900 MB at 200 000.
    let many = scratch_folder("hostile").join("bad_200000_entities.csv");
    let mut text = String::from("time,entity,x,y,z,qx,qy,qz,qw\n");
    for index in 0..200_000 {
        text.push_str(&format!(
            "{:.2},cup_{index},0.1,0.2,0.3,0,0,0,1\n",
            index as f64 * 0.01
        ));
    }
    std::fs::write(&many, text).expect("scratch file");
    inputs.push(many.to_string_lossy().into_owned());
    let binary = env!("CARGO_BIN_EXE_duet");
    for input in &inputs {
        for command in ["inspect", "compile", "simulate"] {
            let output = std::process::Command::new("sh")
                .arg("-c")
                .arg("ulimit -v 1048576 && exec \"$0\" \"$@\"")
                .arg(binary)
                .args([command, input.as_str()])
                .args(if command == "compile" {
                    &["-o", "/dev/null"][..]
                } else {
                    &[][..]
                })
                .current_dir(root())
                .env_remove("RUST_BACKTRACE")
                .output()
                .expect("run duet under ulimit");
            let stderr = String::from_utf8_lossy(&output.stderr);
            let status = output.status.code();
            assert!(
                !stderr.contains("panicked")
                    && !stderr.contains("internal error")
                    && !stderr.contains("memory allocation"),
                "duet {command} {input}: {stderr}"
            );
            assert!(
                matches!(status, Some(0 | 1)),
                "duet {command} {input} ended with {status:?}: {stderr}"
            );
            if input.contains("/bad_") {
                assert_eq!(status, Some(1), "duet {command} {input} must refuse it");
                assert!(
                    stderr.starts_with(&format!("error: {input}")),
                    "duet {command} {input}: the error names the file: {stderr}"
                );
            }
        }
    }
}

#[test]
fn command_line_options_override_the_manifest() {
    let run = duet(&[
        "inspect",
        "examples/csv/pan_cover.csv",
        "--json",
        "--right-hand",
        "left_hand",
        "--left-hand",
        "right_hand",
        "--rate",
        "30",
        "--max-gap",
        "0.1",
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let value: serde_json::Value = serde_json::from_str(&run.stdout).expect("json");
    assert_eq!(value["hands"]["right"], "left_hand");
    assert_eq!(value["rate_hz"], 30.0);
    assert_eq!(value["rate_origin"], "requested");
    // The cover's 0.2 s occlusion is now longer than the gap limit: it stays a gap.
    let cover = value["entities"]
        .as_array()
        .expect("entities")
        .iter()
        .find(|e| e["name"] == "cover")
        .expect("cover");
    assert_eq!(cover["gaps"].as_array().expect("gaps").len(), 1);
}

#[test]
fn a_missing_file_and_a_missing_manifest_are_errors() {
    let run = duet(&["inspect", "examples/nope.csv"]);
    assert_eq!(run.status, 1);
    assert!(
        run.stderr
            .starts_with("error: examples/nope.csv: cannot read:"),
        "{}",
        run.stderr
    );
    let run = duet(&[
        "inspect",
        "examples/csv/pan_cover.csv",
        "--scene",
        "nope.toml",
    ]);
    assert_eq!(run.status, 1);
    assert!(
        run.stderr.starts_with("error: nope.toml: cannot read:"),
        "{}",
        run.stderr
    );
    let run = duet(&[
        "inspect",
        "examples/csv/pan_cover.csv",
        "--right-hand",
        "rihgt_hand",
    ]);
    assert_eq!(run.status, 1);
    assert!(
        run.stderr.contains("'rihgt_hand' is not an entity"),
        "{}",
        run.stderr
    );
    assert!(
        run.stderr.contains("'right_hand'"),
        "suggests the closest: {}",
        run.stderr
    );
}

/// The demonstrations shipped in `examples/demos/` (and the BVH example in `examples/bvh/`) are
/// exactly what the generator makes today: every `synth` line of their `generate.sh` is run into
/// a scratch folder and compared byte for byte.
#[test]
fn shipped_demos_are_up_to_date() {
    assert_eq!(regenerate("examples/demos"), 11, "one demo per scenario");
    assert_eq!(regenerate("examples/bvh"), 1, "the BVH example");
}

/// Runs the `synth` lines of `<folder>/generate.sh` and compares their files with the shipped
/// ones; the number of lines checked.
fn regenerate(folder: &str) -> usize {
    let script =
        std::fs::read_to_string(root().join(folder).join("generate.sh")).expect("generate.sh");
    let scratch = scratch_folder(&folder.replace('/', "_"));
    let mut checked = 0;
    for line in script.lines().filter(|line| line.starts_with("synth ")) {
        let mut args: Vec<String> = line.split_whitespace().skip(1).map(str::to_owned).collect();
        let output = args.last().cloned().expect("-o OUT ends every line");
        let at = args.len() - 1;
        args[at] = scratch.join(&output).to_string_lossy().into_owned();
        let mut command = vec!["synth".to_owned()];
        command.extend(args);
        let run = duet(&command.iter().map(String::as_str).collect::<Vec<_>>());
        assert_eq!(run.status, 0, "{line}: {}", run.stderr);
        let stem = output.split('.').next().expect("a stem");
        for file in [
            output.clone(),
            format!("{stem}.scene.toml"),
            format!("{stem}.truth.json"),
        ] {
            let shipped =
                std::fs::read(root().join(folder).join(&file)).expect("shipped demo file");
            let fresh = std::fs::read(scratch.join(&file)).expect("regenerated file");
            assert!(
                shipped == fresh,
                "{folder}/{file} is stale: run {folder}/generate.sh"
            );
        }
        checked += 1;
    }
    let _ = std::fs::remove_dir_all(&scratch);
    checked
}

#[test]
fn synth_lists_writes_and_rejects() {
    let list = duet(&["synth", "--list"]);
    assert_eq!(list.status, 0);
    for scenario in [
        "cups",
        "profiles",
        "pan_cotransport",
        "box_cotransport",
        "pan_cover",
        "assembly",
        "pour",
        "stir",
        "handover",
        "tray",
        "wipe",
        // The extended set, after the standard one.
        "still_hold",
        "in_hand",
        "two_hand_still",
        "rest_beside",
        "long_handover",
        "cut_start",
        "cut_end",
    ] {
        assert!(
            list.stdout.lines().any(|line| line.starts_with(scenario)),
            "--list lacks {scenario}"
        );
    }

    let scratch = scratch_folder("synth");
    let out = scratch.join("stir.motive.csv");
    let run = duet(&[
        "synth",
        "stir",
        "--seed",
        "3",
        "--noise",
        "markerless",
        "--rate",
        "30",
        "-o",
        &out.to_string_lossy(),
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    for file in ["stir.motive.csv", "stir.scene.toml", "stir.truth.json"] {
        assert!(scratch.join(file).is_file(), "synth wrote {file}");
    }
    // What synth writes, inspect reads, with the hands the manifest names.
    let inspect = duet(&["inspect", &out.to_string_lossy(), "--json"]);
    assert_eq!(inspect.status, 0, "{}", inspect.stderr);
    let value: serde_json::Value = serde_json::from_str(&inspect.stdout).expect("json");
    assert_eq!(value["format"], "motive");
    assert_eq!(value["rate_hz"], 30.0);
    assert_eq!(value["hands"]["right"], "right_hand");
    let truth = scratch.join("stir.truth.json");
    let score = duet(&[
        "score",
        &truth.to_string_lossy(),
        &truth.to_string_lossy(),
        "--json",
    ]);
    assert_eq!(score.status, 0, "{}", score.stderr);
    let value: serde_json::Value = serde_json::from_str(&score.stdout).expect("json");
    assert_eq!(
        value["frame_accuracy"], 1.0,
        "a truth scores perfectly against itself"
    );
    assert_eq!(value["sequence_match"], true);
    let _ = std::fs::remove_dir_all(&scratch);

    let bad = duet(&["synth", "pan_covr", "-o", "x.csv"]);
    assert_eq!(bad.status, 1);
    assert!(
        bad.stderr.contains("did you mean 'pan_cover'?"),
        "{}",
        bad.stderr
    );
    let bad = duet(&["synth", "pan_cover", "--rate", "0", "-o", "x.csv"]);
    assert_eq!(bad.status, 1);
    assert!(
        bad.stderr.contains("--rate 0 is not allowed"),
        "{}",
        bad.stderr
    );
    let bad = duet(&["score", "nope.json", "examples/demos/cups.truth.json"]);
    assert_eq!(bad.status, 1);
    assert!(
        bad.stderr.starts_with("error: nope.json: cannot read"),
        "{}",
        bad.stderr
    );
}

#[test]
fn compile_emits_the_scene_timeline() {
    let run = duet(&["compile", "examples/demos/pan_cover.csv", "--emit", "scene"]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let again = duet(&["compile", "examples/demos/pan_cover.csv", "--emit", "scene"]);
    assert_eq!(
        run.stdout, again.stdout,
        "the same recording gives the same bytes"
    );
    let value: serde_json::Value = serde_json::from_str(&run.stdout).expect("json");
    let runs = value["runs"].as_array().expect("runs");
    // The runs tile the recording.
    assert_eq!(runs[0]["start_frame"], 0);
    assert_eq!(runs.last().expect("a run")["end_frame"], value["frames"]);
    for pair in runs.windows(2) {
        assert_eq!(pair[0]["end_frame"], pair[1]["start_frame"]);
    }
    // The demonstration's story is in the graphs: the left hand holds the pan on the cooker
    // while the right hand brings the cover, which comes to rest on the pan.
    let edges = |side: &str| -> Vec<(String, String, String)> {
        runs.iter()
            .flat_map(|run| run[side]["edges"].as_array().cloned().unwrap_or_default())
            .map(|edge| {
                let text = |key: &str| edge[key].as_str().unwrap_or_default().to_owned();
                (text("from"), text("to"), text("relation"))
            })
            .collect()
    };
    let left = edges("left");
    let right = edges("right");
    for expected in [
        ("left_hand", "pan", "moves"),
        ("left_hand", "pan", "holds"),
        ("pan", "cooker", "rests_on"),
    ] {
        assert!(
            left.iter()
                .any(|(a, b, c)| (a.as_str(), b.as_str(), c.as_str()) == expected),
            "left lacks {expected:?}: {left:?}"
        );
    }
    for expected in [
        ("right_hand", "cover", "moves"),
        ("cover", "pan", "rests_on"),
    ] {
        assert!(
            right
                .iter()
                .any(|(a, b, c)| (a.as_str(), b.as_str(), c.as_str()) == expected),
            "right lacks {expected:?}: {right:?}"
        );
    }
    let ho = runs
        .iter()
        .flat_map(|run| run["left"]["edges"].as_array().cloned().unwrap_or_default())
        .find(|edge| edge["relation"] == "moves")
        .expect("a moving edge");
    assert!(
        ho["mi_bits"].as_f64().expect("mi") > 1.0,
        "HO edges carry their mutual information"
    );
    assert_eq!(ho["pose"].as_array().expect("pose").len(), 7);
}

/// A copy of the pan_cover demo in a scratch folder of its own, so that a test can give it
/// another manifest: the folder, the recording, and the shipped manifest's text.
fn scratch_copy_of_pan_cover(purpose: &str) -> (PathBuf, PathBuf, String) {
    let scratch = scratch_folder(purpose);
    let recording = scratch.join("pan_cover.csv");
    std::fs::copy(root().join("examples/demos/pan_cover.csv"), &recording).expect("copy");
    let manifest = std::fs::read_to_string(root().join("examples/demos/pan_cover.scene.toml"))
        .expect("manifest");
    (scratch, recording, manifest)
}

#[test]
fn the_manifest_tunes_the_analysis() {
    let (scratch, recording, manifest) = scratch_copy_of_pan_cover("analysis");
    // Demand more shared information than any motion carries, a dwell longer than the
    // demonstration and a hand at an object's centre to hold it in the air: nothing is
    // grasped.
    std::fs::write(
        scratch.join("pan_cover.scene.toml"),
        format!(
            "{manifest}\n[analysis]\nmi_threshold_bits = 100.0\ndwell_s = 100.0\nstill_hold_distance_m = 0.0\n"
        ),
    )
    .expect("write manifest");
    let run = duet(&["compile", &recording.to_string_lossy(), "--emit", "scene"]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert!(
        !run.stdout.contains("\"relation\""),
        "no edge at all:\n{}",
        run.stdout
    );
    let default = duet(&["compile", "examples/demos/pan_cover.csv", "--emit", "scene"]);
    assert!(
        default.stdout.contains("\"relation\": \"moves\""),
        "with the defaults there are grasps"
    );
    let _ = std::fs::remove_dir_all(&scratch);
}

#[test]
fn the_compiled_timeline_scores_against_the_truth() {
    let scratch = scratch_folder("timeline");
    let prediction = scratch.join("pan_cover.timeline.json");
    let run = duet(&[
        "compile",
        "examples/demos/pan_cover.csv",
        "--emit",
        "timeline",
        "-o",
        &prediction.to_string_lossy(),
    ]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let text = std::fs::read_to_string(&prediction).expect("timeline written");
    let value: serde_json::Value = serde_json::from_str(&text).expect("json");
    let modes: Vec<&str> = value["units"]
        .as_array()
        .expect("units")
        .iter()
        .filter_map(|unit| unit["mode"].as_str())
        .collect();
    assert_eq!(
        modes,
        [
            "idle",
            "one_arm",
            "uncoordinated",
            "sequential",
            "one_arm",
            "idle"
        ],
        "{text}"
    );
    let sequential = value["units"]
        .as_array()
        .expect("units")
        .iter()
        .find(|unit| unit["mode"] == "sequential")
        .expect("one");
    assert_eq!(sequential["dominant"], "cover");
    assert_eq!(sequential["reference"], "pan");
    let score = duet(&[
        "score",
        &prediction.to_string_lossy(),
        "examples/demos/pan_cover.truth.json",
        "--json",
    ]);
    assert_eq!(score.status, 0, "{}", score.stderr);
    let value: serde_json::Value = serde_json::from_str(&score.stdout).expect("json");
    assert_eq!(value["sequence_match"], true, "{}", score.stdout);
    assert!(
        value["frame_accuracy"].as_f64().expect("accuracy") >= 0.97,
        "{}",
        score.stdout
    );
    let _ = std::fs::remove_dir_all(&scratch);
}

/// Runs `duet compile … --emit timeline` and returns the parsed timeline.
fn timeline(args: &[&str]) -> serde_json::Value {
    let mut command = vec!["compile"];
    command.extend_from_slice(args);
    command.extend_from_slice(&["--emit", "timeline"]);
    let run = duet(&command);
    assert_eq!(run.status, 0, "{}", run.stderr);
    serde_json::from_str(&run.stdout).expect("json")
}

#[test]
fn a_handover_passes_the_object_from_one_arm_to_the_other() {
    let value = timeline(&["examples/demos/handover.csv"]);
    let units = value["units"].as_array().expect("units");
    let handover = units
        .iter()
        .find(|unit| unit["mode"] == "synchronous")
        .expect("a synchronous unit");
    assert_eq!(handover["handover_from"], "right");
    let steps: Vec<String> = value["primitives"]
        .as_array()
        .expect("primitives")
        .iter()
        .filter(|p| p["action"] != "keep_grasp")
        .map(|p| {
            format!(
                "{} {}",
                p["arm"].as_str().unwrap_or("-"),
                p["action"].as_str().unwrap_or("-")
            )
        })
        .collect();
    // The receiving arm grasps before the giving arm lets go.
    assert_eq!(
        steps,
        [
            "arm_x move",
            "arm_x grasp",
            "arm_y move",
            "arm_y grasp",
            "arm_x release",
            "arm_y move",
            "arm_y release"
        ],
        "{value}"
    );
}

#[test]
fn the_manifest_places_the_robots() {
    let (scratch, recording, manifest) = scratch_copy_of_pan_cover("robots");
    // arm_x stands on the left this time: the left hand's actions go to it.
    std::fs::write(
        scratch.join("pan_cover.scene.toml"),
        format!("{manifest}\n[robots.arm_x]\nposition = [0.0, 0.4, 0.75]\n\n[robots.arm_y]\nposition = [0.0, -0.4, 0.75]\n"),
    )
    .expect("write manifest");
    let value = timeline(&[&recording.to_string_lossy()]);
    for primitive in value["primitives"].as_array().expect("primitives") {
        let expected = if primitive["hand"] == "left" {
            "arm_x"
        } else {
            "arm_y"
        };
        assert_eq!(primitive["arm"], expected, "{primitive}");
    }
    // One arm placed and not the other is an error naming the table.
    std::fs::write(
        scratch.join("pan_cover.scene.toml"),
        format!("{manifest}\n[robots.arm_x]\nposition = [0.0, 0.4, 0.75]\n"),
    )
    .expect("write manifest");
    let run = duet(&[
        "compile",
        &recording.to_string_lossy(),
        "--emit",
        "timeline",
    ]);
    assert_eq!(run.status, 1);
    assert!(
        run.stderr.contains("[robots]: only one arm is placed"),
        "{}",
        run.stderr
    );
    let _ = std::fs::remove_dir_all(&scratch);
}

/// Every recording Duet can read, it can also compile: every example and every valid test
/// input gives a scene timeline, an Interaction-Unit timeline and a behaviour tree that the
/// catalog validates, the same bytes twice.
#[test]
fn compile_every_readable_recording() {
    let inputs: Vec<String> = recordings("examples")
        .into_iter()
        .chain(recordings("tests/data"))
        .filter(|path| {
            !Path::new(path)
                .file_name()
                .is_some_and(|name| name.to_string_lossy().starts_with("bad_"))
        })
        .collect();
    assert!(inputs.len() > 20, "{inputs:?}");
    for input in inputs {
        for emit in ["scene", "timeline", "bt"] {
            let run = duet(&["compile", &input, "--emit", emit]);
            if emit == "bt" && run.status == 1 {
                // Recordings where nobody grasps anything, or a hand never lets go, have no
                // plan, and say so (naming the entity and the time).
                assert!(
                    run.stderr.contains("yields no plan")
                        || run.stderr.contains("never releases it"),
                    "{input}: {}",
                    run.stderr
                );
                continue;
            }
            assert_eq!(run.status, 0, "{input} --emit {emit}: {}", run.stderr);
            assert!(!run.stderr.contains("panicked"), "{input}: {}", run.stderr);
            if emit == "bt" {
                assert!(
                    run.stdout
                        .starts_with("<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">"),
                    "{input}"
                );
            } else {
                let value: serde_json::Value = serde_json::from_str(&run.stdout).expect("JSON");
                assert!(value.is_object(), "{input}");
            }
            let again = duet(&["compile", &input, "--emit", emit]);
            assert_eq!(
                run.stdout, again.stdout,
                "{input} --emit {emit} is deterministic"
            );
        }
    }
}

#[test]
fn the_catalog_prints_the_tree_nodes_model() {
    let run = duet(&["catalog", "--emit", "btcpp-model"]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert_eq!(run.stdout, duet_stdlib::catalog::btcpp_model());
    for id in [
        "DetectObject",
        "AtPose",
        "ExecuteTrajectory",
        "ExecCoordinatedTrajectory",
        "Grasp",
        "Release",
        "KeepGrasp",
    ] {
        assert!(
            run.stdout.contains(&format!(" ID=\"{id}\">")),
            "{id} is in the model"
        );
    }
    insta::assert_snapshot!("catalog_btcpp_model", run.stdout);
}

/// The behaviour tree of every shipped demonstration, as a snapshot a reviewer reads.
#[test]
fn behaviour_trees_of_the_demos() {
    for demo in recordings("examples/demos") {
        let run = duet(&["compile", &demo, "--emit", "bt"]);
        assert_eq!(run.status, 0, "{demo}: {}", run.stderr);
        insta::assert_snapshot!(format!("bt_{}", snapshot_name(&demo)), run.stdout);
    }
}

/// The scene graphs of every shipped example recording, summarised as a snapshot a reviewer
/// reads: a change of what interaction detection finds shows as a changed line of a run.
#[test]
fn scene_graphs_of_the_examples() {
    for example in recordings("examples") {
        let run = duet(&["compile", &example, "--emit", "scene"]);
        assert_eq!(run.status, 0, "{example}: {}", run.stderr);
        let scene: serde_json::Value = serde_json::from_str(&run.stdout).expect("scene JSON");
        insta::assert_snapshot!(
            format!("scene_{}", snapshot_name(&example)),
            run.summarised(&scene_summary(&scene))
        );
    }
}

/// `--emit scene` in a few lines: the clock and the hands, each unity with its members and
/// co-information, then each run of identical scene graphs with its time span and frames and
/// each hand's edges as `from -> to (relation)` (nodes on no edge, other than the hand, after
/// `alone:`). The edges' evidence (mutual information, relative pose) is left out: it is the
/// same whenever the edges are, and a reviewer reads a detection change as changed edges.
fn scene_summary(scene: &serde_json::Value) -> String {
    let text = |value: &serde_json::Value| value.as_str().unwrap_or("-").to_owned();
    let number = |value: &serde_json::Value| value.as_f64().expect("a number");
    let mut out = format!(
        "{} frames at {} Hz, {:.3} s; hands: right {}, left {}\n",
        scene["frames"],
        scene["rate_hz"],
        number(&scene["duration_s"]),
        text(&scene["hands"]["right"]),
        text(&scene["hands"]["left"]),
    );
    let unities = scene["unities"].as_array().expect("unities");
    if unities.is_empty() {
        out.push_str("no unities\n");
    }
    for unity in unities {
        let members: Vec<String> = unity["members"]
            .as_array()
            .expect("members")
            .iter()
            .map(text)
            .collect();
        out.push_str(&format!(
            "unity {}: {} (co-information {:.3} bits)\n",
            text(&unity["name"]),
            members.join(", "),
            number(&unity["co_information_bits"]),
        ));
    }
    for run in scene["runs"].as_array().expect("runs") {
        out.push_str(&format!(
            "{:.3}–{:.3} s (frames {}..{})\n",
            number(&run["start"]),
            number(&run["end"]),
            run["start_frame"],
            run["end_frame"],
        ));
        for side in ["right", "left"] {
            let graph = &run[side];
            let edges = graph["edges"].as_array().expect("edges");
            let mut parts: Vec<String> = edges
                .iter()
                .map(|edge| {
                    format!(
                        "{} -> {} ({})",
                        text(&edge["from"]),
                        text(&edge["to"]),
                        text(&edge["relation"])
                    )
                })
                .collect();
            if parts.is_empty() {
                parts.push("-".to_owned());
            }
            let alone: Vec<String> = graph["nodes"]
                .as_array()
                .expect("nodes")
                .iter()
                .filter(|node| {
                    **node != scene["hands"][side]
                        && !edges
                            .iter()
                            .any(|edge| edge["from"] == **node || edge["to"] == **node)
                })
                .map(text)
                .collect();
            let alone = if alone.is_empty() {
                String::new()
            } else {
                format!("; alone: {}", alone.join(", "))
            };
            out.push_str(&format!("  {side}: {}{alone}\n", parts.join(", ")));
        }
    }
    out
}

/// The Interaction-Unit timeline of every shipped example recording, as a snapshot. It is the
/// whole JSON, not a summary: the timeline is a file format that `duet score`, the report and
/// the evaluation read, so its bytes are what a golden file should hold; and printed one field
/// per line, a moved unit boundary or a changed primitive is a one-line diff under its unit.
#[test]
fn timelines_of_the_examples() {
    for example in recordings("examples") {
        let run = duet(&["compile", &example, "--emit", "timeline"]);
        assert_eq!(run.status, 0, "{example}: {}", run.stderr);
        insta::assert_snapshot!(
            format!("timeline_{}", snapshot_name(&example)),
            run.document()
        );
    }
}

/// A demonstration's plan printed as a DSL program compiles back to the same behaviour tree,
/// byte for byte; the tree read back from its XML prints the same program, byte for byte
/// (its shapes folded back into the prelude's calls), which compiles to the same tree again.
#[test]
fn plans_go_through_the_dsl_and_back_unchanged() {
    let scratch = scratch_folder("dsl-cli");
    for demo in recordings("examples/demos") {
        let name = snapshot_name(&demo);
        let bt = duet(&["compile", &demo, "--emit", "bt"]);
        assert_eq!(bt.status, 0, "{demo}: {}", bt.stderr);
        let program = scratch.join(format!("{name}.duet"));
        let program_text = program.to_string_lossy().into_owned();
        let dsl = duet(&["compile", &demo, "--emit", "dsl", "-o", &program_text]);
        assert_eq!(dsl.status, 0, "{demo}: {}", dsl.stderr);
        let again = duet(&["compile", &program_text, "--emit", "bt"]);
        assert_eq!(again.status, 0, "{demo} as DSL: {}", again.stderr);
        assert_eq!(again.stdout, bt.stdout, "{demo}: DSL → XML differs");
        let xml = scratch.join(format!("{name}.xml"));
        std::fs::write(&xml, &bt.stdout).expect("write the tree");
        let xml_text = xml.to_string_lossy().into_owned();
        let imported = scratch.join(format!("{name}.imported.duet"));
        let imported_text = imported.to_string_lossy().into_owned();
        let back = duet(&["compile", &xml_text, "--emit", "dsl", "-o", &imported_text]);
        assert_eq!(back.status, 0, "{demo}: XML → DSL: {}", back.stderr);
        let program_back = std::fs::read_to_string(&imported).expect("the imported program");
        let program_made = std::fs::read_to_string(&program).expect("the program");
        assert_eq!(
            program_back, program_made,
            "{demo}: DSL → XML → DSL differs"
        );
        let round = duet(&["compile", &imported_text, "--emit", "bt"]);
        assert_eq!(round.status, 0, "{demo}: imported DSL: {}", round.stderr);
        assert_eq!(round.stdout, bt.stdout, "{demo}: XML → DSL → XML differs");
    }
    let _ = std::fs::remove_dir_all(&scratch);
}

/// The XML of a program that imports a library prints back as that program when the library
/// is given with `--import`: its shapes fold into the library's calls, and the program
/// imports it as written. `--import` anywhere else is an error.
#[test]
fn imported_xml_folds_into_the_calls_of_a_library_given_with_import() {
    let scratch = scratch_folder("dsl-import");
    let folder = root().join("examples/dsl");
    let bt = duet_in(&folder, &["compile", "cups.duet", "--emit", "bt"]);
    assert_eq!(bt.status, 0, "{}", bt.stderr);
    let xml = scratch.join("cups.xml");
    std::fs::write(&xml, &bt.stdout).expect("write the tree");
    let xml_text = xml.to_string_lossy().into_owned();
    let back = duet_in(
        &folder,
        &[
            "compile",
            &xml_text,
            "--emit",
            "dsl",
            "--import",
            "moves.duet",
        ],
    );
    assert_eq!(back.status, 0, "{}", back.stderr);
    let written = std::fs::read_to_string(folder.join("cups.duet")).expect("the example");
    let code: Vec<&str> = written
        .lines()
        .filter(|line| !line.starts_with("//"))
        .skip_while(|line| line.is_empty())
        .collect();
    assert_eq!(back.stdout, format!("{}\n", code.join("\n")));
    // Without the library the prelude's shapes still fold; the library's stay expanded.
    let alone = duet_in(&folder, &["compile", &xml_text, "--emit", "dsl"]);
    assert_eq!(alone.status, 0, "{}", alone.stderr);
    assert!(alone.stdout.contains("reach(") && alone.stdout.contains("retry 3"));
    let wrong = duet_in(
        &folder,
        &[
            "compile",
            &xml_text,
            "--emit",
            "bt",
            "--import",
            "moves.duet",
        ],
    );
    assert_eq!(wrong.status, 1);
    assert!(wrong.stderr.contains("--emit dsl"), "{}", wrong.stderr);
    let _ = std::fs::remove_dir_all(&scratch);
}

#[test]
fn plan_files_that_do_not_check_are_errors_naming_the_place() {
    let run = duet(&[
        "compile",
        "tests/data/xml/bad_unknown_node.xml",
        "--emit",
        "dsl",
    ]);
    assert_eq!(run.status, 1);
    insta::assert_snapshot!(
        "compile_bad_unknown_node_xml",
        format!("exit status {}\n--- stderr\n{}", run.status, run.stderr)
    );
    // Imported XML meets the same plan rules as the DSL and lowered plans.
    let run = duet(&[
        "compile",
        "tests/data/xml/bad_arm_in_two_branches.xml",
        "--emit",
        "dsl",
    ]);
    assert_eq!(run.status, 1, "{}{}", run.stdout, run.stderr);
    assert!(
        run.stderr
            .contains("plan node 'to_pan': arm_x is used by two branches of a parallel at once"),
        "{}",
        run.stderr
    );
    let run = duet(&["compile", "tests/data/dsl/bad_unknown_node.duet"]);
    assert_eq!(run.status, 1, "{}", run.stderr);
    assert!(
        run.stderr.contains("bad_unknown_node.duet:"),
        "names the file and place: {}",
        run.stderr
    );
    let run = duet(&[
        "compile",
        "examples/dsl/pan_cover.duet",
        "--emit",
        "timeline",
    ]);
    assert_eq!(run.status, 1);
    assert!(
        run.stderr.contains("needs a demonstration"),
        "{}",
        run.stderr
    );
}

/// A plan file simulates in the world of the demonstration given with `--demo`: the
/// demonstration's plan printed as DSL replays exactly as the demonstration itself does.
#[test]
fn a_plan_file_simulates_in_the_world_of_a_demonstration() {
    let scratch = scratch_folder("dsl-sim");
    let demo = "examples/demos/cups.csv";
    let program = scratch.join("cups.duet");
    let program_text = program.to_string_lossy().into_owned();
    let made = duet(&["compile", demo, "--emit", "dsl", "-o", &program_text]);
    assert_eq!(made.status, 0, "{}", made.stderr);
    let direct = duet(&["simulate", demo, "--engine", "kinematic"]);
    let from_dsl = duet(&[
        "simulate",
        &program_text,
        "--demo",
        demo,
        "--engine",
        "kinematic",
    ]);
    assert_eq!(direct.status, 0, "{}", direct.stderr);
    assert_eq!(from_dsl.status, direct.status, "{}", from_dsl.stderr);
    assert_eq!(from_dsl.stdout, direct.stdout);
    let alone = duet(&["simulate", &program_text]);
    assert_eq!(alone.status, 1);
    assert!(
        alone.stderr.contains("--demo RECORDING"),
        "{}",
        alone.stderr
    );
    let _ = std::fs::remove_dir_all(&scratch);
}

/// The book's chapter on the node catalog is what `duet catalog --emit markdown` prints, so it
/// cannot drift from the catalog.
#[test]
fn the_books_catalog_chapter_is_the_catalog() {
    let run = duet(&["catalog", "--emit", "markdown"]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    let chapter = std::fs::read_to_string(root().join("book/src/catalog.md")).expect("the chapter");
    assert_eq!(
        chapter, run.stdout,
        "book/src/catalog.md is stale: `duet catalog --emit markdown > book/src/catalog.md`"
    );
}

/// The book's chapter on parameters is what `duet parameters` prints from the registry, so a
/// parameter added to a pass appears in the book (and a stale chapter fails here).
#[test]
fn the_books_parameters_chapter_is_the_registry() {
    let run = duet(&["parameters"]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert!(
        run.stdout.contains("| `window_s` | s | `0.5` |"),
        "{}",
        run.stdout
    );
    assert!(run.stdout.contains("## runtime"), "{}", run.stdout);
    let chapter =
        std::fs::read_to_string(root().join("book/src/parameters.md")).expect("the chapter");
    assert_eq!(
        chapter, run.stdout,
        "book/src/parameters.md is stale: `duet parameters > book/src/parameters.md`"
    );
}
