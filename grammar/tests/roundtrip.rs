//! Round trips over every plan compiled from the synthetic set (every scenario × mocap and
//! markerless noise × mirrored or not, as `tests/btcpp.rs` and `duet-eval` make them):
//!
//! - plan → DSL → plan: `check(print(plan))` gives the same plan, and the printed text is
//!   already in the canonical layout;
//! - XML → DSL → XML: the emitted BehaviorTree.CPP XML, imported, printed, checked, validated
//!   and emitted again, is the same bytes;
//! - the printed DSL of each scenario (mocap, not mirrored) is a snapshot, to read.

// A test that cannot build its input should stop right there.
#![allow(clippy::expect_used, clippy::unwrap_used)]

use duet_ir::Plan;
use duet_synth::{Noise, Params};

fn synthetic_plans() -> Vec<(String, Plan)> {
    let mut plans = Vec::new();
    for info in &duet_synth::scenarios::SCENARIOS {
        for noise in [Noise::Mocap, Noise::Markerless] {
            for mirror in [false, true] {
                let label = format!(
                    "{}_{}{}",
                    info.name,
                    noise.as_str(),
                    if mirror { "_mirror" } else { "" }
                );
                let demo = duet_synth::generate(&Params {
                    scenario: info.name.into(),
                    seed: 5,
                    noise,
                    rate_hz: 60.0,
                    mirror,
                    bench: None,
                })
                .expect("the scenario generates");
                let session = duet_driver::Session::new(label.clone());
                let sampled = session
                    .condition(&demo.recording())
                    .expect("the demonstration conditions");
                let scene = session
                    .detect(&sampled)
                    .expect("the scene graphs are valid");
                let coordination = session.actions(&sampled, &scene).coordination;
                if coordination.primitives.is_empty() {
                    continue;
                }
                plans.push((label, session.lower(&coordination, &scene, &sampled)));
            }
        }
    }
    plans
}

#[test]
fn every_synthetic_plan_prints_and_parses_back_and_its_xml_round_trips() {
    let plans = synthetic_plans();
    assert!(plans.len() >= 40, "{} plans", plans.len());
    let mut failures = Vec::new();
    let mut checked = 0;
    for (label, plan) in &plans {
        // Plans as the backend sees them: expanded (a no-op until lowering emits calls).
        let plan = duet_dsl::expand(plan.clone()).expect("the plan expands");
        let Ok(valid) = duet_backends::validate(plan.clone()) else {
            failures.push(format!("{label}: the compiled plan is not valid"));
            continue;
        };
        checked += 1;
        let text = duet_dsl::print(&plan);
        match duet_dsl::check(&format!("{label}.duet"), &text, &mut duet_dsl::NoImports) {
            Ok(back) => {
                if *back.plan() != plan {
                    failures.push(format!("{label}: the printed plan parses to another plan"));
                }
            }
            Err(report) => {
                failures.push(format!(
                    "{label}: the printed plan does not check:\n{report}\n{text}"
                ));
                continue;
            }
        }
        match duet_dsl::format("printed.duet", &text) {
            Ok(formatted) if formatted == text => {}
            Ok(_) => failures.push(format!(
                "{label}: the printed text is not in canonical layout"
            )),
            Err(report) => failures.push(format!(
                "{label}: the printed text does not parse: {report}"
            )),
        }
        let xml = duet_backends::btcpp::emit(&valid);
        let imported = duet_dsl::import_xml(&xml).expect("Duet's own XML imports");
        if imported != plan {
            failures.push(format!("{label}: the imported XML is another plan"));
        }
        let dsl = duet_dsl::print(&imported);
        let again = duet_dsl::check("imported.duet", &dsl, &mut duet_dsl::NoImports)
            .map_err(|report| report.render())
            .and_then(|checked| {
                duet_backends::validate(checked.into_plan()).map_err(|error| error.to_string())
            });
        match again {
            Ok(valid) if duet_backends::btcpp::emit(&valid) == xml => {}
            Ok(_) => failures.push(format!("{label}: XML → DSL → XML changed the bytes")),
            Err(problem) => failures.push(format!("{label}: XML → DSL → XML failed: {problem}")),
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {checked} plans failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn the_printed_dsl_of_each_scenario_reads_as_a_plan() {
    for (label, plan) in synthetic_plans() {
        if !label.ends_with("_mocap") {
            continue;
        }
        let plan = duet_dsl::expand(plan).expect("the plan expands");
        insta::assert_snapshot!(format!("print_{label}"), duet_dsl::print(&plan));
    }
}
