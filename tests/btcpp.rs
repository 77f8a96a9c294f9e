//! Every emitted behaviour tree in the real BehaviorTree.CPP 4.8 (the PyPI package
//! `behaviortreepy`, installed by `tests/run.sh` into `.venv`), each in its own process:
//! `tests/btcpp/check_tree.py` checks the ports against the catalog, loads the tree, ticks it
//! to SUCCESS against a symbolic world (arms, grasps, what rests where), and checks that every
//! object ends where the demonstration put it.
//!
//! Trees: every shipped demonstration, and every scenario × noise × mirror made with
//! `duet synth`. Without the engine the test fails when `CI` is set, and says it skipped
//! otherwise.

// A test that cannot run its command should stop right there.
#![allow(clippy::expect_used)]

mod common;

use std::path::Path;
use std::process::Command;

use common::{demos, duet, files_ending, missing_tool, root, scratch_folder, venv_python};

/// The rests the demonstration ends with, from the timeline's primitives, object by object:
/// each object's last move with a target, or `pose` when a placement in the fixed frame came
/// after it; a unity's move carries its members, except a member resting on another member,
/// which keeps its place on it.
fn expected_rests(timeline: &serde_json::Value) -> serde_json::Value {
    let mut rests: std::collections::BTreeMap<String, String> = std::collections::BTreeMap::new();
    for primitive in timeline["primitives"].as_array().expect("primitives") {
        if primitive["action"] == "place"
            && let Some(object) = primitive["object"].as_str()
        {
            for member in object.split('+') {
                let on_member = rests
                    .get(member)
                    .is_some_and(|support| object.split('+').any(|m| m == support));
                if !on_member {
                    rests.insert(member.to_owned(), "pose".to_owned());
                }
            }
        }
        if primitive["action"] == "move"
            && let (Some(object), Some(target)) =
                (primitive["object"].as_str(), primitive["target"].as_str())
        {
            let members: Vec<&str> = object.split('+').collect();
            for member in &members {
                let on_member = rests
                    .get(*member)
                    .is_some_and(|support| members.contains(&support.as_str()));
                if members.len() == 1 || !on_member {
                    rests.insert((*member).to_owned(), target.to_owned());
                }
            }
        }
    }
    serde_json::json!({ "rests": rests })
}

fn check(python: &Path, recording: &str, scratch: &Path, label: &str) -> Result<(), String> {
    let plan = scratch.join(format!("{label}.xml"));
    let bt = duet(&[
        "compile",
        recording,
        "--emit",
        "bt",
        "-o",
        &plan.to_string_lossy(),
    ]);
    if bt.status != 0 {
        return Err(format!(
            "{label}: duet compile --emit bt failed: {}",
            bt.stderr
        ));
    }
    let timeline = duet(&["compile", recording, "--emit", "timeline"]);
    let timeline: serde_json::Value =
        serde_json::from_str(&timeline.stdout).expect("timeline JSON");
    let expect = scratch.join(format!("{label}.expect.json"));
    std::fs::write(&expect, expected_rests(&timeline).to_string()).expect("write expectations");
    let run = Command::new(python)
        .arg(root().join("tests/btcpp/check_tree.py"))
        .arg(&plan)
        .arg("--expect")
        .arg(&expect)
        .output()
        .expect("run the harness");
    if run.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{label}: {}{}",
            String::from_utf8_lossy(&run.stdout),
            String::from_utf8_lossy(&run.stderr)
        ))
    }
}

#[test]
fn every_tree_runs_in_behaviortree_cpp() {
    let Some(python) = venv_python("behaviortreepy") else {
        return missing_tool("BehaviorTree.CPP (the Python package behaviortreepy in .venv)");
    };
    let scratch = scratch_folder("btcpp");
    let mut failures = Vec::new();
    let mut checked = 0;
    for demo in demos() {
        let label = demo
            .rsplit('/')
            .next()
            .unwrap_or_default()
            .replace('.', "_");
        checked += 1;
        if let Err(error) = check(&python, &demo, &scratch, &label) {
            failures.push(error);
        }
    }
    for scenario in duet_synth::scenarios::SCENARIOS.map(|scenario| scenario.name) {
        for noise in ["mocap", "markerless"] {
            for mirror in [false, true] {
                let label = format!("{scenario}_{noise}{}", if mirror { "_mirror" } else { "" });
                let recording = scratch.join(format!("{label}.csv"));
                let mut args = vec![
                    "synth", scenario, "--seed", "5", "--noise", noise, "--rate", "60",
                ];
                if mirror {
                    args.push("--mirror");
                }
                let out = recording.to_string_lossy().into_owned();
                args.extend(["-o", &out]);
                let made = duet(&args);
                assert_eq!(made.status, 0, "{label}: {}", made.stderr);
                checked += 1;
                if let Err(error) = check(&python, &out, &scratch, &label) {
                    failures.push(error);
                }
            }
        }
    }
    // The hand-written DSL programs (a file of subtrees alone has no tree to run).
    for program in files_ending("examples/dsl", ".duet") {
        let source = std::fs::read_to_string(root().join(&program)).expect("read the program");
        if !source.contains("tree Main") {
            continue;
        }
        let label = program
            .rsplit('/')
            .next()
            .unwrap_or_default()
            .replace('.', "_");
        let plan = scratch.join(format!("{label}.xml"));
        let bt = duet(&["compile", &program, "-o", &plan.to_string_lossy()]);
        checked += 1;
        if bt.status != 0 {
            failures.push(format!("{label}: {}", bt.stderr));
            continue;
        }
        let run = Command::new(&python)
            .arg(root().join("tests/btcpp/check_tree.py"))
            .arg(&plan)
            .output()
            .expect("run the harness");
        if !run.status.success() {
            failures.push(format!(
                "{label}: {}{}",
                String::from_utf8_lossy(&run.stdout),
                String::from_utf8_lossy(&run.stderr)
            ));
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(
        failures.is_empty(),
        "{} of {checked} trees failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
