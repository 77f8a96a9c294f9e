//! End-to-end tests of `duet check` and `duet fmt`: the example programs check, imports are
//! read relative to the importing file, bad programs fail with status 1 and their diagnostics
//! (file:line:col, caret, help) on stderr, `fmt --check` lists what it would change and
//! changes nothing, `fmt` rewrites a file into its canonical layout. Each run is a snapshot of
//! the command, its status and its output.

// A test that cannot run its command should stop right there.
#![allow(clippy::expect_used)]

mod common;

use common::{duet, files_ending, root, scratch_folder};

#[test]
fn check_accepts_every_example_and_reads_their_imports() {
    let examples = files_ending("examples/dsl", ".duet");
    let mut args = vec!["check"];
    args.extend(examples.iter().map(String::as_str));
    let run = duet(&args);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert_eq!(run.stderr, "");
    insta::assert_snapshot!("check_examples", run.document());
}

#[test]
fn check_rejects_bad_programs_with_their_diagnostics() {
    for name in [
        "bad_release_wrong_arm",
        "bad_syntax_missing_colon",
        "bad_import_missing",
    ] {
        let path = format!("tests/data/dsl/{name}.duet");
        let args = ["check", path.as_str()];
        let run = duet(&args);
        assert_eq!(run.status, 1, "{path}: {}{}", run.stdout, run.stderr);
        assert!(run.stderr.contains(&format!("{path}:")), "{}", run.stderr);
        assert!(run.stderr.contains("help:"), "{}", run.stderr);
        insta::assert_snapshot!(format!("check_{name}"), run.document());
    }
    // Every bad program of the corpus fails, none panics.
    for path in files_ending("tests/data/dsl", ".duet") {
        if !path.contains("/bad_") {
            continue;
        }
        let run = duet(&["check", &path]);
        assert_eq!(run.status, 1, "{path}");
        assert!(!run.stderr.contains("panicked"), "{path}: {}", run.stderr);
    }
    let run = duet(&["check", "tests/data/dsl/no_such_file.duet"]);
    assert_eq!(run.status, 1);
    assert!(
        run.stderr
            .starts_with("error: tests/data/dsl/no_such_file.duet: ")
    );
}

#[test]
fn fmt_check_lists_what_would_change_and_changes_nothing() {
    let examples = files_ending("examples/dsl", ".duet");
    let mut args = vec!["fmt", "--check"];
    args.extend(examples.iter().map(String::as_str));
    let run = duet(&args);
    assert_eq!(run.status, 0, "the examples are formatted: {}", run.stdout);
    let messy = "tests/data/dsl/format_comments.duet";
    let before = std::fs::read_to_string(root().join(messy)).expect("readable");
    let args = ["fmt", "--check", messy, "examples/dsl/tray.duet"];
    let run = duet(&args);
    assert_eq!(run.status, 1);
    assert_eq!(run.stdout, format!("{messy}\n"));
    assert_eq!(
        std::fs::read_to_string(root().join(messy)).expect("readable"),
        before,
        "--check writes nothing"
    );
    insta::assert_snapshot!("fmt_check", run.document());
    let args = ["fmt", "tests/data/dsl/bad_syntax_missing_brace.duet"];
    let run = duet(&args);
    assert_eq!(run.status, 1);
    insta::assert_snapshot!("fmt_syntax_error", run.document());
}

#[test]
fn fmt_rewrites_a_file_in_the_canonical_layout() {
    let scratch = scratch_folder("fmt");
    let file = scratch.join("messy.duet");
    std::fs::copy(root().join("tests/data/dsl/format_comments.duet"), &file).expect("copy");
    let path = file.to_string_lossy().into_owned();
    let run = duet(&["fmt", &path]);
    assert_eq!(run.status, 0, "{}", run.stderr);
    assert_eq!(run.stdout, "");
    let formatted = std::fs::read_to_string(&file).expect("readable");
    assert!(formatted.contains("tree A = one_arm arm_x {\n    Grasp(object: pan)\n"));
    let run = duet(&["fmt", "--check", &path]);
    assert_eq!(run.status, 0, "formatted once is formatted: {}", run.stdout);
    let _ = std::fs::remove_dir_all(&scratch);
}
