//! The channels of an MCAP file: which schemas carry poses, which channels are read (all pose
//! channels, or the topics asked for), and the errors that list what the file has.

use std::collections::HashMap;

use mcap::records;

use super::foxglove::{FoxEncoding, FoxType};
use super::ros2::RosType;
use super::tf::FrameId;
use super::{Problem, tf};
use crate::{Place, ReadError, suggest};

/// How a channel's messages are decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    /// A Foxglove schema in json or protobuf.
    Foxglove(FoxType, FoxEncoding),
    /// A ROS 2 message in CDR.
    Ros(RosType),
}

/// What a channel is, from its schema name and message encoding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Class {
    /// A pose schema in an encoding this reader decodes.
    Pose(Kind),
    /// A pose schema in an encoding this reader does not decode (ROS 1, FlatBuffers, …).
    PoseInOtherEncoding,
    /// Anything else.
    Other,
}

/// The schemas read, as users should write them.
pub(super) const POSE_SCHEMAS: &str = "foxglove.FrameTransform, foxglove.FrameTransforms, foxglove.PoseInFrame or \
     foxglove.PosesInFrame (json or protobuf), tf2_msgs/msg/TFMessage, geometry_msgs/msg/TransformStamped or \
     geometry_msgs/msg/PoseStamped (cdr)";

/// Classifies a channel. ROS names are accepted as `pkg/msg/Type` and `pkg/Type`.
pub(super) fn classify(schema_name: &str, message_encoding: &str) -> Class {
    let foxglove = match schema_name {
        "foxglove.FrameTransform" => Some(FoxType::FrameTransform),
        "foxglove.FrameTransforms" => Some(FoxType::FrameTransforms),
        "foxglove.PoseInFrame" => Some(FoxType::PoseInFrame),
        "foxglove.PosesInFrame" => Some(FoxType::PosesInFrame),
        _ => None,
    };
    if let Some(kind) = foxglove {
        return match message_encoding {
            "json" => Class::Pose(Kind::Foxglove(kind, FoxEncoding::Json)),
            "protobuf" => Class::Pose(Kind::Foxglove(kind, FoxEncoding::Protobuf)),
            _ => Class::PoseInOtherEncoding,
        };
    }
    let ros = match schema_name.replacen("/msg/", "/", 1).as_str() {
        "tf2_msgs/TFMessage" => Some(RosType::TfMessage),
        "geometry_msgs/TransformStamped" => Some(RosType::TransformStamped),
        "geometry_msgs/PoseStamped" => Some(RosType::PoseStamped),
        _ => None,
    };
    match (ros, message_encoding) {
        (Some(kind), "cdr") => Class::Pose(Kind::Ros(kind)),
        (Some(_), _) => Class::PoseInOtherEncoding,
        (None, _) => Class::Other,
    }
}

/// Frame ids already looked up, by position in the message, so that the names a message
/// repeats in every message cost a string comparison instead of a hash lookup.
#[derive(Debug, Default)]
pub(super) struct NameCache {
    slots: Vec<(Vec<u8>, FrameId)>,
}

impl NameCache {
    /// The frame named `name` at position `slot`, interned by `intern` on a miss.
    pub(super) fn get(
        &mut self,
        slot: usize,
        name: &[u8],
        intern: impl FnOnce(&[u8]) -> Result<FrameId, Problem>,
    ) -> Result<FrameId, Problem> {
        if let Some((cached, id)) = self.slots.get(slot)
            && cached == name
        {
            return Ok(*id);
        }
        let id = intern(name)?;
        // Positions beyond a few hundred are not worth caching.
        if slot < 1024 {
            if self.slots.len() <= slot {
                self.slots.resize(slot + 1, (Vec::new(), FrameId::MAX));
            }
            let entry = &mut self.slots[slot];
            entry.0.clear();
            entry.0.extend_from_slice(name);
            entry.1 = id;
        }
        Ok(id)
    }
}

/// One channel and what reading it produced.
#[derive(Debug)]
pub(super) struct Channel {
    /// The channel id.
    pub id: u16,
    /// The topic.
    pub topic: String,
    /// The schema name (empty without a schema).
    pub schema_name: String,
    /// The message encoding.
    pub message_encoding: String,
    /// What the channel carries.
    pub class: Class,
    /// Whether its messages are decoded.
    pub selected: bool,
    /// `/tf_static`: transforms that hold for the whole recording.
    pub is_static: bool,
    /// Messages read.
    pub messages: u64,
    /// Poses read.
    pub poses: u64,
    /// Messages the summary says the channel has (0 when unknown).
    pub expected_messages: u64,
    /// Reference frames by position in the message.
    pub parents: NameCache,
    /// Child frames by position in the message.
    pub children: NameCache,
    /// Entities of a pose topic, by index in the message (0 for a single pose).
    pub entities: Vec<Option<FrameId>>,
}

impl Channel {
    /// The entity name a pose of this topic is reported under before the tree is resolved.
    pub(super) fn entity_label(&self, index: Option<usize>) -> String {
        let base = tf::short_topic_name(&self.topic);
        match index {
            Some(i) => format!("{base}/{i}"),
            None => base.to_owned(),
        }
    }

    fn describe(&self) -> String {
        let schema = if self.schema_name.is_empty() {
            "no schema"
        } else {
            &self.schema_name
        };
        format!("'{}' ({}, {})", self.topic, schema, self.message_encoding)
    }
}

/// The channels seen so far and the schemas they refer to.
#[derive(Debug)]
pub(super) struct Channels {
    file: String,
    topics: Vec<String>,
    schemas: HashMap<u16, (String, String)>,
    slots: HashMap<u16, usize>,
    /// Channels in the order they were first seen.
    pub list: Vec<Channel>,
}

impl Channels {
    /// An empty table that selects `topics` (all pose channels when empty).
    pub(super) fn new(file: &str, topics: &[String]) -> Self {
        Channels {
            file: file.to_owned(),
            topics: topics.to_vec(),
            schemas: HashMap::new(),
            slots: HashMap::new(),
            list: Vec::new(),
        }
    }

    /// Records a schema.
    pub(super) fn add_schema(&mut self, header: records::SchemaHeader) {
        self.schemas
            .entry(header.id)
            .or_insert((header.name, header.encoding));
    }

    /// Records a channel, linking its schema; a redefinition must match the first.
    pub(super) fn add_channel(
        &mut self,
        channel: records::Channel,
        offset: Option<u64>,
    ) -> Result<(), ReadError> {
        let schema_name = if channel.schema_id == 0 {
            String::new()
        } else {
            match self.schemas.get(&channel.schema_id) {
                Some((name, _)) => name.clone(),
                None => {
                    return Err(self.error_at(
                        offset,
                        format!(
                            "channel '{}' refers to schema {}, which is not defined before it",
                            channel.topic, channel.schema_id
                        ),
                    ));
                }
            }
        };
        if let Some(&slot) = self.slots.get(&channel.id) {
            let known = &self.list[slot];
            if known.topic != channel.topic
                || known.schema_name != schema_name
                || known.message_encoding != channel.message_encoding
            {
                return Err(self.error_at(
                    offset,
                    format!(
                        "channel {} is defined twice differently: {} and '{}' ({}, {})",
                        channel.id,
                        known.describe(),
                        channel.topic,
                        schema_name,
                        channel.message_encoding
                    ),
                ));
            }
            return Ok(());
        }
        let class = classify(&schema_name, &channel.message_encoding);
        let requested = self.topics.is_empty()
            || self
                .topics
                .iter()
                .any(|topic| same_topic(topic, &channel.topic));
        let selected = requested && matches!(class, Class::Pose(_));
        let is_static = channel.topic.trim_matches('/').rsplit('/').next() == Some("tf_static");
        let entry = Channel {
            id: channel.id,
            topic: channel.topic,
            schema_name,
            message_encoding: channel.message_encoding,
            class,
            selected,
            is_static,
            messages: 0,
            poses: 0,
            expected_messages: 0,
            parents: NameCache::default(),
            children: NameCache::default(),
            entities: Vec::new(),
        };
        if !self.topics.is_empty() && requested && !selected {
            let what = if entry.class == Class::PoseInOtherEncoding {
                format!(
                    "is in the '{}' message encoding, which this reader does not decode",
                    entry.message_encoding
                )
            } else {
                "carries no poses".to_owned()
            };
            return Err(ReadError::new(
                &self.file,
                Place::File,
                format!("topic {} {what}", entry.describe()),
            )
            .expected(format!("a channel with one of the schemas {POSE_SCHEMAS}")));
        }
        self.slots.insert(entry.id, self.list.len());
        self.list.push(entry);
        Ok(())
    }

    /// The slot of a channel by id.
    pub(super) fn slot(&self, id: u16) -> Option<usize> {
        self.slots.get(&id).copied()
    }

    /// Whether any channel is read.
    pub(super) fn any_selected(&self) -> bool {
        self.list.iter().any(|channel| channel.selected)
    }

    /// Every requested topic must exist.
    pub(super) fn check_topics(&self) -> Result<(), ReadError> {
        for wanted in &self.topics {
            if !self
                .list
                .iter()
                .any(|channel| same_topic(wanted, &channel.topic))
            {
                let topics: Vec<&str> = self
                    .list
                    .iter()
                    .map(|channel| channel.topic.as_str())
                    .collect();
                let ranked = suggest::ranked(wanted, topics.iter().copied(), 12);
                let listed = if ranked.is_empty() {
                    "the file has no channels".to_owned()
                } else {
                    let mut text = ranked
                        .iter()
                        .map(|topic| format!("'{topic}'"))
                        .collect::<Vec<_>>()
                        .join(", ");
                    if topics.len() > ranked.len() {
                        text.push_str(&format!(" and {} more", topics.len() - ranked.len()));
                    }
                    format!("one of its topics: {text}")
                };
                return Err(ReadError::new(
                    &self.file,
                    Place::File,
                    format!("topic '{wanted}' is not in the file"),
                )
                .expected(listed));
            }
        }
        Ok(())
    }

    /// There must be a pose channel; `note` is added to the error (e.g. that the file is
    /// truncated).
    pub(super) fn check_pose_channels(&self, note: &str) -> Result<(), ReadError> {
        if self.any_selected() {
            return Ok(());
        }
        let described: Vec<String> = self.list.iter().take(30).map(Channel::describe).collect();
        let listing = if described.is_empty() {
            "it has no channels".to_owned()
        } else {
            let mut text = format!("its channels are {}", described.join(", "));
            if self.list.len() > described.len() {
                text.push_str(&format!(" and {} more", self.list.len() - described.len()));
            }
            text
        };
        let other_encoding: Vec<String> = self
            .list
            .iter()
            .filter(|channel| channel.class == Class::PoseInOtherEncoding)
            .map(Channel::describe)
            .collect();
        let message = if other_encoding.is_empty() {
            format!("no channel carries poses{note}: {listing}")
        } else {
            format!(
                "no channel carries poses in an encoding this reader decodes ({} {} another encoding){note}: {listing}",
                other_encoding.join(", "),
                if other_encoding.len() == 1 {
                    "is in"
                } else {
                    "are in"
                }
            )
        };
        Err(ReadError::new(&self.file, Place::File, message)
            .expected(format!("a channel with one of the schemas {POSE_SCHEMAS}")))
    }

    fn error_at(&self, offset: Option<u64>, message: String) -> ReadError {
        ReadError::new(&self.file, offset.map_or(Place::File, Place::Byte), message)
    }
}

/// Topics match with or without their leading `/`.
fn same_topic(wanted: &str, topic: &str) -> bool {
    wanted == topic || wanted.trim_start_matches('/') == topic.trim_start_matches('/')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_are_classified_in_both_ros_spellings() {
        assert_eq!(
            classify("tf2_msgs/msg/TFMessage", "cdr"),
            Class::Pose(Kind::Ros(RosType::TfMessage))
        );
        assert_eq!(
            classify("tf2_msgs/TFMessage", "cdr"),
            Class::Pose(Kind::Ros(RosType::TfMessage))
        );
        assert_eq!(
            classify("tf2_msgs/TFMessage", "ros1"),
            Class::PoseInOtherEncoding
        );
        assert_eq!(
            classify("foxglove.PosesInFrame", "protobuf"),
            Class::Pose(Kind::Foxglove(FoxType::PosesInFrame, FoxEncoding::Protobuf))
        );
        assert_eq!(classify("sensor_msgs/msg/Image", "cdr"), Class::Other);
    }
}
