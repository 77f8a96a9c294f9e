//! Fuzz target for the OptiTrack Motive CSV reader: any bytes must give `Ok` or `Err`, never
//! a panic or a hang.
//!
//! Run: `cargo +nightly fuzz run --fuzz-dir tests/fuzz motive tests/fuzz/seeds/motive`.

#![no_main]

use duet_frontend::{LengthUnit, ReadOptions, motive};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = motive::read("fuzz.csv", data, &ReadOptions::default());
    // With a manifest unit, exports without a metadata line are read too.
    let options = ReadOptions { length_unit: Some(LengthUnit::Millimetres), ..ReadOptions::default() };
    let _ = motive::read("fuzz.csv", data, &options);
});
