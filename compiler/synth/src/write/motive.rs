//! OptiTrack Motive CSV export (format version 1.23) writer: rigid bodies only, Y up,
//! millimetres, quaternions X, Y, Z, W, and empty cells where a body was not observed.
//!
//! Duet's world is Z up; Motive's is Y up. The writer expresses every pose in Motive's frame
//! with the inverse of the reader's conversion: a rotation of −90° about X, so that
//! `(x, y, z)` becomes `(x, z, −y)`.

use std::io::Write;

use nalgebra::{UnitQuaternion, Vector3};

use super::Layout;
use super::csv::field;
use super::fmt::{push_fixed, push_integer};
use crate::SynthError;
use crate::demo::Frame;

/// Mean marker error written for every observed sample, millimetres.
const MEAN_MARKER_ERROR: &str = "0.000300";

pub(super) fn write<W: Write>(
    layout: &Layout,
    frames: impl Iterator<Item = Frame>,
    mut out: W,
) -> Result<W, SynthError> {
    let to_motive =
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
    let rate = format!("{:.6}", layout.rate_hz);
    let mut header = format!(
        "Format Version,1.23,Take Name,{},Take Notes,,Capture Frame Rate,{rate},Export Frame Rate,{rate},Capture Start Time,2025-01-06 10.00.00.000 AM,Capture Start Frame,0,Total Frames in Take,{n},Total Exported Frames,{n},Rotation Type,Quaternion,Length Units,Millimeters,Coordinate Space,Global\n\n",
        field(&layout.take),
        n = layout.frames
    );
    let per_body = |text: &dyn Fn(usize) -> String| -> String {
        (0..layout.names.len())
            .flat_map(|body| std::iter::repeat_n(text(body), 8))
            .collect::<Vec<_>>()
            .join(",")
    };
    header.push_str(&format!(",Type,{}\n", per_body(&|_| "Rigid Body".into())));
    header.push_str(&format!(
        ",Name,{}\n",
        per_body(&|body| field(&layout.names[body]))
    ));
    header.push_str(&format!(
        ",ID,{}\n",
        per_body(&|body| (body + 1).to_string())
    ));
    let properties = vec![
        "Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error";
        layout.names.len()
    ];
    header.push_str(&format!(",,{}\n", properties.join(",")));
    let axes = vec!["X,Y,Z,W,X,Y,Z,"; layout.names.len()];
    header.push_str(&format!("Frame,Time (Seconds),{}\n", axes.join(",")));
    out.write_all(header.as_bytes())?;

    let mut buffer: Vec<u8> = Vec::with_capacity(1 << 16);
    for (index, frame) in frames.enumerate() {
        push_integer(&mut buffer, index as u64);
        buffer.push(b',');
        push_fixed(&mut buffer, frame.time, 6);
        for pose in &frame.poses {
            match pose {
                Some(pose) => {
                    let rotation = to_motive * pose.rotation;
                    let position = to_motive * pose.translation.vector * 1000.0;
                    let q = rotation.quaternion();
                    let sign = if q.w < 0.0 { -1.0 } else { 1.0 };
                    for value in [q.i, q.j, q.k, q.w] {
                        buffer.push(b',');
                        push_fixed(&mut buffer, sign * value, 6);
                    }
                    for value in [position.x, position.y, position.z] {
                        buffer.push(b',');
                        push_fixed(&mut buffer, value, 6);
                    }
                    buffer.push(b',');
                    buffer.extend_from_slice(MEAN_MARKER_ERROR.as_bytes());
                }
                None => buffer.extend_from_slice(b",,,,,,,,"),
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
