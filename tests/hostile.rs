//! Mutation tests of conditioning, analysis and planning: the hostile corpus
//! (`tests/data/hostile/`) and the head of an example, mutated (cut short, bits flipped, digits,
//! exponents and signs written into timestamps and coordinates, bytes taken out), read by the
//! canonical CSV reader and, where it accepts them, conditioned, analysed and planned by the
//! driver as `duet compile` does. Every stage gives its result or a user error: never a panic,
//! never an internal error. (The fuzz target `pipeline` in `tests/fuzz/` does the same with
//! coverage guidance, on nightly.)

// A test whose fixture is missing should stop right there.
#![allow(clippy::expect_used)]

#[path = "common/mod.rs"]
mod common;

use std::time::Instant;

use common::{Prng, root};
use duet_driver::Session;
use duet_ir::Code;

#[test]
fn mutated_recordings_never_reach_an_internal_error() {
    let started = Instant::now();
    let mut fixtures: Vec<Vec<u8>> = common::recordings("tests/data/hostile")
        .iter()
        .map(|path| std::fs::read(root().join(path)).expect("fixture"))
        .collect();
    assert!(fixtures.len() >= 10, "the hostile corpus");
    let example = std::fs::read(root().join("examples/csv/pan_cover.csv")).expect("example");
    fixtures.push(example[..example.len().min(20_000)].to_vec());
    let mut prng = Prng(0x2545_F491_4F6C_DD1D);
    let interesting = [b'9', b'0', b'e', b'-', b'.', b'1', b',', b'\n', b'5', b'+'];
    // [refused by conditioning, analysed and planned (or refused as no plan)]
    let mut outcomes = [0usize; 2];
    for fixture in &fixtures {
        for round in 0..40 {
            let mut input = fixture.clone();
            prng.mutate(&mut input, round % 4, &interesting, 40);
            let Ok(recording) =
                duet_frontend::csv::read("mutated.csv", input.as_slice(), &Default::default())
            else {
                continue;
            };
            let session = Session::new("mutated.csv");
            let sampled = match session.condition(&recording) {
                Ok(sampled) => sampled,
                Err(error) => {
                    assert_ne!(error.code, Code::Internal, "{error}");
                    outcomes[0] += 1;
                    continue;
                }
            };
            let scene = session
                .detect(&sampled)
                .unwrap_or_else(|error| panic!("{error}"));
            let actions = session.actions(&sampled, &scene);
            if let Err(error) = session.plan(&actions.coordination, &scene, &sampled) {
                assert_ne!(error.code, Code::Internal, "{error}");
            }
            outcomes[1] += 1;
        }
    }
    assert!(
        outcomes[0] > 0 && outcomes[1] > 0,
        "both outcomes occur: {outcomes:?}"
    );
    // Each input is a few hundred rows: a minute for all of them means something hangs.
    assert!(
        started.elapsed().as_secs() < 60,
        "took {:?}",
        started.elapsed()
    );
}
