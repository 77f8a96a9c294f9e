//! Fuzz target of the MCAP reader: any bytes give a recording or an error, never a panic, a
//! hang or an allocation the input does not justify.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = duet_frontend::mcap::read("fuzz.mcap", data, &Default::default());
});
