//! The generator's guarantees: determinism, truth that tiles the recording and follows the
//! script, exact rigid grasps, objects that end on their targets, mirrored variants, clear
//! errors, and physically plausible motion.

// Helpers of this test crate panic on failure, like the tests themselves.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use duet_synth::geometry::{Pose, components, mirror};
use duet_synth::scenarios;
use duet_synth::truth::{Mode, Side, collapsed};
use duet_synth::{Noise, Params, SynthError, generate};

fn params(scenario: &str, seed: u64, noise: Noise, rate_hz: f64, mirror: bool) -> Params {
    Params {
        scenario: scenario.into(),
        seed,
        noise,
        rate_hz,
        mirror,
        bench: None,
    }
}

fn close(a: &Pose, b: &Pose, tolerance: f64) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= tolerance
        && a.rotation.angle_to(&b.rotation) <= tolerance
}

#[test]
fn the_generator_is_deterministic_for_a_seed() {
    let p = params("pan_cover", 1, Noise::None, 60.0, false);
    let a = generate(&p).unwrap();
    let b = generate(&p).unwrap();
    assert_eq!(a.truth().to_json(), b.truth().to_json());
    let noisy = params("pan_cover", 1, Noise::Markerless, 60.0, false);
    let fa: Vec<_> = generate(&noisy).unwrap().frames().collect();
    let fb: Vec<_> = generate(&noisy).unwrap().frames().collect();
    assert_eq!(fa, fb);
    insta::assert_snapshot!("pan_cover_seed_1_none_60hz_truth", a.truth().to_json());
}

#[test]
fn other_seeds_give_other_demonstrations() {
    let a = generate(&params("cups", 1, Noise::None, 60.0, false)).unwrap();
    let b = generate(&params("cups", 2, Noise::None, 60.0, false)).unwrap();
    assert_ne!(a.truth().events, b.truth().events);
}

#[test]
fn truth_tiles_every_recording_and_follows_the_script() {
    for scenario in scenarios::all() {
        for mirrored in [false, true] {
            let mut reference: Option<Vec<duet_synth::truth::Unit>> = None;
            for noise in Noise::ALL {
                for rate in [30.0, 60.0, 120.0] {
                    let demo = generate(&params(scenario.name, 3, noise, rate, mirrored)).unwrap();
                    let truth = demo.truth();
                    let what = format!(
                        "{} mirror={mirrored} {} {rate} Hz",
                        scenario.name,
                        noise.as_str()
                    );
                    let units = &truth.units;
                    assert_eq!(units[0].start, 0.0, "{what}");
                    let end = units.last().unwrap().end;
                    assert!(
                        (end - demo.duration()).abs() < 1e-4,
                        "{what}: ends at {end}"
                    );
                    for unit in units {
                        assert!(unit.start < unit.end, "{what}: empty unit {unit:?}");
                        assert_eq!(
                            unit.mode == Mode::Sequential,
                            unit.dominant.is_some() && unit.reference.is_some(),
                            "{what}: {unit:?}"
                        );
                    }
                    for pair in units.windows(2) {
                        assert_eq!(pair[0].end, pair[1].start, "{what}: gap or overlap");
                    }
                    assert_eq!(collapsed(units), scenario.expected, "{what}");
                    assert_eq!(truth.rate_hz, rate);
                    assert_eq!(truth.noise, noise.as_str());
                    // The truth does not depend on noise or rate (only the end does).
                    let body: Vec<_> = units[..units.len() - 1].to_vec();
                    match &reference {
                        None => reference = Some(body),
                        Some(reference) => assert_eq!(reference, &body, "{what}"),
                    }
                    for event in &truth.events {
                        assert!(event.time >= 0.0 && event.time <= end, "{what}: {event:?}");
                    }
                }
            }
        }
    }
}

#[test]
fn mirrored_demonstrations_swap_the_hands_and_reflect_the_geometry() {
    for scenario in scenarios::all() {
        let plain = generate(&params(scenario.name, 5, Noise::None, 30.0, false)).unwrap();
        let mirrored = generate(&params(scenario.name, 5, Noise::None, 30.0, true)).unwrap();
        for (a, b) in plain.truth().units.iter().zip(&mirrored.truth().units) {
            assert_eq!((a.start, a.end, a.mode), (b.start, b.end, b.mode));
            assert_eq!(
                (&a.right, &a.left),
                (&b.left, &b.right),
                "{}",
                scenario.name
            );
            assert_eq!((&a.dominant, &a.reference), (&b.dominant, &b.reference));
        }
        let key = |e: &duet_synth::truth::Event| {
            (
                e.time.to_bits(),
                e.kind.clone(),
                e.object.clone(),
                e.hand.map(|h| h.as_str()),
            )
        };
        let mut swapped: Vec<_> = plain
            .truth()
            .events
            .iter()
            .cloned()
            .map(|mut e| {
                e.hand = e.hand.map(Side::other);
                e
            })
            .collect();
        let mut other = mirrored.truth().events.clone();
        swapped.sort_by_key(key);
        other.sort_by_key(key);
        assert_eq!(swapped, other, "{}", scenario.name);
        let t = plain.duration() / 2.0;
        let left = plain.true_poses(t);
        let right = mirrored.true_poses(t);
        for (entity, pose) in left.iter().enumerate() {
            let swapped = match entity {
                0 => 1,
                1 => 0,
                other => other,
            };
            assert!(
                close(&mirror(pose), &right[swapped], 1e-9),
                "{} entity {entity}",
                scenario.name
            );
        }
    }
}

#[test]
fn a_held_object_follows_its_hand_rigidly() {
    for scenario in scenarios::all() {
        for mirrored in [false, true] {
            let demo = generate(&params(scenario.name, 2, Noise::None, 120.0, mirrored)).unwrap();
            let holds = demo.holds();
            assert!(!holds.is_empty());
            // In-hand motion (the extended set's `in_hand`) is the one time the grasp moves.
            let in_hand = demo.in_hand();
            let mut checked = 0;
            for frame in demo.frames() {
                for hold in &holds {
                    if frame.time < hold.start || frame.time > hold.end {
                        continue;
                    }
                    if in_hand.iter().any(|motion| {
                        motion.entity == hold.entity
                            && motion.start <= frame.time
                            && frame.time <= motion.end
                    }) {
                        continue;
                    }
                    let hand = frame.poses[if hold.hand == Side::Right { 0 } else { 1 }].unwrap();
                    let object = frame.poses[hold.entity].unwrap();
                    assert!(
                        close(&(hand * hold.offset), &object, 1e-9),
                        "{} at {}: {:?} vs {:?}",
                        scenario.name,
                        frame.time,
                        components(&(hand * hold.offset)),
                        components(&object)
                    );
                    checked += 1;
                }
            }
            assert!(checked > 50, "{}: {checked} frames checked", scenario.name);
        }
    }
}

#[test]
fn placed_objects_end_on_their_targets() {
    for scenario in scenarios::all() {
        let demo = generate(&params(scenario.name, 4, Noise::None, 60.0, false)).unwrap();
        let truth = demo.truth();
        let last = demo.frames().last().unwrap();
        // final_poses are the last samples.
        for (entity, name) in demo.names().iter().enumerate().skip(2) {
            let pose = last.poses[entity].unwrap();
            let expected = truth.final_poses[name];
            for (a, b) in components(&pose).iter().zip(expected) {
                assert!((a - b).abs() < 2e-6, "{}: {name}", scenario.name);
            }
        }
        // An object last placed on another stands on top of it.
        let mut last_place = std::collections::BTreeMap::new();
        for event in &truth.events {
            if event.kind == "place" {
                last_place.insert(event.object.clone(), event.on.clone());
            }
            if event.kind == "grasp" {
                last_place.remove(&event.object);
            }
        }
        assert!(!last_place.is_empty(), "{}", scenario.name);
        for (object, on) in last_place {
            let Some(on) = on.filter(|on| on != "table") else {
                continue;
            };
            let top = truth.final_poses[&object];
            let base = truth.final_poses[&on];
            let height = demo.object_size(&object).unwrap()[2] / 2.0
                + demo.object_size(&on).unwrap()[2] / 2.0;
            assert!(
                (top[2] - base[2] - height).abs() < 1e-5,
                "{}: {object} on {on}",
                scenario.name
            );
            let horizontal = ((top[0] - base[0]).powi(2) + (top[1] - base[1]).powi(2)).sqrt();
            assert!(
                horizontal < 0.2,
                "{}: {object} is {horizontal} m off {on}",
                scenario.name
            );
        }
    }
}

#[test]
fn motion_is_smooth_and_objects_at_rest_are_static() {
    for scenario in scenarios::all() {
        let demo = generate(&params(scenario.name, 6, Noise::None, 120.0, false)).unwrap();
        let frames: Vec<_> = demo.frames().collect();
        let dt = 1.0 / 120.0;
        let held: Vec<usize> = demo.holds().iter().map(|h| h.entity).collect();
        for entity in 0..demo.names().len() {
            let mut fastest: f64 = 0.0;
            for pair in frames.windows(2) {
                let a = pair[0].poses[entity].unwrap();
                let b = pair[1].poses[entity].unwrap();
                let speed = (b.translation.vector - a.translation.vector).norm() / dt;
                fastest = fastest.max(speed);
            }
            let name = &demo.names()[entity];
            assert!(
                fastest < 2.0,
                "{}: {name} moves at {fastest:.2} m/s",
                scenario.name
            );
            if entity >= 2 && !held.contains(&entity) && scenario.name != "tray" {
                assert!(
                    fastest < 1e-9,
                    "{}: {name} never held but moves",
                    scenario.name
                );
            }
        }
        // Hands at rest tremble by a millimetre or two, no more (a take cut mid-hold starts
        // with one hand carrying: the other is at rest).
        let resting = if demo
            .holds()
            .iter()
            .any(|h| h.start == 0.0 && h.hand == Side::Right)
        {
            1
        } else {
            0
        };
        let first = frames[0].poses[resting].unwrap().translation.vector;
        let early = frames[..30]
            .iter()
            .map(|f| (f.poses[resting].unwrap().translation.vector - first).norm());
        let wobble = early.fold(0.0, f64::max);
        assert!(
            wobble > 1e-5 && wobble < 4e-3,
            "{}: tremor {wobble}",
            scenario.name
        );
    }
}

#[test]
fn noise_profiles_have_their_sizes() {
    let truth = generate(&params("pan_cover", 8, Noise::None, 60.0, false)).unwrap();
    let clean: Vec<_> = truth.frames().collect();
    for (noise, low, high, drops) in [
        (Noise::Mocap, 0.3e-3, 0.7e-3, false),
        (Noise::Markerless, 6e-3, 10e-3, true),
    ] {
        let demo = generate(&params("pan_cover", 8, noise, 60.0, false)).unwrap();
        let noisy: Vec<_> = demo.frames().collect();
        let mut squares = Vec::new();
        let mut missing = 0;
        for (a, b) in clean.iter().zip(&noisy) {
            for (x, y) in a.poses.iter().zip(&b.poses) {
                match y {
                    Some(y) => {
                        let d = y.translation.vector - x.unwrap().translation.vector;
                        // Outliers (15–25 cm) are not part of the per-axis sigma.
                        if d.norm() < 0.1 {
                            squares.push(d.x * d.x);
                        }
                    }
                    None => missing += 1,
                }
            }
        }
        let sigma = (squares.iter().sum::<f64>() / squares.len() as f64).sqrt();
        assert!(
            sigma > low && sigma < high,
            "{}: sigma {sigma}",
            noise.as_str()
        );
        assert_eq!(missing > 0, drops, "{}: {missing} missing", noise.as_str());
        // The first and last frames are complete.
        assert!(noisy[0].poses.iter().all(Option::is_some));
        assert!(noisy.last().unwrap().poses.iter().all(Option::is_some));
    }
}

#[test]
fn bad_names_and_parameters_are_clear_errors() {
    let error = generate(&params("pan_cvoer", 1, Noise::None, 60.0, false)).unwrap_err();
    assert_eq!(
        error.to_string(),
        "unknown scenario 'pan_cvoer' (did you mean 'pan_cover'?); `duet synth --list` lists the scenarios"
    );
    let error = generate(&params("xylophone_concerto", 1, Noise::None, 60.0, false)).unwrap_err();
    assert!(!error.to_string().contains("did you mean"), "{error}");
    for rate in [0.0, -30.0, f64::NAN, f64::INFINITY] {
        let error = generate(&params("cups", 1, Noise::None, rate, false)).unwrap_err();
        assert!(matches!(error, SynthError::BadParameter(_)), "{error}");
        assert!(error.to_string().starts_with("--rate "), "{error}");
    }
    assert_eq!(
        Noise::parse("loud").unwrap_err().to_string(),
        "unknown noise profile 'loud'; expected none, mocap or markerless"
    );
    // Any positive rate is accepted.
    let odd = generate(&params("cups", 1, Noise::None, 47.5, false)).unwrap();
    assert!((odd.truth().units.last().unwrap().end - odd.duration()).abs() < 1e-4);
}

#[test]
fn the_benchmark_has_its_size_and_a_truth() {
    let p = Params {
        scenario: "bench".into(),
        seed: 1,
        noise: Noise::None,
        rate_hz: 30.0,
        mirror: false,
        bench: Some((60.0, 6)),
    };
    let demo = generate(&p).unwrap();
    assert_eq!(demo.frame_count(), 60 * 30 + 1);
    assert_eq!(demo.names().len(), 8);
    let units = &demo.truth().units;
    assert!(units.len() > 10);
    for pair in units.windows(2) {
        assert_eq!(pair[0].end, pair[1].start);
    }
    assert!(units.iter().any(|u| u.mode == Mode::Uncoordinated));
    let too_many = Params {
        bench: Some((60.0, 500)),
        ..p.clone()
    };
    assert!(
        generate(&too_many)
            .unwrap_err()
            .to_string()
            .contains("--objects 500")
    );
}
