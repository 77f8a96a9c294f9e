//! Protobuf for Foxglove MCAP files: the `foxglove.FrameTransforms` message structs, and the
//! `FileDescriptorSet` that an MCAP protobuf channel carries as its schema.
//!
//! The descriptor structs are the few fields of `google/protobuf/descriptor.proto` that a
//! schema needs (field numbers from that file), encoded with prost, so neither protoc nor
//! prost-types is needed. The set holds the five files in dependency order, as
//! `protoc --include_imports` writes them.

use prost::Message as _;

/// `google.protobuf.Timestamp`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Timestamp {
    /// Seconds.
    #[prost(int64, tag = "1")]
    pub seconds: i64,
    /// Nanoseconds.
    #[prost(int32, tag = "2")]
    pub nanos: i32,
}

/// `foxglove.Vector3`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Vector3 {
    /// x.
    #[prost(double, tag = "1")]
    pub x: f64,
    /// y.
    #[prost(double, tag = "2")]
    pub y: f64,
    /// z.
    #[prost(double, tag = "3")]
    pub z: f64,
}

/// `foxglove.Quaternion`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct Quaternion {
    /// x.
    #[prost(double, tag = "1")]
    pub x: f64,
    /// y.
    #[prost(double, tag = "2")]
    pub y: f64,
    /// z.
    #[prost(double, tag = "3")]
    pub z: f64,
    /// w.
    #[prost(double, tag = "4")]
    pub w: f64,
}

/// `foxglove.FrameTransform`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct FrameTransform {
    /// Stamp.
    #[prost(message, optional, tag = "1")]
    pub timestamp: Option<Timestamp>,
    /// Parent frame.
    #[prost(string, tag = "2")]
    pub parent_frame_id: String,
    /// Child frame.
    #[prost(string, tag = "3")]
    pub child_frame_id: String,
    /// Translation.
    #[prost(message, optional, tag = "4")]
    pub translation: Option<Vector3>,
    /// Rotation.
    #[prost(message, optional, tag = "5")]
    pub rotation: Option<Quaternion>,
}

/// `foxglove.FrameTransforms`.
#[derive(Clone, PartialEq, prost::Message)]
pub struct FrameTransforms {
    /// The transforms.
    #[prost(message, repeated, tag = "1")]
    pub transforms: Vec<FrameTransform>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct FileDescriptorSet {
    #[prost(message, repeated, tag = "1")]
    file: Vec<FileDescriptorProto>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct FileDescriptorProto {
    #[prost(string, optional, tag = "1")]
    name: Option<String>,
    #[prost(string, optional, tag = "2")]
    package: Option<String>,
    #[prost(string, repeated, tag = "3")]
    dependency: Vec<String>,
    #[prost(message, repeated, tag = "4")]
    message_type: Vec<DescriptorProto>,
    #[prost(string, optional, tag = "12")]
    syntax: Option<String>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct DescriptorProto {
    #[prost(string, optional, tag = "1")]
    name: Option<String>,
    #[prost(message, repeated, tag = "2")]
    field: Vec<FieldDescriptorProto>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct FieldDescriptorProto {
    #[prost(string, optional, tag = "1")]
    name: Option<String>,
    #[prost(int32, optional, tag = "3")]
    number: Option<i32>,
    #[prost(int32, optional, tag = "4")]
    label: Option<i32>,
    #[prost(int32, optional, tag = "5")]
    r#type: Option<i32>,
    #[prost(string, optional, tag = "6")]
    type_name: Option<String>,
    #[prost(string, optional, tag = "10")]
    json_name: Option<String>,
}

const LABEL_OPTIONAL: i32 = 1;
const LABEL_REPEATED: i32 = 3;
const TYPE_DOUBLE: i32 = 1;
const TYPE_INT64: i32 = 3;
const TYPE_INT32: i32 = 5;
const TYPE_STRING: i32 = 9;
const TYPE_MESSAGE: i32 = 11;

fn json_name(name: &str) -> String {
    let mut out = String::new();
    let mut upper = false;
    for c in name.chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            out.extend(c.to_uppercase());
            upper = false;
        } else {
            out.push(c);
        }
    }
    out
}

fn field(
    name: &str,
    number: i32,
    kind: i32,
    type_name: Option<&str>,
    repeated: bool,
) -> FieldDescriptorProto {
    FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(if repeated {
            LABEL_REPEATED
        } else {
            LABEL_OPTIONAL
        }),
        r#type: Some(kind),
        type_name: type_name.map(str::to_owned),
        json_name: Some(json_name(name)),
    }
}

fn file(
    name: &str,
    package: &str,
    dependency: &[&str],
    message: &str,
    fields: Vec<FieldDescriptorProto>,
) -> FileDescriptorProto {
    FileDescriptorProto {
        name: Some(name.into()),
        package: Some(package.into()),
        dependency: dependency.iter().map(|d| (*d).to_owned()).collect(),
        message_type: vec![DescriptorProto {
            name: Some(message.into()),
            field: fields,
        }],
        syntax: Some("proto3".into()),
    }
}

/// The serialized `FileDescriptorSet` of `foxglove.FrameTransforms` and its dependencies.
pub fn frame_transforms_descriptor() -> Vec<u8> {
    let double = |name: &str, number| field(name, number, TYPE_DOUBLE, None, false);
    let set = FileDescriptorSet {
        file: vec![
            file(
                "google/protobuf/timestamp.proto",
                "google.protobuf",
                &[],
                "Timestamp",
                vec![
                    field("seconds", 1, TYPE_INT64, None, false),
                    field("nanos", 2, TYPE_INT32, None, false),
                ],
            ),
            file(
                "foxglove/Quaternion.proto",
                "foxglove",
                &[],
                "Quaternion",
                vec![
                    double("x", 1),
                    double("y", 2),
                    double("z", 3),
                    double("w", 4),
                ],
            ),
            file(
                "foxglove/Vector3.proto",
                "foxglove",
                &[],
                "Vector3",
                vec![double("x", 1), double("y", 2), double("z", 3)],
            ),
            file(
                "foxglove/FrameTransform.proto",
                "foxglove",
                &[
                    "foxglove/Quaternion.proto",
                    "foxglove/Vector3.proto",
                    "google/protobuf/timestamp.proto",
                ],
                "FrameTransform",
                vec![
                    field(
                        "timestamp",
                        1,
                        TYPE_MESSAGE,
                        Some(".google.protobuf.Timestamp"),
                        false,
                    ),
                    field("parent_frame_id", 2, TYPE_STRING, None, false),
                    field("child_frame_id", 3, TYPE_STRING, None, false),
                    field(
                        "translation",
                        4,
                        TYPE_MESSAGE,
                        Some(".foxglove.Vector3"),
                        false,
                    ),
                    field(
                        "rotation",
                        5,
                        TYPE_MESSAGE,
                        Some(".foxglove.Quaternion"),
                        false,
                    ),
                ],
            ),
            file(
                "foxglove/FrameTransforms.proto",
                "foxglove",
                &["foxglove/FrameTransform.proto"],
                "FrameTransforms",
                vec![field(
                    "transforms",
                    1,
                    TYPE_MESSAGE,
                    Some(".foxglove.FrameTransform"),
                    true,
                )],
            ),
        ],
    };
    set.encode_to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_descriptor_set_decodes_back() {
        let bytes = frame_transforms_descriptor();
        let set = FileDescriptorSet::decode(bytes.as_slice()).unwrap();
        assert_eq!(set.file.len(), 5);
        let last = &set.file[4];
        assert_eq!(last.name.as_deref(), Some("foxglove/FrameTransforms.proto"));
        assert_eq!(
            last.message_type[0].field[0].type_name.as_deref(),
            Some(".foxglove.FrameTransform")
        );
        assert_eq!(
            set.file[3].message_type[0].field[1].json_name.as_deref(),
            Some("parentFrameId")
        );
    }
}
