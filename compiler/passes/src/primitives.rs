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
    Action, Arm, Coordination, EntityId, Interaction, InteractionKind, Node, Pose, Primitive,
    Relation, Robots, SampledRecording, SceneGraphs, Side, Warning,
};
use nalgebra::{Translation3, UnitQuaternion};

use crate::coordination::members;

/// The default placement of the two arms when the manifest gives none: two Pandas side by
/// side, 0.8 m apart, facing the workspace (+x, the demonstrator's forward), their bases on the
/// table (the lowest object centre at the start) at the demonstrator's position.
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
    Robots {
        bases: [base(-0.4), base(0.4)],
        reach_m: PANDA_REACH_M,
    }
}

/// Where the default arms stand along the workspace's depth axis (m): 0.1 m in front of the
/// demonstrator's position, so that a table 0.3–0.9 m deep is within the Panda's comfortable
/// reach (the far edge at 0.8 m from the shoulder, the near edge beyond the base's footprint).
pub const DEFAULT_BASE_X: f64 = 0.1;

/// How far a Franka Panda reaches from its base (m).
pub const PANDA_REACH_M: f64 = 0.855;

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
                let world = object_at(rester, scene)
                    .and_then(|id| sampled.tracks[id.index()].pose(interaction.start).copied())
                    .unwrap_or_else(Pose::identity);
                primitives.push(Primitive {
                    unit: index,
                    frame: interaction.start,
                    mode: unit.mode,
                    action: Action::Move,
                    hand: side,
                    arm: None,
                    object: rester,
                    target: Some(Node::Object(background)),
                    pose: interaction.relative_pose,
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
            primitives.push(Primitive {
                unit: index,
                frame: last,
                mode: unit.mode,
                action: Action::Move,
                hand,
                arm: None,
                object: dominant,
                target: Some(Node::Object(reference_id)),
                pose: reference_pose.inverse() * dominant_pose,
                world: *dominant_pose,
            });
        }
    }
    primitives.extend(places_on_untracked_surfaces(
        &primitives,
        coordination,
        scene,
        sampled,
    ));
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

/// How far a held object must have travelled since its grasp for its release, with no rest on
/// a tracked object in between, to be a placement on an untracked surface (m).
pub const PLACE_DISTANCE_M: f64 = 0.03;

/// A hand that carried an object and lets it go without it having come to rest on anything
/// tracked (a tray set on the table, a sponge put back) puts it down where it was let go: a
/// `Place` at the object's pose in the fixed frame, in the unit before the release. Not when
/// the other hand holds the object then (a handover, a carry together): it stays in that hand.
fn places_on_untracked_surfaces(
    primitives: &[Primitive],
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Primitive> {
    let mut out = Vec::new();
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
        let rested = earlier.iter().any(|p| {
            p.hand == hand
                && p.frame >= grasp.frame
                && p.action == Action::Move
                && p.target.is_some()
        });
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
        let (Some(start), Some(end)) = (track.pose(grasp.frame), track.pose(last)) else {
            continue;
        };
        let travelled = (end.translation.vector - start.translation.vector).norm();
        if rested || held_by_other || travelled < PLACE_DISTANCE_M {
            continue;
        }
        // Where it was let go: the median position over the last 0.3 s (the object is at rest
        // there, and the median keeps a noisy last sample out), the last orientation.
        let settle = ((0.3 * sampled.clock.rate_hz).round() as usize).max(1);
        let positions: Vec<Option<nalgebra::Vector3<f64>>> = (last.saturating_sub(settle)..=last)
            .map(|k| track.pose(k).map(|pose| pose.translation.vector))
            .collect();
        let mut end = *end;
        if let Some(position) = crate::interactions::signals::median_of(&positions) {
            end.translation.vector = position;
        }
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

/// Gives every primitive an arm (see the module documentation). Returns a warning for every
/// pose that no consistent choice of arm reaches.
pub fn allocate_arms(
    primitives: &mut [Primitive],
    robots: &Robots,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Warning> {
    // The arm on the demonstrator's right is the one whose base has the lower y.
    let right_arm = if robots.bases[0].translation.y <= robots.bases[1].translation.y {
        Arm::X
    } else {
        Arm::Y
    };
    let other = |arm: Arm| if arm == Arm::X { Arm::Y } else { Arm::X };
    let base = |arm: Arm| robots.bases[arm as usize].translation.vector;
    let reaches =
        |arm: Arm, p: &Primitive| (p.world.translation.vector - base(arm)).norm() <= robots.reach_m;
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
        let arm =
            if all_reach(preferred) || !(all_reach(other(preferred)) && free(other(preferred))) {
                preferred
            } else {
                other(preferred)
            };
        for &i in &indices {
            primitives[i].arm = Some(arm);
            if !reaches(arm, &primitives[i]) {
                let p = &primitives[i];
                let distance = (p.world.translation.vector - base(arm)).norm();
                warnings.push(Warning::new(format!(
                    "{} of {} by the {} hand at t = {:.2} s is {:.3} m from {}'s base, beyond its reach of {} m, and the other arm cannot take it over",
                    p.action.as_str(),
                    crate::plan::node_name(p.object, scene, sampled),
                    side.as_str(),
                    p.frame as f64 / sampled.clock.rate_hz,
                    distance,
                    arm.as_str(),
                    robots.reach_m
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
        Robots {
            bases: [at(0.0, -0.4), at(0.0, 0.4)],
            reach_m: PANDA_REACH_M,
        }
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
