//! Hand–object interactions (grasps): what each hand manipulates frame by frame, and the
//! interactions that result, with their evidence (peak mutual information, the hand's pose in the object's
//! frame) and their holds (stretches within the grasp where the object is at rest).

use std::ops::Range;

use duet_ir::{EntityId, Interaction, InteractionKind, Node, Pose, Side, Unity, mean_rotation};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

use super::context::Context;
use super::runs::runs_where;
use super::seeds::Candidate;
use super::signals::{EntitySignals, median_of, relative_positions};
use super::unity::{self, Attachment};

/// One run of frames over which a hand manipulates the same node.
pub(super) struct Grasp {
    /// The hand.
    pub side: Side,
    /// Its entity.
    pub hand: EntityId,
    /// What it manipulates: an object or a unity.
    pub node: Node,
    /// The objects of the node, sorted by id.
    pub members: Vec<EntityId>,
    /// The frames.
    pub frames: Range<usize>,
}

/// What each frame's hand manipulates: the candidate with the highest peak MI (the lower
/// object id on a tie), or the unity of the objects attached to it, interned into `unities`.
pub(super) fn assign_per_frame(
    candidates: &[&Candidate],
    attachments: &[Attachment],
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
            Node::Unity(unity::intern(unities, members, co_information))
        };
        for slot in &mut assigned[start..end] {
            *slot = Some(node);
        }
    }
    assigned
}

/// The hand–object interaction of a grasp: the hand's pose in the (first) object's frame,
/// the peak MI of the hand's candidates on the grasp's objects, and the holds.
pub(super) fn interaction(
    context: &Context,
    grasp: &Grasp,
    candidates: &[Candidate],
) -> Interaction {
    let (start, end) = (grasp.frames.start, grasp.frames.end);
    let hand = context.signal(grasp.hand);
    let object = context.signal(grasp.members[0]);
    let relative = relative_positions(hand, object);
    let position = median_of(&relative[start..end]).unwrap_or_else(Vector3::zeros);
    let relative_pose = relative_pose_over(start..end, hand, object, position);
    let peak_mi = candidates
        .iter()
        .filter(|c| {
            c.side == grasp.side
                && grasp.members.contains(&c.object)
                && c.start < end
                && c.end > start
        })
        .map(|c| c.peak_mi)
        .fold(0.0, f64::max);
    Interaction {
        kind: InteractionKind::HandObject {
            hand: grasp.side,
            object: grasp.node,
        },
        start,
        end,
        relative_pose,
        mi_bits: Some(peak_mi),
        holds: holds(context, object, start..end),
    }
}

/// The stretches of `frames`, at least `dwell_s` long, where `object` is at rest.
fn holds(context: &Context, object: &EntitySignals, frames: Range<usize>) -> Vec<(usize, usize)> {
    let rest_speed = context.rest_speed(object.noise_m);
    let still = |k: usize| {
        context
            .speed(object, k)
            .is_some_and(|speed| speed <= rest_speed)
    };
    let start = frames.start;
    runs_where(frames.len(), |i| still(start + i), context.timing.dwell)
        .into_iter()
        .map(|(from, to)| (start + from, start + to))
        .collect()
}

/// The hand's pose in the object's frame over a grasp. `object_in_hand` is the object's
/// position in the hand's frame (the median over the grasp); the rotation is the mean of the
/// relative rotation over the frames where both are known: a single markerless sample is off
/// by several degrees, and the grasp is rigid, so the mean is the better estimate.
fn relative_pose_over(
    frames: Range<usize>,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interactions::AnalysisParams;
    use crate::interactions::fixtures::{Demo, at, between};
    use duet_ir::{Role, UnityId};

    fn candidate(object: u32, start: usize, end: usize, peak_mi: f64) -> Candidate {
        Candidate {
            side: Side::Right,
            object: EntityId(object),
            start,
            end,
            bounds: (start, end),
            peak_mi,
        }
    }

    #[test]
    fn each_frame_goes_to_the_candidate_with_the_most_information() {
        let weak = candidate(1, 0, 60, 1.5);
        let strong = candidate(2, 40, 100, 4.0);
        let mut unities = Vec::new();
        let assigned = assign_per_frame(&[&weak, &strong], &[], 120, &mut unities);
        let cup = Some(Node::Object(EntityId(1)));
        let jug = Some(Node::Object(EntityId(2)));
        assert!(assigned[..40].iter().all(|node| *node == cup));
        // Where both could be held, the stronger evidence wins.
        assert!(assigned[40..100].iter().all(|node| *node == jug));
        assert!(assigned[100..].iter().all(Option::is_none));
        assert!(unities.is_empty());
        // On a tie, the lower id.
        let tied = candidate(3, 40, 100, 4.0);
        let assigned = assign_per_frame(&[&tied, &strong], &[], 120, &mut unities);
        assert_eq!(assigned[50], jug);
    }

    #[test]
    fn a_held_object_attached_to_another_makes_the_hand_hold_their_unity() {
        let tray = candidate(1, 0, 100, 3.0);
        let attachments = [Attachment {
            a: EntityId(1),
            b: EntityId(2),
            start: 30,
            end: 80,
            peak_mi: 2.5,
        }];
        let mut unities = Vec::new();
        let assigned = assign_per_frame(&[&tray], &attachments, 100, &mut unities);
        assert_eq!(assigned[10], Some(Node::Object(EntityId(1))));
        assert_eq!(assigned[50], Some(Node::Unity(UnityId(0))));
        assert_eq!(assigned[90], Some(Node::Object(EntityId(1))));
        assert_eq!(unities.len(), 1);
        assert_eq!(unities[0].members, vec![EntityId(1), EntityId(2)]);
        assert_eq!(unities[0].co_information_bits, 2.5);
    }

    #[test]
    fn a_grasp_reports_the_hand_pose_its_evidence_and_its_holds() {
        // The hand holds a cup 5 cm above its centre from 0 to 4 s; the cup rests until 1.5 s,
        // moves 0.5 m until 2.5 s, and rests again.
        let cup = |t: f64| between(t, (1.5, at(0.0, 0.0, 1.0)), (2.5, at(0.5, 0.0, 1.0)));
        let demo = Demo::new(100.0, 4.0)
            .body("hand", Role::RightHand, move |t| {
                cup(t) + at(0.0, 0.0, 0.05)
            })
            .body("cup", Role::Object, cup);
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let grasp = demo.right_grasp("hand", "cup", 0..400);
        let candidates = [
            candidate(1, 0, 400, 3.5),
            // Another object's evidence, and the other hand's, are not this grasp's.
            candidate(2, 0, 400, 9.0),
            Candidate {
                side: Side::Left,
                ..candidate(1, 0, 400, 8.0)
            },
        ];
        let interaction = interaction(&context, &grasp, &candidates);
        assert_eq!((interaction.start, interaction.end), (0, 400));
        assert_eq!(interaction.mi_bits, Some(3.5));
        // The hand is 5 cm above the cup, in the cup's frame.
        let offset = interaction.relative_pose.translation.vector;
        assert!((offset - at(0.0, 0.0, 0.05)).norm() < 1e-9, "{offset}");
        // Held still before and after the carry. Speeds span ±12 frames: the carry (0.5 m/s)
        // shows 12 frames before it starts and passes the rest speed (0.05 m/s) 2.4 frames later.
        assert_eq!(interaction.holds, vec![(0, 141), (260, 400)]);
    }
}
