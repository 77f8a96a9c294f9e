//! Grasp retargeting: each human grasp becomes a grasp of the Franka Hand that the arm it was
//! allocated to can hold through the whole episode (grasp … release).
//!
//! A grasp episode's gripper poses are the demonstrator's hand poses at its key frames (the
//! grasp, every move, placement, hold and pattern of that hand, the last frame before the
//! release): the plan brings the gripper exactly there. A human wrist turns where a Panda's
//! cannot: the hand on a spoon handle tilted into a cup points back at the robot's own base.
//! A parallel-jaw grasp keeps its two contacts when the gripper swings about the line through
//! its finger pads (the TCP's y axis, the hand frame's y under the runtime's default
//! `tcp_in_hand`); so when a key pose is outside the arm's joint limits, the grasp swings by
//! the smallest angle, in steps of `swing_step_deg` up to `max_swing_deg` either way, that
//! puts every key pose of the episode within them (inverse kinematics of the runtime's Panda
//! model, the same the simulator and the real arms use). The episode's approach θ (the hand
//! in the object's frame) turns with it, so every later offset of the plan, which lowering
//! derives from θ, agrees. An episode no swing makes reachable keeps its grasp and gets a
//! warning.
//!
//! Two hands also come closer than two arms can (over a cup being poured into, the bottle
//! arm's wrist would pass through the cup arm's flange). Where two episodes of different arms
//! share key frames, the arms' link centre lines there must keep `clearance_m` apart; where
//! they do not, every pair of feasible swings is tried, smallest first, and the first that
//! clears, or else the one that comes closest, is kept (with a warning when that is closer
//! than the runtime's stop).

use duet_ir::{
    Action, Arm, Code, Coordination, Diagnostic, Pose, Robots, SampledRecording, SceneGraphs,
};
use duet_stdlib::runtime::Config;
use duet_stdlib::runtime::panda;
use duet_stdlib::runtime::safety::arm_distance;
use nalgebra::{UnitQuaternion, Vector3};

duet_stdlib::declare_parameters! {
    /// Parameters of grasp retargeting, in degrees.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct GraspParams {
        /// The largest swing of a grasp about its finger-pad line either way (°). A parallel
        /// gripper's palm swings around the part it holds: beyond 60° it would meet a part held
        /// near its end or the table under it.
        pub max_swing_deg: f64 = 60.0, unit "deg";
        /// The steps the swing is tried in (°).
        pub swing_step_deg: f64 = 15.0, unit "deg";
        /// Where two arms hold at the same time, their links' centre lines should stay this far
        /// apart (m): the Panda's links are about 0.06 m thick, so 0.12 m leaves about as much
        /// air between them; the runtime stops at 0.05 m, and its inverse kinematics, seeded from
        /// where the arm is, can end in another elbow configuration than the compiler's, seeded
        /// from the ready pose.
        pub clearance_m: f64 = 0.12, unit "m";
    }
}

/// The swings tried, smallest first: 0, +step, −step, +2 step, … up to ±max.
fn swings(params: &GraspParams) -> Vec<f64> {
    let mut out = vec![0.0];
    if !(params.swing_step_deg > 0.0 && params.max_swing_deg > 0.0) {
        return out;
    }
    let steps = (params.max_swing_deg / params.swing_step_deg).floor() as usize;
    for k in 1..=steps.min(36) {
        let angle = (k as f64 * params.swing_step_deg).to_radians();
        out.push(angle);
        out.push(-angle);
    }
    out
}

/// The swing about the hand frame's y axis (the finger-pad line), as a pose.
fn swing(angle: f64) -> Pose {
    Pose::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), angle),
    )
}

/// One grasp episode of one arm.
struct Episode {
    /// Index of its approach (`Move` without a target) among the primitives.
    approach: usize,
    hand: duet_ir::Side,
    arm: Arm,
    /// Its key frames, in order, and the hand's poses there.
    frames: Vec<usize>,
    poses: Vec<Pose>,
}

/// The arm's configuration that puts its TCP at `hand × turn` (world frame; `turn` is the
/// swing and the runtime's `tcp_in_hand`), by the runtime's inverse kinematics from the ready
/// pose.
fn configuration(
    robots: &Robots,
    runtime: &Config,
    arm: Arm,
    hand: &Pose,
    turn: &Pose,
) -> Option<panda::Joints> {
    let target = robots.bases[arm as usize].inverse() * hand * turn;
    panda::solve(&target, &panda::HOME, &runtime.limits, &runtime.ik).ok()
}

/// The arm's skeleton at `q`, in the world frame.
fn skeleton(robots: &Robots, arm: Arm, q: &panda::Joints) -> [Vector3<f64>; 8] {
    let base = robots.bases[arm as usize];
    panda::chain(q)
        .link_points()
        .map(|point| base.transform_point(&point.into()).coords)
}

/// Retargets the grasps of `coordination`'s primitives (arms allocated) for `robots`, with
/// the runtime's configuration (its TCP in the hand frame, limits, inverse kinematics and the
/// distance at which it stops the arms). Returns a warning for every episode that no swing
/// brings within the joint limits, and for every pair of episodes that no swings keep from
/// coming closer than the runtime allows.
pub fn retarget_grasps(
    coordination: &mut Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
    robots: &Robots,
    runtime: &Config,
    params: &GraspParams,
) -> Vec<Diagnostic> {
    let candidates = swings(params);
    let episodes = episodes(coordination, scene, sampled);
    let mut warnings = Vec::new();
    // The smallest swing is enough unless the other arm is in the way, which only the pairs
    // below can tell: they ask for every swing then.
    let mut feasible: Vec<Vec<Held>> = Vec::with_capacity(episodes.len());
    for episode in &episodes {
        let options: Vec<Held> = candidates
            .iter()
            .find_map(|&angle| held(episode, robots, runtime, angle))
            .into_iter()
            .collect();
        if options.is_empty() {
            let approach = &coordination.primitives[episode.approach];
            warnings.push(Diagnostic::warning(Code::GraspOutsideLimits, format!(
                "the grasp of {} by the {} hand at t = {:.2} s is beyond {}'s joint limits at some pose of its episode, at every swing up to ±{}°",
                scene.node_name(approach.object, sampled),
                episode.hand.as_str(),
                sampled.clock.time(approach.frame),
                episode.arm.as_str(),
                params.max_swing_deg
            )));
        }
        feasible.push(options);
    }
    let mut chosen: Vec<Option<usize>> = feasible
        .iter()
        .map(|options| (!options.is_empty()).then_some(0))
        .collect();
    // Two episodes of different arms that share key frames must not bring the arms closer
    // than the clearance there: where they do, every feasible pair of swings is tried, the
    // first that clears (smallest swings first) or else the one that comes closest wins.
    for a in 0..episodes.len() {
        for b in a + 1..episodes.len() {
            let (x, y) = (&episodes[a], &episodes[b]);
            if x.arm == y.arm {
                continue;
            }
            let shared = shared_frames(x, y);
            if shared.is_empty() {
                continue;
            }
            let (Some(was_a), Some(was_b)) = (chosen[a], chosen[b]) else {
                continue;
            };
            // The closest the arms come over the shared frames, and the frame.
            let clearance = |ia: usize, ib: usize, feasible: &[Vec<Held>]| {
                shared
                    .iter()
                    .map(|&(ka, kb)| {
                        let qa = &feasible[a][ia].1[ka];
                        let qb = &feasible[b][ib].1[kb];
                        let distance = arm_distance(
                            &skeleton(robots, x.arm, qa),
                            &skeleton(robots, y.arm, qb),
                        );
                        (distance, x.frames[ka])
                    })
                    .fold((f64::INFINITY, 0), |best, next| {
                        if next.0 < best.0 { next } else { best }
                    })
            };
            let current = clearance(was_a, was_b, &feasible);
            if current.0 >= params.clearance_m {
                continue;
            }
            // Every swing of both is needed now (the same list, in the same order, when an
            // earlier pair asked for it already).
            for index in [a, b] {
                feasible[index] = all_feasible(&episodes[index], robots, runtime, &candidates);
            }
            let mut best = (current, was_a, was_b);
            'search: for ia in 0..feasible[a].len() {
                for ib in 0..feasible[b].len() {
                    let found = clearance(ia, ib, &feasible);
                    if found.0 > best.0.0 {
                        best = (found, ia, ib);
                    }
                    if found.0 >= params.clearance_m {
                        break 'search;
                    }
                }
            }
            chosen[a] = Some(best.1);
            chosen[b] = Some(best.2);
            // Short of the clearance but clear of the runtime's stop is tight, not wrong.
            let ((distance, frame), _, _) = best;
            if distance < runtime.min_arm_distance_m {
                let grasp = |episode: &Episode| {
                    let approach = &coordination.primitives[episode.approach];
                    format!(
                        "the {} hand's grasp of {}",
                        episode.hand.as_str(),
                        scene.node_name(approach.object, sampled)
                    )
                };
                warnings.push(Diagnostic::warning(Code::ArmsTooClose, format!(
                    "at t = {:.2} s the arms come {:.3} m close (the runtime stops them at {} m) with {} and {}, at every swing up to ±{}°",
                    sampled.clock.time(frame),
                    distance,
                    runtime.min_arm_distance_m,
                    grasp(x),
                    grasp(y),
                    params.max_swing_deg
                )));
            }
        }
    }
    for (index, episode) in episodes.iter().enumerate() {
        if let Some(option) = chosen[index] {
            let angle = feasible[index][option].0;
            if angle != 0.0 {
                coordination.primitives[episode.approach].pose *= swing(angle);
            }
        }
    }
    warnings
}

/// A swing that keeps an episode within the joint limits, with the configurations at its key
/// poses.
type Held = (f64, Vec<panda::Joints>);

/// The episode held with the grasp swung by `angle`, if every key pose is within the joint
/// limits.
fn held(episode: &Episode, robots: &Robots, runtime: &Config, angle: f64) -> Option<Held> {
    let turn = swing(angle) * runtime.tcp_in_hand;
    let configurations: Option<Vec<panda::Joints>> = episode
        .poses
        .iter()
        .map(|pose| configuration(robots, runtime, episode.arm, pose, &turn))
        .collect();
    configurations.map(|configurations| (angle, configurations))
}

/// Every swing that keeps an episode within the joint limits, smallest first.
fn all_feasible(
    episode: &Episode,
    robots: &Robots,
    runtime: &Config,
    candidates: &[f64],
) -> Vec<Held> {
    candidates
        .iter()
        .filter_map(|&angle| held(episode, robots, runtime, angle))
        .collect()
}

/// The key frames at which both episodes hold (each one's key frames within the other's
/// span), as pairs of indices into their poses: the nearest key frame of each.
fn shared_frames(x: &Episode, y: &Episode) -> Vec<(usize, usize)> {
    let span = |e: &Episode| (e.frames[0], *e.frames.last().unwrap_or(&e.frames[0]));
    let ((x0, x1), (y0, y1)) = (span(x), span(y));
    let (from, to) = (x0.max(y0), x1.min(y1));
    if from > to {
        return Vec::new();
    }
    let nearest = |e: &Episode, frame: usize| {
        (0..e.frames.len())
            .min_by_key(|&i| e.frames[i].abs_diff(frame))
            .unwrap_or(0)
    };
    let mut pairs: Vec<(usize, usize)> = x
        .frames
        .iter()
        .chain(&y.frames)
        .filter(|&&frame| frame >= from && frame <= to)
        .map(|&frame| (nearest(x, frame), nearest(y, frame)))
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

/// The grasp episodes of the primitives: each approach with its hand's primitives up to the
/// hand's next release or approach.
fn episodes(
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Episode> {
    let primitives = &coordination.primitives;
    let mut out = Vec::new();
    for (start, approach) in primitives.iter().enumerate() {
        if approach.action != Action::Move || approach.target.is_some() {
            continue;
        }
        let hand = approach.hand;
        let arm = approach.arm.unwrap_or(if hand == duet_ir::Side::Right {
            Arm::X
        } else {
            Arm::Y
        });
        let Some(hand_id) = scene.hand(hand) else {
            continue;
        };
        let track = &sampled.tracks[hand_id.index()];
        let mut frames = vec![approach.frame];
        for later in &primitives[start + 1..] {
            if later.hand != hand {
                continue;
            }
            if later.action == Action::Release {
                frames.push(later.frame.saturating_sub(1));
                break;
            }
            if later.action == Action::Move && later.target.is_none() {
                break;
            }
            frames.push(later.frame);
        }
        frames.sort_unstable();
        frames.dedup();
        let (frames, poses): (Vec<usize>, Vec<Pose>) = frames
            .into_iter()
            .filter_map(|frame| track.pose(frame).map(|pose| (frame, *pose)))
            .unzip();
        if poses.is_empty() {
            continue;
        }
        out.push(Episode {
            approach: start,
            hand,
            arm,
            frames,
            poses,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn swings_are_tried_smallest_first_both_ways() {
        let tried: Vec<i64> = swings(&GraspParams::default())
            .iter()
            .map(|angle| angle.to_degrees().round() as i64)
            .collect();
        assert_eq!(tried, [0, 15, -15, 30, -30, 45, -45, 60, -60]);
        let none = GraspParams {
            max_swing_deg: 0.0,
            ..GraspParams::default()
        };
        assert_eq!(swings(&none), [0.0]);
    }
}
