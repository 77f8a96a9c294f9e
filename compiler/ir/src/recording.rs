//! The recording IR: entities and their timestamped poses, as read from a file.
//!
//! A [`Recording`] is built through a [`RecordingBuilder`], which is what every frontend
//! streams into. The builder owns the rules that all formats share: per-entity time order,
//! merging duplicate timestamps, and moving t = 0 to the first sample. What it changed is
//! counted, never silent.

use std::collections::BTreeMap;

use crate::diagnostic::{Code, Diagnostic};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// A rigid-body pose in the recording's fixed frame: metres and a unit quaternion.
pub type Pose = Isometry3<f64>;

/// The mean of rotations: the quaternions turned into the first one's hemisphere, summed and
/// normalised (the chordal mean, accurate for rotations within tens of degrees of each other,
/// which is what noise about one orientation gives). `None` for no rotations, or when they
/// cancel out.
pub fn mean_rotation(
    rotations: impl IntoIterator<Item = UnitQuaternion<f64>>,
) -> Option<UnitQuaternion<f64>> {
    let mut rotations = rotations.into_iter();
    let first = rotations.next()?.into_inner().coords;
    let mut sum = first;
    for rotation in rotations {
        let q = rotation.into_inner().coords;
        sum += if q.dot(&first) < 0.0 { -q } else { q };
    }
    (sum.norm() > 1e-9).then(|| UnitQuaternion::from_quaternion(nalgebra::Quaternion::from(sum)))
}

/// Index of an entity in [`Recording::entities`] (and of its track).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct EntityId(pub u32);

impl EntityId {
    /// The index into the entity and track vectors.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// What an entity is in the demonstration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Role {
    /// The demonstrator's right hand.
    RightHand,
    /// The demonstrator's left hand.
    LeftHand,
    /// Anything else that was tracked.
    Object,
}

impl Role {
    /// The name used in JSON and text outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            Role::RightHand => "right_hand",
            Role::LeftHand => "left_hand",
            Role::Object => "object",
        }
    }
}

/// The file format a recording came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SourceFormat {
    /// Duet's canonical CSV (`time,entity,x,y,z,qx,qy,qz,qw`).
    Csv,
    /// An MCAP file (Foxglove or ROS 2 messages).
    Mcap,
    /// An OptiTrack Motive CSV export.
    Motive,
    /// A take of the KIT Bimanual Actions derived data.
    Kit,
    /// A BVH file, or a folder of BVH files sharing one clock.
    Bvh,
}

impl SourceFormat {
    /// The name used in JSON and text outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            SourceFormat::Csv => "csv",
            SourceFormat::Mcap => "mcap",
            SourceFormat::Motive => "motive",
            SourceFormat::Kit => "kit",
            SourceFormat::Bvh => "bvh",
        }
    }
}

/// Where the timestamps of a recording came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TimeSource {
    /// A time column in the file.
    TimeColumn,
    /// Message header stamps (MCAP), which may differ from the log times.
    HeaderStamp,
    /// Frame index divided by a frame rate (KIT, which stores no times).
    FrameIndex {
        /// Whether the rate was given by the user rather than the format's default.
        rate_given: bool,
    },
    /// Frame index times the frame time the file declares (BVH's `Frame Time`).
    FrameTime,
}

/// A tracked thing: a hand or an object.
#[derive(Debug, Clone, PartialEq)]
pub struct Entity {
    /// The name shown to users (after manifest aliases).
    pub name: String,
    /// The name as it appears in the recording.
    pub source_name: String,
    /// Hand or object.
    pub role: Role,
    /// False when the format carries positions only (KIT boxes): later passes must never use
    /// the orientation, which is then the identity by convention.
    pub orientation_known: bool,
}

/// The samples of one entity: strictly increasing times, one pose per time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    /// Seconds from the first sample of the recording.
    pub times: Vec<f64>,
    /// Poses, parallel to `times`.
    pub poses: Vec<Pose>,
}

impl Track {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// True when the entity was never observed.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
}

/// A recording in Duet's IR.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The format it was read from.
    pub format: SourceFormat,
    /// Name of the fixed frame all poses are expressed in.
    pub frame: String,
    /// Where the timestamps came from.
    pub time_source: TimeSource,
    /// Time of t = 0 on the source's clock, in seconds.
    pub time_origin_s: f64,
    /// The frame rate the file declares, when it declares one.
    pub declared_rate_hz: Option<f64>,
    /// Hands and objects, indexed by [`EntityId`].
    pub entities: Vec<Entity>,
    /// One track per entity, parallel to `entities`.
    pub tracks: Vec<Track>,
    /// Duplicate timestamps whose poses agreed and were merged into one sample.
    pub duplicates_merged: usize,
    /// Duplicate timestamps whose poses disagreed; the sample closest to the track was kept.
    pub duplicates_conflicting: usize,
    /// What the reader noticed and the user should fix or know is doubtful.
    pub warnings: Vec<Diagnostic>,
    /// Facts about how the file was read that `inspect` shows (channels used, time source).
    pub notes: Vec<String>,
}

impl Recording {
    /// Time of the last sample of any entity (the first is 0 by construction).
    pub fn duration_s(&self) -> f64 {
        self.tracks
            .iter()
            .filter_map(|track| track.times.last().copied())
            .fold(0.0, f64::max)
    }

    /// The entity with this role, if the recording has one.
    pub fn entity_with_role(&self, role: Role) -> Option<EntityId> {
        self.entities
            .iter()
            .position(|entity| entity.role == role)
            .map(|index| EntityId(index as u32))
    }

    /// The entity with this (display or source) name.
    pub fn entity_named(&self, name: &str) -> Option<EntityId> {
        self.entities
            .iter()
            .position(|entity| entity.name == name || entity.source_name == name)
            .map(|index| EntityId(index as u32))
    }

    /// Total number of pose samples over all entities.
    pub fn sample_count(&self) -> usize {
        self.tracks.iter().map(Track::len).sum()
    }
}

/// Two samples of one entity at one instant closer than this (metres and radians) are the same
/// observation reported twice and are merged; farther apart they conflict.
const DUPLICATE_AGREEMENT: f64 = 1e-3;

/// Samples in fixed-size chunks: growing never copies, and the memory held is the samples plus
/// at most one chunk per entity (a doubling `Vec` would hold up to twice the samples). The
/// first chunk grows as a `Vec` does, so that an entity seen once (thousands of them, when an
/// exporter puts the frame number in the name) holds a few samples' memory, not a chunk's.
#[derive(Debug, Default)]
struct ChunkedSamples {
    chunks: Vec<Vec<(f64, Pose)>>,
}

impl ChunkedSamples {
    const CHUNK: usize = 4096;

    fn push(&mut self, sample: (f64, Pose)) {
        match self.chunks.last_mut() {
            Some(chunk) if chunk.len() < Self::CHUNK => chunk.push(sample),
            _ => {
                let capacity = if self.chunks.is_empty() {
                    1
                } else {
                    Self::CHUNK
                };
                let mut chunk = Vec::with_capacity(capacity);
                chunk.push(sample);
                self.chunks.push(chunk);
            }
        }
    }

    fn len(&self) -> usize {
        self.chunks.iter().map(Vec::len).sum()
    }

    fn into_vec(self) -> Vec<(f64, Pose)> {
        let mut all = Vec::with_capacity(self.len());
        for chunk in self.chunks {
            all.extend(chunk);
        }
        all
    }
}

/// Collects samples in any order and produces a [`Recording`].
#[derive(Debug, Default)]
pub struct RecordingBuilder {
    names: Vec<String>,
    by_name: BTreeMap<String, EntityId>,
    orientation_known: Vec<bool>,
    samples: Vec<ChunkedSamples>,
    warnings: Vec<Diagnostic>,
    notes: Vec<String>,
}

impl RecordingBuilder {
    /// An empty builder.
    pub fn new() -> Self {
        Self::default()
    }

    /// The id of the entity with this source name, creating it on first use.
    pub fn entity(&mut self, name: &str) -> EntityId {
        if let Some(&id) = self.by_name.get(name) {
            return id;
        }
        let id = EntityId(self.names.len() as u32);
        self.names.push(name.to_owned());
        self.by_name.insert(name.to_owned(), id);
        self.orientation_known.push(true);
        self.samples.push(ChunkedSamples::default());
        id
    }

    /// Marks an entity as carrying positions only.
    pub fn set_position_only(&mut self, id: EntityId) {
        self.orientation_known[id.index()] = false;
    }

    /// Number of entities created so far.
    pub fn entity_count(&self) -> usize {
        self.names.len()
    }

    /// Adds a sample. `time_s` may be on any origin; the builder moves t = 0 to the first
    /// sample. The caller has checked that the values are finite and the rotation is unit.
    pub fn push(&mut self, id: EntityId, time_s: f64, pose: Pose) {
        self.samples[id.index()].push((time_s, pose));
    }

    /// Adds a sample from raw components, normalising the quaternion (x, y, z, w).
    pub fn push_components(
        &mut self,
        id: EntityId,
        time_s: f64,
        position: [f64; 3],
        quat_xyzw: [f64; 4],
    ) {
        let rotation = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            quat_xyzw[3],
            quat_xyzw[0],
            quat_xyzw[1],
            quat_xyzw[2],
        ));
        let pose = Isometry3::from_parts(
            Translation3::from(Vector3::new(position[0], position[1], position[2])),
            rotation,
        );
        self.push(id, time_s, pose);
    }

    /// Records a warning to be carried by the recording.
    pub fn warn(&mut self, message: impl Into<String>) {
        self.warnings
            .push(Diagnostic::warning(Code::ReadNote, message));
    }

    /// Records a fact about how the file was read, for `inspect`.
    pub fn note(&mut self, message: impl Into<String>) {
        self.notes.push(message.into());
    }

    /// Total samples pushed so far.
    pub fn sample_count(&self) -> usize {
        self.samples.iter().map(ChunkedSamples::len).sum()
    }

    /// Sorts each entity's samples by time, merges duplicate timestamps, and shifts time so the
    /// first sample of the recording is at t = 0. Entities without samples are kept (they were
    /// declared but never observed) so the user hears about them.
    ///
    /// Returns `None` when no entity has a single sample.
    pub fn finish(
        self,
        format: SourceFormat,
        frame: String,
        time_source: TimeSource,
        declared_rate_hz: Option<f64>,
    ) -> Option<Recording> {
        let RecordingBuilder {
            names,
            orientation_known,
            samples,
            mut warnings,
            notes,
            ..
        } = self;
        let origin = samples
            .iter()
            .flat_map(|track| track.chunks.iter().flatten().map(|(time, _)| *time))
            .fold(f64::INFINITY, f64::min);
        if !origin.is_finite() {
            return None;
        }
        let mut duplicates_merged = 0;
        let mut duplicates_conflicting = 0;
        let mut tracks = Vec::with_capacity(samples.len());
        for (index, chunked) in samples.into_iter().enumerate() {
            // One entity's samples at a time are made contiguous, so the peak is the chunks
            // plus one entity's copy.
            let mut raw = chunked.into_vec();
            // Stable: equal times keep file order, so the first report of an instant wins ties.
            raw.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut track = Track {
                times: Vec::with_capacity(raw.len()),
                poses: Vec::with_capacity(raw.len()),
            };
            let mut conflicts_here = 0;
            let mut cursor = 0;
            while cursor < raw.len() {
                let time = raw[cursor].0;
                let mut end = cursor + 1;
                while end < raw.len() && raw[end].0 == time {
                    end += 1;
                }
                let group = &raw[cursor..end];
                let chosen = if group.len() == 1 {
                    group[0].1
                } else if group.iter().all(|(_, pose)| poses_agree(pose, &group[0].1)) {
                    duplicates_merged += group.len() - 1;
                    group[0].1
                } else {
                    duplicates_conflicting += group.len() - 1;
                    conflicts_here += group.len() - 1;
                    // Keep the observation that continues the track; a double detection is
                    // usually the far one.
                    match track.poses.last() {
                        Some(previous) => nearest_to(previous, group),
                        None => group[0].1,
                    }
                };
                track.times.push(time - origin);
                track.poses.push(chosen);
                cursor = end;
            }
            if conflicts_here > 0 {
                warnings.push(Diagnostic::warning(Code::DuplicateTimestamp, format!(
                    "entity '{}': {} {} a timestamp with a different pose; kept the one nearest the track",
                    names[index],
                    conflicts_here,
                    if conflicts_here == 1 { "sample shared" } else { "samples shared" }
                )));
            }
            tracks.push(track);
        }
        let entities = names
            .into_iter()
            .zip(orientation_known)
            .map(|(name, orientation_known)| Entity {
                source_name: name.clone(),
                name,
                role: Role::Object,
                orientation_known,
            })
            .collect();
        Some(Recording {
            format,
            frame,
            time_source,
            time_origin_s: origin,
            declared_rate_hz,
            entities,
            tracks,
            duplicates_merged,
            duplicates_conflicting,
            warnings,
            notes,
        })
    }
}

fn poses_agree(a: &Pose, b: &Pose) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= DUPLICATE_AGREEMENT
        && a.rotation.angle_to(&b.rotation) <= DUPLICATE_AGREEMENT
}

fn nearest_to(previous: &Pose, group: &[(f64, Pose)]) -> Pose {
    let mut best = group[0].1;
    let mut best_distance = f64::INFINITY;
    for (_, pose) in group {
        let distance = (pose.translation.vector - previous.translation.vector).norm();
        if distance < best_distance {
            best_distance = distance;
            best = *pose;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64) -> Pose {
        Isometry3::translation(x, 0.0, 0.0)
    }

    #[test]
    fn finish_sorts_shifts_and_merges() {
        let mut builder = RecordingBuilder::new();
        let hand = builder.entity("hand");
        builder.push(hand, 10.2, at(0.2));
        builder.push(hand, 10.0, at(0.0));
        builder.push(hand, 10.1, at(0.1));
        builder.push(hand, 10.1, at(0.1));
        let recording = builder
            .finish(
                SourceFormat::Csv,
                "world".into(),
                TimeSource::TimeColumn,
                None,
            )
            .expect("has samples");
        let track = &recording.tracks[0];
        assert_eq!(track.len(), 3);
        assert_eq!(track.times[0], 0.0);
        assert!((track.times[2] - 0.2).abs() < 1e-9);
        assert_eq!(recording.duplicates_merged, 1);
        assert_eq!(recording.duplicates_conflicting, 0);
        assert_eq!(recording.time_origin_s, 10.0);
    }

    #[test]
    fn conflicting_duplicate_keeps_the_sample_nearest_the_track() {
        let mut builder = RecordingBuilder::new();
        let hand = builder.entity("hand");
        builder.push(hand, 0.0, at(0.0));
        builder.push(hand, 1.0, at(2.0));
        builder.push(hand, 1.0, at(0.05));
        let recording = builder
            .finish(
                SourceFormat::Csv,
                "world".into(),
                TimeSource::TimeColumn,
                None,
            )
            .expect("has samples");
        assert_eq!(recording.duplicates_conflicting, 1);
        assert_eq!(recording.tracks[0].poses[1].translation.x, 0.05);
        assert_eq!(recording.warnings.len(), 1);
    }

    #[test]
    fn empty_builder_gives_no_recording() {
        let mut builder = RecordingBuilder::new();
        builder.entity("declared_but_never_seen");
        assert!(
            builder
                .finish(
                    SourceFormat::Csv,
                    "world".into(),
                    TimeSource::TimeColumn,
                    None
                )
                .is_none()
        );
    }
}
