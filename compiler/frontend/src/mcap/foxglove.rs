//! Foxglove messages: `foxglove.FrameTransform`, `foxglove.FrameTransforms`,
//! `foxglove.PoseInFrame` and `foxglove.PosesInFrame`, in the `json` and `protobuf` message
//! encodings.
//!
//! JSON timestamps are `{sec, nsec}` (also accepted: `{seconds, nanos}`); strings are
//! borrowed from the message when they hold no escapes. Protobuf is decoded with prost and the
//! hand-written message structs below (field numbers from the Foxglove `.proto` files), so no
//! `protoc` is needed; the decoded message is reused between messages.
//!
//! Proto3 does not encode fields that hold their default, so a protobuf `rotation` that is
//! absent reads as the quaternion (0, 0, 0, 0). That is not a rotation, and it is ambiguous (an
//! unset field, or a writer that meant the identity but left `w` out): it is reported as an
//! error like any other zero quaternion, with a hint, rather than guessed to be the identity.

use std::borrow::Cow;

use prost::Message as _;
use serde::Deserialize;

use super::{Child, Problem, Sample, Stamp};

/// The Foxglove message types that carry poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum FoxType {
    /// One transform.
    FrameTransform,
    /// A list of transforms.
    FrameTransforms,
    /// The pose of the topic's entity.
    PoseInFrame,
    /// Poses of the topic's entities, one per index.
    PosesInFrame,
}

/// The message encodings read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum FoxEncoding {
    /// `json` (schema encoding `jsonschema`).
    Json,
    /// `protobuf` (schema: a FileDescriptorSet).
    Protobuf,
}

const TRANSFORM: super::Fields = super::Fields {
    list: "",
    parent: "parent_frame_id",
    child: "child_frame_id",
    translation: "translation",
    rotation: "rotation",
};
const TRANSFORMS: super::Fields = super::Fields {
    list: "transforms",
    ..TRANSFORM
};
const POSE: super::Fields = super::Fields {
    list: "",
    parent: "frame_id",
    child: "",
    translation: "pose.position",
    rotation: "pose.orientation",
};
// The frame id belongs to the message, not to each pose: no list prefix for it.
const POSES: super::Fields = super::Fields {
    list: "poses",
    parent: "frame_id",
    child: "",
    translation: "position",
    rotation: "orientation",
};

/// Reusable decoding state (protobuf messages whose buffers are kept between messages).
#[derive(Default)]
pub(super) struct Decoder {
    transform: FrameTransform,
    transforms: FrameTransforms,
    pose: PoseInFrame,
    poses: PosesInFrame,
}

impl Decoder {
    /// Decodes one message and hands each pose it carries to `emit`.
    pub(super) fn decode(
        &mut self,
        kind: FoxType,
        encoding: FoxEncoding,
        data: &[u8],
        emit: &mut dyn FnMut(Sample<'_>) -> Result<(), Problem>,
    ) -> Result<(), Problem> {
        match encoding {
            FoxEncoding::Json => decode_json(kind, data, emit),
            FoxEncoding::Protobuf => self.decode_protobuf(kind, data, emit),
        }
    }

    fn decode_protobuf(
        &mut self,
        kind: FoxType,
        data: &[u8],
        emit: &mut dyn FnMut(Sample<'_>) -> Result<(), Problem>,
    ) -> Result<(), Problem> {
        let malformed = |error: prost::DecodeError| {
            Problem::new(format!(
                "the protobuf message does not decode as foxglove.{kind:?}: {error}"
            ))
        };
        match kind {
            FoxType::FrameTransform => {
                let message = &mut self.transform;
                message.clear();
                message.merge(data).map_err(malformed)?;
                emit(message.sample(None, &TRANSFORM)?)
            }
            FoxType::FrameTransforms => {
                let message = &mut self.transforms;
                message.clear();
                message.merge(data).map_err(malformed)?;
                for (item, transform) in message.transforms.iter().enumerate() {
                    let sample = transform
                        .sample(Some(item), &TRANSFORMS)
                        .map_err(|p| p.within("transforms", item))?;
                    emit(sample)?;
                }
                Ok(())
            }
            FoxType::PoseInFrame => {
                let message = &mut self.pose;
                message.clear();
                message.merge(data).map_err(malformed)?;
                let stamp = proto_stamp(message.timestamp.as_ref())?;
                let (translation, rotation) = proto_pose(message.pose.as_ref());
                emit(Sample {
                    stamp,
                    parent: message.frame_id.as_bytes(),
                    child: Child::Topic(None),
                    translation,
                    rotation,
                    item: None,
                    fields: &POSE,
                })
            }
            FoxType::PosesInFrame => {
                let message = &mut self.poses;
                message.clear();
                message.merge(data).map_err(malformed)?;
                let stamp = proto_stamp(message.timestamp.as_ref())?;
                for (item, pose) in message.poses.iter().enumerate() {
                    let (translation, rotation) = proto_pose(Some(pose));
                    emit(Sample {
                        stamp,
                        parent: message.frame_id.as_bytes(),
                        child: Child::Topic(Some(item)),
                        translation,
                        rotation,
                        item: Some(item),
                        fields: &POSES,
                    })?;
                }
                Ok(())
            }
        }
    }
}

fn decode_json(
    kind: FoxType,
    data: &[u8],
    emit: &mut dyn FnMut(Sample<'_>) -> Result<(), Problem>,
) -> Result<(), Problem> {
    let malformed = |error: serde_json::Error| {
        Problem::new(format!(
            "the JSON message does not decode as foxglove.{kind:?}: {error}"
        ))
    };
    match kind {
        FoxType::FrameTransform => {
            let message: JsonFrameTransform<'_> =
                serde_json::from_slice(data).map_err(malformed)?;
            emit(message.sample(None, &TRANSFORM)?)
        }
        FoxType::FrameTransforms => {
            let message: JsonFrameTransforms<'_> =
                serde_json::from_slice(data).map_err(malformed)?;
            for (item, transform) in message.transforms.iter().enumerate() {
                let sample = transform
                    .sample(Some(item), &TRANSFORMS)
                    .map_err(|p| p.within("transforms", item))?;
                emit(sample)?;
            }
            Ok(())
        }
        FoxType::PoseInFrame => {
            let message: JsonPoseInFrame<'_> = serde_json::from_slice(data).map_err(malformed)?;
            emit(Sample {
                stamp: message.timestamp.stamp()?,
                parent: message.frame_id.as_bytes(),
                child: Child::Topic(None),
                translation: message.pose.position.array(),
                rotation: message.pose.orientation.array(),
                item: None,
                fields: &POSE,
            })
        }
        FoxType::PosesInFrame => {
            let message: JsonPosesInFrame<'_> = serde_json::from_slice(data).map_err(malformed)?;
            let stamp = message.timestamp.stamp()?;
            for (item, pose) in message.poses.iter().enumerate() {
                emit(Sample {
                    stamp,
                    parent: message.frame_id.as_bytes(),
                    child: Child::Topic(Some(item)),
                    translation: pose.position.array(),
                    rotation: pose.orientation.array(),
                    item: Some(item),
                    fields: &POSES,
                })?;
            }
            Ok(())
        }
    }
}

// ---- JSON ----

#[derive(Deserialize)]
struct JsonTime {
    #[serde(alias = "seconds")]
    sec: i64,
    #[serde(alias = "nanos", default)]
    nsec: i64,
}

impl JsonTime {
    fn stamp(&self) -> Result<Stamp, Problem> {
        Stamp::checked(self.sec, self.nsec).ok_or_else(|| {
            Problem::new(format!(
                "timestamp {{sec: {}, nsec: {}}} is out of range",
                self.sec, self.nsec
            ))
        })
    }
}

#[derive(Deserialize)]
struct JsonVector3 {
    x: f64,
    y: f64,
    z: f64,
}

impl JsonVector3 {
    fn array(&self) -> [f64; 3] {
        [self.x, self.y, self.z]
    }
}

#[derive(Deserialize)]
struct JsonQuaternion {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

impl JsonQuaternion {
    fn array(&self) -> [f64; 4] {
        [self.x, self.y, self.z, self.w]
    }
}

#[derive(Deserialize)]
struct JsonPose {
    position: JsonVector3,
    orientation: JsonQuaternion,
}

#[derive(Deserialize)]
struct JsonFrameTransform<'a> {
    timestamp: JsonTime,
    #[serde(borrow)]
    parent_frame_id: Cow<'a, str>,
    #[serde(borrow)]
    child_frame_id: Cow<'a, str>,
    translation: JsonVector3,
    rotation: JsonQuaternion,
}

impl JsonFrameTransform<'_> {
    fn sample(
        &self,
        item: Option<usize>,
        fields: &'static super::Fields,
    ) -> Result<Sample<'_>, Problem> {
        Ok(Sample {
            stamp: self.timestamp.stamp()?,
            parent: self.parent_frame_id.as_bytes(),
            child: Child::Frame(self.child_frame_id.as_bytes()),
            translation: self.translation.array(),
            rotation: self.rotation.array(),
            item,
            fields,
        })
    }
}

#[derive(Deserialize)]
struct JsonFrameTransforms<'a> {
    #[serde(borrow)]
    transforms: Vec<JsonFrameTransform<'a>>,
}

#[derive(Deserialize)]
struct JsonPoseInFrame<'a> {
    timestamp: JsonTime,
    #[serde(borrow)]
    frame_id: Cow<'a, str>,
    pose: JsonPose,
}

#[derive(Deserialize)]
struct JsonPosesInFrame<'a> {
    timestamp: JsonTime,
    #[serde(borrow)]
    frame_id: Cow<'a, str>,
    poses: Vec<JsonPose>,
}

// ---- Protobuf (field numbers of foxglove/*.proto and google/protobuf/timestamp.proto) ----

#[derive(Clone, PartialEq, prost::Message)]
struct Timestamp {
    #[prost(int64, tag = "1")]
    seconds: i64,
    #[prost(int32, tag = "2")]
    nanos: i32,
}

#[derive(Clone, PartialEq, prost::Message)]
struct Vector3 {
    #[prost(double, tag = "1")]
    x: f64,
    #[prost(double, tag = "2")]
    y: f64,
    #[prost(double, tag = "3")]
    z: f64,
}

#[derive(Clone, PartialEq, prost::Message)]
struct Quaternion {
    #[prost(double, tag = "1")]
    x: f64,
    #[prost(double, tag = "2")]
    y: f64,
    #[prost(double, tag = "3")]
    z: f64,
    #[prost(double, tag = "4")]
    w: f64,
}

#[derive(Clone, PartialEq, prost::Message)]
struct Pose {
    #[prost(message, optional, tag = "1")]
    position: Option<Vector3>,
    #[prost(message, optional, tag = "2")]
    orientation: Option<Quaternion>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct FrameTransform {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<Timestamp>,
    #[prost(string, tag = "2")]
    parent_frame_id: String,
    #[prost(string, tag = "3")]
    child_frame_id: String,
    #[prost(message, optional, tag = "4")]
    translation: Option<Vector3>,
    #[prost(message, optional, tag = "5")]
    rotation: Option<Quaternion>,
}

impl FrameTransform {
    fn sample(
        &self,
        item: Option<usize>,
        fields: &'static super::Fields,
    ) -> Result<Sample<'_>, Problem> {
        Ok(Sample {
            stamp: proto_stamp(self.timestamp.as_ref())?,
            parent: self.parent_frame_id.as_bytes(),
            child: Child::Frame(self.child_frame_id.as_bytes()),
            translation: proto_vector(self.translation.as_ref()),
            rotation: proto_quaternion(self.rotation.as_ref()),
            item,
            fields,
        })
    }
}

#[derive(Clone, PartialEq, prost::Message)]
struct FrameTransforms {
    #[prost(message, repeated, tag = "1")]
    transforms: Vec<FrameTransform>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct PoseInFrame {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<Timestamp>,
    #[prost(string, tag = "2")]
    frame_id: String,
    #[prost(message, optional, tag = "3")]
    pose: Option<Pose>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct PosesInFrame {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<Timestamp>,
    #[prost(string, tag = "2")]
    frame_id: String,
    #[prost(message, repeated, tag = "3")]
    poses: Vec<Pose>,
}

/// An absent timestamp is proto3's default, the epoch.
fn proto_stamp(timestamp: Option<&Timestamp>) -> Result<Stamp, Problem> {
    let (seconds, nanos) = timestamp.map_or((0, 0), |t| (t.seconds, i64::from(t.nanos)));
    Stamp::checked(seconds, nanos).ok_or_else(|| {
        Problem::new(format!(
            "timestamp {{seconds: {seconds}, nanos: {nanos}}} is out of range"
        ))
    })
}

/// An absent vector is proto3's default, zero.
fn proto_vector(vector: Option<&Vector3>) -> [f64; 3] {
    vector.map_or([0.0; 3], |v| [v.x, v.y, v.z])
}

/// An absent quaternion is proto3's default, (0, 0, 0, 0), which the caller rejects.
fn proto_quaternion(quaternion: Option<&Quaternion>) -> [f64; 4] {
    quaternion.map_or([0.0; 4], |q| [q.x, q.y, q.z, q.w])
}

fn proto_pose(pose: Option<&Pose>) -> ([f64; 3], [f64; 4]) {
    (
        proto_vector(pose.and_then(|p| p.position.as_ref())),
        proto_quaternion(pose.and_then(|p| p.orientation.as_ref())),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn protobuf_frame_transform_decodes() {
        // Encoded by foxglove-sdk 0.30: timestamp (5 s, 7 ns), "a" → "b", translation (1, 2, 3),
        // identity rotation (only w is on the wire).
        let bytes = [
            0x0a, 0x04, 0x08, 0x05, 0x10, 0x07, 0x12, 0x01, 0x61, 0x1a, 0x01, 0x62, 0x22, 0x1b,
            0x09, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f, 0x11, 0, 0, 0, 0, 0, 0, 0, 0x40, 0x19, 0, 0, 0, 0,
            0, 0, 0x08, 0x40, 0x2a, 0x09, 0x21, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f,
        ];
        let mut decoder = Decoder::default();
        let mut seen = Vec::new();
        decoder
            .decode(
                FoxType::FrameTransform,
                FoxEncoding::Protobuf,
                &bytes,
                &mut |sample| {
                    seen.push((
                        sample.stamp,
                        sample.parent.to_owned(),
                        sample.translation,
                        sample.rotation,
                    ));
                    Ok(())
                },
            )
            .unwrap();
        assert_eq!(
            seen,
            vec![(
                Stamp(5_000_000_007),
                b"a".to_vec(),
                [1.0, 2.0, 3.0],
                [0.0, 0.0, 0.0, 1.0]
            )]
        );
    }

    #[test]
    fn json_frame_transforms_decode() {
        let text = br#"{"transforms":[{"timestamp":{"sec":1,"nsec":2},"parent_frame_id":"world","child_frame_id":"cup",
            "translation":{"x":0.5,"y":0,"z":0},"rotation":{"x":0,"y":0,"z":0,"w":1}}]}"#;
        let mut seen = Vec::new();
        Decoder::default()
            .decode(
                FoxType::FrameTransforms,
                FoxEncoding::Json,
                text,
                &mut |sample| {
                    seen.push((sample.stamp, sample.item, sample.translation[0]));
                    Ok(())
                },
            )
            .unwrap();
        assert_eq!(seen, vec![(Stamp(1_000_000_002), Some(0), 0.5)]);
    }
}
