//! Fuzzes the task DSL: any text parses and checks to a plan or to diagnostics, and formats
//! and prints without a panic; a program that checks prints back to the same plan.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(formatted) = duet_dsl::format("fuzz.duet", text) {
        // Formatting is a fixpoint.
        assert_eq!(duet_dsl::format("fuzz.duet", &formatted).ok(), Some(formatted));
    }
    match duet_dsl::check("fuzz.duet", text, &mut duet_dsl::NoImports) {
        Ok(checked) => {
            let printed = duet_dsl::print(checked.plan());
            let again = duet_dsl::check("printed.duet", &printed, &mut duet_dsl::NoImports)
                .map(|checked| checked.into_plan());
            assert_eq!(again.ok().as_ref(), Some(checked.plan()));
        }
        Err(report) => {
            let _ = report.render();
        }
    }
});
