//! Writers: frames of a recording → the bytes of a file in each format Duet reads.
//!
//! Every writer streams: it takes the frames one at a time and keeps nothing of the whole
//! file in memory (MCAP keeps one chunk). Unobserved samples are left out (canonical CSV,
//! MCAP), written as empty cells (Motive), or filled with the last observed pose (BVH, which
//! cannot leave a sample out), as real recorders do.

mod bvh;
mod csv;
mod fmt;
mod mcap;
mod motive;
mod proto;

use std::io::{Seek, Write};

use duet_ir::Recording;

use crate::SynthError;
use crate::demo::Frame;

pub use fmt::push_fixed;

/// A message encoding of MCAP files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Encoding {
    /// Foxglove `FrameTransforms` in JSON.
    Json,
    /// Foxglove `FrameTransforms` in protobuf.
    Protobuf,
    /// ROS 2 `tf2_msgs/msg/TFMessage` in CDR.
    Cdr,
}

impl Encoding {
    /// Parses `json`, `protobuf` or `cdr`.
    pub fn parse(text: &str) -> Result<Encoding, SynthError> {
        match text {
            "json" => Ok(Encoding::Json),
            "protobuf" => Ok(Encoding::Protobuf),
            "cdr" => Ok(Encoding::Cdr),
            other => Err(SynthError::UnknownEncoding(other.to_owned())),
        }
    }

    /// The encoding's name.
    pub fn as_str(self) -> &'static str {
        match self {
            Encoding::Json => "json",
            Encoding::Protobuf => "protobuf",
            Encoding::Cdr => "cdr",
        }
    }
}

/// An output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Duet's canonical CSV.
    Csv,
    /// OptiTrack Motive CSV export 1.23.
    Motive,
    /// MCAP with one `/tf` channel.
    Mcap(Encoding),
    /// BVH: one ROOT per entity, Y up, metres (stated in the manifest).
    Bvh,
}

impl Format {
    /// The format a file name asks for: `.motive.csv`, `.csv`, `.mcap` or `.bvh`, and the stem that
    /// its manifest and truth file share (`x.motive.csv` → `x`). `encoding` is for MCAP only.
    pub fn from_name(
        name: &str,
        encoding: Option<Encoding>,
    ) -> Result<(Format, String), SynthError> {
        let lower = name.to_ascii_lowercase();
        let (format, suffix) = if lower.ends_with(".motive.csv") {
            (Format::Motive, ".motive.csv".len())
        } else if lower.ends_with(".csv") {
            (Format::Csv, ".csv".len())
        } else if lower.ends_with(".bvh") {
            (Format::Bvh, ".bvh".len())
        } else if lower.ends_with(".mcap") {
            (
                Format::Mcap(encoding.unwrap_or(Encoding::Json)),
                ".mcap".len(),
            )
        } else {
            return Err(SynthError::BadParameter(format!(
                "cannot tell the format of '{name}'; expected a name ending in .csv, .motive.csv, .mcap or .bvh"
            )));
        };
        if encoding.is_some() && !matches!(format, Format::Mcap(_)) {
            return Err(SynthError::BadParameter(format!(
                "--encoding is for .mcap outputs, not '{name}'"
            )));
        }
        Ok((format, name[..name.len() - suffix].to_owned()))
    }
}

/// What a writer needs to know before the first frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// Entity names, in frame order.
    pub names: Vec<String>,
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Number of frames.
    pub frames: usize,
    /// A name for the take (Motive's `Take Name`).
    pub take: String,
}

/// Writes `frames` in `format` to `out`, and returns `out`.
pub fn write<W: Write + Seek>(
    format: Format,
    layout: &Layout,
    frames: impl Iterator<Item = Frame>,
    out: W,
) -> Result<W, SynthError> {
    match format {
        Format::Csv => csv::write(layout, frames, out),
        Format::Motive => motive::write(layout, frames, out),
        Format::Mcap(encoding) => mcap::write(encoding, layout, frames, out),
        Format::Bvh => bvh::write(layout, frames, out),
    }
}

/// The frames of a recording: samples of all entities grouped by time (equal within 1 µs),
/// with the layout a writer needs. The rate is the declared one, else the median step.
pub fn frames_of(recording: &Recording, take: &str) -> (Layout, Vec<Frame>) {
    let mut times: Vec<f64> = recording
        .tracks
        .iter()
        .flat_map(|track| track.times.iter().copied())
        .collect();
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    let mut cursors = vec![0usize; recording.tracks.len()];
    let mut frames = Vec::with_capacity(times.len());
    for time in &times {
        let poses = recording
            .tracks
            .iter()
            .zip(cursors.iter_mut())
            .map(|(track, cursor)| {
                while *cursor < track.len() && track.times[*cursor] < time - 1e-6 {
                    *cursor += 1;
                }
                match track.times.get(*cursor) {
                    Some(t) if (t - time).abs() < 1e-6 => Some(track.poses[*cursor]),
                    _ => None,
                }
            })
            .collect();
        frames.push(Frame { time: *time, poses });
    }
    let rate_hz = recording.declared_rate_hz.unwrap_or_else(|| {
        let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        steps.get(steps.len() / 2).map_or(1.0, |step| 1.0 / step)
    });
    let layout = Layout {
        names: recording.entities.iter().map(|e| e.name.clone()).collect(),
        rate_hz,
        frames: frames.len(),
        take: take.to_owned(),
    };
    (layout, frames)
}
