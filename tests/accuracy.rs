//! The accuracy bars of interaction detection, held on synthetic demonstrations with exact
//! ground truth (`duet-eval`, the same code that prints the book's tables).
//!
//! - HO per frame (the right object, unity, or none) ≥ 98 % with mocap noise and ≥ 95 % with
//!   markerless noise, ignoring ±0.25 s around truth transitions; every scenario of the
//!   extended set (standard and learnt from real takes) × mirror × 30/60/120 Hz, two seeds.
//! - Coordination: mode sequences ≥ 97 % / ≥ 95 %, frame-wise modes ≥ 99 % / ≥ 98 %.
//! - Grasp and release times within 0.1 s / 0.2 s of the truth in ≥ 95 % of events, median
//!   signed error within ±0.03 s.
//! - Placements onto tracked objects found ≥ 95 %, and at most one spurious object–object
//!   interaction per demonstration.
//! - The tray and the two items on it are one unity while carried.
//! - No edge across a long gap in the data; a short occlusion does not end a grasp.

// A test that cannot generate its demonstration should stop right there.
#![allow(clippy::expect_used)]

use duet_eval::{
    Case, SceneScore, predicted_object, run_case, score_scene, sweep, sweep_extended, truth_object,
};
use duet_ir::{InteractionKind, Node, Side};
use duet_passes::{AnalysisParams, ConditioningParams, condition, detect_interactions};
use duet_synth::Noise;
use duet_synth::truth::Side as TruthSide;

#[test]
fn interaction_detection_meets_its_bars() {
    let params = AnalysisParams::default();
    let mut totals = [SceneScore::default(), SceneScore::default()];
    let mut worst_spurious = (0, String::new());
    for case in sweep_extended(&[1, 2]) {
        let analysed = run_case(&case, &params).expect("generates");
        let score = score_scene(&analysed);
        if score.spurious_placements > worst_spurious.0 {
            worst_spurious = (score.spurious_placements, case.label());
        }
        let slot = usize::from(case.noise == Noise::Markerless);
        totals[slot].add(&score);
    }
    let [mocap, markerless] = totals;
    assert!(
        mocap.ho_accuracy() >= 0.98,
        "HO per frame with mocap noise: {:.4}",
        mocap.ho_accuracy()
    );
    assert!(
        markerless.ho_accuracy() >= 0.95,
        "HO per frame with markerless noise: {:.4}",
        markerless.ho_accuracy()
    );
    assert!(
        mocap.placement_recall() >= 0.95,
        "placements found (mocap): {:.4}",
        mocap.placement_recall()
    );
    assert!(
        markerless.placement_recall() >= 0.95,
        "placements found (markerless): {:.4}",
        markerless.placement_recall()
    );
    assert!(
        worst_spurious.0 <= 1,
        "{} spurious object–object interactions in {}",
        worst_spurious.0,
        worst_spurious.1
    );
}

#[test]
fn the_tray_and_its_items_are_one_unity_while_carried() {
    for noise in [Noise::Mocap, Noise::Markerless] {
        for mirror in [false, true] {
            let case = Case {
                scenario: "tray",
                noise,
                rate_hz: 60.0,
                mirror,
                seed: 3,
            };
            let analysed = run_case(&case, &AnalysisParams::default()).expect("generates");
            let truth = analysed.demo.truth();
            let (side, truth_side) = if mirror {
                (Side::Left, TruthSide::Left)
            } else {
                (Side::Right, TruthSide::Right)
            };
            let carried: Vec<usize> = (0..analysed.sampled.clock.frames)
                .filter(|&k| {
                    let t = analysed.sampled.clock.time(k);
                    let away = truth
                        .units
                        .iter()
                        .all(|unit| (unit.start - t).abs() > 0.25 && (unit.end - t).abs() > 0.25);
                    away && truth_object(truth, truth_side, t).as_deref() == Some("jug+mug+tray")
                })
                .collect();
            assert!(
                carried.len() > 60,
                "{}: the tray is carried for a while",
                case.label()
            );
            let as_unity = carried
                .iter()
                .filter(|&&k| {
                    predicted_object(&analysed.graphs, &analysed.sampled, side, k).as_deref()
                        == Some("jug+mug+tray")
                })
                .count();
            assert!(
                as_unity as f64 >= 0.95 * carried.len() as f64,
                "{}: one unity in {as_unity} of {} frames",
                case.label(),
                carried.len()
            );
        }
    }
}

/// pan_cover, mocap, 60 Hz: the left hand carries the pan to the cooker and holds it there.
/// Returns the left hand's grasps of the pan when `gap_s` seconds of the pan's samples are
/// removed, starting `offset_s` after the grasp, with the hole and the rate.
fn pan_grasp_with_gap(offset_s: f64, gap_s: f64) -> (Vec<(usize, usize)>, (f64, f64), f64) {
    let case = Case {
        scenario: "pan_cover",
        noise: Noise::Mocap,
        rate_hz: 60.0,
        mirror: false,
        seed: 1,
    };
    let demo = duet_synth::generate(&case.params()).expect("generates");
    let truth = demo.truth();
    let grasp = truth
        .events
        .iter()
        .find(|e| e.kind == "grasp" && e.object == "pan")
        .expect("pan grasp")
        .time;
    let hole = (grasp + offset_s, grasp + offset_s + gap_s);
    let mut recording = demo.recording();
    let pan = recording.entity_named("pan").expect("pan").index();
    let track = &mut recording.tracks[pan];
    let keep: Vec<bool> = track
        .times
        .iter()
        .map(|&t| t < hole.0 || t > hole.1)
        .collect();
    let mut index = 0;
    track.times.retain(|_| {
        index += 1;
        keep[index - 1]
    });
    index = 0;
    track.poses.retain(|_| {
        index += 1;
        keep[index - 1]
    });
    let sampled = condition(&recording, &ConditioningParams::default()).expect("one clock");
    let graphs = detect_interactions(&sampled, &AnalysisParams::default());
    let pan_node = Node::Object(duet_ir::EntityId(pan as u32));
    let grasps = graphs
        .interactions
        .iter()
        .filter(|i| {
            i.kind
                == InteractionKind::HandObject {
                    hand: Side::Left,
                    object: pan_node,
                }
        })
        .map(|i| (i.start, i.end))
        .collect();
    (grasps, hole, sampled.clock.rate_hz)
}

#[test]
fn a_short_occlusion_does_not_end_a_grasp() {
    // Mid-carry.
    let (grasps, hole, rate) = pan_grasp_with_gap(0.8, 0.3);
    let covering = grasps
        .iter()
        .filter(|(start, end)| (*start as f64) < hole.0 * rate && (*end as f64) > hole.1 * rate)
        .count();
    assert_eq!(
        covering, 1,
        "one grasp spans the 0.3 s occlusion: {grasps:?}"
    );
}

#[test]
fn no_edge_is_invented_across_a_long_gap() {
    // While the pan is held still on the cooker, after the carry.
    let (grasps, hole, rate) = pan_grasp_with_gap(3.0, 1.5);
    // Frames deep inside the gap (beyond the occlusion bridge of 0.5 s) have no pan edge.
    let inside = ((hole.0 + 0.55) * rate) as usize..((hole.1 - 0.55) * rate) as usize;
    assert!(!inside.is_empty());
    for (start, end) in &grasps {
        assert!(
            *end <= inside.start || *start >= inside.end,
            "a grasp {start}..{end} covers the gap {inside:?}"
        );
    }
    assert!(
        grasps
            .iter()
            .any(|(start, end)| (*start as f64) < hole.0 * rate
                && (*end as f64) >= hole.0 * rate - 1.0),
        "the grasp before the gap is still found, up to the gap: {grasps:?}, gap {hole:?}"
    );
}

/// Coordination, on the extended set (the standard scenarios and the situations learnt from
/// real takes: still holds, in-hand motion, long handovers, cut takes): the collapsed mode
/// sequence matches the truth in ≥ 97 % of mocap and ≥ 95 % of markerless demonstrations,
/// frame-wise modes are ≥ 99 % and ≥ 98 % right, and every sequential unit found has the
/// right dominant and reference object.
#[test]
fn coordination_meets_its_bars() {
    let params = AnalysisParams::default();
    let (mut sequences, mut demos) = ([0usize; 2], [0usize; 2]);
    let (mut frames_right, mut frames) = ([0.0f64; 2], [0usize; 2]);
    let (mut found, mut agreed) = (0, 0);
    for case in sweep_extended(&[1, 2]) {
        let analysed = run_case(&case, &params).expect("generates");
        let score = duet_eval::score_coordination(&analysed);
        let slot = usize::from(case.noise == Noise::Markerless);
        demos[slot] += 1;
        sequences[slot] += usize::from(score.sequence_match);
        frames[slot] += score.frames_scored;
        frames_right[slot] += score.frame_accuracy.unwrap_or(0.0) * score.frames_scored as f64;
        found += score.roles.found;
        agreed += score.roles.agreed;
    }
    let sequence_rate = |slot: usize| sequences[slot] as f64 / demos[slot] as f64;
    let frame_rate = |slot: usize| frames_right[slot] / frames[slot] as f64;
    assert!(
        sequence_rate(0) >= 0.97,
        "mocap mode sequences right: {:.4}",
        sequence_rate(0)
    );
    assert!(
        sequence_rate(1) >= 0.95,
        "markerless mode sequences right: {:.4}",
        sequence_rate(1)
    );
    assert!(
        frame_rate(0) >= 0.99,
        "mocap frame-wise modes: {:.4}",
        frame_rate(0)
    );
    assert!(
        frame_rate(1) >= 0.98,
        "markerless frame-wise modes: {:.4}",
        frame_rate(1)
    );
    assert!(
        found > 0 && agreed == found,
        "dominant and reference right in {agreed} of {found} sequential units"
    );
}

/// Grasp and release times, on the extended set: for every true grasp and release, the
/// nearest predicted one of its kind, hand and object is within 0.1 s (mocap) or 0.2 s
/// (markerless) in ≥ 95 % of events, and the median signed error of each kind is within
/// ±0.03 s (grasps neither early at the approach nor releases late at the retreat).
#[test]
fn grasp_and_release_times_meet_their_bars() {
    let params = AnalysisParams::default();
    // (noise, kind) → the timings of the whole set.
    let mut timings: Vec<((Noise, String), Vec<duet_synth::score::TimingMatch>)> = Vec::new();
    for case in sweep_extended(&[1, 2]) {
        let analysed = run_case(&case, &params).expect("generates");
        for timing in duet_eval::score_event_timing(&analysed) {
            let key = (case.noise, timing.kind.clone());
            match timings.iter_mut().find(|(k, _)| *k == key) {
                Some((_, list)) => list.push(timing),
                None => timings.push((key, vec![timing])),
            }
        }
    }
    assert_eq!(timings.len(), 4, "grasps and releases at both noise levels");
    for ((noise, kind), list) in &timings {
        let tolerance = duet_synth::score::timing_tolerance(*noise);
        let summary = duet_synth::score::TimingSummary::of(list, tolerance);
        let label = format!("{} {kind}s", noise.as_str());
        assert_eq!(
            summary.found, summary.events,
            "{label}: every event predicted"
        );
        assert!(
            summary.within as f64 >= 0.95 * summary.events as f64,
            "{label}: {} of {} within {tolerance} s",
            summary.within,
            summary.events
        );
        let median = summary.median_s.expect("events were found");
        assert!(median.abs() <= 0.03, "{label}: median error {median:+.3} s");
    }
}

/// Learned motion patterns (pour, stir, wipe): ≥ 95 % of the truth's found with the right
/// hand, object and object acted on, and at most one spurious pattern in a hundred
/// demonstrations; every scenario × mirror × noise × 30/60/120 Hz, two seeds.
#[test]
fn motion_patterns_meet_their_bars() {
    let params = AnalysisParams::default();
    let pattern_params = duet_passes::PatternParams::default();
    let (mut truth, mut found, mut spurious, mut demos) = (0, 0, 0, 0);
    let mut scenarios_with_patterns: Vec<&str> = Vec::new();
    for case in sweep(&[1, 2]) {
        let analysed = run_case(&case, &params).expect("generates");
        let score = duet_eval::score_patterns(&analysed, &pattern_params);
        if score.truth > 0 && !scenarios_with_patterns.contains(&case.scenario) {
            scenarios_with_patterns.push(case.scenario);
        }
        truth += score.truth;
        found += score.found;
        spurious += score.spurious;
        demos += 1;
    }
    scenarios_with_patterns.sort_unstable();
    assert_eq!(scenarios_with_patterns, ["pour", "stir", "wipe"]);
    assert!(
        found as f64 >= 0.95 * truth as f64,
        "patterns found: {found} of {truth}"
    );
    assert!(
        spurious * 100 <= demos,
        "{spurious} spurious patterns in {demos} demonstrations"
    );
}

/// Sequential variant (b): the cup the bottle pours into is mostly still being lifted while
/// the bottle comes, so the dominant arm must track it; the pan the cover goes onto, the joint
/// the profile is assembled onto and the cup stirred in stand still.
#[test]
fn a_moving_reference_is_told_from_a_still_one() {
    let params = AnalysisParams::default();
    for scenario in ["pour", "pan_cover", "assembly", "stir"] {
        let (mut units, mut moving) = (0, 0);
        for case in sweep(&[1, 2])
            .into_iter()
            .filter(|case| case.scenario == scenario && case.rate_hz == 60.0)
        {
            let analysed = run_case(&case, &params).expect("generates");
            let coordination = duet_passes::infer_coordination(
                &analysed.sampled,
                &analysed.graphs,
                &duet_passes::CoordinationParams::default(),
            );
            for unit in &coordination.units {
                if unit.mode == duet_ir::Mode::Sequential {
                    units += 1;
                    moving += usize::from(unit.reference_moves);
                }
            }
        }
        assert!(units > 0, "{scenario}: no sequential unit");
        if scenario == "pour" {
            assert!(
                moving * 2 >= units,
                "{scenario}: {moving} of {units} moving"
            );
        } else {
            assert_eq!(moving, 0, "{scenario}: {moving} of {units} moving");
        }
    }
}
