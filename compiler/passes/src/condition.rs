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
    Recording, SampledRecording, SampledTrack, Track,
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
    }
}

/// A jump that persists this long at its new place is a relocation, not an outlier.
const RELOCATION_CONFIRM_S: f64 = 0.1;

/// Frame rates of common capture systems; an estimated rate within 1 % snaps to one of them.
const COMMON_RATES_HZ: &[f64] = &[
    10.0, 15.0, 20.0, 24.0, 25.0, 29.97, 30.0, 50.0, 59.94, 60.0, 90.0, 100.0, 120.0, 144.0, 180.0,
    200.0, 240.0, 250.0, 360.0, 500.0, 1000.0,
];

/// Two times closer than this (s) are the same instant.
const TIME_EPSILON: f64 = 1e-6;

/// Puts every entity of `recording` on one uniform clock.
pub fn condition(recording: &Recording, params: &ConditioningParams) -> SampledRecording {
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
    let duration = recording
        .tracks
        .iter()
        .zip(&filtered)
        .filter_map(|(track, kept)| kept.last().map(|&last| track.times[last as usize]))
        .fold(0.0, f64::max);
    let frames = (duration * rate_hz + TIME_EPSILON).floor() as usize + 1;
    let clock = Clock { rate_hz, frames };

    let mut tracks = Vec::with_capacity(filtered.len());
    for ((track, kept), report) in recording.tracks.iter().zip(&filtered).zip(&mut reports) {
        // One entity's kept samples at a time.
        let (sampled, gaps, interpolated) =
            resample(&select(track, kept), &clock, params.max_gap_s);
        report.gaps = gaps;
        report.interpolated_frames = interpolated;
        tracks.push(sampled);
    }

    SampledRecording {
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
    }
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
    let middle = intervals.len() / 2;
    let (_, median, _) = intervals.select_nth_unstable_by(middle, f64::total_cmp);
    let rate = 1.0 / *median;
    let snapped = COMMON_RATES_HZ
        .iter()
        .copied()
        .filter(|common| (rate - common).abs() <= 0.01 * common)
        .min_by(|a, b| (rate - a).abs().total_cmp(&(rate - b).abs()));
    Some(snapped.unwrap_or((rate * 1000.0).round() / 1000.0))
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
        let sampled = condition(&line(&samples, None), &ConditioningParams::default());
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
        let sampled = condition(&line(&samples, None), &params);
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
        let sampled = condition(&line(&samples, Some(120.0)), &ConditioningParams::default());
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
        let sampled = condition(&line(&samples, Some(60.0)), &ConditioningParams::default());
        assert_eq!(sampled.report.entities[0].dropped_jumps, 1);
        assert_eq!(x_at(&sampled, 0), None);
        assert_eq!(x_at(&sampled, 1), Some(0.5));
    }

    #[test]
    fn a_lasting_jump_is_a_relocation() {
        let samples: Vec<(f64, f64)> = (0..120)
            .map(|i| (i as f64 / 120.0, if i < 60 { 0.0 } else { 1.0 }))
            .collect();
        let sampled = condition(&line(&samples, Some(120.0)), &ConditioningParams::default());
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
        let sampled = condition(&recording, &ConditioningParams::default());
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
        let sampled = condition(&line(&samples, Some(120.0)), &ConditioningParams::default());
        let worst = (0..sampled.clock.frames)
            .map(|k| {
                (x_at(&sampled, k).expect("all frames observed") - reach(sampled.clock.time(k)))
                    .abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 0.0135, "worst interpolation error {worst} m");
        assert!(worst > 0.005, "the gap was really interpolated ({worst} m)");
    }
}
