//! Integration tests of the KIT Bimanual Actions reader, on the take written by
//! `examples/tools/make_kit.py` (through a `Folder` over the real filesystem) and on synthetic
//! takes (through an in-memory `Folder`).

#[path = "../../../tests/common/mod.rs"]
mod common;

use std::collections::BTreeMap;
use std::io;
use std::path::PathBuf;
use std::time::Instant;

use duet_frontend::kit::{self, Folder};
use duet_frontend::{Place, ReadError, ReadOptions};
use duet_ir::{Recording, SourceFormat, TimeSource, Track};
use nalgebra::{UnitQuaternion, Vector3};

use common::{Prng, assert_mutations_were_read};

/// A folder on disk, shown to the user by the path it was given as.
struct DiskFolder {
    shown: String,
    path: PathBuf,
}

impl DiskFolder {
    /// `relative` is relative to the repository root.
    fn new(relative: &str) -> Self {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(relative);
        DiskFolder {
            shown: relative.to_owned(),
            path,
        }
    }

    fn dir(&self, sub: &str) -> PathBuf {
        if sub.is_empty() {
            self.path.clone()
        } else {
            self.path.join(sub)
        }
    }
}

impl Folder for DiskFolder {
    fn display(&self) -> String {
        self.shown.clone()
    }

    fn list(&self, sub: &str) -> io::Result<Option<Vec<String>>> {
        let entries = match std::fs::read_dir(self.dir(sub)) {
            Ok(entries) => entries,
            Err(error) if error.kind() == io::ErrorKind::NotFound => return Ok(None),
            Err(error) => return Err(error),
        };
        let mut names = Vec::new();
        for entry in entries {
            names.push(entry?.file_name().to_string_lossy().into_owned());
        }
        Ok(Some(names))
    }

    fn read(&self, sub: &str, name: &str) -> io::Result<Vec<u8>> {
        std::fs::read(self.dir(sub).join(name))
    }
}

/// A folder in memory: sub-folder -> file name -> bytes.
#[derive(Default)]
struct MemoryFolder {
    subs: BTreeMap<String, BTreeMap<String, Vec<u8>>>,
}

impl MemoryFolder {
    /// A take whose `3d_objects` holds `frame_<i>.json` for each text, from `first`.
    fn take(first: u64, frames: &[String]) -> Self {
        let mut folder = MemoryFolder::default();
        for (offset, text) in frames.iter().enumerate() {
            folder.add(
                "3d_objects",
                &format!("frame_{}.json", first + offset as u64),
                text.as_bytes(),
            );
        }
        folder
    }

    fn add(&mut self, sub: &str, name: &str, bytes: &[u8]) {
        self.subs
            .entry(sub.to_owned())
            .or_default()
            .insert(name.to_owned(), bytes.to_vec());
    }
}

impl Folder for MemoryFolder {
    fn display(&self) -> String {
        "memory/take_0".to_owned()
    }

    fn list(&self, sub: &str) -> io::Result<Option<Vec<String>>> {
        if sub.is_empty() {
            let mut names: Vec<String> = self
                .subs
                .keys()
                .filter(|key| !key.is_empty())
                .cloned()
                .collect();
            names.extend(
                self.subs
                    .get("")
                    .into_iter()
                    .flat_map(|files| files.keys().cloned()),
            );
            return Ok(Some(names));
        }
        Ok(self
            .subs
            .get(sub)
            .map(|files| files.keys().cloned().collect()))
    }

    fn read(&self, sub: &str, name: &str) -> io::Result<Vec<u8>> {
        self.subs
            .get(sub)
            .and_then(|files| files.get(name))
            .cloned()
            .ok_or_else(|| io::Error::new(io::ErrorKind::NotFound, format!("{sub}/{name}")))
    }
}

/// One detection as the dataset writes it; `coordinates` are x0, x1, y0, y1, z0, z1 (JSON text).
fn detection(class: &str, instance: &str, coordinates: [&str; 6]) -> String {
    let [x0, x1, y0, y1, z0, z1] = coordinates;
    format!(
        r#"{{"bounding_box": {{"x0": {x0}, "x1": {x1}, "y0": {y0}, "y1": {y1}, "z0": {z0}, "z1": {z1}}}, "past_bounding_box": {{"x0": 0, "x1": 0, "y0": 0, "y1": 0, "z0": 0, "z1": 0}}, "certainty": 0.9, "class_index": 5, "class_name": "{class}", "colour": [0, 200, 0], "instance_name": "{instance}"}}"#
    )
}

/// A detection whose box is centred on (x, y, z) millimetres, 20 mm wide.
fn at(class: &str, instance: &str, centre: [f64; 3]) -> String {
    let [x, y, z] = centre;
    let text = |value: f64| format!("{value:.3}");
    detection(
        class,
        instance,
        [
            &text(x - 10.0),
            &text(x + 10.0),
            &text(y - 10.0),
            &text(y + 10.0),
            &text(z - 10.0),
            &text(z + 10.0),
        ],
    )
}

fn frame(detections: &[String]) -> String {
    format!("[\n{}\n]\n", detections.join(",\n"))
}

fn track<'a>(recording: &'a Recording, name: &str) -> &'a Track {
    let id = recording
        .entity_named(name)
        .unwrap_or_else(|| panic!("no entity '{name}' in {:?}", names(recording)));
    &recording.tracks[id.index()]
}

fn names(recording: &Recording) -> Vec<&str> {
    recording
        .entities
        .iter()
        .map(|entity| entity.name.as_str())
        .collect()
}

fn read_ok(folder: &dyn Folder, options: &ReadOptions) -> Recording {
    kit::read(folder, options).unwrap_or_else(|error| panic!("{error}"))
}

fn read_err(folder: &dyn Folder) -> ReadError {
    match kit::read(folder, &ReadOptions::default()) {
        Ok(_) => panic!("{} should not read", folder.display()),
        Err(error) => error,
    }
}

fn close(a: Vector3<f64>, b: Vector3<f64>, tolerance: f64) -> bool {
    (a - b).norm() < tolerance
}

const EXAMPLE: &str = "examples/kit/pouring_take_0";

#[test]
fn example_take_reads_hands_objects_and_noise() {
    let recording = read_ok(&DiskFolder::new(EXAMPLE), &ReadOptions::default());
    assert_eq!(recording.format, SourceFormat::Kit);
    assert_eq!(
        recording.time_source,
        TimeSource::FrameIndex { rate_given: false }
    );
    assert_eq!(recording.declared_rate_hz, Some(30.0));
    let mut sorted = names(&recording);
    sorted.sort_unstable();
    assert_eq!(sorted, ["LeftHand", "RightHand", "bottle", "cup"]);
    assert!(
        recording
            .entities
            .iter()
            .all(|entity| !entity.orientation_known)
    );
    assert!((recording.duration_s() - 149.0 / 30.0).abs() < 1e-9);
    // Frame 40's LeftHand box and frame 97's bottle box are NaN: skipped, not zero.
    assert_eq!(track(&recording, "LeftHand").len(), 149);
    assert_eq!(track(&recording, "bottle").len(), 149);
    assert_eq!(track(&recording, "cup").len(), 150);
    let left = track(&recording, "LeftHand");
    assert!(
        !left
            .times
            .iter()
            .any(|time| (time - 40.0 / 30.0).abs() < 1e-9)
    );
    assert!(
        recording.warnings.iter().any(|w| w.message.starts_with(
            "2 boxes with NaN or infinite coordinates were skipped (LeftHand 1, bottle 1)"
        )),
        "{:?}",
        recording.warnings
    );
    // Frame 120 has a spurious second RightHand 0.4 m away: one sample, the near one.
    let right = track(&recording, "RightHand");
    assert_eq!(right.len(), 150);
    assert_eq!(recording.duplicates_conflicting, 1);
    let jump = (right.poses[120].translation.vector - right.poses[119].translation.vector).norm();
    assert!(jump < 0.05, "kept the ghost: jump {jump}");
    // Identity rotations by convention.
    assert!(
        right
            .poses
            .iter()
            .all(|pose| pose.rotation == UnitQuaternion::identity())
    );
    // The bottle rises from the table (y = -280 mm) to over the cup (y = -70 mm): Z up.
    let bottle = track(&recording, "bottle");
    let start = bottle.poses[0].translation.vector;
    let top = bottle
        .poses
        .iter()
        .map(|pose| pose.translation.z)
        .fold(f64::MIN, f64::max);
    assert!((start.z + 0.28).abs() < 0.02, "start {start:?}");
    assert!((top + 0.07).abs() < 0.03, "top {top}");
    // z = -1050 mm (in front of the camera) is y' = +1.05 m.
    assert!((start.y - 1.05).abs() < 0.02, "start {start:?}");
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note.starts_with("150 frames (frame_0.json to frame_149.json) at 30 Hz")),
        "{:?}",
        recording.notes
    );
}

#[test]
fn the_3d_objects_folder_itself_is_accepted() {
    let take = read_ok(&DiskFolder::new(EXAMPLE), &ReadOptions::default());
    let objects = read_ok(
        &DiskFolder::new(&format!("{EXAMPLE}/3d_objects")),
        &ReadOptions::default(),
    );
    assert_eq!(objects.sample_count(), take.sample_count());
    assert_eq!(objects.tracks, take.tracks);
}

#[test]
fn exact_values_units_and_frame() {
    let frames: Vec<String> = (0..4)
        .map(|i| {
            frame(&[
                at("cup", "", [10.0 * i as f64, 20.0, -1000.0]),
                at("LeftHand", "", [300.0, 0.0, -900.0]),
            ])
        })
        .collect();
    let recording = read_ok(&MemoryFolder::take(0, &frames), &ReadOptions::default());
    let cup = track(&recording, "cup");
    assert_eq!(cup.times, vec![0.0, 1.0 / 30.0, 2.0 / 30.0, 3.0 / 30.0]);
    for (i, pose) in cup.poses.iter().enumerate() {
        // (10 i, 20, -1000) mm, y up  ->  (0.01 i, 1.0, 0.02) m, Z up.
        assert!(
            close(
                pose.translation.vector,
                Vector3::new(0.01 * i as f64, 1.0, 0.02),
                1e-12
            ),
            "{:?}",
            pose.translation.vector
        );
    }
    let left = track(&recording, "LeftHand");
    assert!(close(
        left.poses[0].translation.vector,
        Vector3::new(0.3, 0.9, 0.0),
        1e-12
    ));
    assert!(recording.warnings.is_empty(), "{:?}", recording.warnings);
}

#[test]
fn a_given_rate_sets_the_times() {
    let frames: Vec<String> = (0..3)
        .map(|i| frame(&[at("cup", "", [i as f64, 0.0, 0.0])]))
        .collect();
    let options = ReadOptions {
        frame_rate_hz: Some(15.0),
        ..ReadOptions::default()
    };
    let recording = read_ok(&MemoryFolder::take(0, &frames), &options);
    assert_eq!(
        recording.time_source,
        TimeSource::FrameIndex { rate_given: true }
    );
    assert_eq!(recording.declared_rate_hz, Some(15.0));
    assert_eq!(
        track(&recording, "cup").times,
        vec![0.0, 1.0 / 15.0, 2.0 / 15.0]
    );

    for bad in [0.0, -30.0, f64::NAN] {
        let options = ReadOptions {
            frame_rate_hz: Some(bad),
            ..ReadOptions::default()
        };
        let error = kit::read(&MemoryFolder::take(0, &frames), &options)
            .expect_err("a bad rate is an error");
        assert!(
            error.message.contains("is not a positive number"),
            "{error}"
        );
    }
}

#[test]
fn a_missing_frame_is_named_with_the_frames_that_exist() {
    let error = read_err(&DiskFolder::new("tests/data/kit/bad_missing_frame"));
    assert_eq!(
        error.to_string(),
        "tests/data/kit/bad_missing_frame/3d_objects: frame_17.json is missing (frames 0..=16 and 18..=24 exist); expected one file per frame, frame_0.json to frame_24.json without gaps"
    );
}

#[test]
fn broken_json_names_file_line_and_column() {
    let error = read_err(&DiskFolder::new("tests/data/kit/bad_broken_json"));
    assert_eq!(
        error.file,
        "tests/data/kit/bad_broken_json/3d_objects/frame_1.json"
    );
    assert_eq!(error.place, Place::Line(3));
    // The comma is missing before "class_index": serde_json points at its opening quote.
    let line = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/kit/bad_broken_json/3d_objects/frame_1.json"),
    )
    .expect("fixture")
    .lines()
    .nth(2)
    .expect("line 3")
    .to_owned();
    let column = line.find("0.95 \"class_index\"").expect("the broken spot") + "0.95 \"".len();
    assert_eq!(
        error.message,
        format!("not valid JSON at column {column}: expected `,` or `}}`")
    );
    assert!(
        error
            .expected
            .as_deref()
            .is_some_and(|e| e.starts_with("a JSON array of objects")),
        "{error}"
    );
}

#[test]
fn a_string_coordinate_is_an_error_with_what_was_expected() {
    let error = read_err(&DiskFolder::new("tests/data/kit/bad_wrong_type"));
    assert_eq!(
        error.file,
        "tests/data/kit/bad_wrong_type/3d_objects/frame_0.json"
    );
    assert_eq!(error.place, Place::Line(2));
    assert!(
        error.message.starts_with("not a KIT frame at column "),
        "{error}"
    );
    assert!(
        error
            .message
            .contains("invalid type: string \"left\", expected a number in millimetres"),
        "{error}"
    );
}

#[test]
fn folders_without_frames_say_what_they_hold() {
    let error = read_err(&DiskFolder::new("tests/data/kit/bad_no_objects"));
    assert_eq!(error.place, Place::File);
    assert_eq!(error.file, "tests/data/kit/bad_no_objects");
    assert_eq!(
        error.message,
        "no 3d_objects folder and no frame_<i>.json files (it holds 2d_objects)"
    );

    let error = read_err(&DiskFolder::new("tests/data/kit/bad_empty_objects"));
    assert_eq!(
        error.to_string(),
        "tests/data/kit/bad_empty_objects/3d_objects: the folder holds no frame_<i>.json files; expected one file per frame: frame_0.json, frame_1.json, …"
    );

    let error = read_err(&DiskFolder::new("tests/data/kit/does_not_exist"));
    assert_eq!(error.message, "the folder does not exist");
}

#[test]
fn nan_null_and_infinity_boxes_are_skipped_and_counted() {
    let frames = vec![
        frame(&[
            at("cup", "", [0.0, 0.0, 0.0]),
            at("bottle", "", [100.0, 0.0, 0.0]),
        ]),
        // Python's bare tokens, and null as C++ writers put NaN.
        frame(&[
            detection("cup", "", ["NaN", "NaN", "NaN", "NaN", "NaN", "NaN"]),
            detection("bottle", "", ["null", "1", "2", "3", "4", "5"]),
        ]),
        frame(&[
            detection("cup", "", ["-Infinity", "1", "2", "3", "4", "Infinity"]),
            at("bottle", "", [100.0, 0.0, 0.0]),
        ]),
        frame(&[
            at("cup", "", [0.0, 0.0, 0.0]),
            at("bottle", "", [100.0, 0.0, 0.0]),
        ]),
    ];
    let recording = read_ok(&MemoryFolder::take(0, &frames), &ReadOptions::default());
    assert_eq!(track(&recording, "cup").len(), 2);
    assert_eq!(track(&recording, "bottle").len(), 3);
    for pose in &track(&recording, "cup").poses {
        assert!(
            pose.translation
                .vector
                .iter()
                .all(|value| value.is_finite())
        );
    }
    assert_eq!(recording.warnings.len(), 1, "{:?}", recording.warnings);
    assert!(
        recording.warnings[0]
            .message
            .starts_with("3 boxes with NaN or infinite coordinates were skipped (bottle 1, cup 2)")
    );

    // A take of nothing but noise has no sample.
    let frames = vec![frame(&[detection(
        "cup",
        "",
        ["NaN", "1", "2", "3", "4", "5"],
    )])];
    let error =
        kit::read(&MemoryFolder::take(0, &frames), &ReadOptions::default()).expect_err("no sample");
    assert!(
        error.message.contains("no frame holds a usable box"),
        "{error}"
    );
}

#[test]
fn duplicated_hands_keep_the_sample_nearest_the_track() {
    let frames = vec![
        frame(&[at("LeftHand", "", [0.0, 0.0, 0.0])]),
        frame(&[
            at("LeftHand", "", [500.0, 0.0, 0.0]),
            at("LeftHand", "", [10.0, 0.0, 0.0]),
        ]),
        frame(&[at("LeftHand", "", [20.0, 0.0, 0.0])]),
    ];
    let recording = read_ok(&MemoryFolder::take(0, &frames), &ReadOptions::default());
    assert_eq!(names(&recording), ["LeftHand"]);
    let left = track(&recording, "LeftHand");
    assert_eq!(left.len(), 3);
    assert!(close(
        left.poses[1].translation.vector,
        Vector3::new(0.01, 0.0, 0.0),
        1e-12
    ));
    assert_eq!(recording.duplicates_conflicting, 1);
}

#[test]
fn unnamed_instances_of_a_class_are_told_apart_by_position() {
    // Two cups, listed in a different order each frame; the left one moves right slowly.
    let frames = vec![
        frame(&[
            at("cup", "", [-200.0, 0.0, 0.0]),
            at("cup", "", [200.0, 0.0, 0.0]),
        ]),
        frame(&[
            at("cup", "", [200.0, 0.0, 0.0]),
            at("cup", "", [-190.0, 0.0, 0.0]),
        ]),
        frame(&[at("cup", "", [-180.0, 0.0, 0.0])]),
        frame(&[
            at("cup", "", [201.0, 0.0, 0.0]),
            at("cup", "", [-170.0, 0.0, 0.0]),
        ]),
    ];
    let recording = read_ok(&MemoryFolder::take(0, &frames), &ReadOptions::default());
    assert_eq!(names(&recording), ["cup", "cup_2"]);
    let xs = |name: &str| -> Vec<f64> {
        track(&recording, name)
            .poses
            .iter()
            .map(|pose| (pose.translation.x * 1000.0).round())
            .collect()
    };
    assert_eq!(xs("cup"), [-200.0, -190.0, -180.0, -170.0]);
    assert_eq!(xs("cup_2"), [200.0, 200.0, 201.0]);
    assert_eq!(recording.duplicates_conflicting, 0);
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note.contains("class 'cup' had up to 2 unnamed instances"))
    );
}

#[test]
fn instance_names_and_hand_classes_name_the_entities() {
    let frames = vec![frame(&[
        at("cup", "red_cup", [0.0, 0.0, 0.0]),
        at("cup", "", [100.0, 0.0, 0.0]),
        at("lefthand", "", [200.0, 0.0, 0.0]),
        at("RightHand", "hand_7", [300.0, 0.0, 0.0]),
    ])];
    let recording = read_ok(&MemoryFolder::take(0, &frames), &ReadOptions::default());
    // Named entities are made as they are read; unnamed ones after them, per frame.
    assert_eq!(
        names(&recording),
        ["red_cup", "LeftHand", "RightHand", "cup"]
    );

    // An explicit instance called like the class pushes the unnamed one to cup_2.
    let frames = vec![frame(&[
        at("cup", "cup", [0.0, 0.0, 0.0]),
        at("cup", "", [100.0, 0.0, 0.0]),
    ])];
    let recording = read_ok(&MemoryFolder::take(0, &frames), &ReadOptions::default());
    assert_eq!(names(&recording), ["cup", "cup_2"]);

    let frames = vec![frame(&[at("", "", [0.0, 0.0, 0.0])])];
    let error =
        kit::read(&MemoryFolder::take(0, &frames), &ReadOptions::default()).expect_err("nameless");
    assert_eq!(error.file, "memory/take_0/3d_objects/frame_0.json");
    assert!(
        error.message.contains("empty class_name and instance_name"),
        "{error}"
    );
}

#[test]
fn frame_files_in_natural_order_other_files_ignored_and_a_late_start() {
    let mut folder = MemoryFolder::default();
    for i in [3u64, 10, 4, 5, 6, 7, 8, 9] {
        folder.add(
            "3d_objects",
            &format!("frame_{i}.json"),
            frame(&[at("cup", "", [i as f64, 0.0, 0.0])]).as_bytes(),
        );
    }
    folder.add("3d_objects", ".DS_Store", b"\x00\x01");
    folder.add("3d_objects", "frame_3.json.bak", b"garbage");
    let recording = read_ok(&folder, &ReadOptions::default());
    let cup = track(&recording, "cup");
    assert_eq!(cup.len(), 8);
    let xs: Vec<f64> = cup
        .poses
        .iter()
        .map(|pose| (pose.translation.x * 1000.0).round())
        .collect();
    assert_eq!(xs, [3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]);
    assert!((recording.time_origin_s - 0.1).abs() < 1e-12);
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note == "the frames start at frame 3, not 0")
    );
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note.starts_with("2 files that are not frame_<i>.json were ignored"))
    );

    folder.add("3d_objects", "frame_007.json", b"[]");
    let error = read_err(&folder);
    assert_eq!(
        error.message,
        "frame_007.json and frame_7.json are both frame 7"
    );
}

#[test]
fn mutated_takes_never_panic_or_hang() {
    let started = Instant::now();
    let example = DiskFolder::new(EXAMPLE);
    let originals: Vec<Vec<u8>> = (38..44)
        .map(|i| {
            example
                .read("3d_objects", &format!("frame_{i}.json"))
                .expect("example frame")
        })
        .collect();
    let mut prng = Prng(0x0DDB_1A5E_5BAD_5EED);
    let interesting = [
        b'"', b',', b'{', b'}', b'[', b']', b':', b'-', b'N', b'9', b'e', 0xFF, b'\n',
    ];
    let mut outcomes = [0usize; 2];
    for round in 0..300 {
        let mut frames = originals.clone();
        let victim = prng.below(frames.len());
        let bytes = &mut frames[victim];
        match round % 5 {
            4 => {
                // Drop a frame or rename the class of a box.
                if prng.below(2) == 0 {
                    frames.remove(victim);
                } else {
                    let text =
                        String::from_utf8_lossy(bytes).replacen("\"cup\"", "\"RightHand\"", 1);
                    *bytes = text.into_bytes();
                }
            }
            kind => prng.mutate(bytes, kind, &interesting, 120),
        }
        let mut folder = MemoryFolder::default();
        for (i, bytes) in frames.iter().enumerate() {
            folder.add("3d_objects", &format!("frame_{i}.json"), bytes);
        }
        let result = kit::read(&folder, &ReadOptions::default());
        outcomes[usize::from(result.is_ok())] += 1;
    }
    assert_mutations_were_read(outcomes, started);
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let text = format!("\u{feff}{}", frame(&[at("cup", "", [0.0, 0.0, 0.0])]));
    let recording = read_ok(&MemoryFolder::take(0, &[text]), &ReadOptions::default());
    assert_eq!(track(&recording, "cup").len(), 1);
}
