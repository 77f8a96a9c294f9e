//! Where a hand may hold an object: seeds of grasps and the intervals they grow into, per
//! hand–object pair, before the frames are shared out among the objects.
//!
//! A grasp is seeded by coupling (the object's mutual information with the hand above
//! `mi_threshold_bits` for `confirm_s`) or by a dwell (a reach that ends resting at the object
//! for `dwell_s`: a hand that holds a cup still for the other hand to stir in it never moves
//! it). Each seed grows into the stretch where the object keeps its place in the hand's frame
//! ([`super::extent`]).

use duet_ir::{EntityId, PairSeries, Side};

use super::context::Context;
use super::evidence::Coupling;
use super::extent::{Settled, grow_from_seed, settle_ends};
use super::runs::{runs_bridging, runs_where};
use super::signals::{EntitySignals, relative_positions};

/// A grasp interval of one pair, before per-frame resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Candidate {
    /// The hand.
    pub side: Side,
    /// The object.
    pub object: EntityId,
    /// First frame.
    pub start: usize,
    /// One past the last frame.
    pub end: usize,
    /// The interval as the hold tolerance bounds it, before its ends are fitted to the
    /// hand's arrival and departure: it says how soon after a release the hand came to rest
    /// at something else ([`grasps_of`]).
    pub bounds: (usize, usize),
    /// The highest mutual information of the pair over the interval (bits).
    pub peak_mi: f64,
}

impl Candidate {
    /// Whether the hand moved the object (rather than only resting at it).
    pub fn moved(&self, context: &Context) -> bool {
        self.peak_mi >= context.params.mi_threshold_bits
    }
}

/// The grasp candidates of every hand–object pair, hand by hand (right first), and the
/// evidence series of every pair that comes close enough to interact.
pub(super) fn candidates(context: &Context) -> (Vec<Candidate>, Vec<PairSeries>) {
    let mut series = Vec::new();
    let mut extents: Vec<Extent> = Vec::new();
    for side in Side::BOTH {
        let Some(hand) = context.hand(side) else {
            continue;
        };
        for &object in &context.objects {
            let Some(pair) = analyse_pair(context, context.signal(hand), context.signal(object))
            else {
                continue;
            };
            let pair_index = series.len();
            for (&interval, &settled) in pair.intervals.iter().zip(&pair.settled) {
                extents.push(Extent {
                    side,
                    object,
                    pair: pair_index,
                    interval,
                    settled,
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
    pool_simultaneous_ends(&mut extents, context.timing.leave);
    let candidates = extents
        .iter()
        .map(|extent| {
            let (start, end) = extent.settled.apply(extent.interval);
            let mi = &series[extent.pair].mi_bits;
            Candidate {
                side: extent.side,
                object: extent.object,
                start,
                end,
                bounds: extent.interval,
                peak_mi: peak_mi(mi, start, end),
            }
        })
        .collect();
    (candidates, series)
}

/// One pair's grasp interval with its fitted ends, before the hands' ends are pooled.
struct Extent {
    side: Side,
    object: EntityId,
    /// Index of the pair's evidence series.
    pair: usize,
    interval: (usize, usize),
    settled: Settled,
}

/// Both hands holding one object whose extents begin (or end) within `leave` frames of each
/// other arrive (or depart) together as far as the recording can tell: each fit alone is only
/// as good as one hand's noisy relative position, and two independent fits a few frames apart
/// would cut a moment of one-arm holding into a two-hand grasp or release. Both get the mean
/// of the two fitted times, or the one fitted time where the recording shows only one hand
/// come or go (the other left the range of interaction at once).
fn pool_simultaneous_ends(extents: &mut [Extent], leave: usize) {
    for a in 0..extents.len() {
        for b in a + 1..extents.len() {
            let (first, second) = (&extents[a], &extents[b]);
            if first.side == second.side || first.object != second.object {
                continue;
            }
            let near = |x: usize, y: usize| x.abs_diff(y) <= leave;
            let starts = near(first.interval.0, second.interval.0);
            let ends = near(first.interval.1, second.interval.1);
            let mean = |x: Option<f64>, y: Option<f64>| match (x, y) {
                (Some(x), Some(y)) => Some((x + y) / 2.0),
                (one, other) => one.or(other),
            };
            let arrival = mean(first.settled.arrival, second.settled.arrival);
            let departure = mean(first.settled.departure, second.settled.departure);
            for index in [a, b] {
                let settled = &mut extents[index].settled;
                if starts && arrival.is_some() {
                    settled.arrival = arrival;
                }
                if ends && departure.is_some() {
                    settled.departure = departure;
                }
            }
        }
    }
}

/// The highest mutual information over `start..end` (0 when none is known).
fn peak_mi(mi: &[f32], start: usize, end: usize) -> f64 {
    mi[start..end]
        .iter()
        .copied()
        .filter(|mi| mi.is_finite())
        .fold(0.0f32, f32::max)
        .into()
}

/// The candidates of one hand that are grasps of their own. A hold seen only as a dwell (no
/// motion shared) that starts within a second after the hand let go of something it moved is
/// the hand resting where it put that thing down, not a new grasp (both measured where the
/// tolerance bounds them, as the second was chosen).
pub(super) fn grasps_of<'c>(
    context: &Context,
    side: Side,
    candidates: &'c [Candidate],
) -> Vec<&'c Candidate> {
    candidates
        .iter()
        .filter(|candidate| candidate.side == side)
        .filter(|candidate| {
            candidate.moved(context)
                || !candidates.iter().any(|other| {
                    other.side == side
                        && other.object != candidate.object
                        && other.moved(context)
                        && other.bounds.0 < candidate.bounds.0
                        && other.bounds.1 + context.timing.reach >= candidate.bounds.0
                })
        })
        .collect()
}

/// One hand–object pair's evidence and grasp intervals.
pub(super) struct PairAnalysis {
    /// Mutual information per frame (bits); NaN where not evaluated.
    pub mi: Vec<f32>,
    /// Distance between the centres per frame (m); NaN where either is unobserved.
    pub distance: Vec<f32>,
    /// The grasp intervals as the tolerance bounds them, sorted and disjoint.
    pub intervals: Vec<(usize, usize)>,
    /// The fitted arrival and departure of each interval.
    pub settled: Vec<Settled>,
}

impl PairAnalysis {
    /// The grasps of this pair alone: each interval from its fitted arrival to its departure.
    #[cfg(test)]
    pub fn grasps(&self) -> Vec<(usize, usize)> {
        self.intervals
            .iter()
            .zip(&self.settled)
            .map(|(&interval, settled)| settled.apply(interval))
            .collect()
    }
}

/// The evidence and the grasp intervals of a hand and an object; `None` when they never come
/// within `hand_object_distance_m`.
pub(super) fn analyse_pair(
    context: &Context,
    hand: &EntitySignals,
    object: &EntitySignals,
) -> Option<PairAnalysis> {
    let params = context.params;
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
    // Only where the two are close can they interact; elsewhere the relative position is not
    // needed, and leaving it out keeps the running median off most frames of a long recording.
    let mut raw_relative = relative_positions(hand, object);
    for (k, slot) in raw_relative.iter_mut().enumerate() {
        if !near(k) {
            *slot = None;
        }
    }
    let coupling = Coupling::new(context, hand, object, &raw_relative);
    let mi: Vec<f32> = coupling
        .mi
        .iter()
        .map(|mi| mi.map_or(f32::NAN, |bits| bits as f32))
        .collect();

    let mut seeds = runs_where(
        frames,
        |k| mi[k].is_finite() && f64::from(mi[k]) >= params.mi_threshold_bits,
        context.timing.confirm,
    );
    seeds.extend(dwell_seeds(context, hand, object, &distance));
    seeds.sort_unstable();
    let mut intervals: Vec<(usize, usize)> = Vec::new();
    for (start, end) in seeds {
        if intervals
            .last()
            .is_some_and(|&(_, last_end)| start < last_end)
        {
            continue;
        }
        let Some(grown) = grow_from_seed(
            &coupling.relative,
            start,
            end,
            coupling.tolerance,
            &context.timing,
        ) else {
            continue;
        };
        match intervals.last_mut() {
            Some(last) if grown.0 <= last.1 => last.1 = last.1.max(grown.1),
            _ => intervals.push(grown),
        }
    }
    // The hand's arrival and departure, once overlapping seeds have made one grasp.
    let settled = intervals
        .iter()
        .map(|&interval| {
            settle_ends(
                &coupling.relative,
                interval,
                coupling.tolerance,
                context.timing.arrival_fit,
                context.rate,
            )
        })
        .collect();
    Some(PairAnalysis {
        mi,
        distance,
        intervals,
        settled,
    })
}

/// Frames where the hand, after a reach, rests within contact distance of the object.
fn dwell_seeds(
    context: &Context,
    hand: &EntitySignals,
    object: &EntitySignals,
    distance: &[f32],
) -> Vec<(usize, usize)> {
    let (params, timing) = (context.params, &context.timing);
    let hand_rest = context.rest_speed(hand.noise_m);
    let object_rest = context.rest_speed(object.noise_m);
    // Both at rest: a hand waiting beside an object that is being moved (a spoon stirring in
    // the cup it holds) does not hold that object.
    let resting = |k: usize| {
        let close = distance[k]
            .is_finite()
            .then(|| f64::from(distance[k]) <= params.contact_distance_m)?;
        let hand_still = context.speed(hand, k)? <= hand_rest;
        let object_still = context.speed(object, k)? <= object_rest;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interactions::AnalysisParams;
    use crate::interactions::fixtures::{Demo, at, between, noise};
    use duet_ir::Role;

    /// The grasp intervals of the right hand (entity 0) and the cup (entity 1).
    fn intervals(demo: &Demo) -> Vec<(usize, usize)> {
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        analyse_pair(&context, &context.signals[0], &context.signals[1])
            .map(|pair| pair.grasps())
            .unwrap_or_default()
    }

    /// The hand comes in at 0.4 m/s, arriving 5 cm above the cup at 1 s; they move together
    /// 0.4 m between 1.5 s and 3.5 s, and the hand leaves at 4 s the way it came. Both carry
    /// white noise of `sigma` (m).
    fn carried(seconds: f64, sigma: f64) -> Demo {
        let cup_at = |t: f64| between(t, (1.5, at(0.0, 0.0, 1.0)), (3.5, at(0.4, 0.0, 1.0)));
        let grip = at(0.0, 0.0, 0.05);
        Demo::new(100.0, seconds)
            .body("hand", Role::RightHand, move |t| {
                let path = if t < 1.0 {
                    cup_at(1.0) + grip + at(0.0, 0.4 * (1.0 - t), 0.0)
                } else if t < 4.0 {
                    cup_at(t) + grip
                } else {
                    cup_at(4.0) + grip + at(0.0, 0.4 * (t - 4.0), 0.0)
                };
                path + noise(7, t, sigma)
            })
            .body("cup", Role::Object, move |t| cup_at(t) + noise(8, t, sigma))
    }

    #[test]
    fn a_hand_and_object_moving_together_make_one_grasp_from_arrival_to_leave() {
        let grasps = intervals(&carried(5.0, 0.0));
        assert_eq!(grasps.len(), 1, "{grasps:?}");
        let (start, end) = grasps[0];
        // The hand is within the 2 cm tolerance 5 frames before it arrives (0.4 m/s) and
        // for 5 frames after it leaves.
        assert!((94..=100).contains(&start), "{start}");
        assert!((400..=406).contains(&end), "{end}");
    }

    #[test]
    fn the_same_grasp_survives_sensor_noise() {
        let grasps = intervals(&carried(5.0, 0.002));
        assert_eq!(grasps.len(), 1, "{grasps:?}");
        let (start, end) = grasps[0];
        assert!((90..=102).contains(&start), "{start}");
        assert!((398..=410).contains(&end), "{end}");
    }

    #[test]
    fn a_grasp_survives_a_short_occlusion_and_not_a_long_one() {
        // The cup is unseen for 0.3 s of the carry: the same grasp.
        let short = intervals(&carried(5.0, 0.0).hide(1, 200, 230));
        assert_eq!(short.len(), 1, "{short:?}");
        assert!((94..=100).contains(&short[0].0) && (400..=406).contains(&short[0].1));
        // For 1.2 s, longer than `max_occlusion_s`: two grasps, either side of the gap.
        let long = intervals(&carried(5.0, 0.0).hide(1, 180, 300));
        assert_eq!(long.len(), 2, "{long:?}");
        assert_eq!((long[0].1, long[1].0), (180, 300));
    }

    #[test]
    fn a_hand_that_reaches_an_object_and_rests_at_it_holds_it() {
        // A reach of 0.4 m ending 5 cm from the cup at 1 s; the hand stays 1.5 s, then leaves.
        let demo = Demo::new(100.0, 4.0)
            .body("hand", Role::RightHand, |t| {
                let rest = at(0.0, 0.0, 1.05);
                if t < 1.0 {
                    rest + at(0.0, 0.4 * (1.0 - t), 0.0)
                } else if t < 2.5 {
                    rest
                } else {
                    rest + at(0.0, 0.4 * (t - 2.5), 0.0)
                }
            })
            .body("cup", Role::Object, |_| at(0.0, 0.0, 1.0));
        let grasps = intervals(&demo);
        assert_eq!(grasps.len(), 1, "{grasps:?}");
        let (start, end) = grasps[0];
        assert!((94..=100).contains(&start), "{start}");
        assert!((250..=256).contains(&end), "{end}");
    }

    #[test]
    fn a_hand_resting_beside_an_object_without_reaching_it_does_not_hold_it() {
        // The same rest, but the hand was always there: no reach, no motion, no grasp.
        let demo = Demo::new(100.0, 4.0)
            .body("hand", Role::RightHand, |t| {
                at(0.0, 0.0, 1.05) + noise(1, t, 0.002)
            })
            .body("cup", Role::Object, |t| {
                at(0.0, 0.0, 1.0) + noise(2, t, 0.002)
            });
        assert!(intervals(&demo).is_empty());
    }

    #[test]
    fn pairs_that_never_come_close_are_not_analysed() {
        let demo = Demo::new(100.0, 2.0)
            .body("hand", Role::RightHand, |t| at(t, 0.0, 1.0))
            .body("cup", Role::Object, |_| at(0.0, 1.0, 1.0));
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        assert!(analyse_pair(&context, &context.signals[0], &context.signals[1]).is_none());
    }

    #[test]
    fn a_dwell_right_after_a_release_is_the_hand_resting_not_a_grasp() {
        let sampled = carried(2.0, 0.0).sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let candidate = |object: u32, start: usize, end: usize, peak_mi: f64| Candidate {
            side: Side::Right,
            object: EntityId(object),
            start,
            end,
            bounds: (start, end),
            peak_mi,
        };
        let put_down = candidate(1, 10, 100, 3.0);
        // A dwell half a second after the release, and one more than a second after the last
        // release (of 4, at 200).
        let soon = candidate(2, 150, 200, 0.2);
        let later = candidate(3, 320, 350, 0.2);
        // A dwell soon after, but with motion shared, is a grasp of its own.
        let moved = candidate(4, 150, 200, 1.5);
        let all = [put_down, soon, later, moved];
        let kept: Vec<Candidate> = grasps_of(&context, Side::Right, &all)
            .into_iter()
            .copied()
            .collect();
        assert_eq!(kept, vec![put_down, later, moved]);
        assert!(grasps_of(&context, Side::Left, &all).is_empty());
    }

    fn extent(side: Side, object: u32, interval: (usize, usize), ends: [Option<f64>; 2]) -> Extent {
        Extent {
            side,
            object: EntityId(object),
            pair: 0,
            interval,
            settled: Settled {
                arrival: ends[0],
                departure: ends[1],
            },
        }
    }

    #[test]
    fn two_hands_that_let_go_of_one_object_together_depart_at_one_time() {
        let mut extents = [
            extent(Side::Right, 2, (100, 400), [Some(104.0), Some(392.0)]),
            extent(Side::Left, 2, (103, 398), [Some(106.0), None]),
            // Another object, and the same hand on the same object later: not pooled.
            extent(Side::Left, 3, (100, 400), [Some(110.0), Some(380.0)]),
            extent(Side::Left, 2, (500, 600), [Some(505.0), Some(590.0)]),
        ];
        pool_simultaneous_ends(&mut extents, 9);
        let ends: Vec<[Option<f64>; 2]> = extents
            .iter()
            .map(|e| [e.settled.arrival, e.settled.departure])
            .collect();
        assert_eq!(
            ends,
            [
                [Some(105.0), Some(392.0)],
                [Some(105.0), Some(392.0)],
                [Some(110.0), Some(380.0)],
                [Some(505.0), Some(590.0)],
            ]
        );
    }

    #[test]
    fn hands_that_let_go_far_apart_keep_their_own_times() {
        // A handover: the giver lets go a second after the receiver took it.
        let mut extents = [
            extent(Side::Right, 2, (100, 400), [Some(104.0), Some(392.0)]),
            extent(Side::Left, 2, (340, 700), [Some(344.0), Some(690.0)]),
        ];
        pool_simultaneous_ends(&mut extents, 9);
        assert_eq!(extents[0].settled.departure, Some(392.0));
        assert_eq!(extents[1].settled.arrival, Some(344.0));
    }
}
