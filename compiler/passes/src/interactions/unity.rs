//! Unities: objects that move as one (a tray and what stands on it, an assembly).
//!
//! Two objects are attached while the position of one in the other's frame stays fixed. The
//! evidence is the same estimator as for grasps, applied between objects: mutual information
//! I(X_b; X_a) under the additive model is high only while they move *and* keep their offset.
//! With a hand holding a, the co-information I(h; a; b) = I(a; b) − I(a; b | h) is then about
//! I(a; b), since given the hand nothing is left to share: that is the value a unity reports.
//! An attachment seeded by co-motion grows over the whole stretch where the offset stays
//! fixed, so a mug standing on a tray belongs to the tray's unity from the grasp on, as the
//! truth rules say, not only from the lift.

use duet_ir::EntityId;
use nalgebra::Vector3;

use super::signals::{EntitySignals, noise_estimate, running_median};
use super::window::{PrefixMoments, additive_mutual_information};
use super::{AnalysisParams, Timing, grow_from_seed, runs_where};

/// Two objects attached over `start..end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attachment {
    /// One object (the lower id).
    pub a: EntityId,
    /// The other.
    pub b: EntityId,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// Peak mutual information of their motion (bits).
    pub peak_mi: f64,
}

/// Every attachment among `objects` while one of the two may be held (`held[i][k]` for
/// `objects[i]` at frame k) and they are within `object_object_distance_m` of each other.
pub fn attachments(
    signals: &[EntitySignals],
    objects: &[EntityId],
    held: &[Vec<bool>],
    params: &AnalysisParams,
    timing: &Timing,
) -> Vec<Attachment> {
    let mut found = Vec::new();
    for (i, &a) in objects.iter().enumerate() {
        for (j, &b) in objects.iter().enumerate().skip(i + 1) {
            // A unity is moved by a hand: only frames where one of the two is held count.
            let relevant = |k: usize| held[i][k] || held[j][k];
            found.extend(attached(
                &signals[a.index()],
                &signals[b.index()],
                a,
                b,
                relevant,
                params,
                timing,
            ));
        }
    }
    found
}

fn attached(
    first: &EntitySignals,
    second: &EntitySignals,
    a: EntityId,
    b: EntityId,
    relevant: impl Fn(usize) -> bool,
    params: &AnalysisParams,
    timing: &Timing,
) -> Vec<Attachment> {
    let frames = first.len();
    let near = |k: usize| match (first.position[k], second.position[k]) {
        (Some(p), Some(q)) => relevant(k) && (q - p).norm() <= params.object_object_distance_m,
        _ => false,
    };
    if !(0..frames).any(near) {
        return Vec::new();
    }
    // b's position in a's frame (world axes when a's rotation is unknown).
    let raw: Vec<Option<Vector3<f64>>> = (0..frames)
        .map(|k| {
            if !near(k) {
                return None;
            }
            let offset = second.position[k]? - first.position[k]?;
            Some(first.rotation[k].map_or(offset, |rotation| {
                rotation.inverse_transform_vector(&offset)
            }))
        })
        .collect();
    let offset = running_median(&raw, timing.median | 1);
    let noise = timing
        .filtered_noise(noise_estimate(&raw, &offset).max(first.noise_m.hypot(second.noise_m)));
    let floor = params.noise_floor_m.max(noise);
    let tolerance = params.hold_tolerance_m + 3.0 * noise;
    let masked: Vec<Option<Vector3<f64>>> = second
        .position
        .iter()
        .zip(&offset)
        .map(|(p, o)| o.and(*p))
        .collect();
    let position_moments = PrefixMoments::new(masked.iter().copied());
    let offset_moments = PrefixMoments::new(offset.iter().copied());
    let minimum = (timing.half_window as u32).max(3);
    let mi: Vec<f64> = (0..frames)
        .map(|k| {
            if !near(k) {
                return 0.0;
            }
            let (from, to) = (
                k.saturating_sub(timing.half_window),
                k + timing.half_window + 1,
            );
            let p = position_moments.window(from, to);
            if p.count < minimum {
                return 0.0;
            }
            additive_mutual_information(
                &p.covariance,
                &offset_moments.window(from, to).covariance,
                floor,
            )
        })
        .collect();
    let mut out: Vec<Attachment> = Vec::new();
    // Twice the grasp threshold: two hands can lift two objects alike for a moment (a cup and a
    // bottle picked up together), so an attachment needs the stronger evidence.
    for (start, end) in runs_where(
        frames,
        |k| mi[k] >= 2.0 * params.mi_threshold_bits,
        timing.confirm,
    ) {
        if out.last().is_some_and(|last| start < last.end) {
            continue;
        }
        let Some((from, to)) = grow_from_seed(&offset, start, end, tolerance, timing) else {
            continue;
        };
        let peak_mi = mi[from..to].iter().copied().fold(0.0, f64::max);
        match out.last_mut() {
            Some(last) if from <= last.end => {
                last.end = last.end.max(to);
                last.peak_mi = last.peak_mi.max(peak_mi);
            }
            _ => out.push(Attachment {
                a,
                b,
                start: from,
                end: to,
                peak_mi,
            }),
        }
    }
    out
}

/// The objects attached to `object` (itself included) throughout `start..end`, transitively,
/// sorted by id; and the largest MI among the attachments used.
pub fn component(
    object: EntityId,
    start: usize,
    end: usize,
    attachments: &[Attachment],
) -> (Vec<EntityId>, f64) {
    let active: Vec<&Attachment> = attachments
        .iter()
        .filter(|attachment| attachment.start <= start && attachment.end >= end)
        .collect();
    let mut members = vec![object];
    let mut peak = 0.0f64;
    let mut grew = true;
    while grew {
        grew = false;
        for attachment in &active {
            let (has_a, has_b) = (
                members.contains(&attachment.a),
                members.contains(&attachment.b),
            );
            if has_a != has_b {
                members.push(if has_a { attachment.b } else { attachment.a });
                peak = peak.max(attachment.peak_mi);
                grew = true;
            }
        }
    }
    members.sort_unstable();
    (members, peak)
}
