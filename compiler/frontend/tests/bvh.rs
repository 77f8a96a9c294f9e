//! Integration tests of the BVH reader: forward kinematics and channel orders, several roots,
//! folder takes and their names, units (manifest and guessed), Y-up to Z-up, every error at
//! its place, mutations, and the real ManipNet takes in `../shared/real/manipnet/`.

#[path = "../../../tests/common/mod.rs"]
mod common;

use std::collections::BTreeMap;
use std::time::Instant;

use common::{Prng, assert_mutations_were_read, real_data};

use duet_frontend::bvh::{self, JointRequest};
use duet_frontend::kit::Folder;
use duet_frontend::scene::{self, HandChoice, HandOverrides};
use duet_frontend::{LengthUnit, ReadError, ReadOptions};
use duet_ir::{Code, Recording, SourceFormat, TimeSource};
use nalgebra::{UnitQuaternion, Vector3};

/// A folder in memory.
struct MemFolder {
    name: String,
    files: BTreeMap<String, Vec<u8>>,
}

impl MemFolder {
    fn new(name: &str, files: &[(&str, &str)]) -> Self {
        MemFolder {
            name: name.to_owned(),
            files: files
                .iter()
                .map(|(name, text)| ((*name).to_owned(), text.as_bytes().to_vec()))
                .collect(),
        }
    }
}

impl Folder for MemFolder {
    fn display(&self) -> String {
        self.name.clone()
    }

    fn list(&self, sub: &str) -> std::io::Result<Option<Vec<String>>> {
        Ok(sub.is_empty().then(|| self.files.keys().cloned().collect()))
    }

    fn read(&self, _sub: &str, name: &str) -> std::io::Result<Vec<u8>> {
        self.files
            .get(name)
            .cloned()
            .ok_or_else(|| std::io::Error::from(std::io::ErrorKind::NotFound))
    }
}

/// Disk folders for the real takes.
struct DiskFolder(std::path::PathBuf);

impl Folder for DiskFolder {
    fn display(&self) -> String {
        self.0.display().to_string()
    }

    fn list(&self, sub: &str) -> std::io::Result<Option<Vec<String>>> {
        let mut names = Vec::new();
        for entry in std::fs::read_dir(self.0.join(sub))? {
            names.push(entry?.file_name().to_string_lossy().into_owned());
        }
        Ok(Some(names))
    }

    fn read(&self, sub: &str, name: &str) -> std::io::Result<Vec<u8>> {
        std::fs::read(self.0.join(sub).join(name))
    }
}

fn metres() -> ReadOptions {
    ReadOptions {
        length_unit: Some(LengthUnit::Metres),
        ..ReadOptions::default()
    }
}

fn with_joints(names: &[&str]) -> ReadOptions {
    ReadOptions {
        joints: names
            .iter()
            .enumerate()
            .map(|(index, name)| JointRequest {
                name: (*name).to_owned(),
                file: "scene.toml".to_owned(),
                line: 2 + index as u64,
            })
            .collect(),
        ..metres()
    }
}

fn read(text: &str, options: &ReadOptions) -> Result<Recording, ReadError> {
    bvh::read("t.bvh", text.as_bytes(), options)
}

fn read_ok(text: &str, options: &ReadOptions) -> Recording {
    read(text, options).unwrap_or_else(|error| panic!("{error}"))
}

fn read_err(text: &str) -> String {
    match read(text, &metres()) {
        Ok(_) => panic!("should not read:\n{text}"),
        Err(error) => error.to_string(),
    }
}

fn position(recording: &Recording, name: &str, frame: usize) -> Vector3<f64> {
    let id = recording
        .entity_named(name)
        .unwrap_or_else(|| panic!("no entity '{name}'"));
    recording.tracks[id.index()].poses[frame].translation.vector
}

fn rotation(recording: &Recording, name: &str, frame: usize) -> UnitQuaternion<f64> {
    let id = recording
        .entity_named(name)
        .unwrap_or_else(|| panic!("no entity '{name}'"));
    recording.tracks[id.index()].poses[frame].rotation
}

fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
    (a - Vector3::from(b)).norm() < 1e-9
}

/// A root with six channels and one child joint one unit along X, with the child's rotation
/// channels in `order`; `frame` is the line of values.
fn arm(order: &str, frame: &str) -> String {
    format!(
        "HIERARCHY\nROOT base\n{{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition {order}\n  JOINT tip\n  {{\n    OFFSET 1 0 0\n    CHANNELS 1 Xrotation\n    End Site\n    {{\n      OFFSET 1 0 0\n    }}\n  }}\n}}\nMOTION\nFrames: 1\nFrame Time: 0.5\n{frame}\n"
    )
}

#[test]
fn a_turn_of_the_parent_moves_the_child() {
    // 90° about BVH's vertical Y takes the child from +X to -Z (BVH), which is +Y in Duet's
    // Z-up frame (x' = x, y' = -z, z' = y).
    let recording = read_ok(
        &arm("Zrotation Xrotation Yrotation", "0 0 0 0 0 90 0"),
        &with_joints(&["tip"]),
    );
    assert!(close(position(&recording, "base", 0), [0.0, 0.0, 0.0]));
    assert!(
        close(position(&recording, "tip", 0), [0.0, 1.0, 0.0]),
        "{}",
        position(&recording, "tip", 0)
    );
    // And it is a turn about Duet's vertical Z.
    let (axis, angle) = rotation(&recording, "base", 0)
        .axis_angle()
        .expect("a turn");
    assert!((axis.into_inner() - Vector3::z()).norm() < 1e-9);
    assert!((angle - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
}

#[test]
fn rotation_channels_apply_in_the_order_written() {
    // Intrinsic Y then X (R = Ry(90)·Rx(90)) takes +X to +X·… : Rx keeps X, Ry takes it to -Z.
    let y_then_x = read_ok(
        &arm("Yrotation Xrotation Zrotation", "0 0 0 90 90 0 0"),
        &with_joints(&["tip"]),
    );
    // Rx(90)·(1,0,0) = (1,0,0); Ry(90)·(1,0,0) = (0,0,-1) in BVH: Duet (0, 1, 0).
    assert!(
        close(position(&y_then_x, "tip", 0), [0.0, 1.0, 0.0]),
        "{}",
        position(&y_then_x, "tip", 0)
    );
    // X then Y (R = Rx(90)·Ry(90)): Ry takes +X to -Z, Rx takes -Z to +Y (BVH): Duet (0, 0, 1).
    let x_then_y = read_ok(
        &arm("Xrotation Yrotation Zrotation", "0 0 0 90 90 0 0"),
        &with_joints(&["tip"]),
    );
    assert!(
        close(position(&x_then_y, "tip", 0), [0.0, 0.0, 1.0]),
        "{}",
        position(&x_then_y, "tip", 0)
    );
}

#[test]
fn position_channels_add_to_the_offset_and_y_up_becomes_z_up() {
    let text = "HIERARCHY\nROOT cup\n{\n OFFSET 1 0 0\n CHANNELS 3 Zposition Yposition Xposition\n}\nMOTION\nFrames: 2\nFrame Time: 0.25\n3 2 0\n\n3 2 1\n";
    let recording = read_ok(text, &metres());
    // Frame 0: BVH (1, 2, 3) → Duet (1, -3, 2).
    assert!(close(position(&recording, "cup", 0), [1.0, -3.0, 2.0]));
    assert!(close(position(&recording, "cup", 1), [2.0, -3.0, 2.0]));
    assert_eq!(rotation(&recording, "cup", 0), UnitQuaternion::identity());
    let track = &recording.tracks[0];
    assert_eq!(track.times, vec![0.0, 0.25]);
    assert_eq!(recording.format, SourceFormat::Bvh);
    assert_eq!(recording.time_source, TimeSource::FrameTime);
    assert_eq!(recording.declared_rate_hz, Some(4.0));
}

#[test]
fn several_roots_are_entities_named_by_their_roots() {
    let text = "HIERARCHY\nROOT RightHand\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nROOT LeftHand\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nROOT box\n{\n OFFSET 0 0 0\n CHANNELS 3 Xposition Yposition Zposition\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n1 0 0 2 0 0 3 0 0\n";
    let mut recording = read_ok(text, &metres());
    let names: Vec<&str> = recording
        .entities
        .iter()
        .map(|entity| entity.name.as_str())
        .collect();
    assert_eq!(names, ["RightHand", "LeftHand", "box"]);
    assert!(close(position(&recording, "LeftHand", 0), [2.0, 0.0, 0.0]));
    assert!(close(position(&recording, "box", 0), [3.0, 0.0, 0.0]));
    let report = scene::apply(&mut recording, "t.bvh", None, &HandOverrides::default())
        .expect("hands recognised");
    assert_eq!(report.right, HandChoice::Recognised("RightHand".into()));
}

const HAND: &str = "HIERARCHY\nROOT WRIST\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n JOINT INDEX_MCP\n {\n  OFFSET 0.3 0 0\n  CHANNELS 3 Yrotation Xrotation Zrotation\n  JOINT INDEX_PIP\n  {\n   OFFSET 0.25 0 0\n   CHANNELS 3 Yrotation Xrotation Zrotation\n   End Site\n   {\n    OFFSET 0.2 0 0\n   }\n  }\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.008333334\n1 3 2 0 0 0 0 0 0 0 0 0\n1 3 2 0 0 0 0 0 0 0 0 0\n";

const CUP: &str = "HIERARCHY\nROOT cup1\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Yrotation Xrotation Zrotation\n End Site\n {\n  OFFSET 0 0 0\n }\n}\nMOTION\nFrames: 2\nFrame Time: 0.008333334\n1.5 3.5 2 0 0 0\n1.5 3.5 2 0 0 0\n";

#[test]
fn a_folder_take_names_entities_by_file_and_guesses_the_unit_from_the_hands() {
    let folder = MemFolder::new(
        "take",
        &[
            ("rightHand.bvh", HAND),
            ("leftHand.bvh", HAND),
            ("cup1.bvh", CUP),
            ("scene.toml", ""),
        ],
    );
    let mut recording = bvh::read_folder(&folder, &ReadOptions::default()).expect("reads");
    let names: Vec<&str> = recording
        .entities
        .iter()
        .map(|entity| entity.name.as_str())
        .collect();
    assert_eq!(names, ["cup1", "leftHand", "rightHand"]);
    // Bones of 0.2–0.3 units with finger names: decimetres, and the user hears so.
    let warning = recording
        .warnings
        .iter()
        .find(|warning| warning.message.contains("guessed decimetres"))
        .unwrap_or_else(|| panic!("{:?}", recording.warnings));
    assert_eq!(warning.code, Code::ReadNote);
    assert!(warning.message.contains("[units] length"), "{warning}");
    // The root-only cup takes the hands' unit: 3.5 dm up.
    assert!(close(position(&recording, "cup1", 0), [0.15, -0.2, 0.35]));
    assert!(
        recording
            .notes
            .iter()
            .any(|note| note.contains("1 files that are not .bvh"))
    );
    // The file names are recognised as hands without a manifest.
    let report =
        scene::apply(&mut recording, "take", None, &HandOverrides::default()).expect("applies");
    assert_eq!(report.right, HandChoice::Recognised("rightHand".into()));
    assert_eq!(report.left, HandChoice::Recognised("leftHand".into()));
}

#[test]
fn the_manifest_unit_wins_and_bodies_guess_centimetres() {
    let in_cm = ReadOptions {
        length_unit: Some(LengthUnit::Centimetres),
        ..ReadOptions::default()
    };
    let recording = bvh::read("hand.bvh", HAND.as_bytes(), &in_cm).expect("reads");
    assert!(close(position(&recording, "WRIST", 0), [0.01, -0.02, 0.03]));
    assert!(
        !recording
            .warnings
            .iter()
            .any(|warning| warning.message.contains("guessed"))
    );
    // The same bones without finger names, 30 units long: a body in centimetres.
    let body = HAND
        .replace("INDEX_MCP", "Hips")
        .replace("INDEX_PIP", "Spine")
        .replace("0.3 0 0", "30 0 0")
        .replace("0.25 0 0", "25 0 0")
        .replace("0.2 0 0", "20 0 0");
    let recording = bvh::read("body.bvh", body.as_bytes(), &ReadOptions::default()).expect("reads");
    assert!(
        recording
            .warnings
            .iter()
            .any(|warning| warning.message.contains("guessed centimetres")),
        "{:?}",
        recording.warnings
    );
    // Without any bone: metres, said.
    let recording = bvh::read("cup.bvh", CUP.as_bytes(), &ReadOptions::default()).expect("reads");
    assert!(close(position(&recording, "cup1", 0), [1.5, -2.0, 3.5]));
    assert!(
        recording
            .warnings
            .iter()
            .any(|warning| warning.message.contains("read as metres"))
    );
}

#[test]
fn manifest_joints_become_entities_and_bad_names_are_located() {
    let folder = MemFolder::new("take", &[("rightHand.bvh", HAND), ("leftHand.bvh", HAND)]);
    // Unqualified, the joint is in both skeletons.
    let error = bvh::read_folder(&folder, &with_joints(&["INDEX_PIP"])).unwrap_err();
    assert_eq!(
        error.to_string(),
        "scene.toml:2: [bvh] joints: 'INDEX_PIP' is a joint of several skeletons; expected one of leftHand/INDEX_PIP, rightHand/INDEX_PIP (entity/joint)"
    );
    let recording =
        bvh::read_folder(&folder, &with_joints(&["rightHand/INDEX_PIP"])).expect("reads");
    // In metres: the wrist at BVH (1, 3, 2), the PIP 0.55 along X.
    assert!(close(
        position(&recording, "rightHand/INDEX_PIP", 0),
        [1.55, -2.0, 3.0]
    ));
    let error =
        bvh::read_folder(&folder, &with_joints(&["leftHand/INDEX_PIP", "INDX_MCP"])).unwrap_err();
    let text = error.to_string();
    assert!(
        text.starts_with("scene.toml:3: [bvh] joints: 'INDX_MCP' is not a joint of the recording; expected a joint name or entity/joint; the closest are 'INDEX_MCP'"),
        "{text}"
    );
}

#[test]
fn errors_name_the_line_and_the_channel() {
    let good = arm("Zrotation Xrotation Yrotation", "0 0 0 0 0 0 0");
    let cases: Vec<(String, &str)> = vec![
        (String::new(), "t.bvh: the file is empty"),
        (
            "time,entity,x\n".into(),
            "t.bvh:1: the file starts with 'time,entity,x', not HIERARCHY: it is not BVH",
        ),
        (
            good.replace("0 0 0 0 0 0 0", "0 0 0 0 x 0 0"),
            "t.bvh:19: column 'base Xrotation': 'x' is not a number",
        ),
        (
            good.replace("0 0 0 0 0 0 0", "0 0 0 0 0 0 inf"),
            "t.bvh:19: column 'tip Xrotation': 'inf' is not a finite number",
        ),
        (
            good.replace("0 0 0 0 0 0 0", "0 0 0 0 0"),
            "t.bvh:19: column 'base Yrotation': the frame line ends after 5 values; expected 7 values",
        ),
        (
            good.replace("0 0 0 0 0 0 0", "0 0 0 0 0 0 0 0"),
            "t.bvh:19: the frame line has 8 values; expected 7 values",
        ),
        (
            good.replace("Zrotation Xrotation", "Zrotation Wrotation"),
            "t.bvh:5: unknown channel 'Wrotation' of joint 'base'",
        ),
        (
            good.replace("Frames: 1", "Frames: 2"),
            "t.bvh:17: Frames: 2, but the file has 1 frame lines",
        ),
        (
            good.replace("Frames: 1", "Frames: 0"),
            "t.bvh:19: a frame line beyond the 0 frames",
        ),
        (
            good.replace("Frames: 1", "Frames: many"),
            "t.bvh:17: Frames: 'many' is not a whole number",
        ),
        (
            good.replace("Frame Time: 0.5", "Frame Time: 0"),
            "t.bvh:18: Frame Time '0' is not a positive number",
        ),
        (
            good.replace("  JOINT tip\n  {", "  JOINT tip\n  OFFSET"),
            "t.bvh:7: 'OFFSET' after 'tip' (line 6), not '{'",
        ),
        (
            good.replace("    }\n  }\n}\n", "    }\n  }\n"),
            "t.bvh:15: MOTION inside the hierarchy: joint 'base' (line 2) is not closed",
        ),
        (
            good.replace(
                "OFFSET 1 0 0\n    CHANNELS",
                "OFFSET 1 zero 0\n    CHANNELS",
            ),
            "t.bvh:8: OFFSET Y: 'zero' is not a number",
        ),
        (
            good.replace("    OFFSET 1 0 0\n    CHANNELS", "    CHANNELS"),
            "t.bvh:6: joint 'tip' has no OFFSET",
        ),
        (
            good.replace("CHANNELS 1 Xrotation", "CHANNELS two Xrotation"),
            "t.bvh:9: CHANNELS count 'two' is not a whole number",
        ),
        (
            good.replace("MOTION", "MOTON"),
            "t.bvh:16: unexpected 'MOTON' in the hierarchy; expected ROOT or MOTION",
        ),
        (
            "HIERARCHY\nROOT a\n{\n".into(),
            "t.bvh:3: the file ends inside the hierarchy: joint 'a' (line 2) is not closed",
        ),
    ];
    for (text, expected) in cases {
        let error = read_err(&text);
        assert!(
            error.starts_with(expected),
            "got:      {error}\nexpected: {expected}…"
        );
    }
}

#[test]
fn files_of_a_take_must_share_the_clock() {
    let short = CUP
        .replace("Frames: 2", "Frames: 1")
        .replace("1.5 3.5 2 0 0 0\n1.5", "1.5");
    let folder = MemFolder::new("take", &[("a.bvh", HAND), ("b.bvh", &short)]);
    let error = bvh::read_folder(&folder, &metres()).unwrap_err();
    assert_eq!(
        error.to_string(),
        "take/b.bvh:12: Frames: 1, but take/a.bvh has Frames: 2; expected the same frame count in every file of one take (they share one clock)"
    );
    let slow = CUP.replace("0.008333334", "0.01");
    let folder = MemFolder::new("take", &[("a.bvh", HAND), ("b.bvh", &slow)]);
    let error = bvh::read_folder(&folder, &metres()).unwrap_err();
    assert!(
        error
            .to_string()
            .starts_with("take/b.bvh:13: Frame Time 0.01 s, but take/a.bvh has 0.008333334 s"),
        "{error}"
    );
    let empty = MemFolder::new("take", &[("notes.txt", "")]);
    assert!(
        bvh::read_folder(&empty, &metres())
            .unwrap_err()
            .to_string()
            .contains("holds no .bvh files")
    );
}

#[test]
fn a_hostile_frame_count_is_refused_without_allocating_it() {
    let started = Instant::now();
    let text = arm("Zrotation Xrotation Yrotation", "0 0 0 0 0 0 0")
        .replace("Frames: 1", "Frames: 18446744073709551615");
    let error = read_err(&text);
    assert!(error.contains("but the file has 1 frame lines"), "{error}");
    assert!(started.elapsed().as_secs() < 1);
}

#[test]
fn mutated_files_never_panic_or_hang() {
    let started = Instant::now();
    let fixtures = [
        HAND.to_owned(),
        CUP.to_owned(),
        arm("Zrotation Xrotation Yrotation", "0 0 0 10 20 30 40"),
    ];
    let mut prng = Prng(0x2545_F491_4F6C_DD1D);
    let interesting = [
        b'{', b'}', b'\n', b' ', b'-', b'.', b'e', b'9', b'0', 0xFF, b'X',
    ];
    let mut outcomes = [0usize; 2];
    for fixture in &fixtures {
        for round in 0..300 {
            let mut input = fixture.as_bytes().to_vec();
            prng.mutate(&mut input, round % 4, &interesting, 40);
            let result = bvh::read("mutated.bvh", &input, &ReadOptions::default());
            outcomes[usize::from(result.is_ok())] += 1;
        }
    }
    assert_mutations_were_read(outcomes, started);
}

/// The three ManipNet takes: 4000 frames at 120 Hz, two hands named by their files and the
/// object, decimetres guessed.
#[test]
fn manipnet_takes_read_as_two_hands_and_an_object() {
    let Some(manipnet) = real_data("manipnet") else {
        return;
    };
    for take in ["cup1", "mug1", "teapot2"] {
        let folder = DiskFolder(manipnet.join(take));
        let mut recording = bvh::read_folder(&folder, &ReadOptions::default())
            .unwrap_or_else(|error| panic!("{error}"));
        let mut names: Vec<&str> = recording
            .entities
            .iter()
            .map(|entity| entity.name.as_str())
            .collect();
        names.sort();
        let mut expected = vec!["leftHand", "rightHand", take];
        expected.sort();
        assert_eq!(names, expected, "{take}");
        for track in &recording.tracks {
            assert_eq!(track.times.len(), 4000, "{take}");
        }
        let rate = recording.declared_rate_hz.expect("a rate");
        assert!((rate - 120.0).abs() < 1e-3, "{take}: {rate}");
        assert!(
            recording
                .warnings
                .iter()
                .any(|warning| warning.message.contains("guessed decimetres")),
            "{take}: {:?}",
            recording.warnings
        );
        let object = recording.entity_named(take).expect("object");
        let lowest = recording.tracks[object.index()]
            .poses
            .iter()
            .map(|pose| pose.translation.z)
            .fold(f64::INFINITY, f64::min);
        assert!(
            (0.2..0.6).contains(&lowest),
            "{take}: resting at {lowest} m"
        );
        if take == "cup1" {
            assert!((lowest - 0.35).abs() < 0.03, "cup1 rests at {lowest} m");
        }
        let report =
            scene::apply(&mut recording, take, None, &HandOverrides::default()).expect("hands");
        assert_eq!(report.right, HandChoice::Recognised("rightHand".into()));
        assert_eq!(report.left, HandChoice::Recognised("leftHand".into()));
    }
}
