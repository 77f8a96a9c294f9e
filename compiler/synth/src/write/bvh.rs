//! BVH writer: one file with a ROOT per entity (hands and objects), each with six channels
//! (`Xposition Yposition Zposition Zrotation Yrotation Xrotation`) and no joints, Y up,
//! metres (the unit goes into the manifest, `[units] length = "m"`, since BVH cannot state it).
//!
//! Duet's world is Z up; BVH's is Y up. The writer undoes the reader's conversion: with
//! `C` = +90° about X, a pose `(p, R)` is written as `p_bvh = Cᵀ·p` and `R_bvh = Cᵀ·R·C`,
//! then `R_bvh = Rz(a)·Ry(b)·Rx(c)` in degrees, in the channel order written.
//!
//! BVH has no way to leave a sample out: a frame where an entity was not observed (an
//! occlusion of the noise profile) repeats that entity's last observed pose, as exporters
//! fill gaps. An entity not observed in the first frame is an error.

use std::io::Write;

use nalgebra::{UnitQuaternion, Vector3};

use super::Layout;
use super::fmt::push_fixed;
use crate::SynthError;
use crate::demo::Frame;

pub(super) fn write<W: Write>(
    layout: &Layout,
    frames: impl Iterator<Item = Frame>,
    mut out: W,
) -> Result<W, SynthError> {
    if let Some(bad) = layout
        .names
        .iter()
        .find(|name| name.is_empty() || name.contains(['\n', '\r', '{', '}']))
    {
        return Err(SynthError::BadParameter(format!(
            "the entity name {bad:?} cannot be a BVH ROOT name"
        )));
    }
    let to_bvh = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
    let mut header = String::from("HIERARCHY\n");
    for name in &layout.names {
        header.push_str(&format!(
            "ROOT {name}\n{{\n\tOFFSET 0.000000 0.000000 0.000000\n\tCHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n\tEnd Site\n\t{{\n\t\tOFFSET 0.000000 0.000000 0.000000\n\t}}\n}}\n"
        ));
    }
    header.push_str(&format!(
        "MOTION\nFrames: {}\nFrame Time: {}\n",
        layout.frames,
        1.0 / layout.rate_hz
    ));
    out.write_all(header.as_bytes())?;

    let mut last: Vec<Option<nalgebra::Isometry3<f64>>> = vec![None; layout.names.len()];
    let mut buffer: Vec<u8> = Vec::with_capacity(1 << 16);
    for (index, frame) in frames.enumerate() {
        for (entity, pose) in frame.poses.iter().enumerate() {
            if let Some(pose) = pose {
                last[entity] = Some(*pose);
            }
            let Some(pose) = last[entity] else {
                return Err(SynthError::BadParameter(format!(
                    "'{}' is not observed in frame {index}: BVH cannot leave out a sample",
                    layout.names[entity]
                )));
            };
            let position = to_bvh * pose.translation.vector;
            let rotation = to_bvh * pose.rotation * to_bvh.inverse();
            // nalgebra's (roll, pitch, yaw) is R = Rz(yaw)·Ry(pitch)·Rx(roll).
            let (roll, pitch, yaw) = rotation.euler_angles();
            let values = [
                position.x,
                position.y,
                position.z,
                yaw.to_degrees(),
                pitch.to_degrees(),
                roll.to_degrees(),
            ];
            for value in values {
                push_separator(&mut buffer);
                push_fixed(&mut buffer, value, 6);
            }
        }
        buffer.push(b'\n');
        if buffer.len() > (1 << 16) - 8192 {
            out.write_all(&buffer)?;
            buffer.clear();
        }
    }
    out.write_all(&buffer)?;
    out.flush()?;
    Ok(out)
}

/// A space between values, none at the start of a line.
fn push_separator(buffer: &mut Vec<u8>) {
    if buffer.last().is_some_and(|byte| *byte != b'\n') {
        buffer.push(b' ');
    }
}
