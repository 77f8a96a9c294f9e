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
use duet_passes::{AnalysisParams, detect_interactions};

fn analysis(c: &mut Criterion) {
    let demo = duet_synth::generate(&duet_synth::Params::bench(600.0, 20, 120.0))
        .expect("the benchmark recording generates");
    let session = duet_driver::Session::new("bench");
    let sampled = session
        .condition(&demo.recording())
        .expect("the benchmark recording conditions");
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
    let scene = session
        .detect(&sampled)
        .expect("its scene graphs are valid");
    group.bench_function(
        "coordination_primitives_arms_10min_120hz_22_entities",
        |b| b.iter(|| session.actions(black_box(&sampled), &scene)),
    );
    // Lowering the units to a plan, checking it against the catalog and printing the XML:
    // target ≤ 5 % of the whole compile.
    let coordination = session.actions(&sampled, &scene).coordination;
    group.bench_function("lower_validate_emit_bt_10min_120hz_22_entities", |b| {
        b.iter(|| {
            let plan = session
                .plan(black_box(&coordination), &scene, &sampled)
                .expect("the benchmark's plan is valid");
            duet_backends::btcpp::emit(&plan)
        })
    });
    group.finish();
}

criterion_group!(benches, analysis);
criterion_main!(benches);
