//! Canonical CSV writer: `time,entity,x,y,z,qx,qy,qz,qw`, one row per observed sample,
//! seconds and metres with six decimals.

use std::io::Write;

use super::Layout;
use super::fmt::push_fixed;
use crate::SynthError;
use crate::demo::Frame;
use crate::geometry::components;

/// A name as an RFC 4180 field: quoted when it holds a comma, a quote or a line break.
pub(super) fn field(name: &str) -> String {
    if name.contains([',', '"', '\n', '\r']) || name.starts_with('#') {
        format!("\"{}\"", name.replace('"', "\"\""))
    } else {
        name.to_owned()
    }
}

pub(super) fn write<W: Write>(
    layout: &Layout,
    frames: impl Iterator<Item = Frame>,
    mut out: W,
) -> Result<W, SynthError> {
    let names: Vec<String> = layout.names.iter().map(|name| field(name)).collect();
    let mut buffer: Vec<u8> = Vec::with_capacity(1 << 16);
    buffer.extend_from_slice(
        b"# Duet canonical CSV: seconds, metres, quaternion x,y,z,w\ntime,entity,x,y,z,qx,qy,qz,qw\n",
    );
    for frame in frames {
        let mut time = Vec::with_capacity(16);
        push_fixed(&mut time, frame.time, 6);
        for (name, pose) in names.iter().zip(&frame.poses) {
            let Some(pose) = pose else { continue };
            buffer.extend_from_slice(&time);
            buffer.push(b',');
            buffer.extend_from_slice(name.as_bytes());
            for value in components(pose) {
                buffer.push(b',');
                push_fixed(&mut buffer, value, 6);
            }
            buffer.push(b'\n');
        }
        if buffer.len() > (1 << 16) - 4096 {
            out.write_all(&buffer)?;
            buffer.clear();
        }
    }
    out.write_all(&buffer)?;
    out.flush()?;
    Ok(out)
}
