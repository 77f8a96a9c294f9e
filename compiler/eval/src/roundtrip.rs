//! DSL → XML → DSL: a program as `duet compile … --emit dsl` prints it, compiled to
//! BehaviorTree.CPP XML as `duet compile plan.duet --emit bt` does, read back as
//! `duet compile plan.xml --emit dsl` does (imported, its shapes folded back into calls by
//! `duet_dsl::fold`) and printed again must be the same text, byte for byte. Over the
//! synthetic sweep the program is the one Duet prints for each demonstration; the round-trip
//! test (`tests/dsl_roundtrip.rs`, which adds the example programs) and
//! `duet-eval --roundtrip` share this code. [`handover_table`] counts the handover units that
//! print as `handover` blocks.

use duet_dsl::Loader;
use duet_passes::AnalysisParams;

use crate::{Case, run_case, session_of};

/// The program `duet compile … --emit dsl` prints for a case; `None` when the demonstration
/// has no primitives (nothing to plan).
pub fn printed_program(case: &Case) -> Result<Option<String>, String> {
    let analysed = run_case(case, &AnalysisParams::default())?;
    let session = session_of(case, &AnalysisParams::default());
    let actions = session.actions(&analysed.sampled, &analysed.graphs);
    if actions.coordination.primitives.is_empty() {
        return Ok(None);
    }
    let plan = session.lower(&actions.coordination, &analysed.graphs, &analysed.sampled);
    Ok(Some(duet_dsl::print(&plan)))
}

/// The program `text` (named `name`; its imports `imports`, as it writes them, read through
/// `loader`) compiled to XML and read back as DSL: the text that comes back, or why there is
/// none.
pub fn round_trip(
    name: &str,
    text: &str,
    imports: &[String],
    loader: &mut dyn Loader,
) -> Result<String, String> {
    let checked = duet_dsl::check(name, text, loader)
        .map_err(|report| format!("the program does not check:\n{report}"))?;
    let valid = duet_backends::validate(checked.into_plan())
        .map_err(|error| format!("the plan is invalid: {error}"))?;
    let xml = duet_backends::btcpp::emit(&valid);
    let imported = duet_dsl::import_xml(&xml)
        .map_err(|error| format!("its own XML does not import: {error}"))?;
    let library = duet_dsl::library(name, imports, loader)
        .map_err(|report| format!("the libraries do not check:\n{report}"))?;
    let folded = duet_dsl::fold(imported, &library);
    Ok(duet_dsl::print_program(&folded, &library, imports))
}

/// The round trips of a set of programs.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RoundTrips {
    /// Programs tried.
    pub programs: usize,
    /// Of those, the ones that came back byte-identical.
    pub identical: usize,
    /// Cases without a program (no primitives).
    pub skipped: usize,
    /// One entry per program that did not come back: its label and what happened (the first
    /// line that differs, or the error).
    pub failures: Vec<String>,
}

impl RoundTrips {
    /// Counts one program: `back` is what came back of `text`.
    pub fn add(&mut self, label: &str, text: &str, back: Result<String, String>) {
        self.programs += 1;
        match back {
            Ok(back) if back == text => self.identical += 1,
            Ok(back) => self
                .failures
                .push(format!("{label}: {}", first_difference(text, &back))),
            Err(problem) => self.failures.push(format!("{label}: {problem}")),
        }
    }
}

/// Where two texts first differ, as the line of each.
pub fn first_difference(text: &str, back: &str) -> String {
    let mut lines = text.lines().zip(back.lines()).enumerate();
    match lines.find(|(_, (a, b))| a != b) {
        Some((index, (a, b))) => format!(
            "line {} differs:\n  printed: {a}\n  back:    {b}",
            index + 1
        ),
        None => format!(
            "one text is longer: {} lines printed, {} back",
            text.lines().count(),
            back.lines().count()
        ),
    }
}

/// The round trip of every case's printed program.
pub fn round_trip_table(cases: &[Case]) -> RoundTrips {
    let mut trips = RoundTrips::default();
    for case in cases {
        let label = case.label();
        match printed_program(case) {
            Ok(Some(text)) => {
                let back = round_trip(
                    &format!("{}.duet", case.scenario),
                    &text,
                    &[],
                    &mut duet_dsl::NoImports,
                );
                trips.add(&label, &text, back);
            }
            Ok(None) => trips.skipped += 1,
            Err(problem) => {
                trips.programs += 1;
                trips.failures.push(format!("{label}: {problem}"));
            }
        }
    }
    trips
}

/// How the handover units of a sweep print.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Handovers {
    /// Units with a handover (`handover_from`).
    pub handovers: usize,
    /// Of those, the ones printed as a `handover` block.
    pub printed: usize,
    /// One entry per unit printed as a handover block without being one, or the other way
    /// round: its case, unit and the tree's first line.
    pub wrong: Vec<String>,
}

/// Whether each unit of each case's printed program is a `handover` block exactly when the
/// coordination found a handover there.
pub fn handover_table(cases: &[Case]) -> Handovers {
    let params = AnalysisParams::default();
    let mut table = Handovers::default();
    for case in cases {
        let Ok(analysed) = run_case(case, &params) else {
            continue;
        };
        let session = session_of(case, &params);
        let actions = session.actions(&analysed.sampled, &analysed.graphs);
        let plan = session.lower(&actions.coordination, &analysed.graphs, &analysed.sampled);
        let text = duet_dsl::print(&plan);
        for (index, unit) in actions.coordination.units.iter().enumerate() {
            let header = format!("tree Unit{index}_{} = ", unit.mode.as_str());
            let Some(line) = text.lines().find(|line| line.starts_with(&header)) else {
                continue;
            };
            let is_handover = line[header.len()..].starts_with("handover ");
            table.handovers += usize::from(unit.handover_from.is_some());
            table.printed += usize::from(is_handover && unit.handover_from.is_some());
            if is_handover != unit.handover_from.is_some() {
                table
                    .wrong
                    .push(format!("{} unit {index}: {line}", case.label()));
            }
        }
    }
    table
}
