//! The label-free bars on real recordings (`../shared/real/manipnet/`, read from the BVH
//! folders as they are; `duet_eval::real`): at every frame an object is supported, held or
//! falling, so an object off the table must be held by some hand.
//!
//! - An object above its resting height (its lowest height in the take, plus 2 cm: the
//!   README's check, independent of the analysis's own supports) has a holder for at least
//!   98 % of that time.
//! - The analysis's own diagnostic (the airborne stretches that the timeline, the warnings and
//!   the report show) leaves at most 2 % of the airborne time unheld.
//! - No hold shorter than 0.3 s appears inside a longer hold of the same object: a still
//!   two-hand hold does not flicker.
//!
//! Skips with a message where `../shared/real` is absent; fails under `CI=true`.

mod common;

use common::real_data;
use duet_eval::real::{DiskFolder, score_real_take};
use duet_passes::AnalysisParams;

#[test]
fn objects_off_the_table_are_held_in_every_manipnet_take() {
    let Some(manipnet) = real_data("manipnet") else {
        return;
    };
    let mut report = Vec::new();
    let mut failed = false;
    for take in ["cup1", "mug1", "teapot2"] {
        let scores = score_real_take(&DiskFolder(manipnet.join(take)), &AnalysisParams::default())
            .unwrap_or_else(|error| panic!("{take}: {error}"));
        assert_eq!(scores.len(), 1, "{take}: one object");
        for score in scores {
            report.push(format!(
                "{take}: {} above the table {:.1} s, {:.1} % of it unheld; in the air (analysis) {:.1} s, {:.1} % unheld; short holds inside longer ones: {:?}",
                score.object,
                score.off_table_s,
                100.0 * score.off_table_unheld(),
                score.airborne_s,
                100.0 * score.airborne_unheld(),
                score.flickers
            ));
            assert!(score.off_table_s > 5.0, "{take}: the object is lifted");
            failed |= score.off_table_unheld() > 0.02
                || score.airborne_unheld() > 0.02
                || !score.flickers.is_empty();
        }
    }
    assert!(!failed, "{}", report.join("\n"));
    eprintln!("{}", report.join("\n"));
}
