//! Speed of the canonical CSV reader on the benchmark recording: 10 minutes at 120 Hz of
//! 2 hands + 20 objects (1.58 M poses). Target: ≤ 1 s.
//!
//! `cargo bench -p duet-frontend --bench read_csv`

// A benchmark whose input is invalid has nothing to measure.
#![allow(clippy::expect_used)]

use std::fmt::Write as _;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

/// The benchmark recording as canonical CSV text: smooth motion, every entity every frame.
pub fn benchmark_csv(seconds: f64, rate_hz: f64, objects: usize) -> String {
    let frames = (seconds * rate_hz) as usize;
    let mut names = vec!["right_hand".to_owned(), "left_hand".to_owned()];
    names.extend((0..objects).map(|i| format!("object_{i:02}")));
    let mut text = String::with_capacity(frames * names.len() * 72);
    text.push_str("time,entity,x,y,z,qx,qy,qz,qw\n");
    for k in 0..frames {
        let t = k as f64 / rate_hz;
        for (i, name) in names.iter().enumerate() {
            let phase = i as f64 * 0.7;
            let (x, y, z) = (
                0.4 + 0.2 * (t * 0.5 + phase).sin(),
                0.3 * (t * 0.3 + phase).cos(),
                0.8 + 0.05 * (t + phase).sin(),
            );
            let half = 0.5 * (0.2 * t + phase);
            let _ = writeln!(
                text,
                "{t:.6},{name},{x:.6},{y:.6},{z:.6},0,0,{:.6},{:.6}",
                half.sin(),
                half.cos()
            );
        }
    }
    text
}

fn read_csv(c: &mut Criterion) {
    let text = benchmark_csv(600.0, 120.0, 20);
    let mut group = c.benchmark_group("read");
    group.sample_size(10);
    group.throughput(criterion::Throughput::Bytes(text.len() as u64));
    group.bench_function("csv_10min_120hz_22_entities", |b| {
        b.iter(|| {
            let recording = duet_frontend::csv::read(
                "bench.csv",
                black_box(text.as_bytes()),
                &Default::default(),
            )
            .expect("the benchmark recording is valid");
            assert_eq!(recording.sample_count(), 72_000 * 22);
            recording
        })
    });
    group.finish();
}

criterion_group!(benches, read_csv);
criterion_main!(benches);
