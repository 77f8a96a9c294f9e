//! Supports and holds in the air: the physical invariant that at every frame an object is
//! **supported** (resting on a surface or on another object), **held** by one or both hands,
//! or **falling** (a ballistic stretch of under `max_fall_s`).
//!
//! The analysis uses it, not only checks it. Mutual information needs motion and the extent
//! needs a fixed grip, but a person holds a cup still at chest height and turns it in the
//! fingers; support and proximity need neither:
//!
//! - **Rest heights** ([`rest_heights`]). Per object, the heights it rests at: its lowest still
//!   height (the table, even under a hand), and every height at which it stays still for
//!   `dwell_s` with no hand within `still_hold_distance_m` (a shelf, the top of a pan). An
//!   object still on another object (centres within the rest geometry of `rest.rs`) is
//!   supported too, so a cup on a tray is not in the air.
//! - **In the air** ([`in_the_air`]): off every rest height by more than
//!   `support_tolerance_m` (widened by the position's noise), and not resting on another
//!   object.
//! - **Holds in the air** ([`hold_in_the_air`]). An object in the air that no hand is
//!   assigned is held by a free hand within `still_hold_distance_m`: the hand that last held
//!   it, unless the other is nearer by more than `hold_switch_m`.
//! - **Dropouts** ([`bridge_dropouts`]). A hand lets go by moving away: a gap of under
//!   `max_dropout_s` in its hold of one node, while it stays near, is not a release.
//! - **The check** ([`airborne`]): every object's stretches in the air, with the parts no
//!   hand holds in the final interactions, falls excepted. They go to the timeline, the
//!   warnings and the report.

use duet_ir::{Airborne, EntityId, Interaction, InteractionKind, Node, Side, Unity};

use super::context::Context;
use super::runs::runs_where;
use super::signals::EntitySignals;
use super::unity::members_of;
use nalgebra::Vector3;

/// The heights (z, m) at which `object` rests (`still` saying, per frame, whether it is at
/// rest), lowest first, none closer than
/// `support_tolerance_m` to another.
pub(super) fn rest_heights(context: &Context, object: EntityId, still: &[bool]) -> Vec<f64> {
    let signal = context.signal(object);
    let tolerance = support_tolerance(context, object);
    let still_runs = runs_where(still.len(), |k| still[k], context.timing.dwell);
    let median_height = |frames: std::ops::Range<usize>| {
        let mut heights: Vec<f64> = frames
            .filter_map(|k| signal.position[k].map(|p| p.z))
            .collect();
        heights.sort_by(f64::total_cmp);
        heights.get(heights.len() / 2).copied()
    };
    let mut heights: Vec<f64> = Vec::new();
    // The lowest still height is a support even under a hand: a hand cannot hold an object
    // still lower than the table it stands on.
    let lowest = still_runs
        .iter()
        .filter_map(|&(start, end)| median_height(start..end))
        .fold(f64::INFINITY, f64::min);
    if lowest.is_finite() {
        heights.push(lowest);
    } else if let Some(lowest) = signal
        .position
        .iter()
        .flatten()
        .map(|p| p.z)
        .reduce(f64::min)
    {
        heights.push(lowest);
    }
    for (start, end) in still_runs {
        let alone = runs_where(
            end - start,
            |i| !hand_near(context, object, start + i),
            context.timing.dwell,
        );
        heights.extend(
            alone
                .into_iter()
                .filter_map(|(from, to)| median_height(start + from..start + to)),
        );
    }
    heights.sort_by(f64::total_cmp);
    let mut levels: Vec<f64> = Vec::new();
    for height in heights {
        if levels.last().is_none_or(|&last| height - last > tolerance) {
            levels.push(height);
        }
    }
    levels
}

/// Per object of `context.objects` (in that order), per frame: true where the object is seen
/// and not supported. An object is supported at a frame when it is at one of its rest heights
/// (or below the lowest); when it is still and stands on or in another object that is at one
/// of its own rest heights (the geometry of `rest.rs`); or when it is still beside a still
/// object supported so, within `object_object_distance_m` and not below it by more than
/// `rest_below_m` (a part joined to another part that stands on a scale).
pub(super) fn in_the_air(context: &Context) -> Vec<Vec<bool>> {
    let frames = context.frames;
    let positions: Vec<&[Option<Vector3<f64>>]> = context
        .objects
        .iter()
        .map(|&object| context.signal(object).position.as_slice())
        .collect();
    let still_at: Vec<Vec<bool>> = context
        .objects
        .iter()
        .map(|&object| {
            let signal = context.signal(object);
            (0..frames).map(|k| still(context, signal, k)).collect()
        })
        .collect();
    let at_level: Vec<Vec<bool>> = context
        .objects
        .iter()
        .zip(&positions)
        .zip(&still_at)
        .map(|((&object, position), still)| {
            let levels = rest_heights(context, object, still);
            let tolerance = support_tolerance(context, object);
            (0..frames)
                .map(|k| {
                    position[k].is_some_and(|p| {
                        levels.iter().any(|level| (p.z - level).abs() <= tolerance)
                            || levels.first().is_some_and(|&lowest| p.z < lowest)
                    })
                })
                .collect()
        })
        .collect();
    let params = context.params;
    let directly: Vec<Vec<bool>> = (0..positions.len())
        .map(|o| {
            (0..frames)
                .map(|k| {
                    at_level[o][k]
                        || (still_at[o][k]
                            && (0..positions.len()).any(|p| {
                                p != o
                                    && at_level[p][k]
                                    && offset(&positions, o, p, k).is_some_and(|offset| {
                                        offset.z >= -params.rest_below_m
                                            && offset.xy().norm() <= params.rest_horizontal_m
                                            && offset.norm() <= params.object_object_distance_m
                                    })
                            }))
                })
                .collect()
        })
        .collect();
    (0..positions.len())
        .map(|o| {
            (0..frames)
                .map(|k| {
                    let supported = directly[o][k]
                        || (still_at[o][k]
                            && (0..positions.len()).any(|p| {
                                p != o
                                    && still_at[p][k]
                                    && directly[p][k]
                                    && offset(&positions, o, p, k).is_some_and(|offset| {
                                        offset.z >= -params.rest_below_m
                                            && offset.norm() <= params.object_object_distance_m
                                    })
                            }));
                    positions[o][k].is_some() && !supported
                })
                .collect()
        })
        .collect()
}

/// The position of object `o` relative to object `p` at frame `k` (indices into
/// `context.objects`), where both are seen.
fn offset(
    positions: &[&[Option<Vector3<f64>>]],
    o: usize,
    p: usize,
    k: usize,
) -> Option<Vector3<f64>> {
    Some(positions[o][k]? - positions[p][k]?)
}

/// Frames where no hand holds `object` in `assigned` though it is in the air go to a free
/// hand within `still_hold_distance_m`: the one that last held it, unless the other is nearer
/// by more than `hold_switch_m`. Objects in turn, by id.
#[expect(
    clippy::needless_range_loop,
    reason = "a frame indexes both hands' assignments"
)]
pub(super) fn hold_in_the_air(
    context: &Context,
    air: &[Vec<bool>],
    assigned: &mut [Vec<Option<Node>>; 2],
    unities: &[Unity],
) {
    for (&object, air) in context.objects.iter().zip(air) {
        let holds =
            |node: Option<Node>| node.is_some_and(|node| holds_object(node, object, unities));
        for (start, end) in runs_where(air.len(), |k| air[k], 1) {
            // Who had it last, just before it left its support.
            let mut holder: Option<Side> = (start.saturating_sub(context.timing.reach)..start)
                .rev()
                .find_map(|k| {
                    Side::BOTH
                        .into_iter()
                        .find(|&side| holds(assigned[side as usize][k]))
                });
            for k in start..end {
                let holding: Vec<Side> = Side::BOTH
                    .into_iter()
                    .filter(|&side| holds(assigned[side as usize][k]))
                    .collect();
                if !holding.is_empty() {
                    if holder.is_none_or(|side| !holding.contains(&side)) {
                        holder = holding.first().copied();
                    }
                    continue;
                }
                let free_and_near = |side: Side| {
                    if assigned[side as usize][k].is_some() {
                        return None;
                    }
                    let distance = hand_distance(context, side, object, k)?;
                    (distance <= context.params.still_hold_distance_m).then_some(distance)
                };
                let nearest = Side::BOTH
                    .into_iter()
                    .filter_map(|side| free_and_near(side).map(|distance| (side, distance)))
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                // The last holder keeps the object unless the other hand is clearly nearer.
                let chosen = match (
                    holder.and_then(|side| Some((side, free_and_near(side)?))),
                    nearest,
                ) {
                    (Some((side, distance)), Some((_, closest)))
                        if distance <= closest + context.params.hold_switch_m =>
                    {
                        Some(side)
                    }
                    (_, nearest) => nearest.map(|(side, _)| side),
                };
                if let Some(side) = chosen {
                    assigned[side as usize][k] = Some(Node::Object(object));
                    holder = Some(side);
                }
            }
        }
    }
}

/// Fills every gap of under `max_dropout_s` between two stretches in which `side`'s hand
/// holds the same node, when nothing else is assigned in the gap and the hand stays within
/// `still_hold_distance_m` of the node's first object wherever both are seen.
pub(super) fn bridge_dropouts(
    context: &Context,
    side: Side,
    assigned: &mut [Option<Node>],
    unities: &[Unity],
) {
    let mut k = 0;
    while k < assigned.len() {
        let Some(node) = assigned[k] else {
            k += 1;
            continue;
        };
        let mut end = k;
        while end < assigned.len() && assigned[end] == Some(node) {
            end += 1;
        }
        let gap_end = (end..assigned.len())
            .find(|&i| assigned[i].is_some())
            .unwrap_or(assigned.len());
        let returns = gap_end < assigned.len() && assigned[gap_end] == Some(node);
        let short = gap_end - end <= context.timing.max_dropout;
        // Only a short gap back to the same node is looked at frame by frame.
        let stays_near = || {
            members_of(node, unities).first().is_some_and(|&object| {
                (end..gap_end).all(|i| {
                    hand_distance(context, side, object, i)
                        .is_none_or(|distance| distance <= context.params.still_hold_distance_m)
                })
            })
        };
        if returns && short && gap_end > end && stays_near() {
            for slot in &mut assigned[end..gap_end] {
                *slot = Some(node);
            }
        }
        k = end.max(k + 1);
    }
}

/// Every object's stretches in the air (touches of a support shorter than `max_dropout_s`
/// merged), with the parts that no interaction of `interactions` holds, falls excepted: an
/// unheld stretch shorter than `max_fall_s` that ends where the object comes to rest again.
pub(super) fn airborne(
    context: &Context,
    air: &[Vec<bool>],
    interactions: &[Interaction],
    unities: &[Unity],
) -> Vec<Airborne> {
    let mut out = Vec::new();
    for (&object, air) in context.objects.iter().zip(air) {
        let mut held = vec![false; air.len()];
        for interaction in interactions {
            if let InteractionKind::HandObject { object: node, .. } = interaction.kind
                && holds_object(node, object, unities)
            {
                for slot in
                    &mut held[interaction.start.min(air.len())..interaction.end.min(air.len())]
                {
                    *slot = true;
                }
            }
        }
        // One stretch in the air per lift: touches of a support shorter than `max_dropout_s`
        // (a carried object skimming its rest height) do not split it.
        let mut stretches: Vec<(usize, usize)> = Vec::new();
        for (start, end) in runs_where(air.len(), |k| air[k], 1) {
            match stretches.last_mut() {
                Some(last) if start - last.1 <= context.timing.max_dropout => last.1 = end,
                _ => stretches.push((start, end)),
            }
        }
        for (start, end) in stretches {
            let unheld = runs_where(end - start, |i| air[start + i] && !held[start + i], 1)
                .into_iter()
                .map(|(from, to)| (start + from, start + to))
                .filter(|&(from, to)| {
                    let lands = to == end && end < air.len();
                    !(lands && to - from < context.timing.max_fall)
                })
                .collect();
            out.push(Airborne {
                object,
                start,
                end,
                unheld,
            });
        }
    }
    out
}

/// How far from a rest height `object` still rests there: `support_tolerance_m`, widened by
/// three times the noise left on its position after the running median (markerless heights
/// jitter by centimetres).
fn support_tolerance(context: &Context, object: EntityId) -> f64 {
    context.params.support_tolerance_m
        + 3.0 * context.filtered_noise(context.signal(object).noise_m)
}

/// Whether `node` is `object` or a unity with it.
fn holds_object(node: Node, object: EntityId, unities: &[Unity]) -> bool {
    match node {
        Node::Object(id) => id == object,
        Node::Unity(_) => members_of(node, unities).contains(&object),
        Node::Hand(_) => false,
    }
}

/// Whether the body is at rest at frame `k`.
fn still(context: &Context, signal: &EntitySignals, k: usize) -> bool {
    context
        .speed(signal, k)
        .is_some_and(|speed| speed <= context.rest_speed(signal.noise_m))
}

/// Whether a hand is within `still_hold_distance_m` of `object` at frame `k`.
fn hand_near(context: &Context, object: EntityId, k: usize) -> bool {
    Side::BOTH.into_iter().any(|side| {
        hand_distance(context, side, object, k)
            .is_some_and(|distance| distance <= context.params.still_hold_distance_m)
    })
}

/// The distance from `side`'s hand to `object` at frame `k`, where both are seen.
fn hand_distance(context: &Context, side: Side, object: EntityId, k: usize) -> Option<f64> {
    let hand = context.signal(context.hand(side)?).position[k]?;
    let object = context.signal(object).position[k]?;
    Some((object - hand).norm())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interactions::fixtures::{Demo, at, between};
    use crate::interactions::{AnalysisParams, detect_interactions};
    use duet_ir::Role;

    /// The cup's height: on the table (0.8 m) until 1 s, lifted to 1.1 m by 1.5 s, held there
    /// until 4 s, back on the table by 4.5 s.
    fn height(t: f64) -> f64 {
        if t < 4.0 {
            between(t, (1.0, at(0.0, 0.0, 0.8)), (1.5, at(0.0, 0.0, 1.1))).z
        } else {
            between(t, (4.0, at(0.0, 0.0, 1.1)), (4.5, at(0.0, 0.0, 0.8))).z
        }
    }

    /// A right hand 18 cm above the cup lifts it, holds it still in the air while the fingers
    /// shift it ±2.5 cm at 1 Hz (the grip is not rigid), puts it back and leaves upwards.
    fn still_hold_with_wander() -> Demo {
        let wander = |t: f64| {
            if (1.5..4.0).contains(&t) {
                at(0.025 * (std::f64::consts::TAU * (t - 1.5)).sin(), 0.0, 0.0)
            } else {
                at(0.0, 0.0, 0.0)
            }
        };
        Demo::new(100.0, 6.0)
            .body("hand", Role::RightHand, |t| {
                let leave = if t > 4.6 { 0.5 * (t - 4.6) } else { 0.0 };
                at(0.0, 0.0, height(t.min(4.5)) + 0.18 + leave)
            })
            .body("cup", Role::Object, move |t| {
                at(0.0, 0.0, height(t)) + wander(t)
            })
    }

    #[test]
    fn an_object_off_its_rest_heights_is_in_the_air() {
        let sampled = still_hold_with_wander().sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let air = &in_the_air(&context)[0];
        assert!(!air[50], "on the table before the lift");
        assert!(air[125], "halfway up");
        assert!(air[300], "held still at 1.1 m, where it never rests alone");
        assert!(!air[550], "back on the table");
    }

    #[test]
    fn a_still_hold_with_the_object_wandering_in_the_hand_is_held_throughout() {
        let demo = still_hold_with_wander();
        let scene = detect_interactions(&demo.sampled(), &AnalysisParams::default());
        let cup = demo.id("cup");
        let stretches: Vec<&Airborne> = scene
            .airborne
            .iter()
            .filter(|airborne| airborne.object == cup)
            .collect();
        assert!(!stretches.is_empty(), "the cup is lifted");
        for stretch in &stretches {
            assert!(stretch.unheld.is_empty(), "{:?}", stretch);
            // The right hand holds it over the whole stretch.
            assert!(
                (stretch.start..stretch.end).all(|k| scene.interactions.iter().any(|i| matches!(
                    i.kind,
                    InteractionKind::HandObject {
                        hand: Side::Right,
                        ..
                    }
                ) && i
                    .start
                    <= k
                    && k < i.end)),
                "{:?}",
                scene.interactions
            );
        }
    }

    #[test]
    fn a_short_dropout_is_bridged_only_while_the_hand_stays_near() {
        // The hand 10 cm from the cup throughout, or 60 cm away during frames 50..60.
        let demo = |away: bool| {
            Demo::new(100.0, 1.0)
                .body("hand", Role::RightHand, move |t| {
                    let gone = away && (0.5..0.6).contains(&t);
                    at(if gone { 0.6 } else { 0.1 }, 0.0, 1.0)
                })
                .body("cup", Role::Object, |_| at(0.0, 0.0, 1.0))
        };
        let params = AnalysisParams::default();
        for (away, bridged) in [(false, true), (true, false)] {
            let built = demo(away);
            let sampled = built.sampled();
            let context = Context::new(&sampled, &params);
            let cup = Some(Node::Object(built.id("cup")));
            let mut assigned: Vec<Option<Node>> = (0..100)
                .map(|k| if (50..60).contains(&k) { None } else { cup })
                .collect();
            bridge_dropouts(&context, Side::Right, &mut assigned, &[]);
            assert_eq!(
                assigned[50..60].iter().all(|slot| *slot == cup),
                bridged,
                "hand away: {away}"
            );
        }
    }
}
