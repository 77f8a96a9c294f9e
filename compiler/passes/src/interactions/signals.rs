//! The signals the interaction analysis reads: outlier-free positions, rotations where they
//! are known, speeds, and relative positions of an object in a hand's frame.

use duet_ir::{SampledRecording, SampledTrack};
use nalgebra::{UnitQuaternion, Vector3};

/// One entity's signals on the clock.
pub struct EntitySignals {
    /// Position after the running median; `None` where unobserved.
    pub position: Vec<Option<Vector3<f64>>>,
    /// Rotation where observed and known.
    pub rotation: Vec<Option<UnitQuaternion<f64>>>,
    /// Estimated standard deviation of the position noise (m): the robust spread (median
    /// absolute deviation) of the raw positions about their running median.
    pub noise_m: f64,
}

impl EntitySignals {
    /// Signals of one sampled track. `median_frames` is the running median's length (odd).
    pub fn new(track: &SampledTrack, orientation_known: bool, median_frames: usize) -> Self {
        let raw: Vec<Option<Vector3<f64>>> = (0..track.poses.len())
            .map(|k| track.pose(k).map(|pose| pose.translation.vector))
            .collect();
        let position = running_median(&raw, median_frames);
        let rotation = (0..track.poses.len())
            .map(|k| {
                if orientation_known {
                    track.pose(k).map(|pose| pose.rotation)
                } else {
                    None
                }
            })
            .collect();
        let noise_m = noise_estimate(&raw, &position);
        EntitySignals {
            position,
            rotation,
            noise_m,
        }
    }

    /// Frames.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// True when the signal has no frames.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Speed at frame `k` (m/s), from the observed positions nearest to `half` frames either
    /// side (a dropped sample at the end of the span does not hide the speed).
    pub fn speed(&self, k: usize, half: usize, rate_hz: f64) -> Option<f64> {
        let last = self.len().checked_sub(1)?;
        let from = (k.saturating_sub(half)..=k).find(|&i| self.position[i].is_some())?;
        let to = (k..=(k + half).min(last))
            .rev()
            .find(|&i| self.position[i].is_some())?;
        if to <= from || to - from < half.max(1) {
            return None;
        }
        let (a, b) = (self.position[from]?, self.position[to]?);
        Some((b - a).norm() * rate_hz / (to - from) as f64)
    }
}

/// The signals of every entity of a recording.
pub fn entity_signals(sampled: &SampledRecording, median_frames: usize) -> Vec<EntitySignals> {
    sampled
        .entities
        .iter()
        .zip(&sampled.tracks)
        .map(|(entity, track)| EntitySignals::new(track, entity.orientation_known, median_frames))
        .collect()
}

/// The object's position in the hand's frame (in the world frame's axes when the hand's
/// rotation is unknown), where both are observed.
pub fn relative_positions(
    hand: &EntitySignals,
    object: &EntitySignals,
) -> Vec<Option<Vector3<f64>>> {
    hand.position
        .iter()
        .zip(&object.position)
        .zip(&hand.rotation)
        .map(|((hand_position, object_position), rotation)| {
            let offset = (*object_position)? - (*hand_position)?;
            Some(match rotation {
                Some(rotation) => rotation.inverse_transform_vector(&offset),
                None => offset,
            })
        })
        .collect()
}

/// Per-axis running median over `length` frames (odd) of the observed values; unobserved
/// frames stay unobserved. Removes isolated outliers (a double detection, a marker swap)
/// that a mean would smear over the window.
pub fn running_median(values: &[Option<Vector3<f64>>], length: usize) -> Vec<Option<Vector3<f64>>> {
    let half = length / 2;
    if half == 0 {
        return values.to_vec();
    }
    // One sorted window per axis, updated by one insertion and one removal per frame: the cost
    // per frame is the window's length in moves, with no selection from scratch.
    let mut windows: [Vec<f64>; 3] = std::array::from_fn(|_| Vec::with_capacity(length + 1));
    let insert = |window: &mut Vec<f64>, value: f64| {
        let at = window.partition_point(|probe| probe.total_cmp(&value).is_lt());
        window.insert(at, value);
    };
    let remove = |window: &mut Vec<f64>, value: f64| {
        let at = window.partition_point(|probe| probe.total_cmp(&value).is_lt());
        if window
            .get(at)
            .is_some_and(|found| found.total_cmp(&value).is_eq())
        {
            window.remove(at);
        }
    };
    for value in values.iter().take(half).flatten() {
        for (axis, window) in windows.iter_mut().enumerate() {
            insert(window, value[axis]);
        }
    }
    let mut out = Vec::with_capacity(values.len());
    for k in 0..values.len() {
        if let Some(Some(entering)) = values.get(k + half) {
            for (axis, window) in windows.iter_mut().enumerate() {
                insert(window, entering[axis]);
            }
        }
        if k > half
            && let Some(leaving) = values[k - half - 1]
        {
            for (axis, window) in windows.iter_mut().enumerate() {
                remove(window, leaving[axis]);
            }
        }
        out.push(
            values[k].map(|_| Vector3::from_fn(|axis, _| windows[axis][windows[axis].len() / 2])),
        );
    }
    out
}

/// Robust estimate of the standard deviation of white position noise: the median absolute
/// second difference x[k] − (x[k−1] + x[k+1]) / 2 over all axes, which is √1.5 σ for white
/// noise, scaled by 1.4826 / √1.5. Smooth motion barely contributes at mocap rates, and the
/// median ignores outliers and the fast moments. (`filtered` is unused: the residual about a
/// short running median underestimates the noise, since the median is often the sample.)
pub fn noise_estimate(raw: &[Option<Vector3<f64>>], filtered: &[Option<Vector3<f64>>]) -> f64 {
    let _ = filtered;
    let mut residuals: Vec<f64> = raw
        .windows(3)
        .filter_map(|triple| Some(triple[1]? - (triple[0]? + triple[2]?) / 2.0))
        .flat_map(|residual| [residual.x.abs(), residual.y.abs(), residual.z.abs()])
        .collect();
    if residuals.is_empty() {
        return 0.0;
    }
    let middle = residuals.len() / 2;
    let (_, median, _) = residuals.select_nth_unstable_by(middle, f64::total_cmp);
    1.4826 * *median / 1.5f64.sqrt()
}

/// Per-axis median of the values in `range` that are present.
pub fn median_of(values: &[Option<Vector3<f64>>]) -> Option<Vector3<f64>> {
    let present: Vec<Vector3<f64>> = values.iter().flatten().copied().collect();
    if present.is_empty() {
        return None;
    }
    let mut median = Vector3::zeros();
    let mut axis_values: Vec<f64> = Vec::with_capacity(present.len());
    for axis in 0..3 {
        axis_values.clear();
        axis_values.extend(present.iter().map(|value| value[axis]));
        let middle = axis_values.len() / 2;
        let (_, value, _) = axis_values.select_nth_unstable_by(middle, f64::total_cmp);
        median[axis] = *value;
    }
    Some(median)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_running_median_removes_a_spike_and_keeps_gaps() {
        let mut values: Vec<Option<Vector3<f64>>> = (0..20)
            .map(|i| Some(Vector3::new(i as f64 * 0.01, 0.0, 0.0)))
            .collect();
        values[8] = Some(Vector3::new(0.25, 0.2, 0.0));
        values[14] = None;
        let filtered = running_median(&values, 5);
        let spike = filtered[8].unwrap();
        assert!((spike.x - 0.08).abs() < 0.011 && spike.y == 0.0, "{spike}");
        assert!(filtered[14].is_none());
    }
}
