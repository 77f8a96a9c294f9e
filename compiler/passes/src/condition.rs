//! Conditioning: from a [`Recording`] of raw samples to a [`SampledRecording`] on one clock.
//!
//! Three things happen, each counted in the [`ConditioningReport`]:
//! 1. samples that imply a physically impossible jump (faster than `max_speed_m_per_s`) are
//!    dropped, unless the track stays at the new place: then it was a real relocation (a
//!    re-identified marker set, a long occlusion) and is kept;
//! 2. the clock's rate is chosen: requested, else declared by the file, else the median sample
//!    interval, snapped to a common mocap rate when within 1 %;
//! 3. every entity is interpolated onto the clock (linear in position, slerp in rotation)
//!    between samples no farther apart than `max_gap_s`; across a longer gap, and outside the
//!    entity's first and last sample, frames stay unobserved.

use duet_ir::{
    Clock, Code, ConditioningReport, Diagnostic, EntityConditioning, Gap, Pose, RateOrigin,
    Recording, SampledRecording, SampledTrack, Track, readable, readable_fixed,
};

duet_stdlib::declare_parameters! {
    /// Parameters of conditioning, in physical units.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct ConditioningParams {
        /// Clock rate to resample to (Hz); the native rate when `None`.
        pub rate_hz: Option<f64> = None, unit "Hz";
        /// Longest interval between two samples that is still interpolated (s).
        pub max_gap_s: f64 = 0.25, unit "s";
        /// Fastest plausible motion of any tracked thing (m/s). A human hand peaks near 2–3 m/s in
        /// brisk reaching; 5 m/s leaves margin and still catches marker swaps and outliers.
        pub max_speed_m_per_s: f64 = 5.0, unit "m/s";
        /// Most entities a recording may have (a count). Every entity is analysed against every
        /// other on every frame, and a name that carries a frame counter (a common export
        /// mistake) makes thousands of one-sample entities: beyond this, the recording is
        /// refused rather than the machine's memory exhausted.
        pub max_entities: f64 = 256.0, unit "1";
    }
}

/// The clock is dense: every entity has a slot on every frame. A recording whose frames ×
/// entities exceed this many times its samples is mostly empty time (a stray timestamp far
/// from the rest), and is refused before the slots are allocated.
const MAX_SLOTS_PER_SAMPLE: f64 = 64.0;

/// The slowest clock the analysis can follow (Hz): its windows and rests are tenths of a
/// second long.
const MIN_RATE_HZ: f64 = 1.0;

/// Slots a recording may always have, however few its samples (about 250 MB of poses).
const FREE_SLOTS: f64 = 4.0e6;

/// Why a recording cannot be put on one clock.
#[derive(Debug, Clone, PartialEq)]
pub enum ConditionError {
    /// More entities than `max_entities`.
    TooManyEntities {
        /// How many the recording has.
        count: usize,
        /// The limit.
        limit: usize,
        /// The first few names, in the recording's order.
        first: Vec<String>,
    },
    /// A clock slower than [`MIN_RATE_HZ`]: nothing moves between two frames that the analysis
    /// could follow.
    RateTooLow {
        /// The rate (Hz).
        rate_hz: f64,
        /// Where it came from.
        origin: RateOrigin,
    },
    /// The samples are so sparse in time that the dense clock would be mostly empty.
    MostlyEmpty {
        /// The entity with the longest span without samples.
        entity: String,
        /// That span (s).
        from_s: f64,
        /// Its end (s).
        to_s: f64,
        /// Frames the clock would have.
        frames: f64,
        /// At this rate (Hz).
        rate_hz: f64,
        /// Samples in the whole recording.
        samples: usize,
    },
}

impl ConditionError {
    /// The entity and time the problem is at, when it has one.
    pub fn entity(&self) -> Option<(&str, f64)> {
        match self {
            ConditionError::TooManyEntities { .. } | ConditionError::RateTooLow { .. } => None,
            ConditionError::MostlyEmpty { entity, from_s, .. } => Some((entity, *from_s)),
        }
    }

    /// What was expected instead.
    pub fn expected(&self) -> String {
        match self {
            ConditionError::TooManyEntities { limit, .. } => format!(
                "at most {limit} entities (the analysis parameter max_entities); an entity name \
                 with a frame counter in it is a common export mistake"
            ),
            ConditionError::RateTooLow { .. } => {
                format!("a pose stream of {} Hz or faster", readable(MIN_RATE_HZ))
            }
            ConditionError::MostlyEmpty { .. } => "samples that fill the time they span; a \
                 timestamp far from all the others is most often a wrong one (cut the recording \
                 there or fix its clock)"
                .to_owned(),
        }
    }
}

impl std::fmt::Display for ConditionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConditionError::TooManyEntities { count, first, .. } => {
                write!(f, "the recording has {count} entities (")?;
                for (index, name) in first.iter().enumerate() {
                    let separator = if index == 0 { "" } else { ", " };
                    write!(f, "{separator}'{name}'")?;
                }
                if *count > first.len() {
                    write!(f, ", …")?;
                }
                write!(f, ")")
            }
            ConditionError::RateTooLow { rate_hz, origin } => {
                let origin = match origin {
                    RateOrigin::Requested => "requested",
                    RateOrigin::Declared => "declared by the file",
                    RateOrigin::Estimated => "the median interval between samples",
                };
                write!(
                    f,
                    "the clock would run at {} Hz ({origin}), one frame every {} s",
                    readable(*rate_hz),
                    readable(1.0 / rate_hz)
                )
            }
            ConditionError::MostlyEmpty {
                entity,
                from_s,
                to_s,
                frames,
                rate_hz,
                samples,
            } => write!(
                f,
                "no sample of '{entity}' from {} s to {} s: the recording would span {} frames \
                 at {} Hz for only {samples} samples",
                readable_fixed(*from_s, 3),
                readable_fixed(*to_s, 3),
                readable(frames.floor()),
                readable(*rate_hz),
            ),
        }
    }
}

impl std::error::Error for ConditionError {}

/// A jump that persists this long at its new place is a relocation, not an outlier.
const RELOCATION_CONFIRM_S: f64 = 0.1;

/// Frame rates of common capture systems; an estimated rate within 1 % snaps to one of them.
const COMMON_RATES_HZ: &[f64] = &[
    10.0, 15.0, 20.0, 24.0, 25.0, 29.97, 30.0, 50.0, 59.94, 60.0, 90.0, 100.0, 120.0, 144.0, 180.0,
    200.0, 240.0, 250.0, 360.0, 500.0, 1000.0,
];

/// Two times closer than this (s) are the same instant.
const TIME_EPSILON: f64 = 1e-6;

/// How many entity names a [`ConditionError::TooManyEntities`] shows.
const NAMES_SHOWN: usize = 5;

/// Puts every entity of `recording` on one uniform clock. A recording with more than
/// `max_entities` entities, or whose clock would be mostly empty time, is refused before
/// anything is allocated for it.
pub fn condition(
    recording: &Recording,
    params: &ConditioningParams,
) -> Result<SampledRecording, ConditionError> {
    let limit = params.max_entities.max(0.0).floor() as usize;
    if recording.entities.len() > limit {
        return Err(ConditionError::TooManyEntities {
            count: recording.entities.len(),
            limit,
            first: recording
                .entities
                .iter()
                .take(NAMES_SHOWN)
                .map(|entity| entity.name.clone())
                .collect(),
        });
    }
    let mut warnings = recording.warnings.clone();
    let mut reports = Vec::with_capacity(recording.tracks.len());
    let mut filtered = Vec::with_capacity(recording.tracks.len());
    for (entity, track) in recording.entities.iter().zip(&recording.tracks) {
        let (kept, dropped, relocations) = drop_jumps(track, params.max_speed_m_per_s);
        if dropped > 0 {
            warnings.push(Diagnostic::warning(
                Code::Jump,
                format!(
                    "entity '{}': dropped {dropped} samples that implied a speed above {} m/s",
                    entity.name, params.max_speed_m_per_s
                ),
            ));
        }
        for time in relocations {
            warnings.push(Diagnostic::warning(
                Code::Jump,
                format!(
                    "entity '{}': jumped at t = {time:.3} s and stayed there; kept as a relocation",
                    entity.name
                ),
            ));
        }
        reports.push(EntityConditioning {
            dropped_jumps: dropped,
            ..EntityConditioning::default()
        });
        filtered.push(kept);
    }

    let (rate_hz, rate_origin) = match (params.rate_hz, recording.declared_rate_hz) {
        (Some(rate), _) => (rate, RateOrigin::Requested),
        (None, Some(rate)) => (rate, RateOrigin::Declared),
        (None, None) => (
            estimate_rate(&recording.tracks, &filtered).unwrap_or(30.0),
            RateOrigin::Estimated,
        ),
    };
    // NaN fails too.
    if rate_hz.is_nan() || rate_hz < MIN_RATE_HZ {
        return Err(ConditionError::RateTooLow {
            rate_hz,
            origin: rate_origin,
        });
    }
    let duration = recording
        .tracks
        .iter()
        .zip(&filtered)
        .filter_map(|(track, kept)| kept.last().map(|&last| track.times[last as usize]))
        .fold(0.0, f64::max);
    let frames = (duration * rate_hz + TIME_EPSILON).floor() + 1.0;
    let samples: usize = filtered.iter().map(Vec::len).sum();
    let slots = frames * recording.entities.len() as f64;
    // An infinite span is refused too.
    if slots.is_nan() || slots > FREE_SLOTS.max(MAX_SLOTS_PER_SAMPLE * samples as f64) {
        let (entity, from_s, to_s) = longest_empty_span(recording, &filtered, duration);
        return Err(ConditionError::MostlyEmpty {
            entity,
            from_s,
            to_s,
            frames,
            rate_hz,
            samples,
        });
    }
    let clock = Clock {
        rate_hz,
        frames: frames as usize,
    };

    let mut tracks = Vec::with_capacity(filtered.len());
    for ((track, kept), report) in recording.tracks.iter().zip(&filtered).zip(&mut reports) {
        // One entity's kept samples at a time.
        let (sampled, gaps, interpolated) =
            resample(&select(track, kept), &clock, params.max_gap_s);
        report.gaps = gaps;
        report.interpolated_frames = interpolated;
        tracks.push(sampled);
    }

    for (entity, report) in recording.entities.iter().zip(&reports) {
        if let Some(longest) = report
            .gaps
            .iter()
            .max_by(|a, b| (a.end_s - a.start_s).total_cmp(&(b.end_s - b.start_s)))
        {
            let count = report.gaps.len();
            let (gaps, longest_word) = if count == 1 {
                ("a gap".to_owned(), "")
            } else {
                (format!("{count} gaps"), " the longest")
            };
            warnings.push(Diagnostic::warning(
                Code::Gap,
                format!(
                    "entity '{}': {gaps} without samples longer than max_gap_s ({} s),{longest_word} \
                     from {} s to {} s; its frames there are unobserved",
                    entity.name,
                    readable(params.max_gap_s),
                    readable_fixed(longest.start_s, 3),
                    readable_fixed(longest.end_s, 3),
                ),
            ));
        }
    }

    Ok(SampledRecording {
        format: recording.format,
        frame: recording.frame.clone(),
        time_source: recording.time_source.clone(),
        entities: recording.entities.clone(),
        clock,
        tracks,
        report: ConditioningReport {
            max_gap_s: params.max_gap_s,
            max_speed_m_per_s: params.max_speed_m_per_s,
            rate_origin,
            entities: reports,
        },
        warnings,
    })
}

/// The entity and the span without its samples that is longest, the time before its first
/// sample and after its last (up to `duration`) included.
fn longest_empty_span(
    recording: &Recording,
    kept: &[Vec<u32>],
    duration: f64,
) -> (String, f64, f64) {
    let mut longest = (String::new(), 0.0, duration);
    let mut length = f64::NEG_INFINITY;
    for ((entity, track), kept) in recording.entities.iter().zip(&recording.tracks).zip(kept) {
        let times: Vec<f64> = kept.iter().map(|&i| track.times[i as usize]).collect();
        let bounds = std::iter::once(0.0)
            .chain(times.iter().copied())
            .zip(times.iter().copied().chain(std::iter::once(duration)));
        for (from, to) in bounds {
            if to - from > length {
                length = to - from;
                longest = (entity.name.clone(), from, to);
            }
        }
    }
    longest
}

/// Drops samples that jump faster than `max_speed` from the last kept sample. A run of
/// rejected samples that agree with each other for [`RELOCATION_CONFIRM_S`] is taken back: the
/// entity really is there now. Returns the kept samples, the number dropped, and the times of
/// accepted relocations.
fn drop_jumps(track: &Track, max_speed: f64) -> (Vec<u32>, usize, Vec<f64>) {
    // Indices rather than copies: conditioning an hour of mocap must not hold the recording
    // twice.
    let mut kept: Vec<u32> = Vec::with_capacity(track.len());
    let mut pending: Vec<usize> = Vec::new();
    let mut dropped = 0;
    let mut relocations = Vec::new();
    let speed = |i: usize, j: usize| {
        let dt = (track.times[i] - track.times[j]).abs().max(TIME_EPSILON);
        (track.poses[i].translation.vector - track.poses[j].translation.vector).norm() / dt
    };
    for i in 0..track.len() {
        let Some(&last) = kept.last() else {
            // Lock on only to a sample that its successor confirms, so that an outlier at the
            // very start does not become the reference for everything after it.
            let confirmed = i + 1 >= track.len() || speed(i + 1, i) <= max_speed;
            if confirmed {
                kept.push(i as u32);
            } else {
                dropped += 1;
            }
            continue;
        };
        if speed(i, last as usize) <= max_speed {
            kept.push(i as u32);
            pending.clear();
            continue;
        }
        dropped += 1;
        if let Some(&previous) = pending.last()
            && speed(i, previous) > max_speed
        {
            pending.clear();
        }
        pending.push(i);
        let first = pending[0];
        if track.times[i] - track.times[first] >= RELOCATION_CONFIRM_S {
            relocations.push(track.times[first]);
            dropped -= pending.len();
            kept.extend(pending.iter().map(|&index| index as u32));
            pending.clear();
        }
    }
    (kept, dropped, relocations)
}

/// The samples of `track` at `indices`.
fn select(track: &Track, indices: &[u32]) -> Track {
    Track {
        times: indices.iter().map(|&i| track.times[i as usize]).collect(),
        poses: indices.iter().map(|&i| track.poses[i as usize]).collect(),
    }
}

/// The median interval between consecutive samples over all entities, as a rate.
fn estimate_rate(tracks: &[Track], kept: &[Vec<u32>]) -> Option<f64> {
    // A bounded sample of intervals per entity keeps this cheap on hour-long recordings.
    const PER_ENTITY: usize = 4096;
    let mut intervals: Vec<f64> = tracks
        .iter()
        .zip(kept)
        .flat_map(|(track, kept)| {
            kept.windows(2)
                .take(PER_ENTITY)
                .map(|pair| track.times[pair[1] as usize] - track.times[pair[0] as usize])
        })
        .filter(|dt| *dt > TIME_EPSILON)
        .collect();
    if intervals.is_empty() {
        return None;
    }
    // The lower median: with two intervals per entity (a stray far sample), the shorter.
    let middle = (intervals.len() - 1) / 2;
    let (_, median, _) = intervals.select_nth_unstable_by(middle, f64::total_cmp);
    let rate = 1.0 / *median;
    let snapped = COMMON_RATES_HZ
        .iter()
        .copied()
        .filter(|common| (rate - common).abs() <= 0.01 * common)
        .min_by(|a, b| (rate - a).abs().total_cmp(&(rate - b).abs()));
    // Rounded to a millihertz, but never to zero.
    Some(snapped.unwrap_or_else(|| ((rate * 1000.0).round() / 1000.0).max(rate.min(0.001))))
}

/// Interpolates `track` onto `clock`. Returns the sampled track, the gaps longer than
/// `max_gap_s`, and how many frames were interpolated rather than taken from a sample.
fn resample(track: &Track, clock: &Clock, max_gap_s: f64) -> (SampledTrack, Vec<Gap>, usize) {
    let mut poses = Vec::with_capacity(clock.frames);
    let mut observed = Vec::with_capacity(clock.frames);
    let gaps: Vec<Gap> = track
        .times
        .windows(2)
        .filter(|pair| pair[1] - pair[0] > max_gap_s + TIME_EPSILON)
        .map(|pair| Gap {
            start_s: pair[0],
            end_s: pair[1],
        })
        .collect();
    let mut interpolated = 0;
    let mut next = 0; // first sample with time > t (after the loop body's advance)
    let mut last_pose = track.poses.first().copied().unwrap_or_else(Pose::identity);
    for k in 0..clock.frames {
        let time = clock.time(k);
        while next < track.len() && track.times[next] <= time + TIME_EPSILON {
            next += 1;
        }
        // `before` is the last sample at or before `time`; `next` the first after it.
        let pose = match next.checked_sub(1) {
            Some(before) if (track.times[before] - time).abs() <= TIME_EPSILON => {
                Some(track.poses[before])
            }
            Some(before)
                if next < track.len()
                    && track.times[next] - track.times[before] <= max_gap_s + TIME_EPSILON =>
            {
                let span = track.times[next] - track.times[before];
                let fraction = (time - track.times[before]) / span;
                interpolated += 1;
                Some(interpolate(
                    &track.poses[before],
                    &track.poses[next],
                    fraction,
                ))
            }
            _ => None,
        };
        match pose {
            Some(pose) => {
                last_pose = pose;
                poses.push(pose);
                observed.push(true);
            }
            None => {
                poses.push(last_pose);
                observed.push(false);
            }
        }
    }
    (SampledTrack { poses, observed }, gaps, interpolated)
}

fn interpolate(a: &Pose, b: &Pose, fraction: f64) -> Pose {
    let translation = a.translation.vector.lerp(&b.translation.vector, fraction);
    // Opposite quaternions at the ends (q and −q are one rotation) make slerp undefined; the
    // nlerp fallback is exact enough for the tiny steps between mocap samples.
    let rotation = a
        .rotation
        .try_slerp(&b.rotation, fraction, 1e-9)
        .unwrap_or_else(|| a.rotation.nlerp(&b.rotation, fraction));
    Pose::from_parts(translation.into(), rotation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use duet_ir::{RecordingBuilder, SourceFormat, TimeSource, validate_sampled};
    use nalgebra::Isometry3;

    fn line(samples: &[(f64, f64)], declared: Option<f64>) -> Recording {
        let mut builder = RecordingBuilder::new();
        let id = builder.entity("thing");
        for &(time, x) in samples {
            builder.push(id, time, Isometry3::translation(x, 0.0, 0.0));
        }
        builder
            .finish(
                SourceFormat::Csv,
                "world".into(),
                TimeSource::TimeColumn,
                declared,
            )
            .unwrap()
    }

    fn x_at(sampled: &SampledRecording, k: usize) -> Option<f64> {
        sampled.tracks[0].pose(k).map(|pose| pose.translation.x)
    }

    #[test]
    fn rate_is_estimated_and_snapped() {
        // 100 samples at 1/60 s with a little jitter.
        let samples: Vec<(f64, f64)> = (0..100)
            .map(|i| (i as f64 / 60.0 + if i % 2 == 0 { 2e-5 } else { -2e-5 }, 0.0))
            .collect();
        let sampled =
            condition(&line(&samples, None), &ConditioningParams::default()).expect("one clock");
        assert_eq!(sampled.clock.rate_hz, 60.0);
        assert_eq!(sampled.report.rate_origin, RateOrigin::Estimated);
        assert_eq!(validate_sampled(&sampled), Ok(()));
    }

    #[test]
    fn short_gaps_are_interpolated_and_long_ones_kept() {
        // 10 Hz samples of a slow motion, with a 0.2 s gap (interpolated) and a 0.5 s gap (kept).
        let mut samples: Vec<(f64, f64)> = (0..=10)
            .map(|i| (i as f64 * 0.1, i as f64 * 0.01))
            .collect();
        samples.retain(|&(t, _)| !(0.25..0.35).contains(&t)); // drops t = 0.3: gap 0.2 .. 0.4
        samples.retain(|&(t, _)| !(0.55..0.95).contains(&t)); // drops 0.6..0.9: gap 0.5 .. 1.0
        let params = ConditioningParams {
            rate_hz: Some(10.0),
            ..ConditioningParams::default()
        };
        let sampled = condition(&line(&samples, None), &params).expect("one clock");
        assert_eq!(sampled.clock.frames, 11);
        assert!((x_at(&sampled, 3).unwrap() - 0.03).abs() < 1e-12);
        for k in 6..=9 {
            assert_eq!(x_at(&sampled, k), None, "frame {k} is inside the long gap");
        }
        assert_eq!(x_at(&sampled, 10), Some(0.1));
        let report = &sampled.report.entities[0];
        assert_eq!(
            report.gaps,
            vec![Gap {
                start_s: 0.5,
                end_s: 1.0
            }]
        );
        assert_eq!(report.interpolated_frames, 1);
    }

    #[test]
    fn an_outlier_is_dropped_and_counted() {
        let mut samples: Vec<(f64, f64)> = (0..120).map(|i| (i as f64 / 120.0, 0.1)).collect();
        samples[50].1 = 0.3; // 20 cm in 8 ms: 24 m/s
        let sampled = condition(&line(&samples, Some(120.0)), &ConditioningParams::default())
            .expect("one clock");
        assert_eq!(sampled.report.entities[0].dropped_jumps, 1);
        assert!(
            (x_at(&sampled, 50).unwrap() - 0.1).abs() < 1e-12,
            "interpolated over the outlier"
        );
        assert_eq!(sampled.warnings.len(), 1);
    }

    #[test]
    fn an_outlier_at_the_start_does_not_capture_the_track() {
        let mut samples: Vec<(f64, f64)> = (0..60).map(|i| (i as f64 / 60.0, 0.5)).collect();
        samples[0].1 = 0.0;
        let sampled = condition(&line(&samples, Some(60.0)), &ConditioningParams::default())
            .expect("one clock");
        assert_eq!(sampled.report.entities[0].dropped_jumps, 1);
        assert_eq!(x_at(&sampled, 0), None);
        assert_eq!(x_at(&sampled, 1), Some(0.5));
    }

    #[test]
    fn a_lasting_jump_is_a_relocation() {
        let samples: Vec<(f64, f64)> = (0..120)
            .map(|i| (i as f64 / 120.0, if i < 60 { 0.0 } else { 1.0 }))
            .collect();
        let sampled = condition(&line(&samples, Some(120.0)), &ConditioningParams::default())
            .expect("one clock");
        assert_eq!(sampled.report.entities[0].dropped_jumps, 0);
        assert_eq!(x_at(&sampled, 100), Some(1.0));
        assert!(sampled.warnings[0].message.contains("kept as a relocation"));
    }

    #[test]
    fn frames_outside_an_entity_samples_are_unobserved() {
        let mut builder = RecordingBuilder::new();
        let early = builder.entity("early");
        let late = builder.entity("late");
        for i in 0..=10 {
            builder.push(early, i as f64 * 0.1, Isometry3::identity());
            builder.push(late, 1.0 + i as f64 * 0.1, Isometry3::identity());
        }
        let recording = builder
            .finish(
                SourceFormat::Csv,
                "world".into(),
                TimeSource::TimeColumn,
                Some(10.0),
            )
            .unwrap();
        let sampled = condition(&recording, &ConditioningParams::default()).expect("one clock");
        assert_eq!(sampled.clock.frames, 21);
        assert!((sampled.tracks[0].coverage() - 11.0 / 21.0).abs() < 1e-12);
        assert!(sampled.tracks[1].pose(9).is_none());
        assert!(sampled.tracks[1].pose(10).is_some());
    }

    /// The book's justification of the 0.25 s gap limit: across a 0.25 s gap in a brisk
    /// minimum-jerk reach (0.3 m in 1 s, peak acceleration 1.73 m/s²) linear interpolation
    /// errs by at most g²/8 · a_max ≈ 1.35 cm, about the noise of markerless tracking.
    #[test]
    fn interpolating_a_quarter_second_gap_errs_less_than_one_and_a_half_centimetres() {
        let reach = |t: f64| {
            let s = t.clamp(0.0, 1.0);
            0.3 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5))
        };
        // The worst place for the gap is where acceleration peaks, t ≈ 0.21 s (and 0.79 s).
        let samples: Vec<(f64, f64)> = (0..=120)
            .map(|i| i as f64 / 120.0)
            .filter(|t| !(*t > 0.09 && *t < 0.33))
            .map(|t| (t, reach(t)))
            .collect();
        let sampled = condition(&line(&samples, Some(120.0)), &ConditioningParams::default())
            .expect("one clock");
        let worst = (0..sampled.clock.frames)
            .map(|k| {
                (x_at(&sampled, k).expect("all frames observed") - reach(sampled.clock.time(k)))
                    .abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.0135, "worst interpolation error {worst} m");
        assert!(worst > 0.005, "the gap was really interpolated ({worst} m)");
    }

    #[test]
    fn a_stray_sample_far_from_the_rest_is_refused_before_the_clock_is_allocated() {
        // 2 s at 100 Hz, then one sample 100 000 s later: 10 M frames for 201 samples.
        let mut samples: Vec<(f64, f64)> = (0..200).map(|i| (i as f64 / 100.0, 0.0)).collect();
        samples.push((100_000.0, 0.0));
        let error = condition(&line(&samples, None), &ConditioningParams::default())
            .expect_err("mostly empty");
        assert!(
            matches!(error, ConditionError::MostlyEmpty { from_s, to_s, .. }
                if (from_s - 1.99).abs() < 1e-9 && to_s == 100_000.0),
            "{error:?}"
        );
        assert_eq!(error.entity(), Some(("thing", 1.99)));
        assert!(
            error.to_string().contains("10000001 frames at 100 Hz"),
            "{error}"
        );
        // Three samples per entity, the last far away: the rate is the short interval's, not
        // a rate that rounds to zero.
        let error = condition(
            &line(&[(0.0, 0.0), (0.01, 0.0), (100_000.0, 0.0)], None),
            &ConditioningParams::default(),
        )
        .expect_err("mostly empty");
        assert!(matches!(error, ConditionError::MostlyEmpty { rate_hz, .. } if rate_hz == 100.0));
    }

    #[test]
    fn a_clock_slower_than_a_hertz_is_refused() {
        let error = condition(
            &line(&[(0.0, 0.0), (1e300, 0.0)], None),
            &ConditioningParams::default(),
        )
        .expect_err("too slow");
        assert!(
            matches!(error, ConditionError::RateTooLow { .. }),
            "{error:?}"
        );
        assert!(
            error.to_string().contains("one frame every 1e300 s"),
            "{error}"
        );
    }

    #[test]
    fn more_entities_than_the_analysis_takes_are_refused_by_name() {
        let mut builder = RecordingBuilder::new();
        for index in 0..300 {
            let id = builder.entity(&format!("cup_{index}"));
            builder.push(id, index as f64 * 0.01, Isometry3::identity());
        }
        let recording = builder
            .finish(
                SourceFormat::Csv,
                "world".into(),
                TimeSource::TimeColumn,
                None,
            )
            .unwrap();
        let error = condition(&recording, &ConditioningParams::default()).expect_err("too many");
        assert_eq!(
            error.to_string(),
            "the recording has 300 entities ('cup_0', 'cup_1', 'cup_2', 'cup_3', 'cup_4', …)"
        );
        let params = ConditioningParams {
            max_entities: 300.0,
            ..ConditioningParams::default()
        };
        assert!(condition(&recording, &params).is_ok());
    }

    #[test]
    fn a_gap_longer_than_max_gap_is_a_warning_naming_the_entity_and_span() {
        let samples: Vec<(f64, f64)> = (0..300)
            .filter(|i| !(50..250).contains(i))
            .map(|i| (i as f64 / 100.0, 0.0))
            .collect();
        let sampled =
            condition(&line(&samples, None), &ConditioningParams::default()).expect("one clock");
        let warnings: Vec<String> = sampled.warnings.iter().map(ToString::to_string).collect();
        assert_eq!(
            warnings,
            [
                "entity 'thing': a gap without samples longer than max_gap_s (0.25 s), from 0.490 s \
              to 2.500 s; its frames there are unobserved"
            ]
        );
    }
}
