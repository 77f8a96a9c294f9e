//! Benchmark of the MCAP reader at the size of a long demonstration: 10 min at 120 Hz of two
//! hands and 20 objects, 1.58 M poses in 72 000 `tf2_msgs/msg/TFMessage` messages of 22
//! transforms each, in zstd chunks, with the objects under a static camera frame so that most
//! poses go through the transform chain. Target: read in at most 0.5 s (release).
//!
//! Run: `cargo bench -p duet-frontend --bench read_mcap` (needs `[[bench]] name = "read_mcap"
//! harness = false` in the crate's Cargo.toml).

// Without `harness = false` this file is built as a libtest harness and `main` is unused.
#![cfg_attr(test, allow(dead_code))]

use std::collections::BTreeMap;
use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use duet_frontend::ReadOptions;

const RATE_HZ: u64 = 120;
const SECONDS: u64 = 600;
const OBJECTS: usize = 20;

/// Appends a `geometry_msgs/TransformStamped` in little-endian CDR (alignment counted from the
/// byte after the 4-byte encapsulation header).
fn transform(out: &mut Vec<u8>, stamp_ns: u64, parent: &str, child: &str, values: [f64; 7]) {
    fn align(out: &mut Vec<u8>, n: usize) {
        while !(out.len() - 4).is_multiple_of(n) {
            out.push(0);
        }
    }
    fn string(out: &mut Vec<u8>, text: &str) {
        align(out, 4);
        out.extend((text.len() as u32 + 1).to_le_bytes());
        out.extend(text.as_bytes());
        out.push(0);
    }
    align(out, 4);
    out.extend(((stamp_ns / 1_000_000_000) as i32).to_le_bytes());
    out.extend(((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    string(out, parent);
    string(out, child);
    align(out, 8);
    for value in values {
        out.extend(value.to_le_bytes());
    }
}

/// The benchmark file, written in memory with the `mcap` crate (zstd, default chunk size).
fn recording() -> (Vec<u8>, usize) {
    let mut buffer = std::io::Cursor::new(Vec::new());
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .create(&mut buffer)
        .unwrap_or_else(|error| panic!("writer: {error}"));
    let schema = writer
        .add_schema("tf2_msgs/msg/TFMessage", "ros2msg", b"")
        .unwrap_or_else(|error| panic!("schema: {error}"));
    let tf = writer
        .add_channel(schema, "/tf", "cdr", &BTreeMap::new())
        .unwrap_or_else(|error| panic!("channel: {error}"));
    let tf_static = writer
        .add_channel(schema, "/tf_static", "cdr", &BTreeMap::new())
        .unwrap_or_else(|error| panic!("channel: {error}"));
    let start_ns = 1_700_000_000_000_000_000u64;
    let names: Vec<String> = (0..OBJECTS).map(|i| format!("object_{i:02}")).collect();

    let mut message = vec![0, 1, 0, 0];
    message.extend(1u32.to_le_bytes());
    transform(
        &mut message,
        start_ns,
        "world",
        "camera",
        [0.0, -0.8, 1.4, -0.6, 0.0, 0.0, 0.8],
    );
    let header = mcap::records::MessageHeader {
        channel_id: tf_static,
        sequence: 0,
        log_time: start_ns,
        publish_time: start_ns,
    };
    writer
        .write_to_known_channel(&header, &message)
        .unwrap_or_else(|error| panic!("write: {error}"));

    let frames = RATE_HZ * SECONDS;
    let mut poses = 0;
    for frame in 0..frames {
        let stamp = start_ns + frame * 1_000_000_000 / RATE_HZ;
        let t = frame as f64 / RATE_HZ as f64;
        message.clear();
        message.extend([0, 1, 0, 0]);
        message.extend((2 + OBJECTS as u32).to_le_bytes());
        let (s, c) = (0.5 * t).sin_cos();
        transform(
            &mut message,
            stamp,
            "world",
            "right_hand",
            [0.3 + 0.1 * s, -0.2, 0.9, 0.0, 0.0, s * 0.2, 1.0],
        );
        transform(
            &mut message,
            stamp,
            "world",
            "left_hand",
            [0.3 + 0.1 * c, 0.2, 0.9, 0.0, 0.0, c * 0.2, 1.0],
        );
        for (i, name) in names.iter().enumerate() {
            let x = 0.05 * i as f64;
            transform(
                &mut message,
                stamp,
                "camera",
                name,
                [x, 0.1 * s, 1.0 + 0.01 * c, 0.0, 0.0, 0.0, 1.0],
            );
        }
        poses += 2 + OBJECTS;
        let header = mcap::records::MessageHeader {
            channel_id: tf,
            sequence: frame as u32,
            log_time: stamp + 2_000_000,
            publish_time: stamp + 2_000_000,
        };
        writer
            .write_to_known_channel(&header, &message)
            .unwrap_or_else(|error| panic!("write: {error}"));
    }
    writer
        .finish()
        .unwrap_or_else(|error| panic!("finish: {error}"));
    drop(writer);
    (buffer.into_inner(), poses)
}

fn read_mcap(c: &mut Criterion) {
    let (bytes, poses) = recording();
    let options = ReadOptions::default();
    let recording = duet_frontend::mcap::read("bench.mcap", &bytes, &options)
        .unwrap_or_else(|error| panic!("the benchmark file reads: {error}"));
    assert_eq!(recording.sample_count(), poses);
    eprintln!(
        "benchmark file: {} poses, {:.1} MB of zstd MCAP",
        poses,
        bytes.len() as f64 / 1e6
    );
    let mut group = c.benchmark_group("read_mcap");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.throughput(Throughput::Elements(poses as u64));
    group.bench_function("tf_1.58M_poses_zstd", |b| {
        b.iter(|| {
            duet_frontend::mcap::read("bench.mcap", black_box(&bytes), &options)
                .unwrap_or_else(|error| panic!("reads: {error}"))
        })
    });
    group.finish();
}

criterion_group!(benches, read_mcap);
criterion_main!(benches);
