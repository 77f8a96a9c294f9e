//! Speed of interaction detection on the benchmark recording (10 min at 120 Hz, 2 hands + 20
//! objects, 1.58 M poses), and its independence of the window length (target: ≤ 2 s on one
//! core); of the coordination, primitive and arm passes after it (target: ≤ 10 % of that); and
//! of lowering, validating and printing the behaviour tree (target: ≤ 5 % of the compile).
//!
//! `cargo bench -p duet-eval --bench analysis`

// A benchmark whose input cannot be generated has nothing to measure.
#![allow(clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use duet_passes::{
    AnalysisParams, ConditioningParams, PlanParams, condition, default_robots, detect_interactions,
    plan_actions,
};

fn analysis(c: &mut Criterion) {
    let params = duet_synth::Params {
        scenario: "bench".into(),
        bench: Some((600.0, 20)),
        rate_hz: 120.0,
        ..duet_synth::Params::default()
    };
    let demo = duet_synth::generate(&params).expect("the benchmark recording generates");
    let sampled = condition(&demo.recording(), &ConditioningParams::default());
    let mut group = c.benchmark_group("analysis");
    group.sample_size(10);
    for window_s in [0.25, 0.5, 1.0, 2.0] {
        let analysis = AnalysisParams {
            window_s,
            ..AnalysisParams::default()
        };
        group.bench_function(
            format!("detect_interactions_10min_120hz_22_entities_window_{window_s}s"),
            |b| b.iter(|| detect_interactions(black_box(&sampled), &analysis)),
        );
    }
    // The passes after the analysis: target ≤ 10 % of the analysis time.
    let scene = detect_interactions(&sampled, &AnalysisParams::default());
    let robots = default_robots(&sampled);
    group.bench_function(
        "coordination_primitives_arms_10min_120hz_22_entities",
        |b| b.iter(|| plan_actions(black_box(&sampled), &scene, &PlanParams::default(), &robots)),
    );
    // Lowering the units to a plan, checking it against the catalog and printing the XML:
    // target ≤ 5 % of the whole compile.
    let (coordination, _) = plan_actions(&sampled, &scene, &PlanParams::default(), &robots);
    group.bench_function("lower_validate_emit_bt_10min_120hz_22_entities", |b| {
        b.iter(|| {
            let plan = duet_passes::lower_plan(black_box(&coordination), &scene, &sampled);
            let plan = duet_dsl::expand(plan).expect("the prelude expands");
            let plan = duet_backends::validate(plan).expect("the benchmark's plan is valid");
            duet_backends::btcpp::emit(&plan)
        })
    });
    group.finish();
}

criterion_group!(benches, analysis);
criterion_main!(benches);
