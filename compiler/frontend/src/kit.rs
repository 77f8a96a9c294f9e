//! KIT Bimanual Actions reader: the 3D object boxes of one take of the derived data.
//!
//! # Layout
//!
//! `bimacs_derived_data/<subject>/<task>/<take>/3d_objects/frame_<i>.json`, one file per
//! frame, ordered by the number `i` (natural order: `frame_2` before `frame_10`). Each file is
//! a JSON array of detections:
//!
//! ```json
//! [{"bounding_box": {"x0": -80.1, "x1": 12.3, "y0": -310.0, "y1": -205.5, "z0": -1010.2, "z1": -940.7},
//!   "past_bounding_box": {…}, "certainty": 0.93, "class_index": 3, "class_name": "cup",
//!   "colour": [0, 255, 0], "instance_name": ""}]
//! ```
//!
//! Only `bounding_box`, `class_name` and `instance_name` are read; the other keys are
//! ignored.
//!
//! # Which folder
//!
//! The user may name the take folder (`…/take_0`, which holds `3d_objects/`) or the
//! `3d_objects` folder itself. The reader lists `3d_objects` first; when that sub-folder does
//! not exist it lists the named folder and uses it when it holds `frame_<i>.json` files.
//! Anything else is an error that says what the folder holds. Other files next to the frames
//! are ignored (and counted in a note).
//!
//! # Values
//!
//! * A sample is the centre of the axis-aligned box, converted from millimetres to metres.
//! * There is no orientation: every entity is position only, with the identity rotation by
//!   convention.
//! * The data's frame is the camera frame rotated to undo the camera tilt: y up. It is
//!   rotated to Duet's Z-up exactly as Motive is ([`crate::motive::y_up_to_z_up`], +90° about
//!   X: `x' = x, y' = -z, z' = y`). This assumes the source frame is right-handed (x right,
//!   y up, z towards the camera), so that objects in front of the camera end up at positive
//!   y'.
//! * Times are `i / rate`: 30 frames per second unless [`ReadOptions::frame_rate_hz`] is given
//!   (83 takes of the dataset were recorded at 15 fps and need it).
//!
//! # Entity names
//!
//! * `class_name` `LeftHand` / `RightHand` (any letter case) are always the entities
//!   `LeftHand` / `RightHand`, so the hand recogniser finds them. A person has one left hand:
//!   two `LeftHand` boxes in one frame are a double detection, and both are kept as samples of
//!   the same entity at the same time; the recording builder keeps the one nearest the track
//!   and counts the conflict.
//! * Other objects are named by a non-empty `instance_name`; boxes sharing an instance name in
//!   one frame are, like hands, double detections of one entity.
//! * Objects with an empty `instance_name` are named by `class_name`. A class may have several
//!   unnamed instances at once (two cups): they are told apart by position. Each frame, the
//!   class's boxes are matched to that class's tracks by nearest last position (greedily, the
//!   closest pair first); a box left over when every track is taken starts a new track named
//!   `<class>_2`, `<class>_3`, … (skipping names already used). At most
//!   [`MAX_UNNAMED_INSTANCES`] tracks per class are made; further boxes join the nearest track
//!   as duplicates. Short-lived spurious instances and far outliers are left to conditioning.
//!
//! # Noise
//!
//! Boxes with a NaN or infinite coordinate are known noise of the dataset (the detector lifts
//! 2D boxes to 3D with the depth image, and a box on missing depth has no 3D extent). They are
//! skipped and counted in a warning: the object is simply not observed in that frame, like an
//! occlusion, and failing the whole take would make real takes unreadable. NaN may be written
//! as `null` (C++ writers) or as the bare tokens `NaN`, `Infinity`, `-Infinity` (Python's
//! `json` module); both are accepted.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fmt;

use duet_ir::{EntityId, Recording, RecordingBuilder, SourceFormat, TimeSource};
use nalgebra::Vector3;
use serde::Deserialize;
use serde::de::{self, Deserializer, Visitor};

use crate::{Place, ReadError, ReadOptions};

/// A folder of files, listed and read by the caller (the CLI does the IO).
pub trait Folder {
    /// How the folder is named to the user.
    fn display(&self) -> String;
    /// Names of the files in the sub-folder `sub` (relative names, any order), or `None` when
    /// the sub-folder does not exist.
    fn list(&self, sub: &str) -> std::io::Result<Option<Vec<String>>>;
    /// The bytes of `sub/name`.
    fn read(&self, sub: &str, name: &str) -> std::io::Result<Vec<u8>>;
}

/// The frame rate of KIT takes when the user gives none.
pub const DEFAULT_RATE_HZ: f64 = 30.0;

/// The sub-folder of a take that holds the 3D object boxes.
pub const OBJECTS_FOLDER: &str = "3d_objects";

/// The most tracks made for the unnamed instances of one class.
pub const MAX_UNNAMED_INSTANCES: usize = 16;

/// Millimetres to metres.
const MM: f64 = 0.001;

/// One detection of a frame file.
#[derive(Debug, Deserialize)]
struct Detection {
    bounding_box: BoundingBox,
    class_name: String,
    #[serde(default)]
    instance_name: Option<String>,
}

/// An axis-aligned box, millimetres.
#[derive(Debug, Deserialize)]
struct BoundingBox {
    #[serde(deserialize_with = "coordinate")]
    x0: f64,
    #[serde(deserialize_with = "coordinate")]
    x1: f64,
    #[serde(deserialize_with = "coordinate")]
    y0: f64,
    #[serde(deserialize_with = "coordinate")]
    y1: f64,
    #[serde(deserialize_with = "coordinate")]
    z0: f64,
    #[serde(deserialize_with = "coordinate")]
    z1: f64,
}

impl BoundingBox {
    /// The centre in metres, Z up; `None` when a coordinate is NaN or infinite.
    fn centre(&self) -> Option<[f64; 3]> {
        let values = [self.x0, self.x1, self.y0, self.y1, self.z0, self.z1];
        if !values.iter().all(|value| value.is_finite()) {
            return None;
        }
        let centre =
            Vector3::new(self.x0 + self.x1, self.y0 + self.y1, self.z0 + self.z1) * (0.5 * MM);
        let up = crate::motive::y_up_to_z_up() * centre;
        // Sums of two huge finite values can overflow.
        up.iter()
            .all(|value| value.is_finite())
            .then(|| [up.x, up.y, up.z])
    }
}

// What `sanitise` turns the bare tokens into: strings of the same length, so serde_json's
// line and column numbers stay those of the file.
const NAN_TEXT: &str = "N";
const INFINITY_TEXT: &str = "Infini";
const MINUS_INFINITY_TEXT: &str = "-Infini";

fn coordinate<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    struct Coordinate;
    impl<'de> Visitor<'de> for Coordinate {
        type Value = f64;
        fn expecting(&self, formatter: &mut fmt::Formatter) -> fmt::Result {
            formatter.write_str("a number in millimetres (or null, NaN, Infinity)")
        }
        fn visit_f64<E: de::Error>(self, value: f64) -> Result<f64, E> {
            Ok(value)
        }
        fn visit_i64<E: de::Error>(self, value: i64) -> Result<f64, E> {
            Ok(value as f64)
        }
        fn visit_u64<E: de::Error>(self, value: u64) -> Result<f64, E> {
            Ok(value as f64)
        }
        fn visit_unit<E: de::Error>(self) -> Result<f64, E> {
            Ok(f64::NAN)
        }
        fn visit_none<E: de::Error>(self) -> Result<f64, E> {
            Ok(f64::NAN)
        }
        fn visit_str<E: de::Error>(self, value: &str) -> Result<f64, E> {
            match value {
                NAN_TEXT => Ok(f64::NAN),
                INFINITY_TEXT => Ok(f64::INFINITY),
                MINUS_INFINITY_TEXT => Ok(f64::NEG_INFINITY),
                _ => Err(E::invalid_type(de::Unexpected::Str(value), &self)),
            }
        }
    }
    deserializer.deserialize_any(Coordinate)
}

/// Replaces the bare tokens `NaN`, `Infinity` and `-Infinity` outside strings (which Python's
/// `json` writes and JSON forbids) by strings of the same length that [`coordinate`] reads.
fn sanitise(bytes: &[u8]) -> Cow<'_, [u8]> {
    let replacements: [(&[u8], String); 3] = [
        (b"-Infinity", format!("\"{MINUS_INFINITY_TEXT}\"")),
        (b"Infinity", format!("\"{INFINITY_TEXT}\"")),
        (b"NaN", format!("\"{NAN_TEXT}\"")),
    ];
    let mut output: Option<Vec<u8>> = None;
    let mut in_string = false;
    let mut escaped = false;
    let mut index = 0;
    while index < bytes.len() {
        let byte = bytes[index];
        if in_string {
            if escaped {
                escaped = false;
            } else if byte == b'\\' {
                escaped = true;
            } else if byte == b'"' {
                in_string = false;
            }
            index += 1;
            continue;
        }
        if byte == b'"' {
            in_string = true;
            index += 1;
            continue;
        }
        let found = replacements
            .iter()
            .find(|(token, _)| bytes[index..].starts_with(token));
        if let Some((token, replacement)) = found {
            let out = output.get_or_insert_with(|| bytes.to_vec());
            out[index..index + token.len()].copy_from_slice(replacement.as_bytes());
            index += token.len();
        } else {
            index += 1;
        }
    }
    match output {
        Some(bytes) => Cow::Owned(bytes),
        None => Cow::Borrowed(bytes),
    }
}

/// `frame_<i>.json` → `i`.
fn frame_index(name: &str) -> Option<u64> {
    let digits = name.strip_prefix("frame_")?.strip_suffix(".json")?;
    if digits.is_empty() || !digits.bytes().all(|byte| byte.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// `a..=b` ranges of consecutive indices, for messages.
fn ranges(indices: &[u64]) -> Vec<(u64, u64)> {
    let mut out: Vec<(u64, u64)> = Vec::new();
    for &index in indices {
        match out.last_mut() {
            Some((_, end)) if end.checked_add(1) == Some(index) => *end = index,
            _ => out.push((index, index)),
        }
    }
    out
}

fn describe_ranges(ranges: &[(u64, u64)]) -> String {
    const SHOWN: usize = 4;
    let text: Vec<String> = ranges
        .iter()
        .take(SHOWN)
        .map(|(start, end)| {
            if start == end {
                format!("{start}")
            } else {
                format!("{start}..={end}")
            }
        })
        .collect();
    let mut out = match text.len() {
        0 => String::new(),
        1 => text[0].clone(),
        n => format!("{} and {}", text[..n - 1].join(", "), text[n - 1]),
    };
    if ranges.len() > SHOWN {
        out.push_str(&format!(" (and {} more ranges)", ranges.len() - SHOWN));
    }
    out
}

fn joined(base: &str, sub: &str) -> String {
    let base = base.trim_end_matches(['/', '\\']);
    if sub.is_empty() {
        base.to_owned()
    } else if base.is_empty() {
        sub.to_owned()
    } else {
        format!("{base}/{sub}")
    }
}

fn io_error(file: String, what: &str, error: &std::io::Error) -> ReadError {
    ReadError::new(file, Place::File, format!("cannot {what}: {error}"))
}

/// Finds the folder of frame files: `3d_objects` inside the take, or the named folder itself.
fn locate(take: &dyn Folder) -> Result<(&'static str, Vec<String>), ReadError> {
    let display = take.display();
    if let Some(names) = take
        .list(OBJECTS_FOLDER)
        .map_err(|error| io_error(joined(&display, OBJECTS_FOLDER), "list the folder", &error))?
    {
        return Ok((OBJECTS_FOLDER, names));
    }
    let Some(names) = take
        .list("")
        .map_err(|error| io_error(display.clone(), "list the folder", &error))?
    else {
        return Err(
            ReadError::new(display, Place::File, "the folder does not exist")
                .expected("a KIT take folder holding 3d_objects/frame_<i>.json"),
        );
    };
    if names.iter().any(|name| frame_index(name).is_some()) {
        return Ok(("", names));
    }
    let mut shown: Vec<&str> = names.iter().map(String::as_str).collect();
    shown.sort_unstable();
    let holds = if shown.is_empty() {
        "it is empty".to_owned()
    } else if shown.len() > 6 {
        format!(
            "it holds {}, … ({} entries)",
            shown[..6].join(", "),
            shown.len()
        )
    } else {
        format!("it holds {}", shown.join(", "))
    };
    Err(ReadError::new(
        display,
        Place::File,
        format!("no 3d_objects folder and no frame_<i>.json files ({holds})"),
    )
    .expected(
        "a KIT take folder (…/<take>, holding 3d_objects/frame_<i>.json) or its 3d_objects folder",
    ))
}

/// The tracks of the unnamed instances of one class.
#[derive(Debug, Default)]
struct ClassTracks {
    tracks: Vec<(EntityId, Option<[f64; 3]>)>,
    most_at_once: usize,
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Reads a KIT take folder (or its `3d_objects` folder) into a recording; see the module
/// documentation for names, units, frame and noise.
pub fn read(take: &dyn Folder, options: &ReadOptions) -> Result<Recording, ReadError> {
    let display = take.display();
    let (rate, rate_given) = match options.frame_rate_hz {
        Some(rate) if rate.is_finite() && rate > 0.0 => (rate, true),
        Some(rate) => {
            return Err(ReadError::new(
                display,
                Place::File,
                format!("the frame rate {rate} Hz is not a positive number"),
            )
            .expected("a frame rate such as 30 or 15 (frames per second)"));
        }
        None => (DEFAULT_RATE_HZ, false),
    };
    let (sub, names) = locate(take)?;
    let folder = joined(&display, sub);

    // Frame files in natural order, without duplicates or gaps.
    let mut frames: Vec<(u64, String)> = Vec::new();
    let mut ignored = 0usize;
    for name in names {
        match frame_index(&name) {
            Some(index) => frames.push((index, name)),
            None => ignored += 1,
        }
    }
    frames.sort();
    if frames.is_empty() {
        return Err(ReadError::new(
            folder,
            Place::File,
            "the folder holds no frame_<i>.json files",
        )
        .expected("one file per frame: frame_0.json, frame_1.json, …"));
    }
    for pair in frames.windows(2) {
        if pair[0].0 == pair[1].0 {
            return Err(ReadError::new(
                folder,
                Place::File,
                format!(
                    "{} and {} are both frame {}",
                    pair[0].1, pair[1].1, pair[0].0
                ),
            )
            .expected("one file per frame"));
        }
    }
    let indices: Vec<u64> = frames.iter().map(|(index, _)| *index).collect();
    let present = ranges(&indices);
    if present.len() > 1 {
        let missing = present[0].1 + 1;
        return Err(ReadError::new(
            folder,
            Place::File,
            format!(
                "frame_{missing}.json is missing (frames {} exist)",
                describe_ranges(&present)
            ),
        )
        .expected(format!(
            "one file per frame, frame_{}.json to frame_{}.json without gaps",
            present[0].0,
            present[present.len() - 1].1
        )));
    }

    let mut builder = RecordingBuilder::new();
    let mut classes: BTreeMap<String, ClassTracks> = BTreeMap::new();
    let mut skipped: BTreeMap<String, usize> = BTreeMap::new();
    let mut detections_read = 0usize;
    for (index, name) in &frames {
        let path = joined(&folder, name);
        let bytes = take
            .read(sub, name)
            .map_err(|error| io_error(path.clone(), "read the frame file", &error))?;
        // A UTF-8 byte-order mark is not JSON; some Windows tools write one.
        let text = bytes.strip_prefix(b"\xef\xbb\xbf").unwrap_or(&bytes);
        let detections: Vec<Detection> =
            serde_json::from_slice(&sanitise(text)).map_err(|error| json_error(&path, &error))?;
        let time = *index as f64 / rate;
        // Unnamed instances, grouped by class, are assigned after the named ones.
        let mut unnamed: BTreeMap<String, Vec<[f64; 3]>> = BTreeMap::new();
        for (number, detection) in detections.iter().enumerate() {
            let class = detection.class_name.trim();
            let instance = detection
                .instance_name
                .as_deref()
                .map(str::trim)
                .unwrap_or("");
            let hand = if class.eq_ignore_ascii_case("LeftHand") {
                Some("LeftHand")
            } else if class.eq_ignore_ascii_case("RightHand") {
                Some("RightHand")
            } else {
                None
            };
            let entity_name = match (hand, instance.is_empty(), class.is_empty()) {
                (Some(hand), _, _) => Some(hand.to_owned()),
                (None, false, _) => Some(instance.to_owned()),
                (None, true, false) => None,
                (None, true, true) => {
                    return Err(ReadError::new(
                        path,
                        Place::File,
                        format!(
                            "detection {} (0-based) has an empty class_name and instance_name",
                            number
                        ),
                    )
                    .expected("a class_name such as \"cup\" or \"LeftHand\""));
                }
            };
            let shown_name = entity_name.clone().unwrap_or_else(|| class.to_owned());
            let Some(centre) = detection.bounding_box.centre() else {
                // Known noise (see the module documentation): not observed in this frame.
                *skipped.entry(shown_name).or_default() += 1;
                continue;
            };
            detections_read += 1;
            match entity_name {
                Some(entity_name) => {
                    let id = builder.entity(&entity_name);
                    builder.set_position_only(id);
                    builder.push_components(id, time, centre, [0.0, 0.0, 0.0, 1.0]);
                }
                None => unnamed.entry(class.to_owned()).or_default().push(centre),
            }
        }
        for (class, boxes) in unnamed {
            let tracks = classes.entry(class.clone()).or_default();
            assign(&mut builder, &class, tracks, &boxes, time);
        }
    }

    let first = frames[0].0;
    let last = frames[frames.len() - 1].0;
    builder.note(format!(
        "{} frames (frame_{first}.json to frame_{last}.json) at {rate} Hz{}",
        frames.len(),
        if rate_given {
            " (given)"
        } else {
            " (the KIT default; takes recorded at 15 fps need the rate given)"
        }
    ));
    if first != 0 {
        builder.note(format!("the frames start at frame {first}, not 0"));
    }
    if ignored > 0 {
        builder.note(format!(
            "{ignored} files that are not frame_<i>.json were ignored in {folder}"
        ));
    }
    builder.note(format!(
        "{detections_read} boxes read: positions are box centres in metres (from millimetres), y-up rotated to Z-up (+90° about X); no orientation"
    ));
    for (class, tracks) in &classes {
        if tracks.most_at_once > 1 {
            builder.note(format!(
                "class '{class}' had up to {} unnamed instances in one frame: told apart by nearest position",
                tracks.most_at_once
            ));
        }
    }
    let total_skipped: usize = skipped.values().sum();
    if total_skipped > 0 {
        let each: Vec<String> = skipped
            .iter()
            .map(|(name, count)| format!("{name} {count}"))
            .collect();
        builder.warn(format!(
            "{total_skipped} boxes with NaN or infinite coordinates were skipped ({}): those objects count as not observed in those frames",
            each.join(", ")
        ));
    }
    builder
        .finish(
            SourceFormat::Kit,
            "kit_camera".to_owned(),
            TimeSource::FrameIndex { rate_given },
            Some(rate),
        )
        .ok_or_else(|| {
            ReadError::new(
                folder,
                Place::File,
                "no frame holds a usable box: there is no sample to read",
            )
            .expected("frames with objects whose bounding boxes are finite")
        })
}

/// Matches one frame's unnamed boxes of a class to the class's tracks, nearest first, and
/// pushes them.
fn assign(
    builder: &mut RecordingBuilder,
    class: &str,
    tracks: &mut ClassTracks,
    boxes: &[[f64; 3]],
    time: f64,
) {
    tracks.most_at_once = tracks.most_at_once.max(boxes.len());
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (track_index, (_, last)) in tracks.tracks.iter().enumerate() {
        if let Some(last) = last {
            for (box_index, centre) in boxes.iter().enumerate() {
                pairs.push((distance(last, centre), track_index, box_index));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut track_taken = vec![false; tracks.tracks.len()];
    let mut owner: Vec<Option<usize>> = vec![None; boxes.len()];
    for (_, track_index, box_index) in pairs {
        if !track_taken[track_index] && owner[box_index].is_none() {
            track_taken[track_index] = true;
            owner[box_index] = Some(track_index);
        }
    }
    for (box_index, centre) in boxes.iter().enumerate() {
        let track_index = match owner[box_index] {
            Some(track_index) => track_index,
            None if tracks.tracks.len() < MAX_UNNAMED_INSTANCES => {
                let id = new_instance(builder, class, tracks.tracks.len());
                tracks.tracks.push((id, None));
                tracks.tracks.len() - 1
            }
            // Too many at once: a duplicate of the nearest track.
            None => nearest_track(tracks, centre),
        };
        let (id, last) = &mut tracks.tracks[track_index];
        builder.set_position_only(*id);
        builder.push_components(*id, time, *centre, [0.0, 0.0, 0.0, 1.0]);
        *last = Some(*centre);
    }
}

fn nearest_track(tracks: &ClassTracks, centre: &[f64; 3]) -> usize {
    let mut best = 0;
    let mut best_distance = f64::INFINITY;
    for (index, (_, last)) in tracks.tracks.iter().enumerate() {
        let d = last
            .as_ref()
            .map_or(f64::INFINITY, |last| distance(last, centre));
        if d < best_distance {
            best = index;
            best_distance = d;
        }
    }
    best
}

/// The entity for the `ordinal`-th (0-based) unnamed instance of a class: `cup`, `cup_2`, …,
/// skipping names some other entity already has.
fn new_instance(builder: &mut RecordingBuilder, class: &str, ordinal: usize) -> EntityId {
    let mut suffix = ordinal + 1;
    loop {
        let name = if suffix == 1 {
            class.to_owned()
        } else {
            format!("{class}_{suffix}")
        };
        let before = builder.entity_count();
        let id = builder.entity(&name);
        if builder.entity_count() > before {
            return id;
        }
        suffix += 1;
    }
}

fn json_error(path: &str, error: &serde_json::Error) -> ReadError {
    let full = error.to_string();
    let suffix = format!(" at line {} column {}", error.line(), error.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full);
    let what = match error.classify() {
        serde_json::error::Category::Syntax | serde_json::error::Category::Eof => "not valid JSON",
        serde_json::error::Category::Data | serde_json::error::Category::Io => "not a KIT frame",
    };
    ReadError::new(
        path,
        Place::Line(error.line() as u64),
        format!("{what} at column {}: {message}", error.column()),
    )
    .expected(
        "a JSON array of objects {bounding_box{x0,x1,y0,y1,z0,z1}, class_name, instance_name, …}",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names_parse_in_natural_order() {
        assert_eq!(frame_index("frame_10.json"), Some(10));
        assert_eq!(frame_index("frame_007.json"), Some(7));
        assert_eq!(frame_index("frame_.json"), None);
        assert_eq!(frame_index("frame_1.json.bak"), None);
        assert_eq!(frame_index("frame_-1.json"), None);
    }

    #[test]
    fn sanitise_keeps_lengths_and_strings() {
        let text = br#"{"a": NaN, "b": -Infinity, "c": Infinity, "s": "NaN"}"#;
        let clean = sanitise(text);
        assert_eq!(clean.len(), text.len());
        assert_eq!(
            &*clean,
            br#"{"a": "N", "b": "-Infini", "c": "Infini", "s": "NaN"}"#
        );
    }

    #[test]
    fn ranges_are_described() {
        let present = ranges(&[0, 1, 2, 4, 5, 9]);
        assert_eq!(present, vec![(0, 2), (4, 5), (9, 9)]);
        assert_eq!(describe_ranges(&present), "0..=2, 4..=5 and 9");
    }
}
