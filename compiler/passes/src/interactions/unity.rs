//! Unities: objects that move as one (a tray and what stands on it, an assembly).
//!
//! Two objects are attached while the position of one in the other's frame stays fixed. The
//! evidence is the same estimator as for grasps, applied between objects
//! ([`super::evidence::Coupling`]): mutual information I(X_b; X_a) under the additive model is
//! high only while they move *and* keep their offset. With a hand holding a, the
//! co-information I(h; a; b) = I(a; b) − I(a; b | h) is then about I(a; b), since given the
//! hand nothing is left to share: that is the value a unity reports. An attachment seeded by
//! co-motion grows over the whole stretch where the offset stays fixed
//! ([`super::extent`]), so a mug standing on a tray belongs to the tray's unity from the grasp
//! on, as the truth rules say, not only from the lift.

use duet_ir::{EntityId, Node, Unity, UnityId};
use nalgebra::Vector3;

use super::context::Context;
use super::evidence::Coupling;
use super::extent::grow_from_seed;
use super::runs::runs_where;
use super::seeds::Candidate;

/// Two objects attached over `start..end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Attachment {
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

/// The attachments that make unities: those among objects while a hand may hold one of them
/// (a grasp candidate covers the frame), except two objects that two hands lift side by side.
pub(super) fn unity_attachments(context: &Context, candidates: &[Candidate]) -> Vec<Attachment> {
    let held = held_masks(context, candidates);
    attachments(context, &held)
        .into_iter()
        .filter(|attachment| {
            !lifted_side_by_side(attachment, candidates, context.timing.parallel_lift)
        })
        .collect()
}

/// Per object of the context, the frames where some hand may hold it: only there can it be
/// part of a unity.
fn held_masks(context: &Context, candidates: &[Candidate]) -> Vec<Vec<bool>> {
    let frames = context.frames;
    context
        .objects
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
        .collect()
}

/// Every attachment among the context's objects while one of the two may be held
/// (`held[i][k]` for `objects[i]` at frame k) and they are within `object_object_distance_m`
/// of each other.
fn attachments(context: &Context, held: &[Vec<bool>]) -> Vec<Attachment> {
    let objects = &context.objects;
    let mut found = Vec::new();
    for (i, &a) in objects.iter().enumerate() {
        for (j, &b) in objects.iter().enumerate().skip(i + 1) {
            // A unity is moved by a hand: only frames where one of the two is held count.
            let relevant = |k: usize| held[i][k] || held[j][k];
            found.extend(attached(context, a, b, relevant));
        }
    }
    found
}

/// The attachments of `a` and `b` over the frames where `relevant` holds.
fn attached(
    context: &Context,
    a: EntityId,
    b: EntityId,
    relevant: impl Fn(usize) -> bool,
) -> Vec<Attachment> {
    let params = context.params;
    let (first, second) = (context.signal(a), context.signal(b));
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
    let coupling = Coupling::new(context, first, second, &raw);
    let mi: Vec<f64> = coupling.mi.iter().map(|mi| mi.unwrap_or(0.0)).collect();
    let mut out: Vec<Attachment> = Vec::new();
    // Twice the grasp threshold: two hands can lift two objects alike for a moment (a cup and a
    // bottle picked up together), so an attachment needs the stronger evidence.
    for (start, end) in runs_where(
        frames,
        |k| mi[k] >= 2.0 * params.mi_threshold_bits,
        context.timing.confirm,
    ) {
        if out.last().is_some_and(|last| start < last.end) {
            continue;
        }
        let Some((from, to)) = grow_from_seed(
            &coupling.relative,
            start,
            end,
            coupling.tolerance,
            &context.timing,
        ) else {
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

/// Whether an attachment is two objects that two hands took up side by side, each its own:
/// each is held, longest, by a different hand; the attachment starts within `parallel` frames
/// of the later of those two grasps; and it ends while both hands still hold their objects.
/// While two hands lift two objects together, each hand's motion tells about both, and the
/// objects keep their offset: co-motion alone would join them. Parts of an assembly are
/// brought together after they are grasped, and stay together until they are let go.
fn lifted_side_by_side(attachment: &Attachment, candidates: &[Candidate], parallel: usize) -> bool {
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

/// The objects attached to `object` (itself included) throughout `start..end`, transitively,
/// sorted by id; and the largest MI among the attachments used.
pub(super) fn component(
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

/// The id of the unity of `members`, added to `unities` if it is new; a unity seen again keeps
/// the largest co-information.
pub(super) fn intern(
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

/// The objects a node stands for: itself, or a unity's members (none for a hand).
pub(super) fn members_of(node: Node, unities: &[Unity]) -> Vec<EntityId> {
    match node {
        Node::Object(object) => vec![object],
        Node::Unity(unity) => unities[unity.0 as usize].members.clone(),
        Node::Hand(_) => Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interactions::AnalysisParams;
    use crate::interactions::fixtures::{Demo, at, between};
    use duet_ir::{Role, Side};

    fn attachment(a: u32, b: u32, start: usize, end: usize, peak_mi: f64) -> Attachment {
        Attachment {
            a: EntityId(a),
            b: EntityId(b),
            start,
            end,
            peak_mi,
        }
    }

    fn grasp(side: Side, object: u32, start: usize, end: usize) -> Candidate {
        Candidate {
            side,
            object: EntityId(object),
            start,
            end,
            bounds: (start, end),
            peak_mi: 3.0,
        }
    }

    /// A tray (1) carried 0.4 m in 1 s from 1.5 s on, and a second object (2) that either
    /// stands on it or stays where it was, 10 cm away.
    fn tray_and(rides_along: bool) -> Demo {
        let tray = |t: f64| between(t, (1.5, at(0.0, 0.0, 0.8)), (2.5, at(0.4, 0.0, 0.8)));
        Demo::new(100.0, 4.0)
            .body("hand", Role::RightHand, move |t| {
                tray(t) + at(0.0, 0.2, 0.02)
            })
            .body("tray", Role::Object, tray)
            .body("jug", Role::Object, move |t| {
                if rides_along {
                    tray(t) + at(0.1, 0.0, 0.08)
                } else {
                    at(0.1, 0.0, 0.88)
                }
            })
    }

    /// The attachments with the tray held over the whole recording.
    fn attachments_of(demo: &Demo) -> Vec<Attachment> {
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let held = vec![vec![true; context.frames], vec![false; context.frames]];
        attachments(&context, &held)
    }

    #[test]
    fn two_objects_moved_as_one_are_attached_over_the_whole_stretch_they_keep_their_offset() {
        let found = attachments_of(&tray_and(true));
        assert_eq!(found.len(), 1, "{found:?}");
        let only = found[0];
        assert_eq!((only.a, only.b), (EntityId(1), EntityId(2)));
        // Seeded by the carry, grown over the whole stretch they keep their offset: from the
        // first frame to the last.
        assert_eq!((only.start, only.end), (0, 400));
        assert!(only.peak_mi > 2.0, "{}", only.peak_mi);
    }

    #[test]
    fn an_object_carried_away_from_another_is_not_attached_to_it() {
        assert!(attachments_of(&tray_and(false)).is_empty());
    }

    #[test]
    fn objects_nobody_holds_are_never_attached() {
        let demo = tray_and(true);
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let held = vec![vec![false; context.frames]; 2];
        assert!(attachments(&context, &held).is_empty());
        // Through the candidates: the tray's grasp makes the attachment.
        let candidates = [grasp(Side::Right, 1, 0, 400)];
        assert_eq!(unity_attachments(&context, &candidates).len(), 1);
    }

    #[test]
    fn two_objects_lifted_side_by_side_by_two_hands_are_not_one_unity() {
        let parallel = 50;
        // Right hand holds 1 from 100, left hand 2 from 120; the objects keep their offset
        // from 140 to 300, and both hands hold on past that.
        let candidates = [
            grasp(Side::Right, 1, 100, 400),
            grasp(Side::Left, 2, 120, 400),
        ];
        let lifted = attachment(1, 2, 140, 300, 3.0);
        assert!(lifted_side_by_side(&lifted, &candidates, parallel));
        // Brought together well after the grasps: an assembly.
        let assembled = attachment(1, 2, 200, 300, 3.0);
        assert!(!lifted_side_by_side(&assembled, &candidates, parallel));
        // Together until one is let go: an assembly too.
        let until_release = attachment(1, 2, 140, 400, 3.0);
        assert!(!lifted_side_by_side(&until_release, &candidates, parallel));
        // One hand holding both: a unity.
        let one_hand = [
            grasp(Side::Right, 1, 100, 400),
            grasp(Side::Right, 2, 120, 400),
        ];
        assert!(!lifted_side_by_side(&lifted, &one_hand, parallel));
    }

    #[test]
    fn a_component_joins_attachments_transitively_over_the_whole_stretch() {
        let attachments = [
            attachment(1, 2, 0, 100, 2.5),
            attachment(2, 3, 10, 100, 4.0),
            attachment(3, 4, 50, 100, 9.0),
        ];
        let (members, peak) = component(EntityId(1), 20, 40, &attachments);
        assert_eq!(members, vec![EntityId(1), EntityId(2), EntityId(3)]);
        assert_eq!(peak, 4.0);
        // Seen from the other end, over a stretch only the first covers.
        let (members, peak) = component(EntityId(2), 0, 10, &attachments);
        assert_eq!(members, vec![EntityId(1), EntityId(2)]);
        assert_eq!(peak, 2.5);
        let (alone, none) = component(EntityId(7), 0, 100, &attachments);
        assert_eq!((alone, none), (vec![EntityId(7)], 0.0));
    }

    #[test]
    fn a_unity_seen_again_is_the_same_unity_with_the_larger_co_information() {
        let mut unities = Vec::new();
        let first = intern(&mut unities, vec![EntityId(1), EntityId(2)], 2.0);
        let other = intern(&mut unities, vec![EntityId(1), EntityId(3)], 1.0);
        let again = intern(&mut unities, vec![EntityId(1), EntityId(2)], 3.0);
        assert_eq!((first, other, again), (UnityId(0), UnityId(1), UnityId(0)));
        assert_eq!(unities[0].co_information_bits, 3.0);
        assert_eq!(
            members_of(Node::Unity(UnityId(1)), &unities),
            vec![EntityId(1), EntityId(3)]
        );
        assert_eq!(
            members_of(Node::Object(EntityId(5)), &unities),
            vec![EntityId(5)]
        );
    }
}
