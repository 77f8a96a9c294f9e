//! Fuzzes the task DSL: any text parses and checks to a plan or to diagnostics, and formats
//! and prints without a panic; a program that checks prints back to the same plan, and so
//! does its plan folded back into calls.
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
            // Folded back into the prelude's calls (as an XML import is), it prints as a
            // program of the same plan, its stale default names renumbered.
            let folded = duet_dsl::fold(checked.plan().clone(), duet_dsl::Library::prelude());
            let expanded = duet_dsl::expand(folded.clone()).expect("a folded plan expands");
            let printed = duet_dsl::print(&folded);
            let again = duet_dsl::check("folded.duet", &printed, &mut duet_dsl::NoImports)
                .map(|checked| checked.into_plan());
            assert_eq!(again.ok(), Some(expanded));
        }
        Err(report) => {
            let _ = report.render();
        }
    }
});
