//! DSL → XML → DSL is the identity: a program Duet prints, compiled to BehaviorTree.CPP XML,
//! imported and folded back into the calls of the prelude (and of the libraries it imports)
//! prints as the same bytes (`duet_eval::roundtrip`).
//!
//! - Over the synthetic sweep (every scenario of the standard and the extended set × mocap and
//!   markerless noise × mirrored or not, 60 Hz, seed 1), the program is the one
//!   `duet compile DEMO --emit dsl` prints.
//! - Over the example programs (`examples/**/*.duet`), it is the example as written, but for
//!   its comments (which the XML does not keep): its calls, imports, coordination blocks and
//!   objects line come back as they are. A library of definitions alone has no plan to
//!   compile.
//!
//! `cargo run --release -p duet-eval -- --roundtrip --extended --seeds 3` measures the wider
//! sweep.

// A test that cannot read the examples should stop right there.
#![allow(clippy::expect_used, clippy::unwrap_used)]
// The examples are files.
#![allow(clippy::disallowed_methods)]

mod common;

use std::path::{Path, PathBuf};

use duet_eval::roundtrip::{RoundTrips, handover_table, round_trip, round_trip_table};

#[test]
fn every_printed_program_of_the_synthetic_sweep_comes_back_byte_identical() {
    let cases = duet_eval::sweep_extended_at(&[1], &[60.0]);
    let trips = round_trip_table(&cases);
    eprintln!(
        "sweep: {} of {} printed programs byte-identical, {} cases without a plan",
        trips.identical, trips.programs, trips.skipped
    );
    // Every case but the odd one without primitives has a program.
    assert!(
        trips.programs + trips.skipped == cases.len() && trips.programs >= cases.len() - 4,
        "{trips:?}"
    );
    assert!(
        trips.failures.is_empty(),
        "{} of {} programs did not come back:\n{}",
        trips.failures.len(),
        trips.programs,
        trips.failures.join("\n")
    );
}

/// Reads an import relative to the importing file, as `duet` does.
fn load(path: &str, importer: &str) -> Result<duet_dsl::Loaded, String> {
    let resolved = Path::new(importer)
        .parent()
        .unwrap_or(Path::new(""))
        .join(path);
    std::fs::read_to_string(&resolved)
        .map(|text| duet_dsl::Loaded {
            name: resolved.display().to_string(),
            text,
        })
        .map_err(|error| format!("{}: {error}", resolved.display()))
}

/// `text` without its comment lines, blank lines collapsed, as the printer would lay it out.
fn without_comments(text: &str) -> String {
    let mut out = String::new();
    let mut blank = true;
    for line in text.lines() {
        if line.trim_start().starts_with("//") {
            continue;
        }
        let is_blank = line.trim().is_empty();
        if !(is_blank && blank) {
            out.push_str(line);
            out.push('\n');
        }
        blank = is_blank;
    }
    while out.ends_with("\n\n") {
        out.pop();
    }
    out
}

fn programs_under(folder: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(folder)
        .expect("the folder")
        .flatten()
        .map(|entry| entry.path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            programs_under(&path, out);
        } else if path
            .extension()
            .is_some_and(|extension| extension == "duet")
        {
            out.push(path);
        }
    }
}

#[test]
fn every_example_program_comes_back_byte_identical() {
    let mut programs = Vec::new();
    programs_under(&common::root().join("examples"), &mut programs);
    let mut trips = RoundTrips::default();
    let mut libraries = 0;
    for path in &programs {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).expect("the example");
        let checked = duet_dsl::check(&name, &text, &mut load)
            .unwrap_or_else(|report| panic!("{name} does not check:\n{report}"));
        if checked.plan().trees.is_empty() {
            libraries += 1;
            continue;
        }
        let imports: Vec<String> = duet_dsl::parse(&name, &text)
            .expect("it parsed")
            .items
            .iter()
            .filter_map(|item| match item {
                duet_dsl::ast::Item::Import(import) => Some(import.path.text.clone()),
                duet_dsl::ast::Item::Objects(_) | duet_dsl::ast::Item::Tree(_) => None,
            })
            .collect();
        // The example as written, but for its comments, which the XML does not keep.
        let written = without_comments(&text);
        let again = duet_dsl::check(&name, &written, &mut load)
            .unwrap_or_else(|report| panic!("{name} without comments does not check:\n{report}"));
        assert_eq!(again.plan(), checked.plan(), "{name}:\n{written}");
        let back = round_trip(&name, &written, &imports, &mut load);
        trips.add(&name, &written, back);
    }
    eprintln!(
        "examples: {} of {} programs byte-identical ({libraries} libraries without a plan)",
        trips.identical, trips.programs
    );
    assert!(trips.programs >= 4, "{trips:?}");
    assert!(libraries >= 1, "moves.duet is a library");
    assert!(
        trips.failures.is_empty(),
        "{} of {} examples did not come back:\n{}",
        trips.failures.len(),
        trips.programs,
        trips.failures.join("\n")
    );
}

/// Every handover of the sweep prints as a `handover` block, whichever of its forms plan
/// lowering gave it (the giver's `KeepGrasp` first or last, or none: the giver just holds
/// until the next unit lets go), and no other unit does.
#[test]
fn every_handover_of_the_synthetic_sweep_prints_as_a_handover_block() {
    let table = handover_table(&duet_eval::sweep_extended_at(&[1], &[60.0]));
    eprintln!(
        "handovers: {} of {} printed as handover blocks",
        table.printed, table.handovers
    );
    assert!(table.handovers >= 8, "the sweep has handovers: {table:?}");
    assert_eq!(table.printed, table.handovers, "{table:?}");
    assert!(table.wrong.is_empty(), "{}", table.wrong.join("\n"));
}
