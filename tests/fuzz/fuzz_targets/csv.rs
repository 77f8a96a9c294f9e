//! Fuzzes the canonical CSV reader: any bytes give a recording or an error, never a panic.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = duet_frontend::csv::read("fuzz.csv", data, &Default::default());
});
