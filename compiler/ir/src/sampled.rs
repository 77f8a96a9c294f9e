//! The uniform-clock IR: every entity sampled at the same instants.
//!
//! Frame k is at t = k / rate. A frame where an entity was not observed (outside its samples,
//! or inside a gap longer than the conditioning limit) is marked unobserved; its pose slot holds
//! the last known pose only so that the vector stays dense, and must not be read.

use crate::diagnostic::Diagnostic;
use crate::recording::{Entity, Pose, SourceFormat, TimeSource};

/// The shared clock of a [`SampledRecording`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// Frames per second.
    pub rate_hz: f64,
    /// Number of frames; frame k is at k / rate_hz seconds.
    pub frames: usize,
}

impl Clock {
    /// Time of frame `k` in seconds.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / self.rate_hz
    }

    /// Seconds between frames.
    pub fn period_s(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// One entity on the uniform clock.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SampledTrack {
    /// One pose per frame; meaningful only where `observed` is true.
    pub poses: Vec<Pose>,
    /// Whether the entity was observed (or safely interpolated) at each frame.
    pub observed: Vec<bool>,
}

impl SampledTrack {
    /// The pose at frame `k`, if the entity was observed there.
    pub fn pose(&self, k: usize) -> Option<&Pose> {
        if *self.observed.get(k)? {
            self.poses.get(k)
        } else {
            None
        }
    }

    /// Fraction of frames where the entity was observed.
    pub fn coverage(&self) -> f64 {
        if self.observed.is_empty() {
            return 0.0;
        }
        self.observed.iter().filter(|&&seen| seen).count() as f64 / self.observed.len() as f64
    }
}

/// A stretch of time where an entity has no data, kept as a gap rather than filled in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Last sample before the gap (seconds).
    pub start_s: f64,
    /// First sample after the gap (seconds).
    pub end_s: f64,
}

/// What conditioning did to one entity.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EntityConditioning {
    /// Samples dropped because they implied an impossible speed.
    pub dropped_jumps: usize,
    /// Gaps longer than the limit, left unfilled.
    pub gaps: Vec<Gap>,
    /// Frames filled by interpolating across a short gap or between samples.
    pub interpolated_frames: usize,
}

/// What conditioning did, and with which limits.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditioningReport {
    /// Longest stretch without samples that is still interpolated (seconds).
    pub max_gap_s: f64,
    /// Fastest plausible motion (metres per second); faster jumps are dropped.
    pub max_speed_m_per_s: f64,
    /// Whether the clock rate came from the file, from the data, or from the user.
    pub rate_origin: RateOrigin,
    /// Per entity, parallel to the entity table.
    pub entities: Vec<EntityConditioning>,
}

/// How the clock's rate was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RateOrigin {
    /// The rate the file declares.
    Declared,
    /// Estimated from the median interval between samples.
    Estimated,
    /// Given by the user.
    Requested,
}

impl RateOrigin {
    /// The word used in outputs.
    pub fn as_str(self) -> &'static str {
        match self {
            RateOrigin::Declared => "the frame rate of the recording",
            RateOrigin::Estimated => "estimated from the samples",
            RateOrigin::Requested => "requested",
        }
    }
}

/// A recording on one uniform clock.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledRecording {
    /// The format it was read from.
    pub format: SourceFormat,
    /// Name of the fixed frame.
    pub frame: String,
    /// Where the original timestamps came from.
    pub time_source: TimeSource,
    /// The entity table, as in the [`Recording`].
    pub entities: Vec<Entity>,
    /// The clock.
    pub clock: Clock,
    /// One track per entity.
    pub tracks: Vec<SampledTrack>,
    /// What conditioning did.
    pub report: ConditioningReport,
    /// Warnings from reading and conditioning.
    pub warnings: Vec<Diagnostic>,
}

impl SampledRecording {
    /// Duration covered by the clock, in seconds.
    pub fn duration_s(&self) -> f64 {
        if self.clock.frames == 0 {
            0.0
        } else {
            self.clock.time(self.clock.frames - 1)
        }
    }
}
