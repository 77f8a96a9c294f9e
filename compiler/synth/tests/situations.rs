//! The situations of the extended set (`scenarios::EXTENDED`), measured on the motion they
//! generate: a still hold is still but for tremor, in-hand motion has its stated amplitude and
//! frequency, a hand resting beside an object is near it without holding it, a long handover
//! overlaps by 1–2 s, a cut take's truth has its hold open at the start or the end, and the
//! wrists hold small objects 15–20 cm from their centres.

// Helpers of this test crate panic on failure, like the tests themselves.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use duet_synth::geometry::Pose;
use duet_synth::scenarios::EXTENDED;
use duet_synth::truth::{Event, Mode, Side, Truth};
use duet_synth::{Demo, Noise, Params, generate};

const RATE: f64 = 120.0;
const SEEDS: [u64; 4] = [1, 2, 3, 4];
/// Peak displacement of a trembling hand (three sinusoids of at most 0.5 mm per axis), with
/// a little room: what "still but for tremor" allows.
const TREMOR_M: f64 = 3e-3;

fn demo(scenario: &str, seed: u64, mirror: bool) -> Demo {
    generate(&Params {
        scenario: scenario.into(),
        seed,
        noise: Noise::None,
        rate_hz: RATE,
        mirror,
        bench: None,
    })
    .unwrap()
}

fn entity(demo: &Demo, name: &str) -> usize {
    demo.names().iter().position(|n| n == name).unwrap()
}

fn hand_entity(side: Side) -> usize {
    match side {
        Side::Right => 0,
        Side::Left => 1,
    }
}

/// Every frame's true poses (no sensor noise), with its time.
fn poses(demo: &Demo) -> Vec<(f64, Vec<Pose>)> {
    demo.frames()
        .map(|frame| (frame.time, frame.poses.into_iter().flatten().collect()))
        .collect()
}

fn event<'a>(truth: &'a Truth, kind: &str, object: &str, hand: Side) -> &'a Event {
    truth
        .events
        .iter()
        .find(|e| e.kind == kind && e.object == object && e.hand == Some(hand))
        .unwrap_or_else(|| panic!("no {kind} of {object} by the {} hand", hand.as_str()))
}

/// The 2 s stretch inside `[from, to]` in which `entity` moves least: its start and the
/// largest distance of a position from the stretch's mean.
fn stillest(frames: &[(f64, Vec<Pose>)], entity: usize, from: f64, to: f64) -> (f64, f64) {
    let inside: Vec<&(f64, Vec<Pose>)> = frames
        .iter()
        .filter(|(t, _)| *t >= from && *t <= to)
        .collect();
    let window = (2.0 * RATE) as usize;
    assert!(inside.len() > window, "a hold shorter than 2 s");
    let mut best = (f64::NAN, f64::INFINITY);
    for start in 0..inside.len() - window {
        let points: Vec<_> = inside[start..start + window]
            .iter()
            .map(|(_, poses)| poses[entity].translation.vector)
            .collect();
        let mean = points.iter().sum::<nalgebra::Vector3<f64>>() / points.len() as f64;
        let spread = points.iter().map(|p| (p - mean).norm()).fold(0.0, f64::max);
        if spread < best.1 {
            best = (inside[start].0, spread);
        }
    }
    best
}

fn height_at(frames: &[(f64, Vec<Pose>)], entity: usize, t: f64) -> f64 {
    let (_, poses) = frames
        .iter()
        .min_by(|a, b| (a.0 - t).abs().total_cmp(&(b.0 - t).abs()))
        .unwrap();
    poses[entity].translation.z
}

#[test]
fn a_still_hold_keeps_the_cup_still_at_chest_height_but_for_tremor() {
    for seed in SEEDS {
        let demo = demo("still_hold", seed, false);
        let truth = demo.truth();
        let frames = poses(&demo);
        let cup = entity(&demo, "cup");
        let grasp = event(truth, "grasp", "cup", Side::Right).time;
        let release = event(truth, "release", "cup", Side::Right).time;
        let (start, spread) = stillest(&frames, cup, grasp, release);
        assert!(
            spread <= TREMOR_M,
            "seed {seed}: the cup moves {spread} m in its stillest 2 s"
        );
        // Tremor, not a frozen pose.
        assert!(spread > 2e-4, "seed {seed}: the cup does not tremble");
        let (_, hand_spread) = stillest(&frames, 0, start, start + 2.0 + 1.0 / RATE);
        assert!(hand_spread <= TREMOR_M, "seed {seed}: the hand moves");
        let resting = truth.final_poses["cup"][2];
        let lifted = height_at(&frames, cup, start + 1.0) - resting;
        assert!(
            (0.2..0.4).contains(&lifted),
            "seed {seed}: held {lifted} m above its resting height"
        );
    }
}

#[test]
fn in_hand_motion_has_its_amplitude_and_frequency() {
    for seed in SEEDS {
        let demo = demo("in_hand", seed, false);
        let frames = poses(&demo);
        let motions = demo.in_hand();
        assert_eq!(motions.len(), 1, "seed {seed}");
        let motion = &motions[0];
        assert_eq!(motion.hand, Side::Right);
        assert_eq!(motion.entity, entity(&demo, "mug"));
        let within: Vec<(f64, Pose)> = frames
            .iter()
            .filter(|(t, _)| *t >= motion.start && *t <= motion.end)
            .map(|(t, poses)| (*t, poses[0].inverse() * poses[motion.entity]))
            .collect();
        let offset_at = |t: f64| {
            let poses = demo.true_poses(t);
            poses[0].inverse() * poses[motion.entity]
        };
        let base = offset_at(motion.start);
        let shifts: Vec<nalgebra::Vector3<f64>> = within
            .iter()
            .map(|(_, offset)| offset.translation.vector - base.translation.vector)
            .collect();
        let peak_shift = shifts.iter().map(|s| s.norm()).fold(0.0, f64::max);
        let peak_turn = within
            .iter()
            .map(|(_, offset)| offset.rotation.angle_to(&base.rotation))
            .fold(0.0, f64::max);
        assert!(
            (0.0099..=0.0251).contains(&peak_shift),
            "seed {seed}: the mug shifts {peak_shift} m in the hand"
        );
        assert!(
            (7.9..=20.1).contains(&peak_turn.to_degrees()),
            "seed {seed}: the mug turns {}° in the hand",
            peak_turn.to_degrees()
        );
        // The shift goes back and forth along one direction: its zero crossings are half
        // periods apart.
        let direction = shifts
            .iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap()
            .normalize();
        let along: Vec<f64> = shifts.iter().map(|s| s.dot(&direction)).collect();
        let mut crossings = Vec::new();
        for k in 1..along.len() {
            let (a, b) = (along[k - 1], along[k]);
            if a.abs() > 1e-9 && b.abs() > 1e-9 && a.signum() != b.signum() {
                let (ta, tb) = (within[k - 1].0, within[k].0);
                crossings.push(ta + (tb - ta) * a / (a - b));
            }
        }
        assert!(crossings.len() >= 2, "seed {seed}: {crossings:?}");
        let span = crossings[crossings.len() - 1] - crossings[0];
        let frequency = (crossings.len() - 1) as f64 / (2.0 * span);
        assert!(
            (0.39..=1.21).contains(&frequency),
            "seed {seed}: the mug wanders at {frequency} Hz"
        );
        assert!(
            (frequency - motion.frequency_hz).abs() < 0.02,
            "seed {seed}: measured {frequency} Hz, drawn {} Hz",
            motion.frequency_hz
        );
        // The wrist meanwhile stays put (tremor only): the object moves faster than it.
        let (_, wrist_spread) = stillest(&frames, 0, motion.start, motion.end);
        assert!(wrist_spread <= TREMOR_M, "seed {seed}: the wrist moves");
        // Afterwards the grasp is the same again.
        let last = offset_at(motion.end);
        assert!((last.translation.vector - base.translation.vector).norm() < 1e-9);
        assert!(last.rotation.angle_to(&base.rotation) < 1e-9);
    }
}

#[test]
fn two_hands_hold_the_box_still_in_the_air() {
    for seed in SEEDS {
        let demo = demo("two_hand_still", seed, false);
        let truth = demo.truth();
        let frames = poses(&demo);
        let the_box = entity(&demo, "box");
        let together = truth
            .units
            .iter()
            .find(|unit| unit.mode == Mode::Synchronous)
            .unwrap();
        let (start, spread) = stillest(&frames, the_box, together.start, together.end);
        assert!(spread <= TREMOR_M, "seed {seed}: the box moves {spread} m");
        let lifted = height_at(&frames, the_box, start + 1.0) - (truth.final_poses["box"][2]);
        // It ends on the 4 cm workstation; in the air it is well above that.
        assert!(lifted > 0.12, "seed {seed}: {lifted} m up");
        for hand in [0, 1] {
            let (_, hand_spread) = stillest(&frames, hand, start, start + 2.0 + 1.0 / RATE);
            assert!(hand_spread <= TREMOR_M, "seed {seed}: hand {hand} moves");
        }
    }
}

#[test]
fn a_hand_rests_beside_the_cup_without_holding_it() {
    for seed in SEEDS {
        let demo = demo("rest_beside", seed, false);
        let truth = demo.truth();
        let frames = poses(&demo);
        let cup = entity(&demo, "cup");
        let rests = demo.rests_beside();
        assert_eq!(rests.len(), 1, "seed {seed}");
        let rest = &rests[0];
        assert_eq!((rest.hand, rest.entity), (Side::Right, cup));
        assert!(rest.end - rest.start > 2.0, "seed {seed}: {rest:?}");
        let still = frames[0].1[cup];
        for (t, poses) in frames
            .iter()
            .filter(|(t, _)| *t >= rest.start && *t <= rest.end)
        {
            let d = (poses[0].translation.vector - poses[cup].translation.vector).norm();
            assert!(
                (0.148..=0.202).contains(&d),
                "seed {seed} at {t}: the hand is {d} m from the cup"
            );
            assert_eq!(poses[cup], still, "seed {seed}: the cup moves at {t}");
            let unit = truth
                .units
                .iter()
                .find(|unit| unit.start <= *t && *t < unit.end)
                .unwrap();
            assert_eq!(unit.right, None, "seed {seed} at {t}: {unit:?}");
        }
        // Meanwhile the other hand moves the bottle; afterwards this hand takes the cup.
        let bottle = event(truth, "grasp", "bottle", Side::Left).time;
        assert!(rest.start < bottle, "seed {seed}");
        assert!(event(truth, "grasp", "cup", Side::Right).time > rest.end);
    }
}

#[test]
fn a_long_handover_has_both_hands_hold_for_one_to_two_seconds() {
    for seed in SEEDS {
        for mirror in [false, true] {
            let demo = demo("long_handover", seed, mirror);
            let truth = demo.truth();
            let (giver, taker) = if mirror {
                (Side::Left, Side::Right)
            } else {
                (Side::Right, Side::Left)
            };
            let taken = event(truth, "grasp", "mug", taker).time;
            let let_go = event(truth, "release", "mug", giver).time;
            let overlap = let_go - taken;
            assert!(
                (1.0..=2.0).contains(&overlap),
                "seed {seed}: both hold for {overlap} s"
            );
            let shared = truth
                .units
                .iter()
                .find(|unit| unit.mode == Mode::Synchronous)
                .unwrap();
            assert_eq!((shared.start, shared.end), (taken, let_go));
        }
    }
}

#[test]
fn a_take_cut_at_its_start_has_a_hold_open_at_t_0() {
    for seed in SEEDS {
        let demo = demo("cut_start", seed, false);
        let truth = demo.truth();
        let first = &truth.units[0];
        assert_eq!(
            (first.start, first.mode, first.right.as_deref()),
            (0.0, Mode::OneArm, Some("cup")),
            "seed {seed}"
        );
        assert_eq!(event(truth, "grasp", "cup", Side::Right).time, 0.0);
        // The first frames are mid-carry: the cup is off the table and moving.
        let frames = poses(&demo);
        let cup = entity(&demo, "cup");
        let (a, b) = (&frames[0].1[cup], &frames[1].1[cup]);
        let speed = (b.translation.vector - a.translation.vector).norm() * RATE;
        assert!(speed > 0.05, "seed {seed}: the cup moves at {speed} m/s");
        let resting = truth.final_poses["plate"][2];
        assert!(a.translation.z > resting + 0.03, "seed {seed}");
        let holds = demo.holds();
        assert!(
            holds
                .iter()
                .any(|hold| hold.start == 0.0 && hold.entity == cup)
        );
    }
}

#[test]
fn a_take_cut_at_its_end_has_a_hold_open_at_the_end() {
    for seed in SEEDS {
        let demo = demo("cut_end", seed, false);
        let truth = demo.truth();
        let last = truth.units.last().unwrap();
        assert_eq!(
            (last.mode, last.left.as_deref()),
            (Mode::OneArm, Some("bottle")),
            "seed {seed}"
        );
        let release = event(truth, "release", "bottle", Side::Left).time;
        assert_eq!(release, last.end, "seed {seed}");
        assert!((release - demo.duration()).abs() < 1e-4);
        assert!(
            !truth
                .events
                .iter()
                .any(|e| e.object == "bottle" && e.kind == "place"),
            "seed {seed}: the bottle is put down after the end"
        );
        let frames = poses(&demo);
        let bottle = entity(&demo, "bottle");
        let n = frames.len();
        let (a, b) = (&frames[n - 2].1[bottle], &frames[n - 1].1[bottle]);
        let speed = (b.translation.vector - a.translation.vector).norm() * RATE;
        assert!(speed > 0.05, "seed {seed}: the bottle moves at {speed} m/s");
    }
}

#[test]
fn the_wrists_hold_objects_as_far_from_their_centres_as_in_the_real_takes() {
    for info in &EXTENDED {
        for seed in SEEDS {
            let demo = demo(info.name, seed, false);
            let frames = poses(&demo);
            for grasp in demo.truth().events.iter().filter(|e| e.kind == "grasp") {
                let (_, poses) = frames
                    .iter()
                    .find(|(t, _)| *t >= grasp.time - 1e-9)
                    .unwrap();
                let hand = poses[hand_entity(grasp.hand.unwrap())].translation.vector;
                let object = poses[entity(&demo, &grasp.object)].translation.vector;
                let d = (hand - object).norm();
                // Wobble of ±4 mm per axis around the site.
                let expected = if grasp.object == "box" {
                    0.29..=0.31
                } else {
                    0.14..=0.21
                };
                assert!(
                    expected.contains(&d),
                    "{} seed {seed}: the wrist grasps {} {d} m from its centre",
                    info.name,
                    grasp.object
                );
            }
        }
    }
}

#[test]
fn the_extended_set_is_deterministic_for_a_seed() {
    for info in &EXTENDED {
        let params = Params {
            scenario: info.name.into(),
            seed: 7,
            noise: Noise::Markerless,
            rate_hz: 60.0,
            mirror: false,
            bench: None,
        };
        let a = generate(&params).unwrap();
        let b = generate(&params).unwrap();
        assert_eq!(a.truth().to_json(), b.truth().to_json(), "{}", info.name);
        assert!(a.frames().eq(b.frames()), "{}", info.name);
    }
}
