//! MCAP reader: the pose channels of an MCAP file (Foxglove json/protobuf, ROS 2 CDR) into a
//! recording, with the transform tree resolved into one fixed frame.
//!
//! Submodules: `container` walks the records (chunked or not, zstd/lz4, indexed or not,
//! truncated), `summary` reads the summary section, `channels` picks the pose channels, `foxglove` and `ros2` decode messages, `tf`
//! holds the transform tree and expresses every entity in the fixed frame. See [`read`] for the
//! rules users see.
//!
//! Memory: the file is walked once in file order; messages of channels that are not read are
//! never decoded or copied, and only the decoded poses (64 bytes each) are kept until the tree
//! is resolved.

mod channels;
mod container;
mod foxglove;
mod ros2;
mod summary;
mod tf;

use std::collections::HashMap;

use duet_ir::{Pose, Recording, RecordingBuilder, SourceFormat, TimeSource};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};

use crate::{Place, ReadError, ReadOptions};
use channels::{Channel, Channels, Class, Kind};
use container::{End, Event, WalkError};

/// Header stamps that differ from the log time by more than this (5 ms) are worth a note.
const STAMP_LOG_NOTE_NS: u128 = 5_000_000;

/// The most poses one `PosesInFrame` message may carry (each becomes an entity).
const MAX_POSES_PER_MESSAGE: usize = 10_000;

/// Reads the pose channels of an MCAP file into a recording.
///
/// - **Channels.** Every channel whose schema is `foxglove.FrameTransform`, `FrameTransforms`,
///   `PoseInFrame` or `PosesInFrame` (message encoding `json` or `protobuf`), or
///   `tf2_msgs/msg/TFMessage`, `geometry_msgs/msg/TransformStamped` or
///   `geometry_msgs/msg/PoseStamped` (`cdr`, plain CDR only) is read; schema names may be
///   `pkg/msg/Type` or `pkg/Type`. A non-empty [`ReadOptions::topics`] reads only those topics
///   (with or without the leading `/`); naming a topic the file lacks, or one without poses, is
///   an error. Other channels are skipped without decoding, and with a summary index the chunks
///   that hold only them are not even decompressed.
/// - **Entities.** For transforms the child frame is the entity (a leading `/` dropped). For
///   `PoseInFrame` and `PoseStamped` the entity is named after the topic: its last segment, a
///   final `pose` segment dropped (`/vrpn_client_node/RightHand/pose` → `RightHand`), or the
///   whole topic without its leading `/` when that name is taken by a frame or another topic; a
///   `PosesInFrame` gives `<name>/0` … `<name>/n-1`. The pose's frame id is the entity's parent
///   frame in the transform tree.
/// - **Transform tree.** Frame names lose a leading `/`; each frame has one parent (a second
///   parent, a cycle or an empty frame id is an error). Every entity is expressed in one fixed
///   frame: [`ReadOptions::frame`], else the root of the tree (with several roots, the root of
///   the largest tree, among equals `world`/`map`/`odom`/`earth`/`mocap`, then by name, with a
///   warning; entities in the other trees are skipped with a warning). A frame named in
///   `frame` that is not in the tree is an error listing the frames, closest first.
/// - **Which frames are entities.** The frames below the fixed frame's root that are leaves or
///   move on their own (have transforms of their own over time). Static frames with children
///   (`camera_link`) are only passed through, and so is a frame with children whose transform
///   was published once; the fixed frame and its ancestors are never entities.
/// - **Composition.** A parent's pose at a child's stamp is interpolated between the parent's
///   two samples around it (linear in position, slerp in rotation; the sample itself at an
///   equal stamp) and held before its first or after its last sample (a warning when that
///   exceeds 50 ms). Transforms on `/tf_static` hold for the whole recording regardless of
///   their stamp. A static leaf (a table) is sampled at the stamps of the nearest moving frame
///   above it, else at those of the recording's densest track (it is observed throughout).
/// - **Times.** Message header stamps (ROS `header.stamp`, Foxglove `timestamp`), never the MCAP
///   log time; t = 0 is the earliest dynamic (not `/tf_static`) stamp, and
///   [`Recording::time_origin_s`] is that stamp on the header clock. The largest difference
///   between stamps and log times is noted. File order need not be time order.
/// - **Values.** Positions are metres (REP 103) unless [`ReadOptions::length_unit`] says
///   otherwise. NaN or infinite values and zero quaternions are errors naming the record, the
///   channel, the entity and the field; other quaternions are normalised.
/// - **Damage.** A truncated file (a recorder that was killed) is read up to the damage, including
///   the complete compressed blocks of a chunk cut short, with a warning saying how much was
///   read; other damage is an error naming the byte where the damaged record (or chunk)
///   starts.
pub fn read(file: &str, bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    if !bytes.starts_with(mcap::MAGIC) {
        let message = if bytes.len() < mcap::MAGIC.len() && mcap::MAGIC.starts_with(bytes) {
            format!(
                "the file is {} bytes long, too short to be an MCAP file",
                bytes.len()
            )
        } else {
            "the file does not start with the MCAP magic bytes".to_owned()
        };
        return Err(ReadError::new(file, Place::Byte(0), message)
            .expected("an MCAP file (89 4d 43 41 50 30 0d 0a)"));
    }
    let mut reader = Reader::new(file, options);
    // Reservations are bounded by what the file could hold (a pose takes 56 bytes of a
    // message before compression, which may shrink it: allow 14 times the file).
    reader.max_reserve = bytes.len() as u64 / 4;

    // With a summary that repeats every channel, the channels are known before any message:
    // check the topics early and find the chunks that hold only channels that are not read.
    let mut skippable = HashMap::new();
    if let Some(summary) = summary::read(bytes)
        && summary.has_every_channel()
    {
        reader.preload(&summary)?;
        reader.channels.check_topics()?;
        reader.channels.check_pose_channels("")?;
        for index in &summary.chunk_indexes {
            // Skip a chunk only when its message index names every channel in it and
            // none of them is read.
            let skip = !index.message_index_offsets.is_empty()
                && index.message_index_offsets.keys().all(|id| {
                    reader
                        .channels
                        .slot(*id)
                        .is_some_and(|slot| !reader.channels.list[slot].selected)
                });
            skippable.insert(index.chunk_start_offset, skip);
        }
    }
    let mut skipped_chunks = 0usize;
    let end = container::walk(
        bytes,
        |offset| {
            let skip = skippable.get(&offset).copied().unwrap_or(false);
            skipped_chunks += usize::from(skip);
            skip
        },
        |event| reader.on_event(event),
    )
    .map_err(|error| match error {
        WalkError::Container { offset, message } => {
            ReadError::new(file, Place::Byte(offset), message)
        }
        WalkError::Visitor(error) => error,
    })?;
    reader.finish(end, skipped_chunks)
}

/// Nanoseconds on the header clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
struct Stamp(i64);

impl Stamp {
    /// From seconds and nanoseconds that cannot overflow (ROS: i32 and u32).
    fn from_parts(seconds: i64, nanos: i64) -> Stamp {
        Stamp(seconds.saturating_mul(1_000_000_000).saturating_add(nanos))
    }

    /// From seconds and nanoseconds of any range; `None` when out of range.
    fn checked(seconds: i64, nanos: i64) -> Option<Stamp> {
        seconds
            .checked_mul(1_000_000_000)
            .and_then(|ns| ns.checked_add(nanos))
            .map(Stamp)
    }
}

/// Field paths of a message type, for errors: `<list>[i].<translation>.x`.
struct Fields {
    /// The repeated field holding the poses (`transforms`, `poses`), empty for a single pose.
    list: &'static str,
    /// The reference frame field.
    parent: &'static str,
    /// The child frame field (transforms only).
    child: &'static str,
    /// The position field.
    translation: &'static str,
    /// The rotation field.
    rotation: &'static str,
}

/// Who a sample is about.
#[derive(Debug, Clone, Copy)]
enum Child<'a> {
    /// A transform's child frame, as raw bytes (checked to be UTF-8 when first interned).
    Frame(&'a [u8]),
    /// The entity of a pose topic: index in a `PosesInFrame`, `None` for a single pose.
    Topic(Option<usize>),
}

/// One pose a message carries, as decoded.
struct Sample<'a> {
    stamp: Stamp,
    /// The reference frame (transform parent, or the pose's frame id), as raw bytes.
    parent: &'a [u8],
    child: Child<'a>,
    translation: [f64; 3],
    /// x, y, z, w.
    rotation: [f64; 4],
    /// Position in the message's list, for errors.
    item: Option<usize>,
    fields: &'static Fields,
}

/// What is wrong with a message, before the place is known.
#[derive(Debug, Clone, PartialEq)]
struct Problem {
    message: String,
    expected: Option<String>,
}

impl Problem {
    fn new(message: impl Into<String>) -> Self {
        Problem {
            message: message.into(),
            expected: None,
        }
    }

    fn expected(mut self, expected: impl Into<String>) -> Self {
        self.expected = Some(expected.into());
        self
    }

    /// Says which element of a list the problem is in.
    fn within(mut self, list: &str, item: usize) -> Self {
        self.message = format!("in {list}[{item}]: {}", self.message);
        self
    }
}

/// Facts gathered while reading, for notes and warnings.
#[derive(Debug, Default)]
struct Stats {
    /// Largest |header stamp − log time| of a dynamic pose, and its channel slot.
    largest_gap: Option<(u128, usize)>,
    /// Quaternions whose norm was off by more than 1e-3, and the largest deviation.
    non_unit: usize,
    worst_norm: f64,
}

struct Reader<'o> {
    file: &'o str,
    options: &'o ReadOptions,
    scale: f64,
    channels: Channels,
    store: tf::Store,
    foxglove: foxglove::Decoder,
    /// Messages seen (all channels): the record number of the next error.
    messages: u64,
    /// The most samples to reserve for one frame: what the file could hold.
    max_reserve: u64,
    stats: Stats,
}

impl<'o> Reader<'o> {
    fn new(file: &'o str, options: &'o ReadOptions) -> Self {
        Reader {
            file,
            options,
            scale: options.length_unit.map_or(1.0, |unit| unit.metres()),
            channels: Channels::new(file, &options.topics),
            store: tf::Store::default(),
            foxglove: foxglove::Decoder::default(),
            messages: 0,
            max_reserve: 0,
            stats: Stats::default(),
        }
    }

    /// Takes schemas and channels from the summary.
    fn preload(&mut self, summary: &summary::Summary) -> Result<(), ReadError> {
        for schema in &summary.schemas {
            self.channels.add_schema(schema.clone());
        }
        let counts = summary.message_counts();
        for channel in &summary.channels {
            self.channels.add_channel(channel.clone(), None)?;
            // For reserving sample vectors (bounded by the file size where they are used).
            if let (Some(&count), Some(slot)) =
                (counts.get(&channel.id), self.channels.slot(channel.id))
            {
                self.channels.list[slot].expected_messages = count;
            }
        }
        Ok(())
    }

    fn on_event(&mut self, event: Event<'_>) -> Result<(), ReadError> {
        match event {
            Event::Schema(header) => {
                self.channels.add_schema(header);
                Ok(())
            }
            Event::Channel(channel, offset) => self.channels.add_channel(channel, offset),
            Event::Message {
                header,
                data,
                offset,
            } => {
                self.messages += 1;
                let number = self.messages;
                let Some(slot) = self.channels.slot(header.channel_id) else {
                    return Err(ReadError::new(
                        self.file,
                        Place::Record {
                            number,
                            offset,
                            channel: None,
                        },
                        format!(
                            "the message is on channel {}, which is not defined before it",
                            header.channel_id
                        ),
                    ));
                };
                if !self.channels.list[slot].selected {
                    return Ok(());
                }
                self.decode(slot, header.log_time, data).map_err(|problem| {
                    let mut error = ReadError::new(
                        self.file,
                        Place::Record {
                            number,
                            offset,
                            channel: Some(self.channels.list[slot].topic.clone()),
                        },
                        problem.message,
                    );
                    error.expected = problem.expected.map(String::into_boxed_str);
                    error
                })
            }
        }
    }

    fn decode(&mut self, slot: usize, log_time: u64, data: &[u8]) -> Result<(), Problem> {
        let Reader {
            channels,
            store,
            foxglove,
            stats,
            scale,
            max_reserve,
            ..
        } = self;
        let channel = &mut channels.list[slot];
        channel.messages += 1;
        let Class::Pose(kind) = channel.class else {
            return Ok(());
        };
        let protobuf = matches!(kind, Kind::Foxglove(_, foxglove::FoxEncoding::Protobuf));
        let context = Context {
            slot,
            scale: *scale,
            log_time,
            protobuf,
            max_reserve: *max_reserve,
        };
        let mut emit = |sample: Sample<'_>| accept(store, channel, stats, &context, sample);
        match kind {
            Kind::Foxglove(fox_type, encoding) => {
                foxglove.decode(fox_type, encoding, data, &mut emit)
            }
            Kind::Ros(ros_type) => ros2::decode(ros_type, data, &mut emit),
        }
    }

    fn finish(self, end: End, skipped_chunks: usize) -> Result<Recording, ReadError> {
        let truncation = match end {
            End::Complete => None,
            End::Truncated {
                at,
                record_start,
                in_chunk,
            } => Some((at, record_start, in_chunk)),
        };
        let truncation_note = match truncation {
            Some((at, ..)) => {
                format!(" (the file is truncated at byte {at}, so channels may be missing)")
            }
            None => String::new(),
        };
        self.channels.check_topics()?;
        self.channels.check_pose_channels(&truncation_note)?;
        if self.store.len() == 0 {
            let read: Vec<String> = self
                .channels
                .list
                .iter()
                .filter(|channel| channel.selected)
                .map(|channel| format!("'{}'", channel.topic))
                .collect();
            return Err(ReadError::new(
                self.file,
                Place::File,
                format!(
                    "the pose channels ({}) hold no poses{truncation_note}",
                    read.join(", ")
                ),
            ));
        }

        let mut builder = RecordingBuilder::new();
        builder.note("time source: message header stamps");
        for channel in &self.channels.list {
            if channel.selected {
                builder.note(format!(
                    "read '{}' ({}, {}): {} messages, {} poses{}",
                    channel.topic,
                    channel.schema_name,
                    channel.message_encoding,
                    channel.messages,
                    channel.poses,
                    if channel.is_static {
                        ", static transforms"
                    } else {
                        ""
                    }
                ));
            } else if channel.class == Class::PoseInOtherEncoding && self.options.topics.is_empty()
            {
                builder.warn(format!(
                    "channel '{}' ({}) is in the '{}' message encoding, which this reader does not decode; skipped",
                    channel.topic, channel.schema_name, channel.message_encoding
                ));
            }
        }
        if skipped_chunks > 0 {
            builder.note(format!("{skipped_chunks} chunks hold no pose channel (by the summary index) and were not decompressed"));
        }
        match self.stats.largest_gap {
            Some((gap, slot)) if gap > STAMP_LOG_NOTE_NS => builder.note(format!(
                "header stamps differ from the MCAP log times by up to {:.3} s (largest on '{}'); the header stamps are used",
                gap as f64 * 1e-9,
                self.channels.list[slot].topic
            )),
            Some((gap, _)) => builder.note(format!(
                "header stamps agree with the MCAP log times within {:.1} ms",
                gap as f64 * 1e-6
            )),
            None => {}
        }
        if self.stats.non_unit > 0 {
            builder.warn(format!(
                "{} quaternions were not of unit length (off by up to {:.3}); they were normalised",
                self.stats.non_unit, self.stats.worst_norm
            ));
        }

        let channels = &self.channels;
        let topic_of = |id: u16| {
            channels
                .slot(id)
                .map_or_else(String::new, |slot| channels.list[slot].topic.clone())
        };
        let resolved = self.store.resolve(
            self.file,
            self.options.frame.as_deref(),
            topic_of,
            &mut builder,
        )?;
        if resolved.origin.is_none() {
            builder.note("the recording holds static transforms only: every entity has one pose");
        }
        if let Some((at, record_start, in_chunk)) = truncation {
            let reached = match (resolved.origin, resolved.last) {
                (Some(origin), Some(last)) => {
                    format!(
                        " up to t = {:.2} s",
                        last.0.saturating_sub(origin.0) as f64 * 1e-9
                    )
                }
                _ => String::new(),
            };
            let place = if in_chunk {
                format!(
                    " (inside the chunk that starts at byte {record_start}, read as far as it goes)"
                )
            } else {
                String::new()
            };
            builder.warn(format!(
                "file is truncated at byte {at}{place}: read {} messages{reached}; the rest is lost",
                self.messages
            ));
        }
        let mut recording = builder
            .finish(
                SourceFormat::Mcap,
                resolved.frame,
                TimeSource::HeaderStamp,
                None,
            )
            .ok_or_else(|| {
                ReadError::new(self.file, Place::File, "the pose channels hold no poses")
            })?;
        if let Some(origin) = resolved.origin {
            recording.time_origin_s += origin.0 as f64 * 1e-9;
        }
        Ok(recording)
    }
}

/// What [`accept`] needs to know about the message a sample is from.
struct Context {
    /// The channel's slot in the table.
    slot: usize,
    /// Metres per unit of the file.
    scale: f64,
    /// The message's log time.
    log_time: u64,
    /// Whether the message is protobuf (for the hint about zero quaternions).
    protobuf: bool,
    /// The most samples to reserve for a frame.
    max_reserve: u64,
}

/// Checks one decoded pose, resolves its frames and stores it.
fn accept(
    store: &mut tf::Store,
    channel: &mut Channel,
    stats: &mut Stats,
    context: &Context,
    sample: Sample<'_>,
) -> Result<(), Problem> {
    let Context {
        slot,
        scale,
        log_time,
        protobuf,
        max_reserve,
    } = *context;
    let pose = checked_pose(&sample, channel, protobuf, stats, scale)?;
    let position = sample.item.unwrap_or(0);
    let parent = channel.parents.get(position, sample.parent, |name| {
        // A PosesInFrame has one frame id for all its poses.
        let field = if sample.fields.list == "poses" {
            sample.fields.parent.to_owned()
        } else {
            field_name(&sample, sample.fields.parent)
        };
        store.frame(name, &field)
    })?;
    let child = match sample.child {
        Child::Frame(name) => channel.children.get(position, name, |name| {
            store.frame(name, &field_name(&sample, sample.fields.child))
        })?,
        Child::Topic(index) => {
            let index_or_zero = index.unwrap_or(0);
            if index_or_zero >= MAX_POSES_PER_MESSAGE {
                return Err(Problem::new(format!(
                    "the message carries more than {MAX_POSES_PER_MESSAGE} poses, each of which would be an entity"
                )));
            }
            if channel.entities.len() <= index_or_zero {
                channel.entities.resize(index_or_zero + 1, None);
            }
            match channel.entities[index_or_zero] {
                Some(id) => id,
                None => {
                    let id = store.topic_entity(channel.id, index);
                    channel.entities[index_or_zero] = Some(id);
                    id
                }
            }
        }
    };
    let hint = tf::ReserveHint {
        message: channel.messages,
        channel_messages: channel.expected_messages,
        most: max_reserve,
    };
    if let Err(conflict) = store.add(child, parent, sample.stamp, pose, channel.is_static, hint) {
        let child_name = match sample.child {
            Child::Frame(name) => frame_label(name),
            Child::Topic(index) => channel.entity_label(index),
        };
        return Err(match conflict {
            tf::Conflict::OwnParent => {
                Problem::new(format!("frame '{child_name}' is given as its own parent"))
                    .expected("a transform between two different frames")
            }
            tf::Conflict::OtherParent(known) => Problem::new(format!(
                "frame '{child_name}' has parent '{}' here but '{}' in an earlier message",
                store.name(parent),
                store.name(known)
            ))
            .expected("one parent per frame, as in a tf tree"),
        });
    }
    channel.poses += 1;
    if !channel.is_static {
        let gap = (i128::from(sample.stamp.0) - i128::from(log_time)).unsigned_abs();
        if stats.largest_gap.is_none_or(|(largest, _)| gap > largest) {
            stats.largest_gap = Some((gap, slot));
        }
    }
    Ok(())
}

/// The pose of a sample after checking its values, in metres.
fn checked_pose(
    sample: &Sample<'_>,
    channel: &Channel,
    protobuf: bool,
    stats: &mut Stats,
    scale: f64,
) -> Result<Pose, Problem> {
    let who = || match sample.child {
        Child::Frame(name) => frame_label(name),
        Child::Topic(index) => channel.entity_label(index),
    };
    for (value, axis) in sample.translation.iter().zip(["x", "y", "z"]) {
        if !value.is_finite() {
            return Err(Problem::new(format!(
                "entity '{}': {}.{axis} is {value}",
                who(),
                field_name(sample, sample.fields.translation)
            ))
            .expected("finite numbers"));
        }
    }
    for (value, axis) in sample.rotation.iter().zip(["x", "y", "z", "w"]) {
        if !value.is_finite() {
            return Err(Problem::new(format!(
                "entity '{}': {}.{axis} is {value}",
                who(),
                field_name(sample, sample.fields.rotation)
            ))
            .expected("finite numbers"));
        }
    }
    let [x, y, z, w] = sample.rotation;
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    if norm < 1e-9 {
        let hint = if protobuf {
            " (protobuf leaves out a quaternion whose fields are all 0, so an unset rotation reads this way)"
        } else {
            ""
        };
        return Err(Problem::new(format!(
            "entity '{}': {} is ({x}, {y}, {z}, {w}), which is not a rotation{hint}",
            who(),
            field_name(sample, sample.fields.rotation)
        ))
        .expected("a unit quaternion (x, y, z, w); no rotation is (0, 0, 0, 1)"));
    }
    if (norm - 1.0).abs() > 1e-3 {
        stats.non_unit += 1;
        stats.worst_norm = stats.worst_norm.max((norm - 1.0).abs());
    }
    let [tx, ty, tz] = sample.translation;
    let rotation =
        UnitQuaternion::new_unchecked(Quaternion::new(w / norm, x / norm, y / norm, z / norm));
    Ok(Pose::from_parts(
        Translation3::new(tx * scale, ty * scale, tz * scale),
        rotation,
    ))
}

/// A frame name from a message for error messages.
fn frame_label(raw: &[u8]) -> String {
    let name = String::from_utf8_lossy(raw);
    name.strip_prefix('/').unwrap_or(&name).to_owned()
}

/// `transforms[3].translation`, or the bare field for a single pose.
fn field_name(sample: &Sample<'_>, field: &str) -> String {
    match (sample.fields.list, sample.item) {
        ("", _) | (_, None) => field.to_owned(),
        (list, Some(item)) => format!("{list}[{item}].{field}"),
    }
}
