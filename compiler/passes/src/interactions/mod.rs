//! Interaction detection: from a [`SampledRecording`] to the per-frame scene graphs of each
//! hand ([`SceneGraphs`]), the paper's section II-A.
//!
//! For every hand h and object o close enough to interact:
//!
//! 1. **Motion coupling** (`evidence.rs`). Over a window centred on each frame, the mutual
//!    information between the hand's and the object's positions under the additive model
//!    X_o = X_h + N: I = H(X_o) − H(X_o − X_h), Gaussian entropies with a noise floor. It is
//!    high only when the object moves *and* keeps its place in the hand's frame; a still
//!    object, or one moved by the other hand, gives none
//!    ([`window::additive_mutual_information`]).
//! 2. **Seeds** (`seeds.rs`). Coupling above the threshold for `confirm_s` seeds a grasp. So
//!    does a reach that ends resting at an object for `dwell_s` (a hand that holds a cup still
//!    for the other hand to stir in it never moves it).
//! 3. **Extent** (`extent.rs`). A seed grows backwards and forwards while the object keeps its
//!    place in the hand's frame (within `hold_tolerance_m`), across occlusions up to
//!    `max_occlusion_s`: the grasp starts when the hand arrives, before the lift, and ends when
//!    the hand leaves.
//! 4. **Unities** (`unity.rs`). Objects one hand moves at once that also keep their places
//!    relative to each other are one unity (their co-information with the hand is positive).
//! 5. **Grasps** (`hand_object.rs`). Each frame's hand manipulates the candidate with the most
//!    evidence, or its unity; within a grasp, stretches where the object is at rest are holds.
//! 6. **Support** (`support.rs`). At every frame an object is supported, held or falling: an
//!    object off every height it rests at, with a hand near, is held by it even when nothing
//!    moves and the object turns in the fingers; a hand drops out of a hold only by moving
//!    away. The stretches in the air that no hand holds are the analysis's own check.
//! 7. **Rest** (`rest.rs`). A manipulated object rests on a background object from the frame
//!    after which the distance between their centres stays steady (its entropy drops) for
//!    `rest_window_s`, within `object_object_distance_m`. An object carried past another is
//!    not steady.
//!
//! Every stage reads one `Context` (`context.rs`): the clock, the parameters in seconds and in
//! frames, the hands and objects, and every entity's [`signals`]. `runs.rs` turns per-frame
//! verdicts into intervals; `fixtures.rs` builds the small recordings the unit tests use.

mod context;
mod evidence;
mod extent;
#[cfg(test)]
mod fixtures;
mod hand_object;
mod params;
mod rest;
mod runs;
mod seeds;
pub mod signals;
mod support;
mod unity;
pub mod window;

use duet_ir::{Node, SampledRecording, SceneGraphs, Side, Unity};

use context::Context;
use hand_object::Grasp;
pub use params::AnalysisParams;

/// Finds the interactions of both hands and builds their scene graphs.
pub fn detect_interactions(sampled: &SampledRecording, params: &AnalysisParams) -> SceneGraphs {
    let context = Context::new(sampled, params);
    let (candidates, series) = seeds::candidates(&context);
    let attachments = unity::unity_attachments(&context, &candidates);
    let mut unities: Vec<Unity> = Vec::new();
    let mut assigned: [Vec<Option<Node>>; 2] = [Vec::new(), Vec::new()];
    for side in Side::BOTH {
        if context.hand(side).is_some() {
            let mine = seeds::grasps_of(&context, side, &candidates);
            assigned[side as usize] =
                hand_object::assign_per_frame(&mine, &attachments, context.frames, &mut unities);
        } else {
            assigned[side as usize] = vec![None; context.frames];
        }
    }
    // Computed once: which objects are in the air, frame by frame ([`support::in_the_air`]).
    let air = support::in_the_air(&context);
    support::hold_in_the_air(&context, &air, &mut assigned, &unities);
    let mut interactions = Vec::new();
    for side in Side::BOTH {
        let Some(hand) = context.hand(side) else {
            continue;
        };
        support::bridge_dropouts(&context, side, &mut assigned[side as usize], &unities);
        for (node, start, end) in runs::runs_of(&assigned[side as usize]) {
            if end - start < context.timing.min_interaction {
                continue;
            }
            let grasp = Grasp {
                side,
                hand,
                node,
                members: unity::members_of(node, &unities),
                frames: start..end,
            };
            interactions.push(hand_object::interaction(&context, &grasp, &candidates));
            interactions.extend(rest::rests_on(&context, &grasp));
        }
    }
    interactions.sort_by(|a, b| a.start.cmp(&b.start).then(a.kind.cmp(&b.kind)));
    let runs = SceneGraphs::build_runs(context.frames, &interactions);
    let airborne = support::airborne(&context, &air, &interactions, &unities);
    SceneGraphs {
        rate_hz: context.rate,
        frames: context.frames,
        hands: context.hands,
        unities,
        interactions,
        runs,
        series,
        airborne,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use duet_ir::{EntityId, InteractionKind, Node, Role, UnityId};
    use fixtures::{Demo, at, between, noise};

    /// (kind, start, end) of every interaction, in order.
    fn summary(demo: &Demo) -> Vec<(InteractionKind, usize, usize)> {
        detect_interactions(&demo.sampled(), &AnalysisParams::default())
            .interactions
            .iter()
            .map(|interaction| (interaction.kind, interaction.start, interaction.end))
            .collect()
    }

    /// The right hand comes in at 0.4 m/s and arrives 5 cm above the cup at 1 s; from 2 s
    /// to 3 s they move together from plate A to plate B; the hand leaves at 3.5 s.
    fn pick_and_place() -> Demo {
        let cup = |t: f64| between(t, (2.0, at(0.0, 0.0, 0.85)), (3.0, at(0.4, 0.0, 0.85)));
        let grip = at(0.0, 0.0, 0.05);
        Demo::new(100.0, 4.5)
            .body("hand", Role::RightHand, move |t| {
                let path = if t < 1.0 {
                    cup(1.0) + grip + at(0.0, 0.4 * (1.0 - t), 0.0)
                } else if t < 3.5 {
                    cup(t) + grip
                } else {
                    cup(3.5) + grip + at(0.0, 0.4 * (t - 3.5), 0.0)
                };
                path + noise(1, t, 0.001)
            })
            .body("cup", Role::Object, move |t| cup(t) + noise(2, t, 0.001))
            .body("plate A", Role::Object, |t| {
                at(0.0, 0.0, 0.8) + noise(3, t, 0.001)
            })
            .body("plate B", Role::Object, |t| {
                at(0.4, 0.0, 0.8) + noise(4, t, 0.001)
            })
    }

    #[test]
    fn a_pick_and_place_is_one_grasp_lifted_from_one_support_and_placed_on_another() {
        let demo = pick_and_place();
        let found = summary(&demo);
        let grasp = InteractionKind::HandObject {
            hand: Side::Right,
            object: Node::Object(demo.id("cup")),
        };
        let rest_on = |background: &str| InteractionKind::ObjectObject {
            hand: Side::Right,
            object: Node::Object(demo.id("cup")),
            background: demo.id(background),
        };
        assert_eq!(found.len(), 3, "{found:?}");
        // The grasp: from the hand's arrival (1 s) to its leaving (3.5 s).
        assert_eq!(found[0].0, grasp);
        assert!((92..=100).contains(&found[0].1), "{:?}", found[0]);
        assert!((350..=358).contains(&found[0].2), "{:?}", found[0]);
        // On plate A from the grasp's start; on plate B until the release.
        assert_eq!((found[1].0, found[1].1), (rest_on("plate A"), found[0].1));
        assert!(found[1].2 < 200, "{:?}", found[1]);
        assert_eq!((found[2].0, found[2].2), (rest_on("plate B"), found[0].2));
        assert!((280..=302).contains(&found[2].1), "{:?}", found[2]);
    }

    #[test]
    fn the_graphs_carry_the_pairs_evidence_and_the_hands() {
        let demo = pick_and_place();
        let graphs = detect_interactions(&demo.sampled(), &AnalysisParams::default());
        assert_eq!(graphs.hands, [Some(demo.id("hand")), None]);
        assert_eq!((graphs.frames, graphs.rate_hz), (450, 100.0));
        // Every object comes within reach of the hand at some point.
        let pairs: Vec<EntityId> = graphs.series.iter().map(|pair| pair.object).collect();
        assert_eq!(
            pairs,
            vec![demo.id("cup"), demo.id("plate A"), demo.id("plate B")]
        );
        let peak = graphs.interactions[0].mi_bits.unwrap_or(0.0);
        assert!(peak > 2.0, "{peak}");
    }

    #[test]
    fn noise_alone_makes_no_interaction() {
        // Both hands rest near objects the whole time; only sensor noise moves anything.
        let demo = Demo::new(100.0, 4.0)
            .body("right", Role::RightHand, |t| {
                at(0.0, 0.0, 0.9) + noise(1, t, 0.003)
            })
            .body("left", Role::LeftHand, |t| {
                at(0.3, 0.0, 0.9) + noise(2, t, 0.003)
            })
            .body("cup", Role::Object, |t| {
                at(0.0, 0.0, 0.85) + noise(3, t, 0.003)
            })
            .body("plate", Role::Object, |t| {
                at(0.3, 0.0, 0.8) + noise(4, t, 0.003)
            });
        assert_eq!(summary(&demo), Vec::new());
    }

    #[test]
    fn a_tray_carried_with_a_jug_on_it_is_one_unity() {
        // The hand holds the tray's edge from 0.5 s to 3.5 s and carries it 0.4 m in a second;
        // the jug stands on the tray; a glass stays behind.
        let tray = |t: f64| between(t, (1.5, at(0.0, 0.0, 0.8)), (2.5, at(0.4, 0.0, 0.8)));
        let demo = Demo::new(100.0, 4.0)
            .body("hand", Role::RightHand, move |t| {
                let edge = at(0.0, 0.2, 0.02);
                if t < 0.5 {
                    tray(0.5) + edge + at(0.0, 0.8 * (0.5 - t), 0.0)
                } else if t < 3.5 {
                    tray(t) + edge
                } else {
                    tray(3.5) + edge + at(0.0, 0.8 * (t - 3.5), 0.0)
                }
            })
            .body("tray", Role::Object, tray)
            .body("jug", Role::Object, move |t| tray(t) + at(0.1, 0.0, 0.08))
            .body("glass", Role::Object, |_| at(-0.1, 0.0, 0.85));
        let graphs = detect_interactions(&demo.sampled(), &AnalysisParams::default());
        assert_eq!(graphs.unities.len(), 1, "{:?}", graphs.unities);
        assert_eq!(
            graphs.unities[0].members,
            vec![demo.id("tray"), demo.id("jug")]
        );
        assert!(graphs.unities[0].co_information_bits > 2.0);
        let held: Vec<(Node, usize, usize)> = graphs
            .interactions
            .iter()
            .filter_map(|interaction| match interaction.kind {
                InteractionKind::HandObject { object, .. } => {
                    Some((object, interaction.start, interaction.end))
                }
                InteractionKind::ObjectObject { .. } => None,
            })
            .collect();
        // The hand holds the unity over the whole grasp, not the tray alone.
        assert_eq!(held.len(), 1, "{held:?}");
        assert_eq!(held[0].0, Node::Unity(UnityId(0)));
        assert!((46..=50).contains(&held[0].1), "{held:?}");
        assert!((350..=354).contains(&held[0].2), "{held:?}");
    }

    #[test]
    fn an_object_moved_by_the_other_hand_is_not_held_by_this_one() {
        // The left hand carries the cup past the resting right hand.
        let cup = |t: f64| between(t, (1.0, at(-0.2, 0.0, 0.9)), (3.0, at(0.2, 0.0, 0.9)));
        let demo = Demo::new(100.0, 4.0)
            .body("right", Role::RightHand, |_| at(0.0, 0.1, 0.9))
            .body("left", Role::LeftHand, move |t| {
                cup(t) + at(0.0, -0.05, 0.0)
            })
            .body("cup", Role::Object, cup);
        let hands: Vec<Side> = summary(&demo)
            .iter()
            .map(|(kind, _, _)| match *kind {
                InteractionKind::HandObject { hand, .. }
                | InteractionKind::ObjectObject { hand, .. } => hand,
            })
            .collect();
        assert_eq!(hands, vec![Side::Left]);
    }
}
