//! Integration tests of the OptiTrack Motive CSV reader on the fixtures written by
//! `examples/tools/make_motive.py`.

#[path = "../../../tests/common/mod.rs"]
mod common;

use std::time::Instant;

use common::{Prng, assert_mutations_were_read, root};

use duet_frontend::{LengthUnit, Place, ReadError, ReadOptions, motive};
use duet_ir::{Recording, SourceFormat, TimeSource};
use nalgebra::{UnitQuaternion, Vector3};

fn bytes(relative: &str) -> Vec<u8> {
    let path = root().join(relative);
    std::fs::read(&path).unwrap_or_else(|error| panic!("{}: {error}", path.display()))
}

fn read(relative: &str) -> Result<Recording, ReadError> {
    motive::read(relative, &bytes(relative), &ReadOptions::default())
}

fn read_ok(relative: &str) -> Recording {
    read(relative).unwrap_or_else(|error| panic!("{error}"))
}

fn read_err(relative: &str) -> ReadError {
    match read(relative) {
        Ok(_) => panic!("{relative} should not read"),
        Err(error) => error,
    }
}

fn track<'a>(recording: &'a Recording, name: &str) -> &'a duet_ir::Track {
    let id = recording
        .entity_named(name)
        .unwrap_or_else(|| panic!("no entity '{name}'"));
    &recording.tracks[id.index()]
}

fn close(a: Vector3<f64>, b: Vector3<f64>) -> bool {
    (a - b).norm() < 1e-9
}

const TINY: &str = "tests/data/motive/tiny.csv";

#[test]
fn tiny_export_reads_names_counts_and_converted_values() {
    let recording = read_ok(TINY);
    assert_eq!(recording.format, SourceFormat::Motive);
    assert_eq!(recording.frame, "motive");
    assert_eq!(recording.time_source, TimeSource::TimeColumn);
    assert_eq!(recording.declared_rate_hz, Some(120.0));
    let names: Vec<&str> = recording
        .entities
        .iter()
        .map(|entity| entity.name.as_str())
        .collect();
    // The quoted name keeps its comma; the marker columns make no entity.
    assert_eq!(names, ["RightHand", "Box, large"]);
    assert!(
        recording
            .entities
            .iter()
            .all(|entity| entity.orientation_known)
    );

    let right = track(&recording, "RightHand");
    assert_eq!(right.len(), 5);
    for (k, pose) in right.poses.iter().enumerate() {
        // Motive (100, 200 + 10 k, 300) mm, Y up  ->  (0.1, -0.3, 0.2 + 0.01 k) m, Z up.
        let expected = Vector3::new(0.1, -0.3, 0.2 + 0.01 * k as f64);
        assert!(
            close(pose.translation.vector, expected),
            "frame {k}: {:?}",
            pose.translation.vector
        );
        assert!((right.times[k] - [0.0, 0.008333, 0.016667, 0.025, 0.033333][k]).abs() < 1e-9);
    }
    // Identity in Motive is the frame conversion itself: R_conv * identity.
    let conversion =
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    assert!(right.poses[0].rotation.angle_to(&conversion) < 1e-9);
    assert!(motive::y_up_to_z_up().angle_to(&conversion) < 1e-12);

    // 'Box, large' is occluded at frames 2 and 3: absent, never zero.
    let boxed = track(&recording, "Box, large");
    assert_eq!(boxed.len(), 3);
    assert!((boxed.times[1] - 0.008333).abs() < 1e-9);
    assert!((boxed.times[2] - 0.033333).abs() < 1e-9);
    for pose in &boxed.poses {
        assert!(close(
            pose.translation.vector,
            Vector3::new(-0.05, 0.4, 0.75)
        ));
    }
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note == "marker columns ignored: 3"),
        "{:?}",
        recording.notes
    );
    assert!(recording.notes.iter().any(|note| note == "take name: Tiny"));
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note.starts_with("rigid bodies read: RightHand, Box, large (2)"))
    );
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note == "'Box, large' occluded in 2 of 5 frames")
    );
    assert!(recording.warnings.is_empty(), "{:?}", recording.warnings);
}

#[test]
fn a_turn_about_motive_vertical_is_a_turn_about_z() {
    let recording = read_ok(TINY);
    let right = track(&recording, "RightHand");
    // Frame 2 is turned 90 degrees about Motive's Y (vertical) relative to frame 1.
    let relative = right.poses[2].rotation * right.poses[1].rotation.inverse();
    let (axis, angle) = relative.axis_angle().expect("a real rotation");
    assert!(
        (angle - std::f64::consts::FRAC_PI_2).abs() < 1e-5,
        "angle {angle}"
    );
    assert!(
        (axis.into_inner() - Vector3::z()).norm() < 1e-5,
        "axis {axis:?}"
    );
    // And the body's own y axis (Motive's up) points up in Duet.
    assert!((right.poses[0].rotation * Vector3::y() - Vector3::z()).norm() < 1e-9);
}

#[test]
fn centimetres_and_the_manifest_unit() {
    let recording = read_ok("tests/data/motive/centimeters.csv");
    let right = track(&recording, "RightHand");
    assert!(close(
        right.poses[0].translation.vector,
        Vector3::new(1.0, -3.0, 2.0)
    ));

    // Without the metadata line the unit must come from the manifest.
    let error = read_err("tests/data/motive/bad_no_metadata.csv");
    assert_eq!(error.place, Place::File);
    assert!(error.message.contains("Length Units"), "{error}");
    let options = ReadOptions {
        length_unit: Some(LengthUnit::Millimetres),
        ..ReadOptions::default()
    };
    let file = "tests/data/motive/bad_no_metadata.csv";
    let recording =
        motive::read(file, &bytes(file), &options).unwrap_or_else(|error| panic!("{error}"));
    assert_eq!(recording.declared_rate_hz, None);
    assert!(close(
        track(&recording, "RightHand").poses[4].translation.vector,
        Vector3::new(0.1, -0.3, 0.24)
    ));
}

#[test]
fn example_take_is_read_with_occlusion_and_z_up() {
    let recording = read_ok("examples/motive/pour_into_glass.csv");
    let names: Vec<&str> = recording
        .entities
        .iter()
        .map(|entity| entity.name.as_str())
        .collect();
    assert_eq!(names, ["RightHand", "LeftHand", "Bottle", "Glass", "Tray"]);
    assert_eq!(recording.declared_rate_hz, Some(120.0));
    assert!((recording.duration_s() - 599.0 / 120.0).abs() < 1e-5);
    assert_eq!(track(&recording, "RightHand").len(), 600);
    assert_eq!(track(&recording, "Bottle").len(), 600);
    // 24 frames (0.2 s) of left-hand occlusion: absent samples.
    let left = track(&recording, "LeftHand");
    assert_eq!(left.len(), 576);
    let gap = left
        .times
        .windows(2)
        .map(|pair| pair[1] - pair[0])
        .fold(0.0, f64::max);
    assert!((gap - 25.0 / 120.0).abs() < 1e-4, "largest gap {gap}");
    for pose in &left.poses {
        assert!(
            pose.translation.vector.norm() > 0.3,
            "a zero sample slipped in"
        );
    }
    // The bottle is lifted from 0.88 m to 1.05 m in Motive's Y: that is Duet's Z.
    let bottle = track(&recording, "Bottle");
    let start = bottle.poses[0].translation.vector;
    let top = bottle
        .poses
        .iter()
        .map(|pose| pose.translation.z)
        .fold(f64::MIN, f64::max);
    assert!((start.z - 0.88).abs() < 0.002, "start {start:?}");
    assert!((top - 1.05).abs() < 0.002, "top {top}");
    // Motive's z = -420 mm is Duet's y = +0.42 m.
    assert!((start.y - 0.42).abs() < 0.002, "start {start:?}");
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note == "marker columns ignored: 66"),
        "{:?}",
        recording.notes
    );
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note == "take name: Pour_Into_Glass_003")
    );
}

fn assert_field(error: &ReadError, line: u64, column: &str) {
    assert_eq!(
        error.place,
        Place::Field {
            line,
            column: column.to_owned()
        },
        "{error}"
    );
}

#[test]
fn unknown_units_name_the_line_and_value() {
    let error = read_err("tests/data/motive/bad_unknown_units.csv");
    assert_field(&error, 1, "Length Units");
    assert_eq!(
        error.to_string(),
        "tests/data/motive/bad_unknown_units.csv:1: column 'Length Units': unknown units 'Furlongs'; expected Millimeters, Centimeters or Meters"
    );
}

#[test]
fn euler_rotations_are_refused_with_what_is_supported() {
    let error = read_err("tests/data/motive/bad_euler_rotation.csv");
    assert_field(&error, 1, "Rotation Type");
    assert!(error.message.contains("'XYZ'"), "{error}");
    assert!(
        error
            .expected
            .as_deref()
            .is_some_and(|e| e.starts_with("Quaternion")),
        "{error}"
    );
}

#[test]
fn a_bad_number_names_line_and_column() {
    let error = read_err("tests/data/motive/bad_number.csv");
    assert_eq!(
        error.to_string(),
        "tests/data/motive/bad_number.csv:9: column 'RightHand Position Y': '12.3.4' is not a number; expected a decimal number"
    );
}

#[test]
fn nan_is_an_error_not_an_occlusion() {
    let error = read_err("tests/data/motive/bad_nan_cell.csv");
    assert_field(&error, 10, "RightHand Rotation W");
    assert!(
        error.message.contains("'NaN' is not a finite number"),
        "{error}"
    );
    assert!(
        error
            .expected
            .as_deref()
            .is_some_and(|e| e.contains("empty cell")),
        "{error}"
    );
}

#[test]
fn times_going_backwards_name_the_line() {
    let error = read_err("tests/data/motive/bad_time_backwards.csv");
    assert_field(&error, 11, "Time (Seconds)");
    assert!(
        error
            .message
            .contains("goes backwards (line 10 has 0.016667 s)"),
        "{error}"
    );
}

#[test]
fn a_zero_quaternion_is_an_error() {
    let error = read_err("tests/data/motive/bad_zero_quaternion.csv");
    assert_field(&error, 9, "RightHand Rotation");
    assert!(error.message.contains("is zero"), "{error}");
    assert!(
        error
            .expected
            .as_deref()
            .is_some_and(|e| e.contains("unit quaternion")),
        "{error}"
    );
}

#[test]
fn a_short_row_names_the_first_missing_field() {
    let error = read_err("tests/data/motive/bad_short_row.csv");
    assert_field(&error, 10, "RightHand Rotation W");
    assert!(
        error
            .message
            .contains("the row ends after field 5, before field 6"),
        "{error}"
    );
    assert_eq!(
        error.expected.as_deref(),
        Some("21 fields, as many as the header")
    );
}

#[test]
fn markers_only_and_not_motive() {
    let error = read_err("tests/data/motive/bad_markers_only.csv");
    assert_eq!(error.place, Place::Line(3));
    assert!(
        error
            .message
            .contains("no Rigid Body columns (it has 6 marker columns"),
        "{error}"
    );

    let error = read_err("tests/data/motive/bad_no_header.csv");
    assert!(
        error.message.contains("no 'Frame,Time (Seconds),…' header"),
        "{error}"
    );

    let error =
        motive::read("empty.csv", b"", &ReadOptions::default()).expect_err("empty is an error");
    assert_eq!(
        error.to_string(),
        "empty.csv: the file is empty; expected a Motive CSV export: a metadata line, Type/Name/ID rows and a Frame,Time (Seconds),X,Y,Z,… header"
    );
}

#[test]
fn partly_empty_rigid_bodies_are_not_observed_and_warned() {
    let text = String::from_utf8(bytes(TINY)).expect("utf-8");
    // Frame 0 of RightHand loses its Position Z only.
    let text = text.replacen(
        "100.000000,200.000000,300.000000",
        "100.000000,200.000000,",
        1,
    );
    let recording =
        motive::read("partial.csv", text.as_bytes(), &ReadOptions::default()).expect("reads");
    assert_eq!(track(&recording, "RightHand").len(), 4);
    assert!(recording.warnings.iter().any(|w| {
        w.message
            .contains("1 frames had some but not all cells empty")
    }));
}

#[test]
fn position_only_rigid_bodies() {
    let text = "Format Version,1.23,Rotation Type,Quaternion,Length Units,Meters\r\n\r\n\
                ,Type,Rigid Body,Rigid Body,Rigid Body\r\n,Name,Cup,Cup,Cup\r\n,ID,1,1,1\r\n\
                ,,Position,Position,Position\r\nFrame,Time (Seconds),X,Y,Z\r\n0,0.5,1,2,3\r\n1,0.6,1,2.5,3\r\n";
    let recording =
        motive::read("cup.csv", text.as_bytes(), &ReadOptions::default()).expect("reads");
    assert!(!recording.entities[0].orientation_known);
    let cup = track(&recording, "Cup");
    assert_eq!(cup.len(), 2);
    assert!(cup.times[0] == 0.0 && (cup.times[1] - 0.1).abs() < 1e-12);
    assert!((recording.time_origin_s - 0.5).abs() < 1e-12);
    assert!(close(
        cup.poses[1].translation.vector,
        Vector3::new(1.0, -3.0, 2.5)
    ));
    assert_eq!(cup.poses[1].rotation, UnitQuaternion::identity());
}

#[test]
fn mutated_exports_never_panic_or_hang() {
    let started = Instant::now();
    let mut fixtures: Vec<Vec<u8>> = [
        TINY,
        "tests/data/motive/bad_euler_rotation.csv",
        "tests/data/motive/bad_short_row.csv",
        "tests/data/motive/bad_no_metadata.csv",
    ]
    .iter()
    .map(|path| bytes(path))
    .collect();
    // The head of the example: metadata, column rows and a few frames.
    let example = bytes("examples/motive/pour_into_glass.csv");
    fixtures.push(example[..example.len().min(20_000)].to_vec());
    let mut prng = Prng(0x9E37_79B9_7F4A_7C15);
    let interesting = [
        b',', b'"', b'\r', b'\n', b'-', b'.', b'e', b'N', b'0', 0xFF, b' ',
    ];
    let mut outcomes = [0usize; 2];
    for fixture in &fixtures {
        for round in 0..120 {
            let mut input = fixture.clone();
            prng.mutate(&mut input, round % 4, &interesting, 200);
            let result = motive::read("mutated.csv", &input, &ReadOptions::default());
            outcomes[usize::from(result.is_ok())] += 1;
        }
    }
    assert_mutations_were_read(outcomes, started);
}

#[test]
fn capture_rate_and_local_coordinate_space() {
    let text = "Format Version,1.23,Capture Frame Rate,240.000000,Rotation Type,Quaternion,Length Units,Meters,Coordinate Space,Local\r\n\r\n\
                ,Type,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body\r\n\
                ,Name,Cup,Cup,Cup,Cup,Cup,Cup,Cup\r\n,ID,1,1,1,1,1,1,1\r\n\
                ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position\r\n\
                Frame,Time (Seconds),X,Y,Z,W,X,Y,Z\r\n0,0,0,0,0,2,1,2,3\r\n";
    let recording =
        motive::read("local.csv", text.as_bytes(), &ReadOptions::default()).expect("reads");
    assert_eq!(recording.declared_rate_hz, Some(240.0));
    assert_eq!(recording.frame, "motive_local");
    // A quaternion of norm 2 is normalised and counted.
    assert!(
        recording
            .warnings
            .iter()
            .any(|w| w.message.contains("Coordinate Space is 'Local'"))
    );
    assert!(recording.warnings.iter().any(|w| {
        w.message
            .starts_with("1 rotation quaternions were not of unit length")
    }));
}
