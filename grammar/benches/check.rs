//! Speed of parsing and checking a long program: a generated plan of 10 000 lines (1 000 pick
//! and place units, each reaching, grasping, carrying and releasing, a subtree per unit) must
//! parse and check in well under a second; its expanded plan (as an XML import reads it) folds
//! back into its calls and prints in about as long.
//!
//! `cargo bench -p duet-dsl --bench check`

// A benchmark whose input does not check has nothing to measure.
#![allow(clippy::expect_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};

/// A program of about `lines` lines.
fn program(lines: usize) -> String {
    let units = lines / 10;
    let mut text = String::from("// Generated: pick and place, again and again.\ntree Main {\n");
    for unit in 0..units {
        text.push_str(&format!("    run Unit{unit}_one_arm\n"));
    }
    text.push_str("}\n");
    for unit in 0..units {
        let arm = if unit % 2 == 0 { "arm_x" } else { "arm_y" };
        text.push_str(&format!(
            "\ntree Unit{unit}_one_arm = one_arm {arm} {{\n    reach(object: cup{unit}, pose: {{cup{unit}_pose}}, offset: (0, 0, 80) mm rpy(180, 0, 90) deg)\n    Grasp(object: cup{unit}, force_n: 15 N)\n    // Carry it to the table.\n    reach(object: table, pose: {{table_pose}}, offset: (10, -5, 120) mm)\n    retry 3 {{\n        ObjectAt(object: cup{unit}, reference: table, relative: (0, 0, 40) mm)\n    }}\n    Release(object: cup{unit})\n}}\n"
        ));
    }
    text
}

fn check(c: &mut Criterion) {
    let text = program(10_000);
    let lines = text.lines().count();
    assert!(lines >= 10_000, "{lines} lines");
    duet_dsl::check("bench.duet", &text, &mut duet_dsl::NoImports).expect("the program checks");
    let mut group = c.benchmark_group("dsl");
    group.sample_size(10);
    group.bench_function(format!("parse_check_{lines}_lines"), |b| {
        b.iter(|| duet_dsl::check("bench.duet", black_box(&text), &mut duet_dsl::NoImports))
    });
    group.bench_function(format!("format_{lines}_lines"), |b| {
        b.iter(|| duet_dsl::format("bench.duet", black_box(&text)))
    });
    // The same plan read back from its XML: every call expanded, folded back into calls and
    // printed (`duet compile plan.xml --emit dsl`, after the import).
    let checked = duet_dsl::check("bench.duet", &text, &mut duet_dsl::NoImports).expect("checks");
    let expanded = checked.plan().clone();
    let folded = duet_dsl::fold(expanded.clone(), duet_dsl::Library::prelude());
    assert_eq!(&folded, checked.plan_with_calls(), "every call folds back");
    group.bench_function(format!("fold_print_{lines}_lines"), |b| {
        b.iter(|| {
            let folded = duet_dsl::fold(black_box(expanded.clone()), duet_dsl::Library::prelude());
            duet_dsl::print(&folded)
        })
    });
    group.finish();
}

criterion_group!(benches, check);
criterion_main!(benches);
