//! Graph differencing into primitives (the paper's Eq. 2 and Algorithm 1), and role
//! allocation of the hands to the two arms.
//!
//! Between two adjacent Interaction Units, each hand's part of the graphs is compared:
//!
//! - a new HO interaction → `move` (θ = T^{o}_{h}, the hand in the object's frame) then `grasp`;
//! - an ended HO interaction → `release`;
//! - a new OO interaction of the hand's object → `move` (θ = T^{o_bkg}_{o_m}, the object in its
//!   target's frame) with the target;
//! - a unit in which the hand only holds a still object, and nothing rests anew → `keep_grasp`.
//!
//! A change of what a hand manipulates that keeps a member (the pan becoming the unity
//! `cover+pan` once the cover rests on it) is the same grasp, not a release and a new grasp.
//!
//! Role allocation gives each hand's grasp episode (grasp … release) to the arm on its side;
//! when that arm cannot reach a pose of the episode and the other arm can reach all of them and
//! is free meanwhile, the episode goes to the other arm; otherwise the pose out of reach is
//! reported.

use duet_ir::{
    Action, Arm, Code, Coordination, Diagnostic, EntityId, Interaction, InteractionKind, Mode,
    Node, Pose, Primitive, Relation, Robots, SampledRecording, SceneGraphs, Side,
};
use nalgebra::{Translation3, UnitQuaternion};

use crate::coordination::members;

/// The default placement of the two arms when the manifest gives none: two Pandas side by
/// side, [`DEFAULT_BASE_SPACING_M`] apart, facing the workspace (+x, the demonstrator's
/// forward), their bases on the table (the lowest object centre at the start) at the
/// demonstrator's position.
pub fn default_robots(sampled: &SampledRecording) -> Robots {
    let table = sampled
        .entities
        .iter()
        .zip(&sampled.tracks)
        .filter(|(entity, _)| entity.role == duet_ir::Role::Object)
        .filter_map(|(_, track)| {
            (0..track.poses.len())
                .find_map(|k| track.pose(k))
                .map(|pose| pose.translation.z)
        })
        .fold(f64::INFINITY, f64::min);
    let z = if table.is_finite() { table } else { 0.0 };
    let base = |y: f64| {
        Pose::from_parts(
            Translation3::new(DEFAULT_BASE_X, y, z),
            UnitQuaternion::identity(),
        )
    };
    Robots::at([
        base(-DEFAULT_BASE_SPACING_M / 2.0),
        base(DEFAULT_BASE_SPACING_M / 2.0),
    ])
}

/// Where the default arms stand along the workspace's depth axis (m): 0.1 m in front of the
/// demonstrator's position, so that a table 0.3–0.9 m deep is within the Panda's comfortable
/// reach (the far edge at 0.8 m from the shoulder, the near edge beyond the base's footprint).
pub const DEFAULT_BASE_X: f64 = 0.1;

/// How far apart the default arms stand (m): 0.6 m, so that both reach the middle of the
/// table, where two hands meet. Replicas of the synthetic set (396): 323 at 0.6 m against 300
/// at 0.8 m with grasps as the hands held them; with grasps retargeted (at the default
/// clearance of 0.12 m) 394 against 374, and 392 at 0.5 m, where the arms meet more often.
/// The book's "Coordination and Interaction Units" has the figures.
pub const DEFAULT_BASE_SPACING_M: f64 = 0.6;

fn object_at(node: Node, scene: &SceneGraphs) -> Option<EntityId> {
    members(node, scene).first().copied()
}

/// The hand–object interaction of `side` with `node` that covers `frame`, else the first one
/// after it (a sequential unit opens with the approach, before the grasp).
fn hand_object_at(
    scene: &SceneGraphs,
    side: Side,
    node: Node,
    frame: usize,
) -> Option<&Interaction> {
    // Interactions come in time order of their start, so the first that has not ended by
    // `frame` either covers it or is the next one.
    scene.interactions.iter().find(|interaction| {
        interaction.end > frame
            && interaction.kind
                == InteractionKind::HandObject {
                    hand: side,
                    object: node,
                }
    })
}

fn side_object(unit: &duet_ir::InteractionUnit, side: Side) -> Option<Node> {
    match side {
        Side::Right => unit.right,
        Side::Left => unit.left,
    }
}

fn same_grasp(a: Node, b: Node, scene: &SceneGraphs) -> bool {
    let b_members = members(b, scene);
    members(a, scene)
        .iter()
        .any(|member| b_members.contains(member))
}

/// The primitives that reproduce the units of `coordination`, in time order (arms not yet
/// allocated).
pub fn extract_primitives(
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Primitive> {
    let mut primitives = Vec::new();
    // What each hand closed on: it releases and keeps holding that object, even after the
    // object became part of a unity (the grasp of profile_a holds the assembly).
    let mut grasped: [Option<Node>; 2] = [None, None];
    let hand_pose = |side: Side, frame: usize| {
        scene
            .hand(side)
            .and_then(|id| sampled.tracks[id.index()].pose(frame).copied())
    };
    for (index, unit) in coordination.units.iter().enumerate() {
        let previous = index.checked_sub(1).map(|i| &coordination.units[i]);
        for side in Side::BOTH {
            let before = previous.and_then(|unit| side_object(unit, side));
            let now = side_object(unit, side);
            let changed = match (before, now) {
                (Some(a), Some(b)) => !same_grasp(a, b, scene),
                (None, None) => false,
                (Some(_), None) | (None, Some(_)) => true,
            };
            if changed && let Some(held) = before {
                primitives.push(Primitive {
                    unit: index,
                    frame: unit.start,
                    mode: unit.mode,
                    action: Action::Release,
                    hand: side,
                    arm: None,
                    object: grasped[side as usize].take().unwrap_or(held),
                    target: None,
                    pose: Pose::identity(),
                    world: hand_pose(side, unit.start.saturating_sub(1))
                        .unwrap_or_else(Pose::identity),
                });
            }
            if changed && let Some(object) = now {
                grasped[side as usize] = Some(object);
                let theta = hand_object_at(scene, side, object, unit.start)
                    .map_or_else(Pose::identity, |i| i.relative_pose);
                let world = hand_pose(side, unit.start).unwrap_or_else(Pose::identity);
                for action in [Action::Move, Action::Grasp] {
                    primitives.push(Primitive {
                        unit: index,
                        frame: unit.start,
                        mode: unit.mode,
                        action,
                        hand: side,
                        arm: None,
                        object,
                        target: None,
                        pose: if action == Action::Move {
                            theta
                        } else {
                            Pose::identity()
                        },
                        world,
                    });
                }
            }
            let Some(object) = now else { continue };
            // New rests of this hand's object within the unit.
            let mut rested = false;
            for interaction in &scene.interactions {
                let InteractionKind::ObjectObject {
                    hand,
                    object: rester,
                    background,
                } = interaction.kind
                else {
                    continue;
                };
                if hand != side || !same_grasp(rester, object, scene) {
                    continue;
                }
                if interaction.start < unit.start || interaction.start >= unit.end {
                    continue;
                }
                rested = true;
                // The hand is where the arm must reach: a unity's first member can be far from
                // the part this hand holds (the other end of an assembly).
                let world = hand_pose(side, interaction.start)
                    .or_else(|| {
                        object_at(rester, scene).and_then(|id| {
                            sampled.tracks[id.index()].pose(interaction.start).copied()
                        })
                    })
                    .unwrap_or_else(Pose::identity);
                let relative = object_at(rester, scene)
                    .and_then(|id| rest_pose(sampled, scene, interaction, rester, id, background))
                    .unwrap_or(interaction.relative_pose);
                primitives.push(Primitive {
                    unit: index,
                    frame: interaction.start,
                    mode: unit.mode,
                    action: Action::Move,
                    hand: side,
                    arm: None,
                    object: rester,
                    target: Some(Node::Object(background)),
                    pose: relative,
                    world,
                });
            }
            let holds_still = scene
                .runs
                .iter()
                .filter(|run| run.start < unit.end && run.end > unit.start)
                .all(|run| {
                    run.graph(side).edges(Node::Hand(side)).all(|(_, _, edge)| {
                        !edge.relation.is_hand_object() || edge.relation == Relation::Holds
                    })
                });
            if holds_still && !rested && !changed {
                primitives.push(Primitive {
                    unit: index,
                    frame: unit.start,
                    mode: unit.mode,
                    action: Action::KeepGrasp,
                    hand: side,
                    arm: None,
                    object: grasped[side as usize].unwrap_or(object),
                    target: None,
                    pose: Pose::identity(),
                    world: hand_pose(side, unit.start).unwrap_or_else(Pose::identity),
                });
            }
        }
    }
    // A sequential unit brings the dominant object to the reference even when no rest is seen
    // (an assembly: the parts become one unity instead): then the move is the dominant's pose
    // in the reference's frame at the end of the unit.
    for (index, unit) in coordination.units.iter().enumerate() {
        let (Some(dominant), Some(reference)) = (unit.dominant, unit.reference) else {
            continue;
        };
        let hand = if unit.right == Some(dominant) {
            Side::Right
        } else {
            Side::Left
        };
        let moved = primitives.iter().any(|p| {
            p.unit == index && p.hand == hand && p.action == Action::Move && p.target.is_some()
        });
        let (Some(dominant_id), Some(reference_id)) =
            (object_at(dominant, scene), object_at(reference, scene))
        else {
            continue;
        };
        let last = unit.end.saturating_sub(1);
        let (Some(dominant_pose), Some(reference_pose)) = (
            sampled.tracks[dominant_id.index()].pose(last),
            sampled.tracks[reference_id.index()].pose(last),
        ) else {
            continue;
        };
        if !moved {
            // Once joined, the parts keep their relative pose while the unity is carried: the
            // mean over the unity's carries is the fit, where the unit's last frame can catch
            // the dominant still sliding home.
            let carries = scene
                .interactions
                .iter()
                .filter(|interaction| match interaction.kind {
                    InteractionKind::HandObject {
                        object: Node::Unity(unity),
                        ..
                    } => {
                        let parts = &scene.unities[unity.0 as usize].members;
                        parts.contains(&dominant_id) && parts.contains(&reference_id)
                    }
                    InteractionKind::HandObject { .. } | InteractionKind::ObjectObject { .. } => {
                        false
                    }
                });
            // From the first carry's start to the last one's end: between them the pair is
            // still joined.
            let joined = carries.fold(None, |span: Option<(usize, usize)>, carry| {
                Some(span.map_or((carry.start, carry.end), |(from, to)| {
                    (from.min(carry.start), to.max(carry.end))
                }))
            });
            let fit = joined
                .and_then(|(from, to)| {
                    mean_pose(sampled, dominant_id, Some(reference_id), from..to)
                })
                .unwrap_or_else(|| reference_pose.inverse() * dominant_pose);
            primitives.push(Primitive {
                unit: index,
                frame: last,
                mode: unit.mode,
                action: Action::Move,
                hand,
                arm: None,
                object: dominant,
                target: Some(Node::Object(reference_id)),
                pose: fit,
                world: *dominant_pose,
            });
        }
    }
    primitives.extend(held_references(&primitives, coordination, scene, sampled));
    primitives.extend(places_on_untracked_surfaces(
        &primitives,
        coordination,
        scene,
        sampled,
    ));
    primitives.extend(held_to_the_end(&primitives, coordination, scene, sampled));
    primitives.sort_by_key(|primitive| {
        (
            primitive.frame,
            primitive.unit,
            primitive.hand,
            primitive.action,
        )
    });
    primitives
}

/// How long before the dominant's move a moving reference's pose is averaged (s).
const REFERENCE_HOLD_S: f64 = 0.5;

/// A sequential unit whose reference moves (the cup lifted to be poured into): the reference
/// arm first brings it to where the demonstrator held it while the dominant acted (a `Place`
/// in the fixed frame, the mean pose over the last [`REFERENCE_HOLD_S`] before the dominant's
/// move), then holds it still there.
fn held_references(
    primitives: &[Primitive],
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Primitive> {
    let mut out = Vec::new();
    for (index, unit) in coordination.units.iter().enumerate() {
        if unit.mode != Mode::Sequential || !unit.reference_moves {
            continue;
        }
        let (Some(dominant), Some(reference)) = (unit.dominant, unit.reference) else {
            continue;
        };
        let (dominant_hand, reference_hand) = if unit.right == Some(dominant) {
            (Side::Right, Side::Left)
        } else {
            (Side::Left, Side::Right)
        };
        let Some(act) = primitives
            .iter()
            .filter(|p| {
                p.unit == index
                    && p.hand == dominant_hand
                    && p.action == Action::Move
                    && p.target.is_some()
            })
            .map(|p| p.frame)
            .min()
        else {
            continue;
        };
        let Some(reference_id) = object_at(reference, scene) else {
            continue;
        };
        let window = ((REFERENCE_HOLD_S * sampled.clock.rate_hz).round() as usize).max(1);
        let frames = act.saturating_sub(window).max(unit.start)..(act + 1).min(unit.end);
        let Some(pose) = mean_pose(sampled, reference_id, None, frames) else {
            continue;
        };
        let world = scene
            .hand(reference_hand)
            .and_then(|id| sampled.tracks[id.index()].pose(act).copied())
            .unwrap_or(pose);
        out.push(Primitive {
            unit: index,
            // After the reference's grasp at the unit's start, before the dominant's move.
            frame: (unit.start + 1).min(act),
            mode: unit.mode,
            action: Action::Place,
            hand: reference_hand,
            arm: None,
            object: reference,
            target: None,
            pose,
            world,
        });
    }
    out
}

/// How far from where it last rested (or was grasped) a held object must be let go for the
/// release to be a placement on an untracked surface (m).
pub const PLACE_DISTANCE_M: f64 = 0.03;

/// How long after a release the object's pose is averaged to find where it was put (s),
/// unless a hand touches it again sooner.
pub const PLACE_REST_S: f64 = 1.5;

/// The object's first stay free of every hand from `frame` on: from the first frame no hand
/// holds any of its members (within [`PLACE_REST_S`] of `frame`) to the next hand–object
/// interaction with one of them, at most [`PLACE_REST_S`] long.
fn free_stay(
    frame: usize,
    object: Node,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Option<std::ops::Range<usize>> {
    let object_members = members(object, scene);
    let touches: Vec<&Interaction> = scene
        .interactions
        .iter()
        .filter(|interaction| match interaction.kind {
            InteractionKind::HandObject { object, .. } => members(object, scene)
                .iter()
                .any(|member| object_members.contains(member)),
            InteractionKind::ObjectObject { .. } => false,
        })
        .collect();
    let longest = ((PLACE_REST_S * sampled.clock.rate_hz).round() as usize).max(1);
    let mut from = frame;
    while let Some(hold) = touches
        .iter()
        .find(|interaction| interaction.start <= from && from < interaction.end)
    {
        from = hold.end;
    }
    if from >= sampled.clock.frames || from - frame > longest {
        return None;
    }
    let next = touches
        .iter()
        .map(|interaction| interaction.start)
        .filter(|&start| start > from)
        .min()
        .unwrap_or(sampled.clock.frames);
    Some(from..next.min(from + longest).min(sampled.clock.frames))
}

/// Where a held object rests on `background`, in the background's frame. A rest that the
/// hands end by letting go is estimated over the object's free stay after it when that stay is
/// long enough (a third of [`PLACE_REST_S`]) and on the same support (within
/// [`SAME_REST_M`]): the detected rest can open while the object still settles, and it can be
/// cut short when a noisy hand seems to let go early. Otherwise over the rest itself.
fn rest_pose(
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    rest: &Interaction,
    rester: Node,
    object: EntityId,
    background: EntityId,
) -> Option<Pose> {
    let during = mean_pose(sampled, object, Some(background), rest.start..rest.end)?;
    let shortest = (PLACE_REST_S / 3.0 * sampled.clock.rate_hz).round() as usize;
    let after = free_stay(rest.end, rester, scene, sampled)
        .filter(|stay| stay.len() >= shortest.max(1))
        .and_then(|stay| mean_pose(sampled, object, Some(background), stay))
        .filter(|after| {
            (after.translation.vector - during.translation.vector).norm() <= SAME_REST_M
        });
    Some(after.unwrap_or(during))
}

/// How far apart (m) the object's position on its support during a rest and in the free stay
/// after it may be for the two to be the same rest.
pub const SAME_REST_M: f64 = 0.05;

/// An object's pose over `frames`, in the fixed frame or relative to `background`: the median
/// of the (relative) position and the mean rotations, over the frames where both are observed.
/// Rotations are the identity where the recording has none.
fn mean_pose(
    sampled: &SampledRecording,
    object: EntityId,
    background: Option<EntityId>,
    frames: std::ops::Range<usize>,
) -> Option<Pose> {
    let object_track = &sampled.tracks[object.index()];
    let background_pose = |k: usize| match background {
        Some(id) => sampled.tracks[id.index()].pose(k).copied(),
        None => Some(Pose::identity()),
    };
    let both: Vec<(Pose, Pose)> = frames
        .filter_map(|k| Some((*object_track.pose(k)?, background_pose(k)?)))
        .collect();
    let offsets: Vec<Option<nalgebra::Vector3<f64>>> = both
        .iter()
        .map(|(pose, base)| Some(pose.translation.vector - base.translation.vector))
        .collect();
    let offset = crate::interactions::signals::median_of(&offsets)?;
    let known = |id: EntityId| sampled.entities[id.index()].orientation_known;
    let rotation = |poses: &mut dyn Iterator<Item = UnitQuaternion<f64>>| {
        duet_ir::mean_rotation(poses).unwrap_or_else(UnitQuaternion::identity)
    };
    let object_rotation = if known(object) {
        rotation(&mut both.iter().map(|(pose, _)| pose.rotation))
    } else {
        UnitQuaternion::identity()
    };
    let base_rotation = match background {
        Some(id) if known(id) => rotation(&mut both.iter().map(|(_, base)| base.rotation)),
        _ => UnitQuaternion::identity(),
    };
    Some(Pose::from_parts(
        Translation3::from(base_rotation.inverse_transform_vector(&offset)),
        base_rotation.inverse() * object_rotation,
    ))
}

/// A hand that carried an object and lets it go more than [`PLACE_DISTANCE_M`] from where it
/// last rested (on something tracked, where the plan held it up, or where it was grasped) puts
/// it down where it was let go (a tray set on the table, a bottle back from pouring): a
/// `Place` at the object's pose in the fixed frame, in the unit before the release. When the
/// other hand holds the object then, it stays in that hand (a handover) — unless the two
/// carried it together: a synchronous unit before the first release puts it down with both
/// arms (a `Place` in that unit, at the smoothed pose where it was put), and the later
/// release of the other hand puts it nowhere again.
fn places_on_untracked_surfaces(
    primitives: &[Primitive],
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Primitive> {
    let mut out: Vec<Primitive> = Vec::new();
    let mut ordered: Vec<&Primitive> = primitives.iter().collect();
    ordered.sort_by_key(|primitive| (primitive.frame, primitive.unit, primitive.action));
    for (index, release) in ordered.iter().enumerate() {
        if release.action != Action::Release || release.unit == 0 {
            continue;
        }
        let hand = release.hand;
        let earlier = &ordered[..index];
        let Some(grasp) = earlier
            .iter()
            .rev()
            .find(|p| p.hand == hand && p.action == Action::Grasp)
        else {
            continue;
        };
        // The last rest of this grasp: an object let go still on it (within
        // `PLACE_DISTANCE_M` of its pose there) is placed by that rest; one carried off it
        // (the bottle leaving the cup it poured into, for the table) is put down anew.
        // A placement the plan makes itself (a reference held up) counts as a rest there.
        let last_rest = earlier.iter().rev().find(|p| {
            p.hand == hand
                && p.frame >= grasp.frame
                && ((p.action == Action::Move && p.target.is_some()) || p.action == Action::Place)
        });
        // Put down already by both arms, after this hand's grasp.
        let carried_down = out.iter().any(|place| {
            place.mode == Mode::Synchronous
                && place.frame >= grasp.frame
                && same_grasp(place.object, release.object, scene)
        });
        if carried_down {
            continue;
        }
        let held_by_other = coordination
            .units
            .get(release.unit - 1)
            .and_then(|unit| side_object(unit, hand.other()))
            .is_some_and(|other| same_grasp(other, release.object, scene));
        let Some(id) = object_at(release.object, scene) else {
            continue;
        };
        let track = &sampled.tracks[id.index()];
        let last = release.frame.saturating_sub(1);
        let Some(end) = track.pose(last) else {
            continue;
        };
        // Where it was let go, robust to a stray sample (markerless outliers jump 15–25 cm):
        // the median over the last tenth of a second.
        let settle = ((0.1 * sampled.clock.rate_hz).round() as usize).max(1);
        let let_go: Vec<Option<nalgebra::Vector3<f64>>> = (last.saturating_sub(settle)..=last)
            .map(|k| track.pose(k).map(|pose| pose.translation.vector))
            .collect();
        let let_go =
            crate::interactions::signals::median_of(&let_go).unwrap_or(end.translation.vector);
        let origin = match last_rest {
            Some(placed) if placed.action == Action::Place => Some(placed.pose),
            Some(rest) => rest
                .target
                .and_then(|target| object_at(target, scene))
                .and_then(|target| sampled.tracks[target.index()].pose(last))
                .map(|target| target * rest.pose),
            None => track.pose(grasp.frame).copied(),
        };
        let Some(origin) = origin else {
            continue;
        };
        let travelled = (let_go - origin.translation.vector).norm();
        // Where the plan held the object up itself, it always puts it back.
        let held_up = last_rest.is_some_and(|placed| placed.action == Action::Place);
        // Carried together and put down together: the unit before this release is a
        // synchronous one that is no handover, and the other hand lets go too, soon and with
        // the object where this one let go of it.
        let other_lets_go = ordered[index + 1..]
            .iter()
            .find(|p| {
                p.hand == hand.other()
                    && p.action == Action::Release
                    && same_grasp(p.object, release.object, scene)
            })
            .is_some_and(|other| {
                let soon = other.frame - release.frame
                    <= (PLACE_REST_S * sampled.clock.rate_hz).round() as usize;
                let still_there = track
                    .pose(other.frame.saturating_sub(1))
                    .is_some_and(|pose| {
                        (pose.translation.vector - let_go).norm() < PLACE_DISTANCE_M
                    });
                soon && still_there
            });
        let together = other_lets_go
            && coordination
                .units
                .get(release.unit - 1)
                .is_some_and(|unit| unit.mode == Mode::Synchronous && unit.handover_from.is_none());
        if held_by_other && together && travelled >= PLACE_DISTANCE_M {
            // Carried together onto a surface no tracker sees: both arms put it down where it
            // was put (its mean pose once both hands let go), else where it was let go (the
            // mean pose over the last tenth of a second held).
            let unit = release.unit - 1;
            let pose = free_stay(release.frame, release.object, scene, sampled)
                .and_then(|stay| mean_pose(sampled, id, None, stay))
                .or_else(|| pose_held_at(sampled, id, last))
                .unwrap_or(*end);
            out.push(Primitive {
                unit,
                frame: last.max(coordination.units[unit].start),
                mode: Mode::Synchronous,
                action: Action::Place,
                hand,
                arm: None,
                object: release.object,
                target: None,
                pose,
                world: pose,
            });
            continue;
        }
        if held_by_other || (travelled < PLACE_DISTANCE_M && !held_up) {
            continue;
        }
        // Where it was put: the median position and the mean orientation over its stay after
        // the release (one markerless sample is off by centimetres and degrees, and the
        // tracker's drift outlasts a short window); the last held sample when none follows.
        let end = free_stay(release.frame, release.object, scene, sampled)
            .and_then(|stay| mean_pose(sampled, id, None, stay))
            .unwrap_or(*end);
        let end = &end;
        let unit = release.unit - 1;
        out.push(Primitive {
            unit,
            frame: last.max(coordination.units[unit].start),
            mode: coordination.units[unit].mode,
            action: Action::Place,
            hand,
            arm: None,
            object: release.object,
            target: None,
            pose: *end,
            world: *end,
        });
    }
    out
}

/// The object's pose as a hand held it at `frame`: its mean over the tenth of a second up to
/// it (one markerless sample is off by centimetres).
fn pose_held_at(sampled: &SampledRecording, object: EntityId, frame: usize) -> Option<Pose> {
    let span = ((0.1 * sampled.clock.rate_hz).round() as usize).max(1);
    mean_pose(sampled, object, None, frame.saturating_sub(span)..frame + 1)
}

/// A recording cut while a hand still holds an object: the plan ends with that arm holding it
/// at its last pose (its mean over the last tenth of a second): a `Place` without a release
/// in the last unit, one for both hands when they hold the same object there together.
fn held_to_the_end(
    primitives: &[Primitive],
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Primitive> {
    let mut out: Vec<Primitive> = Vec::new();
    let (Some(last_unit), Some(last_frame)) = (
        coordination.units.len().checked_sub(1),
        sampled.clock.frames.checked_sub(1),
    ) else {
        return out;
    };
    let unit = &coordination.units[last_unit];
    for side in Side::BOTH {
        let Some(held) = side_object(unit, side) else {
            continue;
        };
        let mine = || primitives.iter().filter(move |p| p.hand == side);
        let Some(grasp) = mine()
            .filter(|p| p.action == Action::Grasp)
            .max_by_key(|p| p.frame)
        else {
            continue;
        };
        if mine().any(|p| p.action == Action::Release && p.frame >= grasp.frame) {
            continue;
        }
        let together = out
            .iter()
            .any(|place| place.mode == Mode::Synchronous && same_grasp(place.object, held, scene));
        let Some(id) = object_at(held, scene) else {
            continue;
        };
        if together {
            continue;
        }
        let Some(pose) = pose_held_at(sampled, id, last_frame)
            .or_else(|| sampled.tracks[id.index()].pose(last_frame).copied())
        else {
            continue;
        };
        out.push(Primitive {
            unit: last_unit,
            frame: last_frame.max(unit.start),
            mode: unit.mode,
            action: Action::Place,
            hand: side,
            arm: None,
            object: held,
            target: None,
            pose,
            world: pose,
        });
    }
    out
}

/// Gives every primitive an arm (see the module documentation). Returns a warning for every
/// pose that no consistent choice of arm reaches.
pub fn allocate_arms(
    primitives: &mut [Primitive],
    robots: &Robots,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Diagnostic> {
    // The arm on the demonstrator's right is the one whose base has the lower y.
    let right_arm = if robots.bases[0].translation.y <= robots.bases[1].translation.y {
        Arm::X
    } else {
        Arm::Y
    };
    let other = |arm: Arm| if arm == Arm::X { Arm::Y } else { Arm::X };
    let base = |arm: Arm| robots.base(arm).translation.vector;
    let reaches = |arm: Arm, p: &Primitive| {
        (p.world.translation.vector - base(arm)).norm() <= robots.reach_m()
    };
    // Episodes: per hand, from a grasp to the release that ends it.
    let mut episodes: Vec<(Side, usize, usize)> = Vec::new(); // (hand, first index, last index)
    for side in Side::BOTH {
        let mut open: Option<usize> = None;
        for (index, primitive) in primitives
            .iter()
            .enumerate()
            .filter(|(_, p)| p.hand == side)
        {
            if open.is_none() {
                open = Some(index);
            }
            if primitive.action == Action::Release
                && let Some(first) = open.take()
            {
                episodes.push((side, first, index));
            }
        }
        if let Some(first) = open {
            let last = primitives
                .iter()
                .rposition(|p| p.hand == side)
                .unwrap_or(first);
            episodes.push((side, first, last));
        }
    }
    episodes.sort_by_key(|&(_, first, _)| primitives[first].frame);
    let mut busy: Vec<(Arm, usize, usize)> = Vec::new(); // (arm, first frame, last frame)
    let mut warnings = Vec::new();
    for (side, first, last) in episodes {
        let indices: Vec<usize> = (first..=last)
            .filter(|&i| primitives[i].hand == side)
            .collect();
        let (from, to) = (primitives[first].frame, primitives[last].frame);
        let preferred = if side == Side::Right {
            right_arm
        } else {
            other(right_arm)
        };
        let all_reach = |arm: Arm| indices.iter().all(|&i| reaches(arm, &primitives[i]));
        let free = |arm: Arm| {
            !busy
                .iter()
                .any(|&(a, s, e)| a == arm && s <= to && from <= e)
        };
        // The arm on the hand's side when it reaches everything and is free; else the other
        // when it is free and reaches (or when the preferred is busy: one arm cannot do two
        // things at once, and an unreachable pose is a warning, not a clash).
        let alternative = other(preferred);
        let arm = if all_reach(preferred) && free(preferred) {
            preferred
        } else if free(alternative) && (all_reach(alternative) || !free(preferred)) {
            alternative
        } else {
            preferred
        };
        for &i in &indices {
            primitives[i].arm = Some(arm);
            if !reaches(arm, &primitives[i]) {
                let p = &primitives[i];
                let distance = (p.world.translation.vector - base(arm)).norm();
                warnings.push(Diagnostic::warning(Code::Unreachable, format!(
                    "{} of {} by the {} hand at t = {:.2} s is {:.3} m from {}'s base, beyond its reach of {} m, and the other arm cannot take it over",
                    p.action.as_str(),
                    scene.node_name(p.object, sampled),
                    side.as_str(),
                    p.frame as f64 / sampled.clock.rate_hz,
                    distance,
                    arm.as_str(),
                    robots.reach_m()
                )));
            }
        }
        busy.push((arm, from, to));
    }
    warnings
}

#[cfg(test)]
mod tests {
    use super::*;
    use duet_ir::{
        Clock, ConditioningReport, Mode, RateOrigin, SampledRecording, SourceFormat, TimeSource,
    };

    fn empty_recording() -> SampledRecording {
        SampledRecording {
            format: SourceFormat::Csv,
            frame: "world".into(),
            time_source: TimeSource::TimeColumn,
            entities: Vec::new(),
            clock: Clock {
                rate_hz: 10.0,
                frames: 100,
            },
            tracks: Vec::new(),
            report: ConditioningReport {
                max_gap_s: 0.25,
                max_speed_m_per_s: 5.0,
                rate_origin: RateOrigin::Declared,
                entities: Vec::new(),
            },
            warnings: Vec::new(),
        }
    }

    fn empty_scene() -> SceneGraphs {
        SceneGraphs {
            rate_hz: 10.0,
            frames: 100,
            hands: [None, None],
            unities: Vec::new(),
            interactions: Vec::new(),
            runs: Vec::new(),
            series: Vec::new(),
            airborne: Vec::new(),
        }
    }

    fn at(x: f64, y: f64) -> Pose {
        Pose::translation(x, y, 0.0)
    }

    fn primitive(hand: Side, action: Action, frame: usize, world: Pose) -> Primitive {
        Primitive {
            unit: 0,
            frame,
            mode: Mode::OneArm,
            action,
            hand,
            arm: None,
            object: Node::Object(EntityId(0)),
            target: None,
            pose: Pose::identity(),
            world,
        }
    }

    fn robots() -> Robots {
        Robots::at([at(0.0, -0.4), at(0.0, 0.4)])
    }

    #[test]
    fn each_hand_goes_to_the_arm_on_its_side() {
        let mut primitives = vec![
            primitive(Side::Right, Action::Grasp, 10, at(0.5, -0.2)),
            primitive(Side::Right, Action::Release, 20, at(0.5, -0.1)),
            primitive(Side::Left, Action::Grasp, 30, at(0.5, 0.2)),
            primitive(Side::Left, Action::Release, 40, at(0.5, 0.1)),
        ];
        let warnings = allocate_arms(
            &mut primitives,
            &robots(),
            &empty_scene(),
            &empty_recording(),
        );
        assert!(warnings.is_empty());
        let arms: Vec<Option<Arm>> = primitives.iter().map(|p| p.arm).collect();
        assert_eq!(
            arms,
            vec![Some(Arm::X), Some(Arm::X), Some(Arm::Y), Some(Arm::Y)]
        );
    }

    #[test]
    fn an_episode_out_of_reach_goes_to_the_other_arm_when_it_is_free() {
        // The right hand works far on the left: 1.13 m from arm_x, 0.8 m from arm_y.
        let mut primitives = vec![
            primitive(Side::Right, Action::Grasp, 10, at(0.8, 0.4)),
            primitive(Side::Right, Action::Release, 20, at(0.7, 0.3)),
        ];
        let warnings = allocate_arms(
            &mut primitives,
            &robots(),
            &empty_scene(),
            &empty_recording(),
        );
        assert!(warnings.is_empty(), "{warnings:?}");
        assert!(primitives.iter().all(|p| p.arm == Some(Arm::Y)));
    }

    #[test]
    fn a_pose_no_free_arm_reaches_is_reported() {
        let mut primitives = vec![
            primitive(Side::Left, Action::Grasp, 5, at(0.5, 0.3)),
            primitive(Side::Right, Action::Grasp, 10, at(0.8, 0.4)),
            primitive(Side::Right, Action::Release, 20, at(0.8, 0.4)),
            primitive(Side::Left, Action::Release, 30, at(0.5, 0.3)),
        ];
        let warnings = allocate_arms(
            &mut primitives,
            &robots(),
            &empty_scene(),
            &empty_recording(),
        );
        assert_eq!(warnings.len(), 2, "{warnings:?}");
        assert!(
            warnings[0].message.contains("beyond its reach of 0.855 m"),
            "{}",
            warnings[0].message
        );
        assert_eq!(
            primitives[1].arm,
            Some(Arm::X),
            "arm_y is busy with the left hand's grasp"
        );
    }
}
