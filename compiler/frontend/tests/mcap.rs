//! Integration tests of the MCAP reader on the fixtures written by
//! `examples/tools/make_mcap.py` (real files from the official Python writers), on small files
//! written here with the `mcap` crate, and a robustness test that mutates every fixture.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;
use std::sync::mpsc;
use std::time::Duration;

use duet_frontend::mcap::read;
use duet_frontend::{LengthUnit, Place, ReadError, ReadOptions};
use duet_ir::{Pose, Recording};
use nalgebra::{Quaternion, Translation3, UnitQuaternion, Vector3};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn example(name: &str) -> Vec<u8> {
    let path = repo().join("examples/mcap").join(name);
    std::fs::read(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

fn data(name: &str) -> Vec<u8> {
    let path = repo().join("tests/data/mcap").join(name);
    std::fs::read(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

fn read_ok(name: &str, bytes: &[u8], options: &ReadOptions) -> Recording {
    read(name, bytes, options).unwrap_or_else(|error| panic!("{name}: {error}"))
}

fn read_err(name: &str, bytes: &[u8], options: &ReadOptions) -> ReadError {
    match read(name, bytes, options) {
        Ok(recording) => panic!(
            "{name}: expected an error, read {} entities",
            recording.entities.len()
        ),
        Err(error) => error,
    }
}

/// The expected world poses written by make_mcap.py: entity → (time, pose) in time order.
fn expected(name: &str) -> BTreeMap<String, Vec<(f64, Pose)>> {
    let text = String::from_utf8(data(&format!("{name}.expected.txt")))
        .unwrap_or_else(|error| panic!("{error}"));
    let mut tracks: BTreeMap<String, Vec<(f64, Pose)>> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let number = |i: usize| {
            fields[i]
                .parse::<f64>()
                .unwrap_or_else(|error| panic!("{error}"))
        };
        let pose = Pose::from_parts(
            Translation3::new(number(2), number(3), number(4)),
            UnitQuaternion::from_quaternion(Quaternion::new(
                number(8),
                number(5),
                number(6),
                number(7),
            )),
        );
        tracks
            .entry(fields[1].to_owned())
            .or_default()
            .push((number(0), pose));
    }
    tracks
}

fn names(recording: &Recording) -> BTreeSet<String> {
    recording
        .entities
        .iter()
        .map(|entity| entity.name.clone())
        .collect()
}

fn track<'a>(recording: &'a Recording, name: &str) -> &'a duet_ir::Track {
    let id = recording
        .entity_named(name)
        .unwrap_or_else(|| panic!("no entity '{name}' in {:?}", names(recording)));
    &recording.tracks[id.index()]
}

fn assert_pose_near(actual: &Pose, expected: &Pose, tolerance: f64, what: &str) {
    let distance = (actual.translation.vector - expected.translation.vector).norm();
    let angle = actual.rotation.angle_to(&expected.rotation);
    assert!(
        distance <= tolerance && angle <= tolerance,
        "{what}: {actual:?} vs {expected:?} (Δ {distance:e} m, {angle:e} rad)"
    );
}

/// Every entity matches the expected world poses, sample for sample, to 1e-9.
fn assert_matches_expected(recording: &Recording, name: &str) {
    let expected = expected(name);
    assert_eq!(
        names(recording),
        expected.keys().cloned().collect::<BTreeSet<_>>(),
        "{name}: entity names"
    );
    for (entity, samples) in &expected {
        let track = track(recording, entity);
        assert_eq!(track.len(), samples.len(), "{name}: samples of '{entity}'");
        for (index, (time, pose)) in samples.iter().enumerate() {
            assert!(
                (track.times[index] - time).abs() < 1e-9,
                "{name}: '{entity}' sample {index} at {} s, expected {time} s",
                track.times[index]
            );
            assert_pose_near(
                &track.poses[index],
                pose,
                1e-9,
                &format!("{name}: '{entity}' at {time} s"),
            );
        }
    }
}

fn has_note(recording: &Recording, needle: &str) -> bool {
    recording.notes.iter().any(|note| note.contains(needle))
}

fn has_warning(recording: &Recording, needle: &str) -> bool {
    recording
        .warnings
        .iter()
        .any(|warning| warning.message.contains(needle))
}

// ---------------------------------------------------------------- the demos

#[test]
fn ros2_tf_demo_composes_the_chain_through_static_frames() {
    let bytes = example("ros2_tf_demo.mcap");
    let recording = read_ok("ros2_tf_demo.mcap", &bytes, &ReadOptions::default());
    assert_eq!(recording.frame, "world");
    assert_matches_expected(&recording, "ros2_tf_demo");
    // 60 Hz hands, 30 Hz objects over 6 s; the table is static: sampled with the densest track.
    assert_eq!(track(&recording, "right_hand").len(), 361);
    assert_eq!(track(&recording, "cup").len(), 181);
    assert_eq!(
        track(&recording, "table").times,
        track(&recording, "right_hand").times
    );
    // camera and camera_optical are only passed through; world is the fixed frame.
    for frame in ["camera", "camera_optical", "world"] {
        assert!(
            recording.entity_named(frame).is_none(),
            "'{frame}' must not be an entity"
        );
    }
    assert!(has_note(
        &recording,
        "frames only passed through (static, with children; not entities): 'camera', 'camera_optical'"
    ));
    // Header stamps, not log times: t = 0 is the first stamp (1.7e9 s), the log times lag by
    // 8–75 ms and jitter, the stamps are exactly 60 Hz.
    assert_eq!(recording.time_origin_s, 1_700_000_000.0);
    assert!(
        has_note(&recording, "time source: message header stamps"),
        "{:?}",
        recording.notes
    );
    let gap_note = recording
        .notes
        .iter()
        .find(|note| note.contains("differ from the MCAP log times"))
        .expect("gap note");
    assert!(
        gap_note.contains("by up to 0.0") && gap_note.contains("'/tf'"),
        "{gap_note}"
    );
    let hand = track(&recording, "right_hand");
    for pair in hand.times.windows(2) {
        assert!(
            (pair[1] - pair[0] - 1.0 / 60.0).abs() < 1e-9,
            "stamps must be uniform: {pair:?}"
        );
    }
    assert!(recording.warnings.is_empty(), "{:?}", recording.warnings);
    assert_eq!(recording.duplicates_conflicting, 0);
}

#[test]
fn foxglove_json_frame_transforms() {
    let bytes = example("foxglove_json_demo.mcap");
    let recording = read_ok("foxglove_json_demo.mcap", &bytes, &ReadOptions::default());
    assert_eq!(recording.frame, "world");
    assert_matches_expected(&recording, "foxglove_json_demo");
    assert_eq!(track(&recording, "RightHand").len(), 181);
    assert!(
        has_note(
            &recording,
            "read '/tf' (foxglove.FrameTransforms, json): 181 messages, 724 poses"
        ),
        "{:?}",
        recording.notes
    );
    assert!(
        has_note(
            &recording,
            "header stamps agree with the MCAP log times within 2.0 ms"
        ),
        "{:?}",
        recording.notes
    );
    assert!(recording.warnings.is_empty(), "{:?}", recording.warnings);
}

#[test]
fn foxglove_protobuf_poses_in_frame() {
    let bytes = example("foxglove_protobuf_demo.mcap");
    let recording = read_ok(
        "foxglove_protobuf_demo.mcap",
        &bytes,
        &ReadOptions::default(),
    );
    // PoseInFrame topics name their entity after the topic; PosesInFrame gives <topic>/<index>;
    // 'mocap' (one FrameTransform, with children) is held like a static frame.
    assert_eq!(recording.frame, "world");
    assert_matches_expected(&recording, "foxglove_protobuf_demo");
    assert!(recording.entity_named("mocap").is_none());
    assert!(recording.warnings.is_empty(), "{:?}", recording.warnings);
}

#[test]
fn ros2_pose_stamped_topics_name_their_entities() {
    let bytes = example("ros2_pose_stamped_demo.mcap");
    let recording = read_ok(
        "ros2_pose_stamped_demo.mcap",
        &bytes,
        &ReadOptions::default(),
    );
    assert_matches_expected(&recording, "ros2_pose_stamped_demo");
    assert_eq!(track(&recording, "RightHand").len(), 601);
    assert!((recording.duration_s() - 5.0).abs() < 1e-9);
}

#[test]
fn examples_stay_small() {
    for name in [
        "ros2_tf_demo.mcap",
        "foxglove_json_demo.mcap",
        "foxglove_protobuf_demo.mcap",
        "ros2_pose_stamped_demo.mcap",
    ] {
        assert!(example(name).len() <= 1 << 20, "{name} is over 1 MB");
    }
}

// ---------------------------------------------------------------- containers

/// Every sample of `part` is a sample of `whole` (same time, same pose), except for static
/// entities, which are sampled at the first and last stamp of what was read.
fn assert_subset_of(part: &Recording, whole: &Recording, static_entities: &[&str]) {
    for (entity, part_track) in part.entities.iter().zip(&part.tracks) {
        let whole_track = track(whole, &entity.name);
        assert!(
            part_track.len() <= whole_track.len(),
            "'{}' longer than in the whole file",
            entity.name
        );
        if static_entities.contains(&entity.name.as_str()) {
            assert_pose_near(
                &part_track.poses[0],
                &whole_track.poses[0],
                1e-12,
                &entity.name,
            );
            continue;
        }
        for (time, pose) in part_track.times.iter().zip(&part_track.poses) {
            let index = whole_track.times.partition_point(|t| *t < time - 1e-9);
            assert!(
                index < whole_track.len() && (whole_track.times[index] - time).abs() < 1e-9,
                "'{}' at {time} s is not in the whole file",
                entity.name
            );
            assert_pose_near(pose, &whole_track.poses[index], 1e-12, &entity.name);
        }
    }
}

#[test]
fn unchunked_unindexed_file_is_read_linearly() {
    let bytes = data("unindexed.mcap");
    assert!(
        mcap::Summary::read(&bytes).unwrap().is_none(),
        "fixture must have no summary"
    );
    let recording = read_ok("unindexed.mcap", &bytes, &ReadOptions::default());
    assert_eq!(track(&recording, "right_hand").len(), 61);
    assert_eq!(track(&recording, "box").len(), 31);
    // Same motion as the demo: its first second must match the demo's expected poses.
    let expected = expected("ros2_tf_demo");
    for name in ["right_hand", "left_hand", "cup", "box"] {
        let track = track(&recording, name);
        for (index, (time, pose)) in expected[name]
            .iter()
            .take_while(|(time, _)| *time <= 1.0 + 1e-9)
            .enumerate()
        {
            assert!((track.times[index] - time).abs() < 1e-9);
            assert_pose_near(&track.poses[index], pose, 1e-9, name);
        }
    }
}

#[test]
fn truncated_file_is_read_up_to_the_damage() {
    let whole_bytes = data("truncated.complete.mcap");
    let cut = data("truncated.mcap");
    assert_eq!(&whole_bytes[..cut.len()], &cut[..]);
    let whole = read_ok(
        "truncated.complete.mcap",
        &whole_bytes,
        &ReadOptions::default(),
    );
    let part = read_ok("truncated.mcap", &cut, &ReadOptions::default());
    assert_eq!(names(&part), names(&whole));
    assert_subset_of(&part, &whole, &["table"]);
    let read_samples = track(&part, "right_hand").len();
    assert!(
        read_samples > 20 && read_samples < track(&whole, "right_hand").len(),
        "{read_samples}"
    );
    let warning = part
        .warnings
        .iter()
        .find(|w| w.message.starts_with("file is truncated"))
        .expect("truncation warning");
    let message = &warning.message;
    assert!(
        message.contains(&format!("file is truncated at byte {}", cut.len())),
        "{message}"
    );
    assert!(
        message.contains("inside the chunk that starts at byte"),
        "{message}"
    );
    assert!(message.ends_with("s; the rest is lost"), "{message}");
    let reached = part.duration_s();
    assert!(
        message.contains(&format!("up to t = {reached:.2} s")),
        "{message} (duration {reached})"
    );
    assert!(whole.warnings.is_empty(), "{:?}", whole.warnings);
}

#[test]
fn truncation_at_every_record_boundary_of_an_unchunked_file_keeps_what_was_complete() {
    let bytes = data("unindexed.mcap");
    let whole = read_ok("unindexed.mcap", &bytes, &ReadOptions::default());
    // Cut well inside the data (past the static transforms and a few messages).
    for cut in [bytes.len() / 3, bytes.len() / 2, bytes.len() - 40] {
        let part = read_ok("cut.mcap", &bytes[..cut], &ReadOptions::default());
        assert_subset_of(&part, &whole, &["table"]);
        assert!(
            has_warning(&part, &format!("file is truncated at byte {cut}")),
            "{:?}",
            part.warnings
        );
    }
}

#[test]
fn a_file_cut_inside_its_only_chunk_keeps_the_messages_before_the_cut() {
    // One chunk for the whole file (about 400 kB before compression: several zstd blocks, of
    // which the complete ones can be decompressed); the cut chunk record claims more bytes
    // than the file has.
    let transforms: Vec<(&str, Vec<Transform<'_>>)> = (0..4000)
        .map(|i| {
            (
                "/tf",
                vec![(i * S / 100, "world", "hand", [i as f64, 0.0, 0.0], IDENTITY)],
            )
        })
        .collect();
    let bytes = tf_file(&transforms, None, 0);
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    assert_eq!(summary.chunk_indexes.len(), 1);
    let chunk = &summary.chunk_indexes[0];
    let cut = &bytes[..(chunk.chunk_start_offset + chunk.chunk_length / 2) as usize];
    let recording = read_ok("one_chunk.mcap", cut, &ReadOptions::default());
    let hand = track(&recording, "hand");
    assert!(hand.len() > 500 && hand.len() < 4000, "{}", hand.len());
    for (index, pose) in hand.poses.iter().enumerate() {
        assert_eq!(pose.translation.x, index as f64);
    }
    assert!(
        has_warning(&recording, "inside the chunk that starts at byte"),
        "{:?}",
        recording.warnings
    );
}

#[test]
fn a_damaged_length_in_a_complete_file_is_an_error_not_a_truncation() {
    let bytes = data("unindexed.mcap");
    // The first record after the magic is the header; make its length run past the end.
    let mut damaged = bytes.clone();
    damaged[9..17].copy_from_slice(&(bytes.len() as u64).to_le_bytes());
    let error = read_err("damaged.mcap", &damaged, &ReadOptions::default());
    assert_eq!(error.place, Place::Byte(8));
    assert!(error.message.contains("its length is damaged"), "{error}");
}

#[test]
fn lz4_chunks() {
    let bytes = data("lz4.mcap");
    let recording = read_ok("lz4.mcap", &bytes, &ReadOptions::default());
    assert_eq!(track(&recording, "LeftHand").len(), 61);
    let expected = expected("foxglove_json_demo");
    let track = track(&recording, "LeftHand");
    for (index, (time, pose)) in expected["LeftHand"].iter().take(61).enumerate() {
        assert!((track.times[index] - time).abs() < 1e-9);
        assert_pose_near(&track.poses[index], pose, 1e-9, "LeftHand");
    }
}

#[test]
fn big_endian_cdr() {
    let bytes = data("big_endian.mcap");
    let recording = read_ok("big_endian.mcap", &bytes, &ReadOptions::default());
    let hand = track(&recording, "right_hand");
    assert_eq!(hand.times.len(), 3);
    for (index, pose) in hand.poses.iter().enumerate() {
        let expected = Pose::from_parts(
            Translation3::new(0.1 * index as f64, 0.2, 0.3),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.1 * index as f64),
        );
        assert_pose_near(pose, &expected, 1e-12, "big endian pose");
        assert!((hand.times[index] - 0.1 * index as f64).abs() < 1e-9);
    }
}

// ---------------------------------------------------------------- bad inputs

#[test]
fn no_pose_channels_lists_the_channels() {
    let error = read_err(
        "no_pose.mcap",
        &data("bad_no_pose_channels.mcap"),
        &ReadOptions::default(),
    );
    assert_eq!(error.place, Place::File);
    assert!(
        error
            .message
            .starts_with("no channel carries poses: its channels are "),
        "{error}"
    );
    for listed in [
        "'/camera/image_raw' (sensor_msgs/msg/Image, cdr)",
        "'/rosout' (rcl_interfaces/msg/Log, cdr)",
        "'/diagnostics' (diagnostics, json)",
    ] {
        assert!(error.message.contains(listed), "{error}");
    }
    assert!(
        error
            .expected
            .as_deref()
            .unwrap_or("")
            .contains("tf2_msgs/msg/TFMessage"),
        "{error}"
    );
}

#[test]
fn ros1_tf_is_a_pose_schema_in_another_encoding() {
    let error = read_err(
        "ros1_tf.mcap",
        &data("bad_ros1_tf.mcap"),
        &ReadOptions::default(),
    );
    assert!(
        error.message.contains("no channel carries poses in an encoding this reader decodes ('/tf' (tf2_msgs/TFMessage, ros1) is in another encoding)"),
        "{error}"
    );
}

#[test]
fn xcdr2_names_record_channel_and_header_bytes() {
    let error = read_err(
        "xcdr2.mcap",
        &data("bad_xcdr2.mcap"),
        &ReadOptions::default(),
    );
    assert!(
        matches!(&error.place, Place::Record { number: 3, channel: Some(channel), .. } if channel == "/natnet/RightHand/pose"),
        "{error}"
    );
    assert_eq!(
        error.message,
        "the CDR encapsulation header is 00 07 (XCDR2 little endian)"
    );
    assert_eq!(
        error.expected.as_deref(),
        Some(
            "plain CDR, encapsulation 00 01 (little endian) or 00 00 (big endian), as ROS 2 writes"
        )
    );
    assert!(
        error
            .to_string()
            .starts_with("xcdr2.mcap: record 3 on '/natnet/RightHand/pose': "),
        "{error}"
    );
}

#[test]
fn nan_names_record_channel_entity_and_field() {
    let error = read_err(
        "nan_pose.mcap",
        &data("bad_nan_pose.mcap"),
        &ReadOptions::default(),
    );
    assert!(
        matches!(&error.place, Place::Record { number: 5, channel: Some(channel), .. } if channel == "/tf"),
        "{error}"
    );
    assert_eq!(
        error.message,
        "entity 'cup': transforms[1].transform.translation.y is NaN"
    );
    assert_eq!(error.expected.as_deref(), Some("finite numbers"));
}

#[test]
fn zero_quaternion_from_protobuf_is_an_error_with_a_hint() {
    let error = read_err(
        "zero_quaternion.mcap",
        &data("bad_zero_quaternion.mcap"),
        &ReadOptions::default(),
    );
    // Messages: the world → mocap transform, then three per frame; the fourth frame's is record 11.
    assert!(
        matches!(&error.place, Place::Record { number: 11, channel: Some(channel), .. } if channel == "/tf"),
        "{error}"
    );
    assert!(
        error
            .message
            .starts_with("entity 'cup': rotation is (0, 0, 0, 0), which is not a rotation"),
        "{error}"
    );
    assert!(
        error
            .message
            .contains("protobuf leaves out a quaternion whose fields are all 0"),
        "{error}"
    );
    assert!(
        error
            .expected
            .as_deref()
            .unwrap_or("")
            .contains("(0, 0, 0, 1)"),
        "{error}"
    );
}

#[test]
fn a_string_length_past_its_record_is_an_error_not_an_allocation() {
    // Found by fuzzing: a channel (and a summary schema) whose string claims 4 GB. The crate's
    // record parser would reserve that much; the reader checks lengths first.
    let error = read_err(
        "damaged.mcap",
        &data("bad_damaged_string_length.mcap"),
        &ReadOptions::default(),
    );
    assert_eq!(error.place, Place::Byte(109));
    assert_eq!(
        error.message,
        "the channel record is damaged: a field runs past the end of the record"
    );
}

#[test]
fn not_an_mcap_file() {
    let error = read_err("x.mcap", b"time,entity,x\n", &ReadOptions::default());
    assert_eq!(error.place, Place::Byte(0));
    assert!(
        error.message.contains("does not start with the MCAP magic"),
        "{error}"
    );
    let error = read_err("x.mcap", &mcap::MAGIC[..3], &ReadOptions::default());
    assert!(error.message.contains("too short"), "{error}");
}

// ---------------------------------------------------------------- options

#[test]
fn unknown_topic_lists_the_topics_closest_first() {
    let options = ReadOptions {
        topics: vec!["/tff".into()],
        ..Default::default()
    };
    let error = read_err("demo.mcap", &example("ros2_tf_demo.mcap"), &options);
    assert_eq!(error.message, "topic '/tff' is not in the file");
    assert_eq!(
        error.expected.as_deref(),
        Some("one of its topics: '/tf', '/tf_static'")
    );
    // Also without a summary (the check happens after the linear read).
    let error = read_err("unindexed.mcap", &data("unindexed.mcap"), &options);
    assert_eq!(
        error.expected.as_deref(),
        Some("one of its topics: '/tf', '/tf_static'")
    );
}

#[test]
fn a_topic_without_poses_is_refused() {
    let options = ReadOptions {
        topics: vec!["/rosout".into()],
        ..Default::default()
    };
    let error = read_err("no_pose.mcap", &data("bad_no_pose_channels.mcap"), &options);
    assert_eq!(
        error.message,
        "topic '/rosout' (rcl_interfaces/msg/Log, cdr) carries no poses"
    );
}

#[test]
fn topic_selection_without_tf_static_splits_the_tree() {
    let options = ReadOptions {
        topics: vec!["tf".into()],
        ..Default::default()
    };
    let recording = read_ok("demo.mcap", &example("ros2_tf_demo.mcap"), &options);
    // Without /tf_static, camera_optical is a second root: world wins (same size, conventional
    // name) and the objects under camera_optical are skipped with warnings.
    assert_eq!(recording.frame, "world");
    assert_eq!(
        names(&recording),
        ["left_hand", "right_hand"]
            .iter()
            .map(|s| s.to_string())
            .collect()
    );
    assert!(
        has_warning(
            &recording,
            "the transforms form 2 separate trees (roots 'world', 'camera_optical')"
        ),
        "{:?}",
        recording.warnings
    );
    assert!(
        has_warning(
            &recording,
            "2 frames ('cup', 'box') cannot be expressed in the fixed frame 'world'"
        ),
        "{:?}",
        recording.warnings
    );
}

#[test]
fn another_fixed_frame_keeps_relative_poses() {
    let bytes = example("ros2_tf_demo.mcap");
    let world = read_ok("demo.mcap", &bytes, &ReadOptions::default());
    let options = ReadOptions {
        frame: Some("camera_optical".into()),
        ..Default::default()
    };
    let camera = read_ok("demo.mcap", &bytes, &options);
    assert_eq!(camera.frame, "camera_optical");
    assert_eq!(names(&camera), names(&world));
    // The pose of the hand relative to the cup does not depend on the fixed frame.
    let relative = |recording: &Recording, index: usize| {
        let cup = &track(recording, "cup").poses[index];
        let hand = &track(recording, "right_hand").poses[index * 2];
        cup.inverse() * hand
    };
    for index in [0, 60, 120, 180] {
        assert_pose_near(
            &relative(&camera, index),
            &relative(&world, index),
            1e-9,
            "hand in cup frame",
        );
    }
    // The cup's pose in camera_optical is what the tracker published; the static table is
    // constant in it.
    let table = track(&camera, "table");
    assert_pose_near(&table.poses[0], &table.poses[1], 1e-12, "table");
    let error = read_err(
        "demo.mcap",
        &bytes,
        &ReadOptions {
            frame: Some("wrld".into()),
            ..Default::default()
        },
    );
    assert_eq!(error.message, "frame 'wrld' is not in the transform tree");
    assert!(
        error
            .expected
            .as_deref()
            .unwrap_or("")
            .starts_with("one of its frames: 'world'"),
        "{error}"
    );
}

#[test]
fn length_unit_scales_positions() {
    let bytes = example("foxglove_json_demo.mcap");
    let metres = read_ok("demo.mcap", &bytes, &ReadOptions::default());
    let options = ReadOptions {
        length_unit: Some(LengthUnit::Millimetres),
        ..Default::default()
    };
    let millimetres = read_ok("demo.mcap", &bytes, &options);
    let a = &track(&metres, "cup").poses[10];
    let b = &track(&millimetres, "cup").poses[10];
    assert!((b.translation.vector - a.translation.vector * 0.001).norm() < 1e-15);
    assert!(b.rotation.angle_to(&a.rotation) < 1e-15);
}

// ---------------------------------------------------------------- files written here

/// A ROS 2 TransformStamped in little-endian CDR.
fn cdr_transform(
    out: &mut Vec<u8>,
    stamp_ns: i64,
    parent: &str,
    child: &str,
    translation: [f64; 3],
    rotation: [f64; 4],
) {
    // Alignment is relative to the byte after the 4-byte encapsulation header.
    fn align(out: &mut Vec<u8>, n: usize) {
        while !(out.len() - 4).is_multiple_of(n) {
            out.push(0);
        }
    }
    fn string(out: &mut Vec<u8>, text: &str) {
        align(out, 4);
        out.extend((text.len() as u32 + 1).to_le_bytes());
        out.extend(text.as_bytes());
        out.push(0);
    }
    align(out, 4);
    out.extend(((stamp_ns / 1_000_000_000) as i32).to_le_bytes());
    out.extend(((stamp_ns % 1_000_000_000) as u32).to_le_bytes());
    string(out, parent);
    string(out, child);
    align(out, 8);
    for value in translation.iter().chain(&rotation) {
        out.extend(value.to_le_bytes());
    }
}

type Transform<'a> = (i64, &'a str, &'a str, [f64; 3], [f64; 4]);

fn tf_message(transforms: &[Transform<'_>]) -> Vec<u8> {
    let mut out = vec![0, 1, 0, 0];
    out.extend((transforms.len() as u32).to_le_bytes());
    for &(stamp, parent, child, translation, rotation) in transforms {
        cdr_transform(&mut out, stamp, parent, child, translation, rotation);
    }
    out
}

const IDENTITY: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

/// An MCAP with the given (topic, stamp-as-log-time, TFMessage) messages, plus optional raw
/// messages on a non-pose channel.
fn tf_file(
    messages: &[(&str, Vec<Transform<'_>>)],
    chunk_size: Option<u64>,
    filler: usize,
) -> Vec<u8> {
    tf_file_with(mcap::WriteOptions::new(), messages, chunk_size, filler)
}

/// Like [`tf_file`], with other writer options.
fn tf_file_with(
    options: mcap::WriteOptions,
    messages: &[(&str, Vec<Transform<'_>>)],
    chunk_size: Option<u64>,
    filler: usize,
) -> Vec<u8> {
    let mut buffer = std::io::Cursor::new(Vec::new());
    let mut writer = options
        .chunk_size(chunk_size)
        .compression(Some(mcap::Compression::Zstd))
        .create(&mut buffer)
        .unwrap_or_else(|error| panic!("{error}"));
    let schema = writer
        .add_schema("tf2_msgs/msg/TFMessage", "ros2msg", b"")
        .unwrap_or_else(|error| panic!("{error}"));
    let image_schema = writer
        .add_schema("sensor_msgs/msg/Image", "ros2msg", b"")
        .unwrap_or_else(|error| panic!("{error}"));
    let mut channels = BTreeMap::new();
    let image = writer
        .add_channel(image_schema, "/camera/image", "cdr", &BTreeMap::new())
        .unwrap_or_else(|error| panic!("{error}"));
    let mut sequence = 0;
    for _ in 0..filler {
        sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: image,
            sequence,
            log_time: 0,
            publish_time: 0,
        };
        writer
            .write_to_known_channel(&header, &vec![7u8; 4096])
            .unwrap_or_else(|error| panic!("{error}"));
    }
    for (topic, transforms) in messages {
        let channel = *channels.entry(topic.to_string()).or_insert_with(|| {
            writer
                .add_channel(schema, topic, "cdr", &BTreeMap::new())
                .unwrap_or_else(|error| panic!("{error}"))
        });
        sequence += 1;
        let log_time = transforms.first().map_or(0, |t| t.0 as u64);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence,
            log_time,
            publish_time: log_time,
        };
        writer
            .write_to_known_channel(&header, &tf_message(transforms))
            .unwrap_or_else(|error| panic!("{error}"));
    }
    writer.finish().unwrap_or_else(|error| panic!("{error}"));
    drop(writer);
    buffer.into_inner()
}

const S: i64 = 1_000_000_000;

#[test]
fn parent_poses_are_interpolated_at_the_child_stamp() {
    // base moves along x from 0 to 1 m between t = 0 and t = 1 s, rotating 90° about z;
    // the tool sits 0.1 m along the base's x axis, sampled at t = 0.25 s.
    let quarter = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2);
    let q = [quarter.i, quarter.j, quarter.k, quarter.w];
    let bytes = tf_file(
        &[
            ("/tf", vec![(0, "world", "base", [0.0; 3], IDENTITY)]),
            (
                "/tf",
                vec![(S / 4, "base", "tool", [0.1, 0.0, 0.0], IDENTITY)],
            ),
            ("/tf", vec![(S, "world", "base", [1.0, 0.0, 0.0], q)]),
        ],
        None,
        0,
    );
    let recording = read_ok("interp.mcap", &bytes, &ReadOptions::default());
    assert_eq!(
        names(&recording),
        ["base", "tool"].iter().map(|s| s.to_string()).collect()
    );
    let tool = track(&recording, "tool");
    assert_eq!(tool.len(), 1);
    assert!((tool.times[0] - 0.25).abs() < 1e-12);
    // base at 0.25: x = 0.25, yaw = 22.5°; the tool 0.1 m along the rotated x axis.
    let yaw = std::f64::consts::FRAC_PI_8;
    let expected = Pose::from_parts(
        Translation3::new(0.25 + 0.1 * yaw.cos(), 0.1 * yaw.sin(), 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
    );
    assert_pose_near(&tool.poses[0], &expected, 1e-12, "tool");
}

#[test]
fn holding_a_parent_past_its_samples_is_a_warning() {
    let bytes = tf_file(
        &[
            ("/tf", vec![(0, "world", "base", [0.0; 3], IDENTITY)]),
            (
                "/tf",
                vec![(S / 10, "world", "base", [0.1, 0.0, 0.0], IDENTITY)],
            ),
            (
                "/tf",
                vec![(2 * S, "base", "tool", [0.0, 0.0, 0.5], IDENTITY)],
            ),
        ],
        None,
        0,
    );
    let recording = read_ok("hold.mcap", &bytes, &ReadOptions::default());
    assert!((track(&recording, "tool").poses[0].translation.x - 0.1).abs() < 1e-12);
    assert!(
        has_warning(
            &recording,
            "entity 'tool': 1 samples lie outside the time span of a frame it is expressed through (by up to 1.900 s)"
        ),
        "{:?}",
        recording.warnings
    );
}

#[test]
fn a_cycle_is_an_error() {
    let bytes = tf_file(
        &[
            (
                "/tf",
                vec![
                    (0, "world", "a", [0.0; 3], IDENTITY),
                    (0, "a", "b", [0.0; 3], IDENTITY),
                ],
            ),
            (
                "/tf",
                vec![
                    (0, "b", "c", [0.0; 3], IDENTITY),
                    (0, "c", "a2", [0.0; 3], IDENTITY),
                ],
            ),
            (
                "/tf",
                vec![
                    (0, "c", "b2", [0.0; 3], IDENTITY),
                    (0, "b2", "c", [0.0; 3], IDENTITY),
                ],
            ),
        ],
        None,
        0,
    );
    let error = read_err("cycle.mcap", &bytes, &ReadOptions::default());
    // c's parent is b, so "b2 → c" gives c a second parent before the cycle closes.
    assert!(
        error
            .message
            .contains("frame 'c' has parent 'b2' here but 'b' in an earlier message"),
        "{error}"
    );
    assert!(
        matches!(error.place, Place::Record { number: 3, .. }),
        "{error}"
    );

    let bytes = tf_file(
        &[(
            "/tf",
            vec![
                (0, "a", "b", [0.0; 3], IDENTITY),
                (0, "b", "a", [0.0; 3], IDENTITY),
            ],
        )],
        None,
        0,
    );
    let error = read_err("cycle.mcap", &bytes, &ReadOptions::default());
    assert!(
        error.message.starts_with("the transforms form a cycle: "),
        "{error}"
    );
}

#[test]
fn empty_and_self_parent_frames_are_errors() {
    let bytes = tf_file(
        &[("/tf", vec![(0, "", "cup", [0.0; 3], IDENTITY)])],
        None,
        0,
    );
    let error = read_err("empty.mcap", &bytes, &ReadOptions::default());
    assert_eq!(error.message, "transforms[0].header.frame_id is empty");
    let bytes = tf_file(
        &[("/tf", vec![(0, "cup", "/cup", [0.0; 3], IDENTITY)])],
        None,
        0,
    );
    let error = read_err("self.mcap", &bytes, &ReadOptions::default());
    assert_eq!(error.message, "frame 'cup' is given as its own parent");
}

#[test]
fn chunks_without_pose_channels_are_not_decompressed() {
    // 200 camera messages of 4 kB in their own chunks, then the transforms.
    let transforms: Vec<(&str, Vec<Transform<'_>>)> = (0..10)
        .map(|i| {
            (
                "/tf",
                vec![(i * S / 10, "world", "hand", [i as f64, 0.0, 0.0], IDENTITY)],
            )
        })
        .collect();
    let bytes = tf_file(&transforms, Some(64 * 1024), 200);
    let recording = read_ok("filler.mcap", &bytes, &ReadOptions::default());
    assert_eq!(track(&recording, "hand").len(), 10);
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let tf = summary
        .channels
        .values()
        .find(|c| c.topic == "/tf")
        .expect("/tf")
        .id;
    let without_tf = summary
        .chunk_indexes
        .iter()
        .filter(|index| !index.message_index_offsets.contains_key(&tf))
        .count();
    assert!(without_tf >= 10, "{without_tf}");
    let note = format!(
        "{without_tf} chunks hold no pose channel (by the summary index) and were not decompressed"
    );
    assert!(has_note(&recording, &note), "{:?}", recording.notes);
}

#[test]
fn a_summary_without_channels_is_not_trusted_for_skipping() {
    // The summary indexes the chunks but repeats no channel: every chunk must still be read.
    let transforms: Vec<(&str, Vec<Transform<'_>>)> = (0..10)
        .map(|i| {
            (
                "/tf",
                vec![(i * S / 10, "world", "hand", [i as f64, 0.0, 0.0], IDENTITY)],
            )
        })
        .collect();
    let options = mcap::WriteOptions::new()
        .repeat_channels(false)
        .repeat_schemas(false);
    let bytes = tf_file_with(options, &transforms, Some(64 * 1024), 200);
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    assert!(summary.channels.is_empty() && !summary.chunk_indexes.is_empty());
    let recording = read_ok("no_repeats.mcap", &bytes, &ReadOptions::default());
    assert_eq!(track(&recording, "hand").len(), 10);
    assert!(
        !has_note(&recording, "were not decompressed"),
        "{:?}",
        recording.notes
    );
}

#[test]
fn static_transforms_hold_whatever_their_stamp() {
    let bytes = tf_file(
        &[
            (
                "/tf_static",
                vec![(-50 * S, "world", "camera", [0.0, 0.0, 1.0], IDENTITY)],
            ),
            (
                "/tf",
                vec![(100 * S, "camera", "cup", [0.5, 0.0, 0.0], IDENTITY)],
            ),
            (
                "/tf",
                vec![(101 * S, "camera", "cup", [0.6, 0.0, 0.0], IDENTITY)],
            ),
        ],
        None,
        0,
    );
    let recording = read_ok("static.mcap", &bytes, &ReadOptions::default());
    let cup = track(&recording, "cup");
    assert_eq!(cup.times, vec![0.0, 1.0]);
    assert_eq!(recording.time_origin_s, 100.0);
    assert!((cup.poses[1].translation.vector - Vector3::new(0.6, 0.0, 1.0)).norm() < 1e-12);
    assert!(recording.warnings.is_empty(), "{:?}", recording.warnings);
}

// ---------------------------------------------------------------- robustness

/// A fixed xorshift generator: the same mutations on every run.
struct XorShift(u64);

impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Truncations and byte changes per fixture.
const MUTATIONS: usize = 100;

#[test]
fn mutated_fixtures_never_panic_or_hang() {
    let fixtures: Vec<(String, Vec<u8>)> = [
        "unindexed.mcap",
        "truncated.mcap",
        "lz4.mcap",
        "bad_no_pose_channels.mcap",
        "bad_ros1_tf.mcap",
        "bad_xcdr2.mcap",
        "bad_nan_pose.mcap",
        "bad_zero_quaternion.mcap",
        "bad_damaged_string_length.mcap",
        "big_endian.mcap",
    ]
    .iter()
    .map(|name| (name.to_string(), data(name)))
    .chain(
        ["foxglove_protobuf_demo.mcap"]
            .iter()
            .map(|name| (name.to_string(), example(name))),
    )
    .collect();
    let (done, finished) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
        let mut outcomes = [0usize; 2];
        for (name, bytes) in &fixtures {
            let mut inputs: Vec<(String, Vec<u8>)> = Vec::new();
            for _ in 0..MUTATIONS {
                let cut = rng.below(bytes.len());
                inputs.push((format!("{name} cut at {cut}"), bytes[..cut].to_vec()));
            }
            for _ in 0..MUTATIONS {
                let mut mutated = bytes.clone();
                let flips = 1 + rng.below(4);
                let mut what = Vec::new();
                for _ in 0..flips {
                    let at = rng.below(mutated.len());
                    let value = (rng.next() & 0xff) as u8;
                    mutated[at] = if value == mutated[at] { !value } else { value };
                    what.push(at);
                }
                inputs.push((format!("{name} with bytes {what:?} changed"), mutated));
            }
            for (what, input) in inputs {
                let result = std::panic::catch_unwind(|| {
                    read("mutated.mcap", &input, &ReadOptions::default())
                });
                match result {
                    Ok(Ok(_)) => outcomes[0] += 1,
                    Ok(Err(error)) => {
                        assert!(!error.message.is_empty(), "{what}: empty error message");
                        outcomes[1] += 1;
                    }
                    Err(_) => panic!("the reader panicked on {what}"),
                }
            }
        }
        done.send(outcomes).unwrap();
    });
    match finished.recv_timeout(Duration::from_secs(120)) {
        Ok(outcomes) => {
            // Both outcomes must occur: the mutations are neither all harmless nor all fatal.
            assert!(outcomes[0] > 0 && outcomes[1] > 0, "{outcomes:?}");
        }
        Err(_) => {
            if worker.is_finished() {
                worker.join().unwrap();
            }
            panic!("the reader hung on a mutated fixture");
        }
    }
    worker.join().unwrap();
}
