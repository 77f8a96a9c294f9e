//! The corpus of programs, driven by data:
//!
//! - every `tests/data/dsl/bad_*.duet` is rejected, and its rendered diagnostics (file:line:col,
//!   the caret, the help line) are an insta snapshot;
//! - every `examples/dsl/*.duet` checks (imports resolved beside it), its plan validates, and
//!   it is in the canonical layout;
//! - `format` is a fixpoint on every file of the corpus, the prelude and the examples; the
//!   formatting of `tests/data/dsl/format_*.duet` is a snapshot.

// A test that cannot read its data should stop right there.
#![allow(clippy::expect_used, clippy::unwrap_used)]
// The tests read their data files; the crate itself does no IO.
#![allow(clippy::disallowed_methods)]

#[path = "../../tests/common/mod.rs"]
mod common;

use std::path::Path;

use common::{files_ending, root};

/// Reads an import relative to the importing file, as the command line does.
fn loader(path: &str, importer: &str) -> Result<duet_dsl::Loaded, String> {
    let name = Path::new(importer)
        .parent()
        .unwrap_or(Path::new(""))
        .join(path)
        .to_string_lossy()
        .into_owned();
    std::fs::read_to_string(root().join(&name))
        .map(|text| duet_dsl::Loaded {
            name: name.clone(),
            text,
        })
        .map_err(|error| error.to_string())
}

fn read(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).expect("readable")
}

#[test]
fn every_bad_program_is_rejected_with_its_diagnostics() {
    let bad: Vec<String> = files_ending("tests/data/dsl", ".duet")
        .into_iter()
        .filter(|path| {
            path.rsplit('/')
                .next()
                .is_some_and(|name| name.starts_with("bad_"))
        })
        .collect();
    assert!(bad.len() >= 25, "{} bad programs", bad.len());
    for path in bad {
        let text = read(&path);
        let report = match duet_dsl::check(&path, &text, &mut loader) {
            Ok(_) => panic!("{path} was accepted"),
            Err(report) => report,
        };
        assert!(report.has_errors(), "{path}");
        let rendered = report.render();
        for line in rendered.lines() {
            assert!(!line.contains("internal error"), "{path}: {rendered}");
        }
        assert!(
            rendered.contains("help:"),
            "{path} has no help line: {rendered}"
        );
        let name = path
            .rsplit('/')
            .next()
            .unwrap_or_default()
            .trim_end_matches(".duet");
        insta::assert_snapshot!(name, format!("{text}\n---\n{rendered}"));
    }
}

/// The rules of a plan as it runs are one set, the backends' validator's: each bad program
/// breaks its rule with its code in the checker, and the same program lowered without the
/// checker's run checks is refused by `duet_backends::validate` with the same code.
#[test]
fn the_checker_and_the_validator_apply_the_same_plan_rules() {
    use duet_ir::Code;
    for (name, code) in [
        ("bad_arm_twice_in_parallel", Code::ArmInTwoBranches),
        ("bad_duplicate_name", Code::DuplicateName),
        ("bad_keep_grasp_not_held", Code::NotHeld),
        ("bad_key_read_before_written", Code::ReadBeforeWrite),
        ("bad_release_not_held", Code::NotHeld),
        ("bad_release_wrong_arm", Code::NotHeld),
        ("bad_tree_runs_itself", Code::TreeRunsItself),
    ] {
        let path = format!("tests/data/dsl/{name}.duet");
        let text = read(&path);
        let report = duet_dsl::check(&path, &text, &mut loader).expect_err("rejected");
        assert!(
            report.codes().contains(&code),
            "{name}: {:?}",
            report.codes()
        );
        if code == Code::TreeRunsItself {
            // The validator's structural walk refuses the endless tree first.
            continue;
        }
        let lowered = duet_dsl::lower(&path, &text, &mut loader)
            .unwrap_or_else(|report| panic!("{name} lowers: {report}"));
        let error = duet_backends::validate(lowered.into_plan()).expect_err(name);
        assert_eq!(error.code, code, "{name}: {error}");
    }
    let path = "tests/data/dsl/bad_syntax_missing_brace.duet";
    let report = duet_dsl::check(path, &read(path), &mut loader).expect_err("rejected");
    assert_eq!(report.codes(), [Code::Syntax]);
    // As the shared diagnostic type: the rule, the file and the place the rendering shows.
    let [typed] = report.to_diagnostics().try_into().expect("one diagnostic");
    assert_eq!(typed.code, Code::Syntax);
    assert!(typed.is_error());
    let duet_ir::Place::Span { line, column, .. } = typed.place else {
        panic!("a span: {typed:?}");
    };
    let shown = format!("{path}:{line}:{column}");
    assert!(
        report.render().contains(&shown),
        "{shown} in {}",
        report.render()
    );
    assert!(typed.to_string().starts_with(&shown), "{typed}");
}

#[test]
fn every_example_checks_validates_and_is_formatted() {
    let examples = files_ending("examples/dsl", ".duet");
    assert!(examples.len() >= 4);
    for path in examples {
        let text = read(&path);
        let checked = duet_dsl::check(&path, &text, &mut loader)
            .unwrap_or_else(|report| panic!("{path}:\n{report}"));
        if !checked.plan().trees.is_empty() {
            duet_backends::validate(checked.plan().clone())
                .unwrap_or_else(|error| panic!("{path}: {error}"));
            // The printed plan comes back as the same plan.
            let printed = duet_dsl::print(checked.plan());
            let again = duet_dsl::check("printed.duet", &printed, &mut duet_dsl::NoImports)
                .unwrap_or_else(|report| panic!("{path} printed:\n{report}\n{printed}"));
            assert_eq!(again.plan(), checked.plan(), "{path}");
        }
        let formatted = duet_dsl::format(&path, &text).unwrap_or_else(|r| panic!("{r}"));
        assert_eq!(formatted, text, "{path} is not in the canonical layout");
    }
}

#[test]
fn formatting_is_a_fixpoint_on_every_file() {
    let mut all = files_ending("tests/data/dsl", ".duet");
    all.extend(files_ending("examples/dsl", ".duet"));
    all.push("stdlib/prelude.duet".into());
    let mut formatted_any = 0;
    for path in all {
        let text = read(&path);
        let Ok(once) = duet_dsl::format(&path, &text) else {
            continue;
        };
        formatted_any += 1;
        let twice = duet_dsl::format(&path, &once).unwrap_or_else(|r| panic!("{path}: {r}"));
        assert_eq!(twice, once, "{path}: formatting twice changed it");
        // Formatting never changes the meaning.
        let before = duet_dsl::lower(&path, &text, &mut loader).map(|c| c.plan().clone());
        let after = duet_dsl::lower(&path, &once, &mut loader).map(|c| c.plan().clone());
        if let (Ok(before), Ok(after)) = (before, after) {
            assert_eq!(before, after, "{path}: formatting changed the plan");
        }
        // Every comment is still there.
        let comments = |text: &str| text.matches("//").count();
        assert_eq!(
            comments(&text),
            comments(&once),
            "{path}: a comment was lost"
        );
    }
    assert!(formatted_any >= 30);
}

#[test]
fn the_formatter_lays_out_a_messy_file() {
    for path in files_ending("tests/data/dsl", ".duet") {
        let name = path.rsplit('/').next().unwrap_or_default();
        if !name.starts_with("format_") {
            continue;
        }
        let text = read(&path);
        let formatted = duet_dsl::format(&path, &text).unwrap_or_else(|r| panic!("{r}"));
        insta::assert_snapshot!(name.trim_end_matches(".duet"), formatted);
    }
}

#[test]
fn the_book_s_first_example_is_a_program_that_checks() {
    let chapter = read("book/src/dsl.md");
    let start = chapter.find("```duet\n").expect("a duet block") + "```duet\n".len();
    let end = start + chapter[start..].find("```").expect("its end");
    let program = &chapter[start..end];
    let checked = duet_dsl::check("book.duet", program, &mut duet_dsl::NoImports)
        .unwrap_or_else(|report| panic!("{report}"));
    duet_backends::validate(checked.into_plan()).expect("valid");
    // Every block of the chapter that starts a tree parses.
    for block in chapter.split("```duet\n").skip(1) {
        let block = block.split("```").next().unwrap_or_default();
        if block.starts_with("tree ") || block.starts_with("//") || block.starts_with("objects") {
            duet_dsl::parse("book.duet", block).unwrap_or_else(|report| panic!("{report}"));
        }
    }
}
