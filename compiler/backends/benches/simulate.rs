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
use duet_stdlib::runtime::Config;

fn interpreter(c: &mut Criterion) {
    let demo = duet_synth::generate(&duet_synth::Params::bench(140.0, 6, 60.0))
        .expect("the benchmark recording generates");
    let session = duet_driver::Session::new("bench");
    let sampled = session
        .condition(&demo.recording())
        .expect("the benchmark recording conditions");
    let scene = session
        .detect(&sampled)
        .expect("its scene graphs are valid");
    let actions = session.actions(&sampled, &scene);
    let plan = session
        .plan(&actions.coordination, &scene, &sampled)
        .expect("the benchmark's plan is valid");
    let robots = actions.robots;
    let runtime: Config = session.parameters().runtime;
    let world = simulate::world(&sampled, &scene, &robots);
    let run = simulate::run(&plan, &world, runtime);
    eprintln!(
        "benchmark plan: {:.1} s of robot time, {} nodes run, outcome {:?}",
        run.summary.robot_time_s,
        run.summary.log.len(),
        run.result.as_ref().map_err(|stop| stop.to_string())
    );
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    group.bench_function("interpret_plan_of_140s_bench_demo", |b| {
        b.iter(|| simulate::run(black_box(&plan), &world, runtime))
    });
    group.finish();
}

criterion_group!(benches, interpreter);
criterion_main!(benches);
