//! Interaction detection: from a [`SampledRecording`] to the per-frame scene graphs of each
//! hand ([`SceneGraphs`]), the paper's section II-A.
//!
//! For every hand h and object o close enough to interact:
//!
//! 1. **Motion coupling.** Over a window centred on each frame, the mutual information between
//!    the hand's and the object's positions under the additive model X_o = X_h + N:
//!    I = H(X_o) − H(X_o − X_h), Gaussian entropies with a noise floor. It is high only when
//!    the object moves *and* keeps its place in the hand's frame; a still object, or one moved
//!    by the other hand, gives none ([`window::additive_mutual_information`]).
//! 2. **Seeds.** Coupling above the threshold for `confirm_s` seeds a grasp. So does a reach
//!    that ends resting at an object for `dwell_s` (a hand that holds a cup still for the other
//!    hand to stir in it never moves it).
//! 3. **Extent.** A seed grows backwards and forwards while the object keeps its place in the
//!    hand's frame (within `hold_tolerance_m`), across occlusions up to `max_occlusion_s`: the
//!    grasp starts when the hand arrives, before the lift, and ends when the hand leaves.
//! 4. **Unities.** Objects one hand moves at once that also keep their places relative to each
//!    other are one unity (their co-information with the hand is positive).
//! 5. **Rest.** A manipulated object rests on a background object from the frame after which
//!    the distance between their centres stays steady (its entropy drops) for `rest_window_s`,
//!    within `object_object_distance_m`. An object carried past another is not steady.
//! 6. **Holds.** Within a grasp, stretches where the object is at rest are holds.

mod params;
pub mod signals;
mod unity;
pub mod window;

use duet_ir::{
    EntityId, Interaction, InteractionKind, Node, PairSeries, Pose, Role, SampledRecording,
    SceneGraphs, Side, Unity, UnityId, mean_rotation,
};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

pub use params::AnalysisParams;
use signals::{
    EntitySignals, entity_signals, median_of, noise_estimate, relative_positions, running_median,
};
use window::{PrefixMoments, additive_mutual_information};

/// Finds the interactions of both hands and builds their scene graphs.
pub fn detect_interactions(sampled: &SampledRecording, params: &AnalysisParams) -> SceneGraphs {
    let rate = sampled.clock.rate_hz;
    let frames = sampled.clock.frames;
    let timing = Timing::new(params, rate);
    let signals = entity_signals(sampled, timing.median | 1);
    let hands = [
        sampled_role(sampled, Role::RightHand),
        sampled_role(sampled, Role::LeftHand),
    ];
    let objects: Vec<EntityId> = sampled
        .entities
        .iter()
        .enumerate()
        .filter(|(_, entity)| entity.role == Role::Object)
        .map(|(index, _)| EntityId(index as u32))
        .collect();

    let mut series = Vec::new();
    let mut candidates: Vec<Candidate> = Vec::new();
    for side in Side::BOTH {
        let Some(hand) = hands[side as usize] else {
            continue;
        };
        for &object in &objects {
            let pair = analyse_pair(
                &signals[hand.index()],
                &signals[object.index()],
                params,
                &timing,
                rate,
            );
            let Some(pair) = pair else { continue };
            for (start, end) in &pair.intervals {
                candidates.push(Candidate {
                    side,
                    object,
                    start: *start,
                    end: *end,
                    peak_mi: pair.peak_mi(*start, *end),
                });
            }
            series.push(PairSeries {
                hand: side,
                object,
                mi_bits: pair.mi,
                distance_m: pair.distance,
            });
        }
    }

    // Per object, the frames where some hand may hold it: only there can it be part of a unity.
    let held: Vec<Vec<bool>> = objects
        .iter()
        .map(|object| {
            let mut mask = vec![false; frames];
            for candidate in candidates
                .iter()
                .filter(|candidate| candidate.object == *object)
            {
                mask[candidate.start..candidate.end.min(frames)].fill(true);
            }
            mask
        })
        .collect();
    let attachments = unity::attachments(&signals, &objects, &held, params, &timing);
    let parallel = AnalysisParams::frames(params.parallel_lift_s, rate);
    let attachments: Vec<unity::Attachment> = attachments
        .into_iter()
        .filter(|attachment| !lifted_side_by_side(attachment, &candidates, parallel))
        .collect();
    let mut unities: Vec<Unity> = Vec::new();
    let mut interactions = Vec::new();
    for side in Side::BOTH {
        let Some(hand) = hands[side as usize] else {
            continue;
        };
        // A hold seen only as a dwell (no motion shared) right after the hand let go of
        // something else is the hand resting where it put that thing down, not a new grasp.
        let moved = |c: &Candidate| c.peak_mi >= params.mi_threshold_bits;
        let mine: Vec<&Candidate> = candidates
            .iter()
            .filter(|candidate| candidate.side == side)
            .filter(|candidate| {
                moved(candidate)
                    || !candidates.iter().any(|other| {
                        other.side == side
                            && other.object != candidate.object
                            && moved(other)
                            && other.start < candidate.start
                            && other.end + timing.reach >= candidate.start
                    })
            })
            .collect();
        let assigned = assign_per_frame(&mine, &attachments, frames, &mut unities);
        for (node, start, end) in runs_of(&assigned) {
            if end - start < timing.min_interaction {
                continue;
            }
            let members = members_of(node, &unities);
            interactions.push(hand_object(
                side,
                hand,
                node,
                &members,
                start,
                end,
                &signals,
                &candidates,
                params,
                &timing,
                rate,
            ));
            interactions.extend(rests_on(
                side, node, &members, start, end, &signals, &objects, params, &timing,
            ));
        }
    }
    interactions.sort_by(|a, b| a.start.cmp(&b.start).then(a.kind.cmp(&b.kind)));
    let runs = SceneGraphs::build_runs(frames, &interactions);
    SceneGraphs {
        rate_hz: rate,
        frames,
        hands,
        unities,
        interactions,
        runs,
        series,
    }
}

/// Whether an attachment is two objects that two hands took up side by side, each its own:
/// each is held, longest, by a different hand; the attachment starts within `parallel` frames
/// of the later of those two grasps; and it ends while both hands still hold their objects.
/// While two hands lift two objects together, each hand's motion tells about both, and the
/// objects keep their offset: co-motion alone would join them. Parts of an assembly are
/// brought together after they are grasped, and stay together until they are let go.
fn lifted_side_by_side(
    attachment: &unity::Attachment,
    candidates: &[Candidate],
    parallel: usize,
) -> bool {
    // The grasp of `object` at the attachment's start that lasts longest.
    let holder = |object: EntityId| {
        candidates
            .iter()
            .filter(|candidate| {
                candidate.object == object
                    && candidate.start <= attachment.start + parallel
                    && attachment.start < candidate.end
            })
            .max_by_key(|candidate| (candidate.end, candidate.side))
    };
    let (Some(a), Some(b)) = (holder(attachment.a), holder(attachment.b)) else {
        return false;
    };
    a.side != b.side
        && attachment.start < a.start.max(b.start) + parallel
        && a.end > attachment.end
        && b.end > attachment.end
}

fn sampled_role(sampled: &SampledRecording, role: Role) -> Option<EntityId> {
    sampled
        .entities
        .iter()
        .position(|entity| entity.role == role)
        .map(|index| EntityId(index as u32))
}

/// Parameters converted to frames at this clock's rate.
struct Timing {
    half_window: usize,
    median: usize,
    confirm: usize,
    max_occlusion: usize,
    leave: usize,
    dwell: usize,
    reach: usize,
    rest_window: usize,
    min_interaction: usize,
    speed_half: usize,
}

impl Timing {
    /// The noise left after the running median, from the raw noise: the median of m samples
    /// has about 1.25 σ / √m spread for Gaussian noise.
    fn filtered_noise(&self, raw_noise_m: f64) -> f64 {
        1.25 * raw_noise_m / ((self.median | 1) as f64).sqrt()
    }

    /// The speed below which a body with this raw noise is at rest: the parameter plus twice
    /// the speed that the filtered noise alone shows over the speed's span.
    fn rest_speed(&self, params: &AnalysisParams, raw_noise_m: f64, rate: f64) -> f64 {
        let span_s = (2 * self.speed_half) as f64 / rate;
        params.rest_speed_m_per_s + 2.0 * 6f64.sqrt() * self.filtered_noise(raw_noise_m) / span_s
    }
}

impl Timing {
    fn new(params: &AnalysisParams, rate: f64) -> Self {
        let frames = |seconds| AnalysisParams::frames(seconds, rate);
        Timing {
            half_window: (frames(params.window_s) / 2).max(1),
            median: frames(params.median_s),
            confirm: frames(params.confirm_s),
            max_occlusion: frames(params.max_occlusion_s),
            leave: frames(params.leave_s).max(2),
            dwell: frames(params.dwell_s),
            reach: frames(1.0),
            rest_window: frames(params.rest_window_s),
            min_interaction: frames(params.min_interaction_s),
            speed_half: (frames(params.window_s) / 4).max(1),
        }
    }
}

/// One hand–object pair's evidence and grasp intervals.
struct PairAnalysis {
    mi: Vec<f32>,
    distance: Vec<f32>,
    intervals: Vec<(usize, usize)>,
}

impl PairAnalysis {
    fn peak_mi(&self, start: usize, end: usize) -> f64 {
        self.mi[start..end]
            .iter()
            .copied()
            .filter(|mi| mi.is_finite())
            .fold(0.0f32, f32::max)
            .into()
    }
}

/// A grasp interval of one pair, before per-frame resolution.
#[derive(Debug, Clone, Copy)]
struct Candidate {
    side: Side,
    object: EntityId,
    start: usize,
    end: usize,
    peak_mi: f64,
}

fn analyse_pair(
    hand: &EntitySignals,
    object: &EntitySignals,
    params: &AnalysisParams,
    timing: &Timing,
    rate: f64,
) -> Option<PairAnalysis> {
    let frames = hand.len();
    let distance: Vec<f32> = hand
        .position
        .iter()
        .zip(&object.position)
        .map(|(h, o)| match (h, o) {
            (Some(h), Some(o)) => (o - h).norm() as f32,
            _ => f32::NAN,
        })
        .collect();
    let near = |k: usize| f64::from(distance[k]) <= params.hand_object_distance_m;
    // Pairs that are never close are not evaluated at all.
    if !(0..frames).any(near) {
        return None;
    }
    // The relative position mixes both positions' noise with the hand's rotation noise times
    // the lever arm; it gets its own running median, and the thresholds widen with the noise
    // measured on it, so one set of parameters serves mocap and markerless data alike.
    // Only where the two are close can they interact; elsewhere the relative position is not
    // needed, and leaving it out keeps the running median off most frames of a long recording.
    let mut raw_relative = relative_positions(hand, object);
    for (k, slot) in raw_relative.iter_mut().enumerate() {
        if !near(k) {
            *slot = None;
        }
    }
    let relative = running_median(&raw_relative, timing.median | 1);
    let noise = timing.filtered_noise(
        noise_estimate(&raw_relative, &relative).max(hand.noise_m.hypot(object.noise_m)),
    );
    let floor = params.noise_floor_m.max(noise);
    let tolerance = params.hold_tolerance_m + 3.0 * noise;
    let both: Vec<Option<Vector3<f64>>> = object
        .position
        .iter()
        .zip(&relative)
        .map(|(o, r)| if r.is_some() { *o } else { None })
        .collect();
    let object_moments = PrefixMoments::new(both.iter().copied());
    let relative_moments = PrefixMoments::new(relative.iter().copied());
    let minimum = (timing.half_window as u32).max(3);
    let mi: Vec<f32> = (0..frames)
        .map(|k| {
            if !near(k) {
                return f32::NAN;
            }
            let (from, to) = (
                k.saturating_sub(timing.half_window),
                k + timing.half_window + 1,
            );
            let o = object_moments.window(from, to);
            if o.count < minimum {
                return f32::NAN;
            }
            let r = relative_moments.window(from, to);
            additive_mutual_information(&o.covariance, &r.covariance, floor) as f32
        })
        .collect();

    let mut seeds = runs_where(
        frames,
        |k| mi[k].is_finite() && f64::from(mi[k]) >= params.mi_threshold_bits,
        timing.confirm,
    );
    seeds.extend(dwell_seeds(hand, object, &distance, params, timing, rate));
    seeds.sort_unstable();
    let mut intervals: Vec<(usize, usize)> = Vec::new();
    for (start, end) in seeds {
        if intervals
            .last()
            .is_some_and(|&(_, last_end)| start < last_end)
        {
            continue;
        }
        let Some(grown) = grow_from_seed(&relative, start, end, tolerance, timing) else {
            continue;
        };
        match intervals.last_mut() {
            Some(last) if grown.0 <= last.1 => last.1 = last.1.max(grown.1),
            _ => intervals.push(grown),
        }
    }
    Some(PairAnalysis {
        mi,
        distance,
        intervals,
    })
}

/// Runs of frames where `test` is true, at least `min_len` long; frames where it is unknown
/// (`None`: data missing) continue a run when no more than `max_gap` of them follow each other.
fn runs_bridging(
    frames: usize,
    test: impl Fn(usize) -> Option<bool>,
    min_len: usize,
    max_gap: usize,
) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start: Option<usize> = None;
    let mut last_true = 0;
    for k in 0..=frames {
        let verdict = if k < frames { test(k) } else { Some(false) };
        match verdict {
            Some(true) => {
                start.get_or_insert(k);
                last_true = k;
            }
            None if start.is_some() && k - last_true <= max_gap => {}
            Some(false) | None => {
                if let Some(from) = start.take()
                    && last_true + 1 - from >= min_len
                {
                    runs.push((from, last_true + 1));
                }
            }
        }
    }
    runs
}

/// Runs of frames where `test` holds, at least `min_len` long.
fn runs_where(frames: usize, test: impl Fn(usize) -> bool, min_len: usize) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for k in 0..=frames {
        let inside = k < frames && test(k);
        match (inside, start) {
            (true, None) => start = Some(k),
            (false, Some(from)) => {
                if k - from >= min_len {
                    runs.push((from, k));
                }
                start = None;
            }
            _ => {}
        }
    }
    runs
}

/// Frames where the hand, after a reach, rests within contact distance of the object.
fn dwell_seeds(
    hand: &EntitySignals,
    object: &EntitySignals,
    distance: &[f32],
    params: &AnalysisParams,
    timing: &Timing,
    rate: f64,
) -> Vec<(usize, usize)> {
    let hand_rest = timing.rest_speed(params, hand.noise_m, rate);
    let object_rest = timing.rest_speed(params, object.noise_m, rate);
    // Both at rest: a hand waiting beside an object that is being moved (a spoon stirring in
    // the cup it holds) does not hold that object.
    let resting = |k: usize| {
        let close = distance[k]
            .is_finite()
            .then(|| f64::from(distance[k]) <= params.contact_distance_m)?;
        let hand_still = hand.speed(k, timing.speed_half, rate)? <= hand_rest;
        let object_still = object.speed(k, timing.speed_half, rate)? <= object_rest;
        Some(close && hand_still && object_still)
    };
    runs_bridging(hand.len(), resting, timing.dwell, timing.max_occlusion)
        .into_iter()
        .filter(|&(start, _)| {
            // A reach towards the object ends here: in the second before, the hand moved and
            // came at least `reach_m` closer to it. (A retreat that stops near an object does
            // not, and neither does an object brought to a resting hand.)
            let before = start.saturating_sub(timing.reach);
            let travelled = hand.position[before]
                .zip(hand.position[start])
                .map_or(0.0, |(a, b)| (b - a).norm());
            travelled >= params.reach_m
                && f64::from(distance[before]) - f64::from(distance[start]) >= params.reach_m
        })
        .collect()
}

/// Grows `start..end` while the relative position stays within `tolerance` of `reference`,
/// bridging up to `max_gap` unobserved frames.
/// The interval a seed `start..end` stands for: grown from the seed's most typical frame (the
/// one closest to its median relative position) while the relative position stays within
/// `tolerance` of that median. A window centred on a frame sees motion up to half a window
/// away, so a seed overlaps the approach and the retreat; growing from its core does not.
fn grow_from_seed(
    relative: &[Option<Vector3<f64>>],
    start: usize,
    end: usize,
    tolerance: f64,
    timing: &Timing,
) -> Option<(usize, usize)> {
    let reference = median_of(&relative[start..end])?;
    let core = (start..end)
        .filter_map(|k| relative[k].map(|r| (k, (r - reference).norm())))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)?;
    Some(grow(
        relative,
        reference,
        core,
        core + 1,
        tolerance,
        timing.max_occlusion,
        timing.leave,
    ))
}

fn grow(
    relative: &[Option<Vector3<f64>>],
    reference: Vector3<f64>,
    start: usize,
    end: usize,
    tolerance: f64,
    max_gap: usize,
    patience: usize,
) -> (usize, usize) {
    let consistent = |k: usize| relative[k].map(|r| (r - reference).norm() <= tolerance);
    // One frame beyond the tolerance is noise, not the hand leaving: growing stops after
    // `patience` inconsistent frames in a row (or a gap longer than `max_gap`), and the
    // interval ends at the last consistent frame.
    let walk = |frames: &mut dyn Iterator<Item = usize>, boundary: &mut usize| {
        let (mut gap, mut misses) = (0, 0);
        for k in frames {
            match consistent(k) {
                Some(true) => {
                    *boundary = k;
                    gap = 0;
                    misses = 0;
                }
                Some(false) => {
                    misses += 1;
                    if misses >= patience {
                        break;
                    }
                }
                None => {
                    gap += 1;
                    if gap > max_gap {
                        break;
                    }
                }
            }
        }
    };
    let mut from = start;
    walk(&mut (0..start).rev(), &mut from);
    let mut last = end.saturating_sub(1);
    walk(&mut (end..relative.len()), &mut last);
    (from, (last + 1).max(end))
}

/// What each frame's hand manipulates: the candidate with the highest peak MI, or the unity
/// of the objects attached to it.
fn assign_per_frame(
    candidates: &[&Candidate],
    attachments: &[unity::Attachment],
    frames: usize,
    unities: &mut Vec<Unity>,
) -> Vec<Option<Node>> {
    let mut assigned = vec![None; frames];
    // Each stretch between two boundaries (of a candidate or an attachment) is resolved once.
    let mut cuts: Vec<usize> = candidates
        .iter()
        .flat_map(|c| [c.start, c.end])
        .chain(
            attachments
                .iter()
                .flat_map(|attachment| [attachment.start, attachment.end]),
        )
        .filter(|&cut| cut <= frames)
        .collect();
    cuts.sort_unstable();
    cuts.dedup();
    for pair in cuts.windows(2) {
        let (start, end) = (pair[0], pair[1]);
        let best = candidates
            .iter()
            .copied()
            .filter(|c| c.start <= start && c.end >= end)
            .max_by(|a, b| {
                a.peak_mi
                    .total_cmp(&b.peak_mi)
                    .then(b.object.cmp(&a.object))
            });
        let Some(best) = best else { continue };
        let (members, co_information) = unity::component(best.object, start, end, attachments);
        let node = if members.len() == 1 {
            Node::Object(best.object)
        } else {
            Node::Unity(intern_unity(unities, members, co_information))
        };
        for slot in &mut assigned[start..end] {
            *slot = Some(node);
        }
    }
    assigned
}

fn intern_unity(
    unities: &mut Vec<Unity>,
    members: Vec<EntityId>,
    co_information_bits: f64,
) -> UnityId {
    if let Some(index) = unities.iter().position(|unity| unity.members == members) {
        let unity = &mut unities[index];
        unity.co_information_bits = unity.co_information_bits.max(co_information_bits);
        return UnityId(index as u32);
    }
    unities.push(Unity {
        members,
        co_information_bits,
    });
    UnityId(unities.len() as u32 - 1)
}

fn members_of(node: Node, unities: &[Unity]) -> Vec<EntityId> {
    match node {
        Node::Object(object) => vec![object],
        Node::Unity(unity) => unities[unity.0 as usize].members.clone(),
        Node::Hand(_) => Vec::new(),
    }
}

/// Maximal runs of equal, present values: (value, start, end).
fn runs_of<T: Copy + PartialEq>(assigned: &[Option<T>]) -> Vec<(T, usize, usize)> {
    let mut runs = Vec::new();
    let mut k = 0;
    while k < assigned.len() {
        let Some(node) = assigned[k] else {
            k += 1;
            continue;
        };
        let start = k;
        while k < assigned.len() && assigned[k] == Some(node) {
            k += 1;
        }
        runs.push((node, start, k));
    }
    runs
}

#[allow(clippy::too_many_arguments)]
fn hand_object(
    side: Side,
    hand: EntityId,
    node: Node,
    members: &[EntityId],
    start: usize,
    end: usize,
    signals: &[EntitySignals],
    candidates: &[Candidate],
    params: &AnalysisParams,
    timing: &Timing,
    rate: f64,
) -> Interaction {
    let grasped = members[0];
    let relative = relative_positions(&signals[hand.index()], &signals[grasped.index()]);
    let position = median_of(&relative[start..end]).unwrap_or_else(Vector3::zeros);
    let relative_pose = relative_pose_over(
        start..end,
        &signals[hand.index()],
        &signals[grasped.index()],
        position,
    );
    let peak_mi = candidates
        .iter()
        .filter(|c| c.side == side && members.contains(&c.object) && c.start < end && c.end > start)
        .map(|c| c.peak_mi)
        .fold(0.0, f64::max);
    let object = &signals[grasped.index()];
    let rest_speed = timing.rest_speed(params, object.noise_m, rate);
    let still = |k: usize| {
        object
            .speed(k, timing.speed_half, rate)
            .is_some_and(|speed| speed <= rest_speed)
    };
    let holds = runs_where(end - start, |i| still(start + i), timing.dwell)
        .into_iter()
        .map(|(from, to)| (start + from, start + to))
        .collect();
    Interaction {
        kind: InteractionKind::HandObject {
            hand: side,
            object: node,
        },
        start,
        end,
        relative_pose,
        mi_bits: Some(peak_mi),
        holds,
    }
}

/// The hand's pose in the object's frame over a grasp. `object_in_hand` is the object's
/// position in the hand's frame (the median over the grasp); the rotation is the mean of the
/// relative rotation over the frames where both are known: a single markerless sample is off
/// by several degrees, and the grasp is rigid, so the mean is the better estimate.
fn relative_pose_over(
    frames: std::ops::Range<usize>,
    hand: &EntitySignals,
    object: &EntitySignals,
    object_in_hand: Vector3<f64>,
) -> Pose {
    let rotation = mean_rotation(
        frames.filter_map(|k| Some(object.rotation[k]?.inverse() * hand.rotation[k]?)),
    )
    .unwrap_or_else(UnitQuaternion::identity);
    // T_o^h = (T_w^o)⁻¹ T_w^h; with p_o − p_h = R_h · r: hand position in the object frame is
    // −R_oᵀ R_h r, and the rotation is R_oᵀ R_h.
    let translation = -(rotation * object_in_hand);
    Pose::from_parts(Translation3::from(translation), rotation)
}

#[allow(clippy::too_many_arguments)]
fn rests_on(
    side: Side,
    node: Node,
    members: &[EntityId],
    start: usize,
    end: usize,
    signals: &[EntitySignals],
    objects: &[EntityId],
    params: &AnalysisParams,
    timing: &Timing,
) -> Vec<Interaction> {
    let mut support: Vec<Option<EntityId>> = vec![None; end - start];
    for (slot, k) in support.iter_mut().zip(start..end) {
        // Only the nearest other object can be the support: while a cup descends onto its
        // plate, its distance to a far object barely changes, and that must not pass for rest.
        let mut nearest: Option<(f64, EntityId, EntityId)> = None;
        // A unity rests through its lowest member (the tray, not the jug standing on it).
        let base = members
            .iter()
            .copied()
            .filter_map(|member| signals[member.index()].position[k].map(|p| (p, member)))
            .min_by(|a, b| a.0.z.total_cmp(&b.0.z));
        if let Some((position, member)) = base {
            for &background in objects {
                if members.contains(&background) {
                    continue;
                }
                let Some(other) = signals[background.index()].position[k] else {
                    continue;
                };
                let distance = (other - position).norm();
                if nearest.is_none_or(|(best, _, _)| distance < best) {
                    nearest = Some((distance, member, background));
                }
            }
        }
        *slot = nearest.and_then(|(_, member, background)| {
            let noise = timing.filtered_noise(
                signals[member.index()]
                    .noise_m
                    .hypot(signals[background.index()].noise_m),
            );
            steady_distance(
                &signals[member.index()],
                &signals[background.index()],
                k,
                timing.rest_window,
                noise,
                params,
            )
            .map(|_| background)
        });
    }
    // A short lapse (noise, an occlusion) inside a rest does not split it in two.
    let mut lapse_start = None;
    for k in 0..support.len() {
        match support[k] {
            None => {
                lapse_start.get_or_insert(k);
            }
            Some(background) => {
                if let Some(from) = lapse_start.take()
                    && from > 0
                    && support[from - 1] == Some(background)
                    && k - from <= timing.max_occlusion
                {
                    for slot in &mut support[from..k] {
                        *slot = Some(background);
                    }
                }
            }
        }
    }
    let mut out = Vec::new();
    for (background, from, to) in runs_of(&support) {
        // A placement right before the release is short inside the grasp; it still counts.
        let reaches_release = to == support.len();
        if to - from < timing.min_interaction && !reaches_release {
            continue;
        }
        let (first, last) = (start + from, start + to);
        let member = members[0];
        let offsets: Vec<Option<Vector3<f64>>> = (first..last)
            .map(|frame| {
                Some(
                    signals[member.index()].position[frame]?
                        - signals[background.index()].position[frame]?,
                )
            })
            .collect();
        let offset = median_of(&offsets).unwrap_or_else(Vector3::zeros);
        // Both at rest and steady: the mean rotations over the rest (single markerless
        // samples are off by several degrees, which the offset's lever arm would amplify).
        let mean_over = |entity: EntityId| {
            mean_rotation((first..last).filter_map(|frame| signals[entity.index()].rotation[frame]))
                .unwrap_or_else(UnitQuaternion::identity)
        };
        let background_rotation = mean_over(background);
        let member_rotation = mean_over(member);
        let relative_pose = Pose::from_parts(
            Translation3::from(background_rotation.inverse_transform_vector(&offset)),
            background_rotation.inverse() * member_rotation,
        );
        out.push(Interaction {
            kind: InteractionKind::ObjectObject {
                hand: side,
                object: node,
                background,
            },
            start: first,
            end: last,
            relative_pose,
            mi_bits: None,
            holds: Vec::new(),
        });
    }
    out
}

/// The mean distance between two objects' centres over the `length` frames from `k` on, when
/// it is within reach and steady (its standard deviation, i.e. its entropy, is low) and the
/// background `b` is at rest. `a` may move at a steady distance (a spoon stirring in a cup).
fn steady_distance(
    a: &EntitySignals,
    b: &EntitySignals,
    k: usize,
    length: usize,
    noise: f64,
    params: &AnalysisParams,
) -> Option<f64> {
    let steady_std = params.rest_distance_std_m + 2.0 * noise;
    let to = (k + length).min(a.len());
    // The support stays where it is (every sample near the first: a spoon circling in a cup
    // ends where it began, but is not a support).
    let first = *b.position[k..to].iter().flatten().next()?;
    if b.position[k..to]
        .iter()
        .flatten()
        .any(|p| (p - first).norm() > 2.0 * steady_std)
    {
        return None;
    }
    // Least-squares line through the distance over the window: a support holds the distance
    // still, so the line's drift over the window must be small, and so must the scatter about
    // it (its entropy). The drift, not the range, tells the last centimetres of a slow
    // descent from rest even under centimetre noise.
    let (mut count, mut st, mut stt, mut sd, mut sdd, mut std_) = (0usize, 0.0, 0.0, 0.0, 0.0, 0.0);
    let mut offset = Vector3::zeros();
    for frame in k..to {
        if let (Some(pa), Some(pb)) = (a.position[frame], b.position[frame]) {
            let distance = (pa - pb).norm();
            let t = (frame - k) as f64;
            count += 1;
            st += t;
            stt += t * t;
            sd += distance;
            sdd += distance * distance;
            std_ += t * distance;
            offset += pa - pb;
        }
    }
    if count * 2 < length.min(to - k).max(1) || count < 3 {
        return None;
    }
    let n = count as f64;
    let mean = sd / n;
    // On or in the support, not beside it: within reach horizontally and not below it (world
    // z is up). Two things standing side by side on the table keep their distance too.
    let offset = offset / n;
    if offset.xy().norm() > params.rest_horizontal_m || offset.z < -params.rest_below_m {
        return None;
    }
    let var_t = stt / n - (st / n).powi(2);
    let var_d = (sdd / n - mean * mean).max(0.0);
    let cov = std_ / n - (st / n) * mean;
    let slope = if var_t > 0.0 { cov / var_t } else { 0.0 };
    let drift = slope.abs() * (to - k - 1).max(1) as f64;
    let scatter = (var_d - slope * slope * var_t).max(0.0).sqrt();
    // The noise alone moves a fitted line's end by about σ √(12 / n).
    let drift_allowed = 2.0 * params.rest_distance_std_m + 2.0 * noise * (12.0 / n).sqrt();
    (mean <= params.object_object_distance_m && drift <= drift_allowed && scatter <= steady_std)
        .then_some(mean)
}
