//! Fuzzes conditioning and analysis behind the canonical CSV reader: any recording the reader
//! accepts (arbitrary timestamps: duplicates, one sample, huge spans, subnormal steps; extreme
//! coordinates; entities that appear once) is conditioned, analysed and planned by the driver
//! as `duet compile` does, and every stage gives its result or a user error, never a panic
//! or an internal error.
#![no_main]

use duet_driver::Session;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(recording) = duet_frontend::csv::read("fuzz.csv", data, &Default::default()) else {
        return;
    };
    let session = Session::new("fuzz.csv");
    let sampled = match session.condition(&recording) {
        Ok(sampled) => sampled,
        Err(error) => {
            assert_ne!(error.code, duet_ir::Code::Internal, "{error}");
            return;
        }
    };
    let scene = session.detect(&sampled).expect("valid scene graphs");
    let actions = session.actions(&sampled, &scene);
    if let Err(error) = session.plan(&actions.coordination, &scene, &sampled) {
        assert_ne!(error.code, duet_ir::Code::Internal, "{error}");
    }
});
