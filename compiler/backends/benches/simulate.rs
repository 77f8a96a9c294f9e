//! Speed of `duet simulate`'s interpreter: the plan compiled from a long synthetic
//! demonstration (`duet_synth`'s bench scenario: one-arm pick-and-places on both sides), run on
//! the simulated arms — every motion through inverse kinematics, Ruckig, the limit checks and
//! the distance check. Target: ≤ 1 s for a plan of 60 s of robot time (measured: 11.8 ms for
//! 61.0 s and 316 nodes, book/src/simulate.md). The robot time and the
//! node count are printed first.
//!
//! `cargo bench -p duet-backends --bench simulate`

// A benchmark whose input cannot be generated has nothing to measure.
#![allow(clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use duet_backends::simulate;
use duet_passes::{
    AnalysisParams, ConditioningParams, PlanParams, condition, default_robots, detect_interactions,
    plan_actions,
};
use duet_stdlib::runtime::Config;

fn interpreter(c: &mut Criterion) {
    let params = duet_synth::Params {
        scenario: "bench".into(),
        bench: Some((140.0, 6)),
        rate_hz: 60.0,
        ..duet_synth::Params::default()
    };
    let demo = duet_synth::generate(&params).expect("the benchmark recording generates");
    let sampled = condition(&demo.recording(), &ConditioningParams::default());
    let scene = detect_interactions(&sampled, &AnalysisParams::default());
    let robots = default_robots(&sampled);
    let (coordination, _) = plan_actions(&sampled, &scene, &PlanParams::default(), &robots);
    let plan = duet_passes::lower_plan(&coordination, &scene, &sampled);
    let plan = duet_dsl::expand(plan).expect("the prelude expands");
    let plan = duet_backends::validate(plan).expect("the benchmark's plan is valid");
    let world = simulate::world(&sampled, &scene, &robots);
    let run = simulate::run(&plan, &world, Config::default());
    eprintln!(
        "benchmark plan: {:.1} s of robot time, {} nodes run, outcome {:?}",
        run.summary.robot_time_s,
        run.summary.log.len(),
        run.result.as_ref().map_err(|stop| stop.to_string())
    );
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    group.bench_function("interpret_plan_of_140s_bench_demo", |b| {
        b.iter(|| simulate::run(black_box(&plan), &world, Config::default()))
    });
    group.finish();
}

criterion_group!(benches, interpreter);
criterion_main!(benches);
