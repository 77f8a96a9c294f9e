//! Learned motion patterns: where a held object does something other than being carried to a
//! place — poured from, stirred with, wiped with — the plan gets a `MotionPattern` slot (the
//! paper's section II-D: recognised and marked, not replayed).
//!
//! Two signatures, both read from the held object's own motion during its hand–object
//! interaction, both in physical units:
//! - **pour**: the object tips over: its up axis turns more than `pour_tilt_deg` away from
//!   where it pointed when grasped, for at least `pour_hold_s`;
//! - **oscillation** (stir, wipe): the object goes back and forth. Its position, freed of
//!   outliers by a running median and of the carrying motion by a centred moving average over
//!   `oscillation_period_s`, swings from more than `oscillation_band_m` on one side to more than
//!   that on the other at least `oscillation_reversals` times, reversals no further apart
//!   than `oscillation_period_s`. A sweep wider than `wipe_sweep_m` (peak to peak) is a wipe;
//!   a narrower one a stir: a spoon stays inside its cup, a sponge crosses its board.
//!
//! A pattern acts on something: the nearest other object within `pattern_reference_m` of the
//! held one in the middle of the pattern (the cup poured into, the board wiped). Without one
//! no pattern is marked: a bottle tipped in the air is not pouring into anything.

use duet_ir::{
    Action, Coordination, EntityId, InteractionKind, Node, Pattern, Pose, Primitive, Role,
    SampledRecording, SceneGraphs,
};
use nalgebra::Vector3;

use crate::coordination::members;
use crate::interactions::AnalysisParams;
use crate::interactions::signals::running_median;

duet_stdlib::declare_parameters! {
    /// Parameters of [`recognise_patterns`]; each can be overridden in the manifest's `[analysis]`
    /// table, and the book's chapter on plans gives the measurement behind each default.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PatternParams {
        /// Turn of the held object's up axis from its grasp orientation that counts as pouring
        /// (degrees).
        pub pour_tilt_deg: f64 = 80.0, unit "deg";
        /// How long the object must stay tipped (s).
        pub pour_hold_s: f64 = 0.3, unit "s";
        /// Half-width of the band the detrended position must leave on each side for a swing to
        /// count (m): above the noise after the median, below the smallest stir.
        pub oscillation_band_m: f64 = 0.008, unit "m";
        /// Window of the moving average that removes the carrying motion, and the longest time
        /// between two reversals (s): patterns repeat at least once a second.
        pub oscillation_period_s: f64 = 1.0, unit "s";
        /// Reversals that make an oscillation (two full strokes are four).
        pub oscillation_reversals: f64 = 4.0, unit "1";
        /// Peak-to-peak sweep above which an oscillation is wiping rather than stirring (m).
        pub wipe_sweep_m: f64 = 0.06, unit "m";
        /// Farthest the object acted on may be from the held object's centre (m).
        pub pattern_reference_m: f64 = 0.3, unit "m";
        /// Running median applied to the positions first (s).
        pub pattern_median_s: f64 = 0.15, unit "s";
        /// Moving average that then smooths the noise away (s): short against the fastest
        /// stirring (about 3 Hz).
        pub pattern_smooth_s: f64 = 0.15, unit "s";
    }
}

/// A recognised pattern: which hand did what with which object, on what, when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Recognised {
    /// The hand.
    pub hand: duet_ir::Side,
    /// The held object (or unity).
    pub object: Node,
    /// What it acts on.
    pub reference: EntityId,
    /// Which pattern.
    pub pattern: Pattern,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
}

/// The motion patterns of every hand–object interaction of `scene`, in time order.
pub fn recognise_patterns(
    scene: &SceneGraphs,
    sampled: &SampledRecording,
    params: &PatternParams,
) -> Vec<Recognised> {
    let rate = sampled.clock.rate_hz;
    let median = AnalysisParams::frames(params.pattern_median_s, rate) | 1;
    let mut found: Vec<Recognised> = Vec::new();
    for interaction in &scene.interactions {
        let InteractionKind::HandObject { hand, object } = interaction.kind else {
            continue;
        };
        let held = members(object, scene);
        let Some(&first) = held.first() else { continue };
        let track = &sampled.tracks[first.index()];
        let (start, end) = (interaction.start, interaction.end.min(track.poses.len()));
        if end <= start {
            continue;
        }
        let mut episodes = Vec::new();
        if sampled.entities[first.index()].orientation_known {
            episodes.extend(pours(track, start, end, rate, params));
        }
        let raw: Vec<Option<Vector3<f64>>> = (start..end)
            .map(|k| track.pose(k).map(|pose| pose.translation.vector))
            .collect();
        let positions = running_median(&raw, median);
        let swinging: Vec<(usize, usize, Pattern)> = oscillations(&positions, rate, params)
            .into_iter()
            .map(|(from, to, pattern)| (start + from, start + to, pattern))
            .collect();
        // A tipped object that goes back and forth is stirring or wiping, not pouring.
        episodes.retain(|&(from, to, _)| !swinging.iter().any(|&(a, b, _)| from < b && a < to));
        episodes.extend(swinging);
        episodes.sort_by_key(|&(from, _, _)| from);
        let mut previous: Option<usize> = None;
        for (from, to, pattern) in episodes {
            if let Some(reference) = nearest_object(sampled, &held, first, (from, to), params) {
                // The same motion on the same thing, resumed within one grasp (after a pause
                // or an occlusion), is one pattern.
                if let Some(last) = previous.and_then(|index| found.get_mut(index))
                    && last.pattern == pattern
                    && last.reference == reference
                {
                    last.end = last.end.max(to);
                    continue;
                }
                previous = Some(found.len());
                found.push(Recognised {
                    hand,
                    object,
                    reference,
                    pattern,
                    start: from,
                    end: to,
                });
            }
        }
    }
    found.sort_by_key(|pattern| (pattern.start, pattern.hand));
    found
}

/// Stretches (relative to nothing: absolute frames) where the object is tipped far from its
/// orientation at `start`.
fn pours(
    track: &duet_ir::SampledTrack,
    start: usize,
    end: usize,
    rate_hz: f64,
    params: &PatternParams,
) -> Vec<(usize, usize, Pattern)> {
    let Some(grasped) = (start..end).find_map(|k| track.pose(k)) else {
        return Vec::new();
    };
    let up = grasped.rotation * Vector3::z();
    let limit = params.pour_tilt_deg.to_radians();
    let hold = AnalysisParams::frames(params.pour_hold_s, rate_hz);
    let mut out: Vec<(usize, usize, Pattern)> = Vec::new();
    let mut run: Option<usize> = None;
    for k in start..=end {
        let tipped = k < end
            && track
                .pose(k)
                .is_some_and(|pose| (pose.rotation * Vector3::z()).angle(&up) > limit);
        match (tipped, run) {
            (true, None) => run = Some(k),
            (false, Some(from)) => {
                // A dip back under the tilt shorter than the hold (noise) does not split it.
                match out.last_mut() {
                    Some(last) if from - last.1 < hold => last.1 = k,
                    _ => out.push((from, k, Pattern::Pour)),
                }
                run = None;
            }
            (true, Some(_)) | (false, None) => {}
        }
    }
    out.retain(|&(from, to, _)| to - from >= hold);
    out
}

/// Oscillations in `positions` (frames relative to its start).
fn oscillations(
    positions: &[Option<Vector3<f64>>],
    rate_hz: f64,
    params: &PatternParams,
) -> Vec<(usize, usize, Pattern)> {
    let window = AnalysisParams::frames(params.oscillation_period_s, rate_hz);
    // Prefix sums of the observed positions for the centred moving average.
    let mut sum = vec![Vector3::zeros(); positions.len() + 1];
    let mut count = vec![0usize; positions.len() + 1];
    for (k, position) in positions.iter().enumerate() {
        sum[k + 1] = sum[k] + position.unwrap_or_else(Vector3::zeros);
        count[k + 1] = count[k] + usize::from(position.is_some());
    }
    // Band-pass: the mean over `pattern_smooth_s` (noise out) less the mean over the period
    // (carrying motion out).
    let smooth = AnalysisParams::frames(params.pattern_smooth_s, rate_hz);
    let mean = |k: usize, length: usize| {
        let half = length / 2;
        let (from, to) = (k.saturating_sub(half), (k + half + 1).min(positions.len()));
        let n = count[to] - count[from];
        // Near the ends and gaps the window is cut short; require most of it.
        (n * 4 >= (2 * half + 1) * 3).then(|| (sum[to] - sum[from]) / n as f64)
    };
    let detrended: Vec<Option<Vector3<f64>>> = (0..positions.len())
        .map(|k| {
            positions[k]?;
            Some(mean(k, smooth)? - mean(k, window)?)
        })
        .collect();
    let mut out: Vec<(usize, usize, Pattern)> = Vec::new();
    for axis in 0..2 {
        for (from, to, sweep) in swings(&detrended, axis, window, params) {
            let pattern = if sweep > params.wipe_sweep_m {
                Pattern::Wipe
            } else {
                Pattern::Stir
            };
            // One episode seen on both horizontal axes is one pattern; keep the wider sweep's.
            match out.iter_mut().find(|(a, b, _)| from < *b && *a < to) {
                Some(existing) => {
                    existing.0 = existing.0.min(from);
                    existing.1 = existing.1.max(to);
                    if pattern == Pattern::Wipe {
                        existing.2 = Pattern::Wipe;
                    }
                }
                None => out.push((from, to, pattern)),
            }
        }
    }
    out.sort_by_key(|&(from, _, _)| from);
    out
}

/// Runs of reversals of one axis of the detrended position: (first frame, one past the last,
/// peak-to-peak sweep over the run).
fn swings(
    detrended: &[Option<Vector3<f64>>],
    axis: usize,
    max_gap: usize,
    params: &PatternParams,
) -> Vec<(usize, usize, f64)> {
    let band = params.oscillation_band_m;
    let value = |k: usize| detrended[k].map(|v| v[axis]);
    let mut out = Vec::new();
    // The sweep is the median of the swings between successive reversals (each from the
    // extreme of one half-stroke to the extreme of the next), so the approach into and the
    // retreat out of the pattern do not widen it.
    let close = |reversals: &[usize], out: &mut Vec<(usize, usize, f64)>| {
        if (reversals.len() as f64) < params.oscillation_reversals {
            return;
        }
        let (Some(&first), Some(&last)) = (reversals.first(), reversals.last()) else {
            return;
        };
        let extremes: Vec<f64> = reversals
            .windows(2)
            .map(|pair| {
                let values = (pair[0]..pair[1]).filter_map(value);
                let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                    (l.min(v), h.max(v))
                });
                if high.abs() >= low.abs() { high } else { low }
            })
            .collect();
        let mut sweeps: Vec<f64> = extremes
            .windows(2)
            .map(|pair| (pair[1] - pair[0]).abs())
            .collect();
        sweeps.sort_by(f64::total_cmp);
        let sweep = sweeps.get(sweeps.len() / 2).copied().unwrap_or(0.0);
        out.push((first, last + 1, sweep));
    };
    // The side of the band last left, and the frames at which the side changed.
    let mut side = 0i8;
    let mut reversals: Vec<usize> = Vec::new();
    for k in 0..detrended.len() {
        let Some(v) = value(k) else { continue };
        if reversals.last().is_some_and(|&last| k - last > max_gap) {
            close(&reversals, &mut out);
            reversals.clear();
        }
        let now = if v > band {
            1
        } else if v < -band {
            -1
        } else {
            0
        };
        if now != 0 && now != side {
            if side != 0 {
                reversals.push(k);
            }
            side = now;
        }
    }
    close(&reversals, &mut out);
    out
}

/// The object nearest to the held one over `frames` (the smallest median distance over the
/// frames where both are seen), within reach of the pattern.
fn nearest_object(
    sampled: &SampledRecording,
    held: &[EntityId],
    first: EntityId,
    (from, to): (usize, usize),
    params: &PatternParams,
) -> Option<EntityId> {
    let track = &sampled.tracks[first.index()];
    // Eleven frames spread over the pattern are plenty for a median.
    let step = ((to - from) / 10).max(1);
    let frames: Vec<usize> = (from..to).step_by(step).collect();
    sampled
        .entities
        .iter()
        .enumerate()
        .filter(|(index, entity)| {
            entity.role == Role::Object && !held.iter().any(|id| id.index() == *index)
        })
        .filter_map(|(index, _)| {
            let other = &sampled.tracks[index];
            let mut distances: Vec<f64> = frames
                .iter()
                .filter_map(|&k| {
                    Some(
                        (other.pose(k)?.translation.vector - track.pose(k)?.translation.vector)
                            .norm(),
                    )
                })
                .collect();
            distances.sort_by(f64::total_cmp);
            let distance = *distances.get(distances.len() / 2)?;
            (distance <= params.pattern_reference_m).then_some((distance, index))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .and_then(|(_, index)| u32::try_from(index).ok().map(EntityId))
}

/// The `MotionPattern` primitives of `patterns`, each in the unit where it starts, with θ the
/// held object's pose in the reference's frame at the start.
pub fn pattern_primitives(
    coordination: &Coordination,
    patterns: &[Recognised],
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Primitive> {
    patterns
        .iter()
        .filter_map(|recognised| {
            let unit = coordination
                .units
                .iter()
                .position(|unit| unit.start <= recognised.start && recognised.start < unit.end)?;
            let first = *members(recognised.object, scene).first()?;
            let object_pose = *sampled.tracks[first.index()].pose(recognised.start)?;
            let reference_pose = sampled.tracks[recognised.reference.index()]
                .pose(recognised.start)
                .copied()
                .unwrap_or_else(Pose::identity);
            Some(Primitive {
                unit,
                frame: recognised.start,
                mode: coordination.units[unit].mode,
                action: Action::MotionPattern(recognised.pattern),
                hand: recognised.hand,
                arm: None,
                object: recognised.object,
                target: Some(Node::Object(recognised.reference)),
                pose: reference_pose.inverse() * object_pose,
                world: object_pose,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Positions at 60 Hz: a carry along x from 0 to 0.4 m over `seconds`, plus a swing along
    /// y of `amplitude` at `hz`.
    fn carried_swing(seconds: f64, amplitude: f64, hz: f64) -> Vec<Option<Vector3<f64>>> {
        let frames = (seconds * 60.0) as usize;
        (0..frames)
            .map(|k| {
                let t = k as f64 / 60.0;
                let carry = 0.4 * t / seconds;
                let swing = amplitude * (std::f64::consts::TAU * hz * t).sin();
                Some(Vector3::new(carry, swing, 0.1))
            })
            .collect()
    }

    #[test]
    fn wide_strokes_are_wiping_and_small_ones_stirring() {
        let params = PatternParams::default();
        let wipe = oscillations(&carried_swing(4.0, 0.10, 1.0), 60.0, &params);
        assert_eq!(wipe.len(), 1, "{wipe:?}");
        assert_eq!(wipe[0].2, Pattern::Wipe);
        let stir = oscillations(&carried_swing(3.0, 0.015, 1.5), 60.0, &params);
        assert_eq!(stir.len(), 1, "{stir:?}");
        assert_eq!(stir[0].2, Pattern::Stir);
        // The pattern spans most of the motion, not just a stroke.
        assert!(stir[0].1 - stir[0].0 > 60, "{stir:?}");
    }

    #[test]
    fn a_plain_carry_or_a_small_tremor_is_no_pattern() {
        let params = PatternParams::default();
        assert!(oscillations(&carried_swing(3.0, 0.0, 1.0), 60.0, &params).is_empty());
        // Tremor of 3 mm at 2 Hz stays inside the band.
        assert!(oscillations(&carried_swing(3.0, 0.003, 2.0), 60.0, &params).is_empty());
        // One stroke there and back is a gesture, not a pattern.
        assert!(oscillations(&carried_swing(1.0, 0.05, 0.8), 60.0, &params).is_empty());
    }

    #[test]
    fn parameters_are_named_for_the_manifest() {
        let mut params = PatternParams::default();
        assert!(params.set("pour_tilt_deg", 60.0));
        assert_eq!(params.get("pour_tilt_deg"), Some(60.0));
        assert!(!params.set("pour_tilt", 60.0));
        assert!(
            PatternParams::parameters()
                .iter()
                .any(|parameter| parameter.name == "wipe_sweep_m")
        );
    }
}
