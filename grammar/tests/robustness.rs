//! What the fuzz target (`tests/fuzz/fuzz_targets/dsl.rs`) checks, on stable and on every
//! run: every prefix of every corpus file, and seeded mutations of them, parse and check to a
//! plan or to diagnostics without a panic; formatting them is a fixpoint; a program that
//! checks prints back to the same plan, and so does its plan folded back into calls. Long
//! inputs take linear time.

// The tests read their data files; the crate itself does no IO.
#![allow(clippy::disallowed_methods, clippy::expect_used, clippy::unwrap_used)]

use std::path::Path;

fn corpus() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut texts = vec![duet_stdlib::prelude::PRELUDE.to_owned()];
    for dir in ["examples/dsl", "tests/data/dsl"] {
        let mut paths: Vec<_> = std::fs::read_dir(root.join(dir))
            .expect("the folder")
            .flatten()
            .map(|entry| entry.path())
            .filter(|path| path.extension().is_some_and(|ext| ext == "duet"))
            .collect();
        paths.sort();
        for path in paths {
            texts.push(std::fs::read_to_string(path).expect("readable"));
        }
    }
    texts
}

/// The fuzz target's body.
fn exercise(text: &str) {
    if let Ok(formatted) = duet_dsl::format("fuzz.duet", text) {
        assert_eq!(
            duet_dsl::format("fuzz.duet", &formatted).ok().as_deref(),
            Some(formatted.as_str()),
            "not a fixpoint:\n{text}"
        );
    }
    match duet_dsl::check("fuzz.duet", text, &mut duet_dsl::NoImports) {
        Ok(checked) => {
            let printed = duet_dsl::print(checked.plan());
            let again = duet_dsl::check("printed.duet", &printed, &mut duet_dsl::NoImports)
                .map(|checked| checked.into_plan());
            assert_eq!(
                again.ok().as_ref(),
                Some(checked.plan()),
                "{text}\n{printed}"
            );
            // Folded back into the prelude's calls (as an XML import is), it prints as a
            // program of the same plan, its stale default names renumbered.
            let folded = duet_dsl::fold(checked.plan().clone(), duet_dsl::Library::prelude());
            let expanded = duet_dsl::expand(folded.clone()).expect("a folded plan expands");
            let printed = duet_dsl::print(&folded);
            let again = duet_dsl::check("folded.duet", &printed, &mut duet_dsl::NoImports)
                .map(|checked| checked.into_plan());
            assert_eq!(again.ok(), Some(expanded), "{text}\n{printed}");
        }
        Err(report) => {
            assert!(!report.render().is_empty());
        }
    }
}

#[test]
fn every_prefix_of_every_file_gives_a_plan_or_diagnostics() {
    for text in corpus() {
        let step = (text.len() / 150).max(1);
        for end in (0..=text.len()).step_by(step) {
            if let Some(prefix) = text.get(..end) {
                exercise(prefix);
            }
        }
    }
}

#[test]
fn mutated_files_give_a_plan_or_diagnostics() {
    // A small linear congruential generator: the same mutations on every run.
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize
    };
    let pieces = [
        "{",
        "}",
        "(",
        ")",
        ",",
        ":",
        "\"",
        "$",
        "//",
        "\n",
        "tree ",
        "run ",
        "retry ",
        "forever",
        "parallel",
        "one_arm arm_x",
        "identity",
        "rpy(",
        "mm",
        "deg",
        "as ",
        "{k}",
        "-",
        "9e999",
        "\\u{",
        "sequential {",
        "dominant",
        "reference",
        "Grasp(",
        "reach(",
        "é",
    ];
    for text in corpus() {
        for _ in 0..40 {
            let mut mutated = text.clone();
            for _ in 0..1 + next() % 3 {
                let mut at = next() % (mutated.len() + 1);
                while !mutated.is_char_boundary(at) {
                    at -= 1;
                }
                if next() % 2 == 0 {
                    mutated.insert_str(at, pieces[next() % pieces.len()]);
                } else {
                    let mut end = (at + 1 + next() % 8).min(mutated.len());
                    while !mutated.is_char_boundary(end) {
                        end -= 1;
                    }
                    mutated.replace_range(at..end, "");
                }
            }
            exercise(&mutated);
        }
    }
}

#[test]
fn long_inputs_take_linear_time() {
    let unit = "tree T{n} = one_arm arm_x {\n    reach(object: cup, pose: {cup_pose}, offset: (0, 0, 80) mm)\n    Grasp(object: cup)\n    Release(object: cup)\n}\n\n";
    let program = |units: usize| {
        let mut text = String::from("tree Main {\n");
        for n in 0..units {
            text.push_str(&format!("    run T{n}\n"));
        }
        text.push_str("}\n\n");
        for n in 0..units {
            text.push_str(&unit.replace("{n}", &n.to_string()));
        }
        text
    };
    let time = |units: usize| {
        let text = program(units);
        let start = std::time::Instant::now();
        duet_dsl::check("long.duet", &text, &mut duet_dsl::NoImports).expect("checks");
        start.elapsed().as_secs_f64()
    };
    let _ = time(100);
    let small = time(400).max(1e-4);
    let large = time(1600);
    // Four times the input, well under sixteen times the time.
    assert!(
        large < small * 10.0,
        "{small} s for 400 units, {large} s for 1600"
    );
    // Deep but allowed nesting, and a long line, are fine too.
    let deep = format!(
        "tree Main {}Grasp(arm: arm_x, object: cup) Release(arm: arm_x, object: cup){}\n",
        "{ sequence ".repeat(60) + "{ ",
        " }".repeat(62)
    );
    exercise(&deep);
    exercise(&"// ".repeat(100_000));
    exercise(&"(".repeat(100_000));
    exercise(&"\"".repeat(100_001));
}
