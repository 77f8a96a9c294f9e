//! MCAP writer: one `/tf` channel, one message per frame holding a transform from `world` to
//! each observed entity, header stamps set (log and publish times equal the stamps).
//!
//! - `json`: schema `foxglove.FrameTransforms` (`jsonschema`), messages in JSON with
//!   `{sec, nsec}` timestamps.
//! - `protobuf`: schema `foxglove.FrameTransforms` (`protobuf`, a `FileDescriptorSet`),
//!   messages in protobuf with `{seconds, nanos}` timestamps.
//! - `cdr`: schema `tf2_msgs/msg/TFMessage` (`ros2msg`, the concatenated message definition),
//!   messages in plain CDR, little endian, after the `00 01 00 00` encapsulation header;
//!   profile `ros2`.
//!
//! Chunks are zstd-compressed on one thread, so the bytes are the same on every machine.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use prost::Message as _;

use super::fmt::{push_fixed, push_integer};
use super::proto;
use super::{Encoding, Layout};
use crate::SynthError;
use crate::demo::Frame;
use crate::geometry::components;

/// Stamp of t = 0: 2025-01-06 10:00:00 UTC, in seconds since the Unix epoch.
pub const EPOCH_S: u64 = 1_736_157_600;

/// The fixed frame every transform is expressed in.
pub const WORLD: &str = "world";

const TF_MESSAGE_DEFINITION: &str = "geometry_msgs/TransformStamped[] transforms
================================================================================
MSG: geometry_msgs/TransformStamped
std_msgs/Header header
string child_frame_id
Transform transform
================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id
================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
================================================================================
MSG: geometry_msgs/Transform
Vector3 translation
Quaternion rotation
================================================================================
MSG: geometry_msgs/Vector3
float64 x
float64 y
float64 z
================================================================================
MSG: geometry_msgs/Quaternion
float64 x 0
float64 y 0
float64 z 0
float64 w 1
";

const FRAME_TRANSFORMS_JSON_SCHEMA: &str = r#"{"title":"foxglove.FrameTransforms","description":"An array of FrameTransform messages","type":"object","properties":{"transforms":{"type":"array","description":"Array of transforms","items":{"title":"foxglove.FrameTransform","description":"A transform between two reference frames in 3D space","type":"object","properties":{"timestamp":{"type":"object","title":"time","description":"Timestamp of transform","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}},"parent_frame_id":{"type":"string","description":"Name of the parent frame"},"child_frame_id":{"type":"string","description":"Name of the child frame"},"translation":{"title":"foxglove.Vector3","description":"Translation component of the transform","type":"object","properties":{"x":{"type":"number","description":"x coordinate length"},"y":{"type":"number","description":"y coordinate length"},"z":{"type":"number","description":"z coordinate length"}}},"rotation":{"title":"foxglove.Quaternion","description":"Rotation component of the transform","type":"object","properties":{"x":{"type":"number","description":"x value"},"y":{"type":"number","description":"y value"},"z":{"type":"number","description":"z value"},"w":{"type":"number","description":"w value"}}}}}}}}"#;

fn mcap_error(error: mcap::McapError) -> SynthError {
    SynthError::Mcap(error.to_string())
}

/// The stamp of frame time `t`: (seconds, nanoseconds) since the Unix epoch.
fn stamp(t: f64) -> (u64, u32) {
    let nanos = (t * 1e9).round().max(0.0) as u64;
    (
        EPOCH_S + nanos / 1_000_000_000,
        (nanos % 1_000_000_000) as u32,
    )
}

pub(super) fn write<W: Write + Seek>(
    encoding: Encoding,
    layout: &Layout,
    frames: impl Iterator<Item = Frame>,
    out: W,
) -> Result<W, SynthError> {
    let profile = if encoding == Encoding::Cdr {
        "ros2"
    } else {
        ""
    };
    let mut writer = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_threads(0)
        .library("duet-synth")
        .profile(profile)
        .create(out)
        .map_err(mcap_error)?;
    let (schema, schema_encoding, data, message_encoding): (&str, &str, Vec<u8>, &str) =
        match encoding {
            Encoding::Json => (
                "foxglove.FrameTransforms",
                "jsonschema",
                FRAME_TRANSFORMS_JSON_SCHEMA.as_bytes().to_vec(),
                "json",
            ),
            Encoding::Protobuf => (
                "foxglove.FrameTransforms",
                "protobuf",
                proto::frame_transforms_descriptor(),
                "protobuf",
            ),
            Encoding::Cdr => (
                "tf2_msgs/msg/TFMessage",
                "ros2msg",
                TF_MESSAGE_DEFINITION.as_bytes().to_vec(),
                "cdr",
            ),
        };
    let schema_id = writer
        .add_schema(schema, schema_encoding, &data)
        .map_err(mcap_error)?;
    let channel = writer
        .add_channel(schema_id, "/tf", message_encoding, &BTreeMap::new())
        .map_err(mcap_error)?;
    let json_names: Vec<String> = layout
        .names
        .iter()
        .map(|name| serde_json::to_string(name).unwrap_or_else(|_| "\"\"".into()))
        .collect();
    let mut payload: Vec<u8> = Vec::with_capacity(4096);
    let mut message = proto::FrameTransforms::default();
    for (sequence, frame) in frames.enumerate() {
        let (sec, nsec) = stamp(frame.time);
        payload.clear();
        match encoding {
            Encoding::Json => json_message(&mut payload, &json_names, sec, nsec, &frame),
            Encoding::Protobuf => {
                protobuf_message(&mut message, &layout.names, sec, nsec, &frame);
                message
                    .encode(&mut payload)
                    .map_err(|error| SynthError::Mcap(error.to_string()))?;
            }
            Encoding::Cdr => cdr_message(&mut payload, &layout.names, sec, nsec, &frame),
        }
        let time = sec * 1_000_000_000 + u64::from(nsec);
        writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence: sequence as u32,
                    log_time: time,
                    publish_time: time,
                },
                &payload,
            )
            .map_err(mcap_error)?;
    }
    writer.finish().map_err(mcap_error)?;
    Ok(writer.into_inner())
}

fn json_message(out: &mut Vec<u8>, names: &[String], sec: u64, nsec: u32, frame: &Frame) {
    out.extend_from_slice(b"{\"transforms\":[");
    let mut first = true;
    for (name, pose) in names.iter().zip(&frame.poses) {
        let Some(pose) = pose else { continue };
        if !first {
            out.push(b',');
        }
        first = false;
        out.extend_from_slice(b"{\"timestamp\":{\"sec\":");
        push_integer(out, sec);
        out.extend_from_slice(b",\"nsec\":");
        push_integer(out, u64::from(nsec));
        out.extend_from_slice(b"},\"parent_frame_id\":\"world\",\"child_frame_id\":");
        out.extend_from_slice(name.as_bytes());
        let [x, y, z, qx, qy, qz, qw] = components(pose);
        out.extend_from_slice(b",\"translation\":{\"x\":");
        push_fixed(out, x, 9);
        out.extend_from_slice(b",\"y\":");
        push_fixed(out, y, 9);
        out.extend_from_slice(b",\"z\":");
        push_fixed(out, z, 9);
        out.extend_from_slice(b"},\"rotation\":{\"x\":");
        push_fixed(out, qx, 9);
        out.extend_from_slice(b",\"y\":");
        push_fixed(out, qy, 9);
        out.extend_from_slice(b",\"z\":");
        push_fixed(out, qz, 9);
        out.extend_from_slice(b",\"w\":");
        push_fixed(out, qw, 9);
        out.extend_from_slice(b"}}");
    }
    out.extend_from_slice(b"]}");
}

fn protobuf_message(
    message: &mut proto::FrameTransforms,
    names: &[String],
    sec: u64,
    nsec: u32,
    frame: &Frame,
) {
    let observed = frame.poses.iter().filter(|pose| pose.is_some()).count();
    message.transforms.truncate(observed);
    let mut slot = 0;
    for (name, pose) in names.iter().zip(&frame.poses) {
        let Some(pose) = pose else { continue };
        let [x, y, z, qx, qy, qz, qw] = components(pose);
        let transform = proto::FrameTransform {
            timestamp: Some(proto::Timestamp {
                seconds: sec as i64,
                nanos: nsec as i32,
            }),
            parent_frame_id: String::new(),
            child_frame_id: String::new(),
            translation: Some(proto::Vector3 { x, y, z }),
            rotation: Some(proto::Quaternion {
                x: qx,
                y: qy,
                z: qz,
                w: qw,
            }),
        };
        if slot < message.transforms.len() {
            let existing = &mut message.transforms[slot];
            existing.timestamp = transform.timestamp;
            existing.translation = transform.translation;
            existing.rotation = transform.rotation;
            if existing.child_frame_id != *name {
                existing.child_frame_id.clear();
                existing.child_frame_id.push_str(name);
            }
        } else {
            message.transforms.push(proto::FrameTransform {
                parent_frame_id: WORLD.to_owned(),
                child_frame_id: name.clone(),
                ..transform
            });
        }
        slot += 1;
    }
}

/// Pads the CDR body (after the 4-byte encapsulation header) to a multiple of `n`.
fn align(out: &mut Vec<u8>, n: usize) {
    while !(out.len() - 4).is_multiple_of(n) {
        out.push(0);
    }
}

fn cdr_string(out: &mut Vec<u8>, text: &str) {
    align(out, 4);
    out.extend_from_slice(&(text.len() as u32 + 1).to_le_bytes());
    out.extend_from_slice(text.as_bytes());
    out.push(0);
}

fn cdr_message(out: &mut Vec<u8>, names: &[String], sec: u64, nsec: u32, frame: &Frame) {
    out.extend_from_slice(&[0x00, 0x01, 0x00, 0x00]);
    let observed = frame.poses.iter().filter(|pose| pose.is_some()).count();
    out.extend_from_slice(&(observed as u32).to_le_bytes());
    for (name, pose) in names.iter().zip(&frame.poses) {
        let Some(pose) = pose else { continue };
        align(out, 4);
        out.extend_from_slice(&(sec as i32).to_le_bytes());
        out.extend_from_slice(&nsec.to_le_bytes());
        cdr_string(out, WORLD);
        cdr_string(out, name);
        align(out, 8);
        for value in components(pose) {
            out.extend_from_slice(&value.to_le_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::at;

    #[test]
    fn a_cdr_tf_message_has_the_ros2_layout() {
        let frame = Frame {
            time: 1.5,
            poses: vec![Some(at(1.0, 2.0, 3.0, 0.0)), None],
        };
        let mut out = Vec::new();
        cdr_message(&mut out, &["ab".into(), "c".into()], 7, 9, &frame);
        let mut expected = vec![0, 1, 0, 0];
        expected.extend_from_slice(&1u32.to_le_bytes());
        expected.extend_from_slice(&7i32.to_le_bytes());
        expected.extend_from_slice(&9u32.to_le_bytes());
        expected.extend_from_slice(&6u32.to_le_bytes());
        expected.extend_from_slice(b"world\0");
        expected.extend_from_slice(&[0, 0]);
        expected.extend_from_slice(&3u32.to_le_bytes());
        expected.extend_from_slice(b"ab\0");
        // Body offset 31 → pad to 32 for the first float64.
        expected.push(0);
        for value in [1.0f64, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] {
            expected.extend_from_slice(&value.to_le_bytes());
        }
        assert_eq!(out, expected);
    }

    #[test]
    fn stamps_split_into_seconds_and_nanoseconds() {
        assert_eq!(stamp(0.0), (EPOCH_S, 0));
        assert_eq!(stamp(1.25), (EPOCH_S + 1, 250_000_000));
    }
}
