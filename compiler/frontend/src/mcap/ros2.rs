//! ROS 2 messages in CDR: `tf2_msgs/msg/TFMessage`, `geometry_msgs/msg/TransformStamped` and
//! `geometry_msgs/msg/PoseStamped`.
//!
//! The payload starts with a 4-byte encapsulation header: `00 01` is plain CDR little endian,
//! `00 00` plain CDR big endian (the two ROS 2 writes); every other kind (XCDR2 `00 07`/`00 0b`,
//! parameter lists `00 02`/`00 03`, …) is refused with the bytes found. Alignment is relative to
//! the byte after the header; 8-byte values align to 8 as in plain CDR.
//!
//! The reader is a small hand-written cursor rather than `cdr-encoding` with serde structs:
//! that crate's byte order is a type parameter from `byteorder`, which this crate does not
//! depend on (the crate does not re-export it), and it would copy every string. This one
//! borrows strings from the payload, allocates nothing per message, and names the field where
//! a payload ends early.

use super::{Child, Problem, Sample, Stamp};

/// The ROS 2 message types that carry poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum RosType {
    /// `tf2_msgs/msg/TFMessage`: a list of transforms.
    TfMessage,
    /// `geometry_msgs/msg/TransformStamped`: one transform.
    TransformStamped,
    /// `geometry_msgs/msg/PoseStamped`: the pose of the topic's entity.
    PoseStamped,
}

/// Field paths of a transform, for messages that name the field with a bad value.
const TRANSFORM: super::Fields = super::Fields {
    list: "transforms",
    parent: "header.frame_id",
    child: "child_frame_id",
    translation: "transform.translation",
    rotation: "transform.rotation",
};
const SINGLE_TRANSFORM: super::Fields = super::Fields {
    list: "",
    ..TRANSFORM
};
const POSE: super::Fields = super::Fields {
    list: "",
    parent: "header.frame_id",
    child: "",
    translation: "pose.position",
    rotation: "pose.orientation",
};

/// Decodes one message and hands each pose it carries to `emit`.
pub(super) fn decode(
    kind: RosType,
    payload: &[u8],
    emit: &mut dyn FnMut(Sample<'_>) -> Result<(), Problem>,
) -> Result<(), Problem> {
    let mut cdr = Cdr::new(payload)?;
    match kind {
        RosType::TfMessage => {
            let count = cdr.sequence_length("transforms", 8 + 4 + 4 + 7 * 8)?;
            for item in 0..count {
                let sample = transform_stamped(&mut cdr, Some(item))
                    .map_err(|p| p.within("transforms", item))?;
                emit(sample)?;
            }
        }
        RosType::TransformStamped => emit(transform_stamped(&mut cdr, None)?)?,
        RosType::PoseStamped => {
            let (stamp, frame) = header(&mut cdr)?;
            let translation = cdr.vector3("pose.position")?;
            let rotation = cdr.quaternion("pose.orientation")?;
            emit(Sample {
                stamp,
                parent: frame,
                child: Child::Topic(None),
                translation,
                rotation,
                item: None,
                fields: &POSE,
            })?;
        }
    }
    Ok(())
}

fn transform_stamped<'a>(cdr: &mut Cdr<'a>, item: Option<usize>) -> Result<Sample<'a>, Problem> {
    let (stamp, parent) = header(cdr)?;
    let child = cdr.name("child_frame_id")?;
    let translation = cdr.vector3("transform.translation")?;
    let rotation = cdr.quaternion("transform.rotation")?;
    let fields = if item.is_some() {
        &TRANSFORM
    } else {
        &SINGLE_TRANSFORM
    };
    Ok(Sample {
        stamp,
        parent,
        child: Child::Frame(child),
        translation,
        rotation,
        item,
        fields,
    })
}

/// `std_msgs/Header`: `builtin_interfaces/Time stamp {int32 sec; uint32 nanosec}`, `string
/// frame_id`.
fn header<'a>(cdr: &mut Cdr<'a>) -> Result<(Stamp, &'a [u8]), Problem> {
    let sec = cdr.i32("header.stamp.sec")?;
    let nanosec = cdr.u32("header.stamp.nanosec")?;
    let frame = cdr.name("header.frame_id")?;
    Ok((Stamp::from_parts(i64::from(sec), i64::from(nanosec)), frame))
}

/// The encapsulation kinds of the DDS-XTypes specification, for error messages.
fn encapsulation_name(kind: [u8; 2]) -> &'static str {
    match kind {
        [0, 0x02] => "PL_CDR big endian",
        [0, 0x03] => "PL_CDR little endian",
        [0, 0x06] => "XCDR2 big endian",
        [0, 0x07] => "XCDR2 little endian",
        [0, 0x08] => "delimited XCDR2 big endian",
        [0, 0x09] => "delimited XCDR2 little endian",
        [0, 0x0a] => "PL_CDR2 big endian",
        [0, 0x0b] => "PL_CDR2 little endian",
        _ => "unknown",
    }
}

/// A cursor over a CDR payload (after its encapsulation header).
struct Cdr<'a> {
    body: &'a [u8],
    position: usize,
    big_endian: bool,
}

impl<'a> Cdr<'a> {
    fn new(payload: &'a [u8]) -> Result<Self, Problem> {
        let Some((&[kind0, kind1, _, _], body)) = payload.split_first_chunk::<4>() else {
            return Err(Problem::new(format!(
                "the CDR payload is {} bytes, too short for its 4-byte encapsulation header",
                payload.len()
            )));
        };
        let big_endian = match [kind0, kind1] {
            [0, 0] => true,
            [0, 1] => false,
            other => {
                return Err(Problem::new(format!(
                    "the CDR encapsulation header is {:02x} {:02x} ({})",
                    other[0],
                    other[1],
                    encapsulation_name(other)
                ))
                .expected("plain CDR, encapsulation 00 01 (little endian) or 00 00 (big endian), as ROS 2 writes"));
            }
        };
        Ok(Cdr {
            body,
            position: 0,
            big_endian,
        })
    }

    fn take<const N: usize>(&mut self, field: &str) -> Result<[u8; N], Problem> {
        // Primitive values align to their size.
        let aligned = self.position.next_multiple_of(N);
        match self
            .body
            .get(aligned..aligned + N)
            .and_then(|bytes| <[u8; N]>::try_from(bytes).ok())
        {
            Some(bytes) => {
                self.position = aligned + N;
                Ok(bytes)
            }
            None => Err(self.ends_early(field)),
        }
    }

    fn ends_early(&self, field: &str) -> Problem {
        Problem::new(format!(
            "the CDR payload ends after {} bytes, before {field}",
            self.body.len() + 4
        ))
    }

    fn u32(&mut self, field: &str) -> Result<u32, Problem> {
        let bytes = self.take::<4>(field)?;
        Ok(if self.big_endian {
            u32::from_be_bytes(bytes)
        } else {
            u32::from_le_bytes(bytes)
        })
    }

    fn i32(&mut self, field: &str) -> Result<i32, Problem> {
        let bytes = self.take::<4>(field)?;
        Ok(if self.big_endian {
            i32::from_be_bytes(bytes)
        } else {
            i32::from_le_bytes(bytes)
        })
    }

    /// A CDR string: a u32 length that counts the terminating NUL, the bytes, the NUL. The
    /// bytes are returned unchecked: frame names are checked to be UTF-8 once, when first seen.
    fn name(&mut self, field: &str) -> Result<&'a [u8], Problem> {
        let length = self.u32(field)? as usize;
        let start = self.position;
        let Some(bytes) = start
            .checked_add(length)
            .and_then(|end| self.body.get(start..end))
        else {
            return Err(Problem::new(format!(
                "{field} claims {length} bytes but the CDR payload has {} left",
                self.body.len() - start.min(self.body.len())
            )));
        };
        self.position = start + length;
        Ok(bytes.strip_suffix(&[0]).unwrap_or(bytes))
    }

    /// A sequence length, checked against what the rest of the payload can hold.
    fn sequence_length(
        &mut self,
        field: &str,
        least_element_size: usize,
    ) -> Result<usize, Problem> {
        let count = self.u32(field)? as usize;
        let left = self.body.len() - self.position;
        if count.saturating_mul(least_element_size) > left {
            return Err(Problem::new(format!(
                "{field} claims {count} elements but the CDR payload has only {left} bytes left"
            )));
        }
        Ok(count)
    }

    /// `N` consecutive f64 values (one alignment, one bounds check).
    fn f64s<const N: usize>(&mut self, field: &str, axes: [&str; N]) -> Result<[f64; N], Problem> {
        let start = self.position.next_multiple_of(8);
        let Some(bytes) = self.body.get(start..start + 8 * N) else {
            // Name the first value that is missing.
            let available = self.body.len().saturating_sub(start) / 8;
            let axis = axes.get(available).copied().unwrap_or("x");
            return Err(self.ends_early(&format!("{field}.{axis}")));
        };
        self.position = start + 8 * N;
        let mut out = [0.0; N];
        for (value, chunk) in out.iter_mut().zip(bytes.chunks_exact(8)) {
            let mut raw = [0u8; 8];
            raw.copy_from_slice(chunk);
            *value = if self.big_endian {
                f64::from_be_bytes(raw)
            } else {
                f64::from_le_bytes(raw)
            };
        }
        Ok(out)
    }

    fn vector3(&mut self, field: &str) -> Result<[f64; 3], Problem> {
        self.f64s(field, ["x", "y", "z"])
    }

    fn quaternion(&mut self, field: &str) -> Result<[f64; 4], Problem> {
        self.f64s(field, ["x", "y", "z", "w"])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn le_transform_stamped() -> Vec<u8> {
        let mut bytes = vec![0, 1, 0, 0];
        bytes.extend(7i32.to_le_bytes());
        bytes.extend(500u32.to_le_bytes());
        bytes.extend(6u32.to_le_bytes());
        bytes.extend(b"world\0");
        bytes.extend([0, 0]); // align to 4
        bytes.extend(4u32.to_le_bytes());
        bytes.extend(b"cup\0");
        // 4 + 4 + 4 + 8 + 4 + 4 = 28 bytes so far; align to 8 → 32
        bytes.extend([0; 4]);
        for value in [1.0f64, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] {
            bytes.extend(value.to_le_bytes());
        }
        bytes
    }

    #[test]
    fn transform_stamped_decodes_with_alignment() {
        let bytes = le_transform_stamped();
        let mut seen = Vec::new();
        decode(RosType::TransformStamped, &bytes, &mut |sample| {
            let Child::Frame(child) = sample.child else {
                panic!("frame child")
            };
            seen.push((
                sample.stamp,
                sample.parent.to_owned(),
                child.to_owned(),
                sample.translation,
                sample.rotation,
            ));
            Ok(())
        })
        .unwrap();
        assert_eq!(seen.len(), 1);
        assert_eq!(seen[0].0, Stamp(7_000_000_500));
        assert_eq!(seen[0].1, b"world");
        assert_eq!(seen[0].2, b"cup");
        assert_eq!(seen[0].3, [1.0, 2.0, 3.0]);
        assert_eq!(seen[0].4, [0.0, 0.0, 0.0, 1.0]);
    }

    #[test]
    fn xcdr2_is_refused_with_the_bytes_found() {
        let mut bytes = le_transform_stamped();
        bytes[1] = 0x07;
        let problem = decode(RosType::TransformStamped, &bytes, &mut |_| Ok(())).unwrap_err();
        assert!(
            problem.message.contains("00 07 (XCDR2 little endian)"),
            "{}",
            problem.message
        );
        assert!(problem.expected.unwrap().contains("00 01"));
    }

    #[test]
    fn truncated_payload_names_the_field() {
        let bytes = le_transform_stamped();
        let problem = decode(
            RosType::TransformStamped,
            &bytes[..bytes.len() - 4],
            &mut |_| Ok(()),
        )
        .unwrap_err();
        assert!(
            problem.message.contains("transform.rotation.w"),
            "{}",
            problem.message
        );
    }
}
