//! Rests and supports: what a manipulated object rests on during a grasp (a cup on its
//! plate before the lift, on the table's coaster after the placement).
//!
//! A manipulated object rests on a background object from the frame after which the distance
//! between their centres stays steady (its entropy drops) for `rest_window_s`, within
//! `object_object_distance_m`, with the object on or in the support rather than beside or
//! under it, and the support itself at rest. An object carried past another is not steady.

use duet_ir::{EntityId, Interaction, InteractionKind, Pose, mean_rotation};
use nalgebra::{Translation3, UnitQuaternion, Vector3};

use super::context::Context;
use super::hand_object::Grasp;
use super::runs::runs_of;
use super::signals::{EntitySignals, median_of};

/// The rests of a grasp's objects on the other objects: object–object interactions within
/// the grasp, each with the object's pose in its support's frame.
pub(super) fn rests_on(context: &Context, grasp: &Grasp) -> Vec<Interaction> {
    let support = supports(context, grasp);
    let start = grasp.frames.start;
    let mut out = Vec::new();
    for (background, from, to) in runs_of(&support) {
        // A placement right before the release is short inside the grasp; it still counts.
        let reaches_release = to == support.len();
        if to - from < context.timing.min_interaction && !reaches_release {
            continue;
        }
        let (first, last) = (start + from, start + to);
        let member = grasp.members[0];
        let (resting, under) = (context.signal(member), context.signal(background));
        let offsets: Vec<Option<Vector3<f64>>> = (first..last)
            .map(|frame| Some(resting.position[frame]? - under.position[frame]?))
            .collect();
        let offset = median_of(&offsets).unwrap_or_else(Vector3::zeros);
        // Both at rest and steady: the mean rotations over the rest (single markerless
        // samples are off by several degrees, which the offset's lever arm would amplify).
        let mean_over = |body: &EntitySignals| {
            mean_rotation((first..last).filter_map(|frame| body.rotation[frame]))
                .unwrap_or_else(UnitQuaternion::identity)
        };
        let background_rotation = mean_over(under);
        let member_rotation = mean_over(resting);
        let relative_pose = Pose::from_parts(
            Translation3::from(background_rotation.inverse_transform_vector(&offset)),
            background_rotation.inverse() * member_rotation,
        );
        out.push(Interaction {
            kind: InteractionKind::ObjectObject {
                hand: grasp.side,
                object: grasp.node,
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

/// Per frame of the grasp, the object its node rests on, if any; short lapses bridged.
fn supports(context: &Context, grasp: &Grasp) -> Vec<Option<EntityId>> {
    let members = &grasp.members;
    let mut support: Vec<Option<EntityId>> = vec![None; grasp.frames.len()];
    for (slot, k) in support.iter_mut().zip(grasp.frames.clone()) {
        // Only the nearest other object can be the support: while a cup descends onto its
        // plate, its distance to a far object barely changes, and that must not pass for rest.
        let mut nearest: Option<(f64, EntityId, EntityId)> = None;
        // A unity rests through its lowest member (the tray, not the jug standing on it).
        let base = members
            .iter()
            .copied()
            .filter_map(|member| context.signal(member).position[k].map(|p| (p, member)))
            .min_by(|a, b| a.0.z.total_cmp(&b.0.z));
        if let Some((position, member)) = base {
            for &background in &context.objects {
                if members.contains(&background) {
                    continue;
                }
                let Some(other) = context.signal(background).position[k] else {
                    continue;
                };
                let distance = (other - position).norm();
                if nearest.is_none_or(|(best, _, _)| distance < best) {
                    nearest = Some((distance, member, background));
                }
            }
        }
        *slot = nearest.and_then(|(_, member, background)| {
            let (resting, under) = (context.signal(member), context.signal(background));
            let noise = context.filtered_noise(resting.noise_m.hypot(under.noise_m));
            steady_distance(context, resting, under, k, noise).map(|_| background)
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
                    && k - from <= context.timing.max_occlusion
                {
                    for slot in &mut support[from..k] {
                        *slot = Some(background);
                    }
                }
            }
        }
    }
    support
}

/// The mean distance between two objects' centres over the `rest_window_s` frames from `k`
/// on, when it is within reach and steady (its standard deviation, i.e. its entropy, is low)
/// and the background `b` is at rest. `a` may move at a steady distance (a spoon stirring in
/// a cup). `noise` is the filtered noise of the distance (m).
fn steady_distance(
    context: &Context,
    a: &EntitySignals,
    b: &EntitySignals,
    k: usize,
    noise: f64,
) -> Option<f64> {
    let params = context.params;
    let length = context.timing.rest_window;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interactions::AnalysisParams;
    use crate::interactions::fixtures::{Demo, at, between, noise};
    use duet_ir::Role;

    /// The steady distance of the cup (entity 1) on the plate (entity 2) from frame `k`.
    fn steady(demo: &Demo, k: usize) -> Option<f64> {
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let (cup, plate) = (
            context.signal(demo.id("cup")),
            context.signal(demo.id("plate")),
        );
        let noise = context.filtered_noise(cup.noise_m.hypot(plate.noise_m));
        steady_distance(&context, cup, plate, k, noise)
    }

    fn demo(cup: impl Fn(f64) -> Vector3<f64> + 'static) -> Demo {
        Demo::new(100.0, 3.0)
            .body("hand", Role::RightHand, |_| at(0.0, 0.0, 1.2))
            .body("cup", Role::Object, cup)
            .body("plate", Role::Object, |_| at(0.0, 0.0, 0.8))
    }

    #[test]
    fn an_object_standing_on_another_rests_on_it() {
        let on = demo(|t| at(0.0, 0.0, 0.85) + noise(3, t, 0.002));
        let distance = steady(&on, 50);
        assert!(
            distance.is_some_and(|d| (d - 0.05).abs() < 0.005),
            "{distance:?}"
        );
    }

    #[test]
    fn an_object_beside_another_or_under_it_does_not_rest_on_it() {
        // 25 cm away on the table: the distance is steady, but the cup is not on the plate.
        assert_eq!(steady(&demo(|_| at(0.25, 0.0, 0.8)), 50), None);
        // 5 cm below it.
        assert_eq!(steady(&demo(|_| at(0.0, 0.0, 0.75)), 50), None);
    }

    #[test]
    fn an_object_carried_past_another_does_not_rest_on_it() {
        // The cup passes 5 cm over the plate at 0.2 m/s.
        let past = demo(|t| at(0.2 * t - 0.3, 0.0, 0.85));
        assert_eq!(steady(&past, 100), None);
    }

    #[test]
    fn an_object_on_a_support_that_moves_does_not_rest_on_it() {
        let demo = Demo::new(100.0, 3.0)
            .body("hand", Role::RightHand, |_| at(0.0, 0.0, 1.2))
            .body("cup", Role::Object, |t| at(0.1 * t, 0.0, 0.85))
            .body("plate", Role::Object, |t| at(0.1 * t, 0.0, 0.8));
        assert_eq!(steady(&demo, 50), None);
    }

    #[test]
    fn a_grasp_rests_on_the_support_it_is_lifted_from_and_the_one_it_is_placed_on() {
        // The hand holds the cup from 0 to 4 s; the cup stands on plate A until 1.5 s, is
        // carried 0.4 m until 2.5 s, and stands on plate B from then on.
        let cup = |t: f64| between(t, (1.5, at(0.0, 0.0, 0.85)), (2.5, at(0.4, 0.0, 0.85)));
        let demo = Demo::new(100.0, 4.0)
            .body("hand", Role::RightHand, move |t| {
                cup(t) + at(0.0, 0.0, 0.05)
            })
            .body("cup", Role::Object, cup)
            .body("plate A", Role::Object, |_| at(0.0, 0.0, 0.8))
            .body("plate B", Role::Object, |_| at(0.4, 0.0, 0.8));
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let grasp = demo.right_grasp("hand", "cup", 0..400);
        let rests = rests_on(&context, &grasp);
        let found: Vec<(EntityId, usize, usize)> = rests
            .iter()
            .map(|rest| match rest.kind {
                InteractionKind::ObjectObject { background, .. } => {
                    (background, rest.start, rest.end)
                }
                InteractionKind::HandObject { .. } => panic!("a rest is object–object"),
            })
            .collect();
        assert_eq!(found.len(), 2, "{found:?}");
        let (a, b) = (found[0], found[1]);
        assert_eq!((a.0, a.1), (demo.id("plate A"), 0));
        // The rest ends once the window (0.8 s ahead) sees the lift coming.
        assert!((70..=150).contains(&a.2), "{a:?}");
        // Plate B from once the cup is within a few centimetres of its place until the
        // window is too short to tell (three samples): the recording's last two frames.
        assert_eq!((b.0, b.2), (demo.id("plate B"), 398));
        assert!((230..=252).contains(&b.1), "{b:?}");
        // The cup stands 5 cm above plate B's centre.
        let offset = rests[1].relative_pose.translation.vector;
        assert!((offset - at(0.0, 0.0, 0.05)).norm() < 1e-9, "{offset}");
    }
}
