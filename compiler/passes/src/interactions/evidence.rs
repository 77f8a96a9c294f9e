//! The evidence that one body moves another: a body that keeps its place in the other's frame
//! while it moves shares information with it. One estimator serves grasps (an object in a
//! hand's frame) and unities (an object in another object's frame).
//!
//! Under the additive model X_moved = X_reference + N the mutual information is
//! I = H(X_moved) − H(X_moved − X_reference), Gaussian entropies over a window centred on each
//! frame with a noise floor ([`additive_mutual_information`]). It is high only when the body
//! moves *and* keeps its place; a still body, or one moved by something else, gives none.

use nalgebra::Vector3;

use super::context::Context;
use super::signals::{EntitySignals, noise_estimate, running_median};
use super::window::{PrefixMoments, additive_mutual_information};

/// How one body (`moved`) moves with another (`reference`).
pub(super) struct Coupling {
    /// The moved body's position in the reference's frame after the running median; `None`
    /// where the two are not evaluated (too far apart, or unobserved).
    pub relative: Vec<Option<Vector3<f64>>>,
    /// How far the relative position may stray while the two are still coupled (m): the
    /// hold tolerance widened by the noise measured on the relative position.
    pub tolerance: f64,
    /// Per frame, the mutual information (bits) over the window centred on it; `None` where
    /// the two are not evaluated or the window holds too few samples.
    pub mi: Vec<Option<f64>>,
}

impl Coupling {
    /// The coupling of `moved` to `reference` from the raw relative position (the moved
    /// body's position in the reference's frame), `None` at every frame not to evaluate.
    ///
    /// The relative position mixes both positions' noise with the reference's rotation noise
    /// times the lever arm; it gets its own running median, and the noise floor and the
    /// tolerance widen with the noise measured on it, so one set of parameters serves mocap
    /// and markerless data alike.
    pub fn new(
        context: &Context,
        reference: &EntitySignals,
        moved: &EntitySignals,
        raw_relative: &[Option<Vector3<f64>>],
    ) -> Self {
        let params = context.params;
        let timing = &context.timing;
        let relative = running_median(raw_relative, timing.median | 1);
        let noise = context.filtered_noise(
            noise_estimate(raw_relative, &relative).max(reference.noise_m.hypot(moved.noise_m)),
        );
        let floor = params.noise_floor_m.max(noise);
        let tolerance = params.hold_tolerance_m + 3.0 * noise;
        // The moved body's own position, over the same frames as the relative position.
        let position: Vec<Option<Vector3<f64>>> = moved
            .position
            .iter()
            .zip(&relative)
            .map(|(p, r)| r.and(*p))
            .collect();
        let position_moments = PrefixMoments::new(position.iter().copied());
        let relative_moments = PrefixMoments::new(relative.iter().copied());
        let minimum = (timing.half_window as u32).max(3);
        let mi = (0..raw_relative.len())
            .map(|k| {
                raw_relative[k]?;
                let (from, to) = (
                    k.saturating_sub(timing.half_window),
                    k + timing.half_window + 1,
                );
                let p = position_moments.window(from, to);
                if p.count < minimum {
                    return None;
                }
                let r = relative_moments.window(from, to);
                Some(additive_mutual_information(
                    &p.covariance,
                    &r.covariance,
                    floor,
                ))
            })
            .collect();
        Coupling {
            relative,
            tolerance,
            mi,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interactions::AnalysisParams;
    use crate::interactions::fixtures::{Demo, at, noise};
    use crate::interactions::signals::relative_positions;
    use duet_ir::Role;

    /// The coupling of object 1 to hand 0 over every frame.
    fn coupling_of(demo: &Demo) -> Vec<Option<f64>> {
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let (hand, object) = (&context.signals[0], &context.signals[1]);
        Coupling::new(&context, hand, object, &relative_positions(hand, object)).mi
    }

    #[test]
    fn a_carried_object_is_coupled_while_it_moves() {
        // Hand and object 5 cm apart, moving 0.4 m along x between 1 s and 2 s.
        let carry = |t: f64| at(0.4 * (t - 1.0).clamp(0.0, 1.0), 0.0, 1.0);
        let demo = Demo::new(100.0, 3.0)
            .body("hand", Role::RightHand, move |t| {
                carry(t) + at(0.0, 0.0, 0.05)
            })
            .body("cup", Role::Object, carry);
        let mi = coupling_of(&demo);
        let during = mi[150].unwrap_or(0.0);
        assert!(during > 2.0, "{during}");
        // Before and after, both are still: no information however long they stay together.
        assert!(mi[50].unwrap_or(0.0) < 0.1, "{:?}", mi[50]);
        assert!(mi[270].unwrap_or(0.0) < 0.1, "{:?}", mi[270]);
    }

    #[test]
    fn an_object_the_hand_moves_past_is_not_coupled() {
        // The hand sweeps past a still cup: the cup's own position carries nothing.
        let demo = Demo::new(100.0, 3.0)
            .body("hand", Role::RightHand, |t| at(0.3 * t - 0.45, 0.0, 1.05))
            .body("cup", Role::Object, |_| at(0.0, 0.0, 1.0));
        let mi = coupling_of(&demo);
        assert!(mi.iter().flatten().all(|&bits| bits == 0.0), "{mi:?}");
    }

    #[test]
    fn sensor_noise_alone_makes_no_information() {
        // A hand resting at a cup, both with 3 mm of white noise: below the noise floor.
        let demo = Demo::new(100.0, 3.0)
            .body("hand", Role::RightHand, |t| {
                at(0.0, 0.0, 1.05) + noise(1, t, 0.003)
            })
            .body("cup", Role::Object, |t| {
                at(0.0, 0.0, 1.0) + noise(2, t, 0.003)
            });
        let mi = coupling_of(&demo);
        let peak = mi.iter().flatten().fold(0.0f64, |a, &b| a.max(b));
        assert!(peak < 0.5, "{peak}");
    }

    #[test]
    fn frames_not_evaluated_have_no_evidence() {
        let demo = Demo::new(100.0, 2.0)
            .body("hand", Role::RightHand, |_| at(0.0, 0.0, 1.05))
            .body("cup", Role::Object, |_| at(0.0, 0.0, 1.0));
        let sampled = demo.sampled();
        let params = AnalysisParams::default();
        let context = Context::new(&sampled, &params);
        let (hand, object) = (&context.signals[0], &context.signals[1]);
        let mut raw = relative_positions(hand, object);
        for slot in &mut raw[100..] {
            *slot = None;
        }
        let coupling = Coupling::new(&context, hand, object, &raw);
        assert!(coupling.mi[..100].iter().all(Option::is_some));
        assert!(coupling.mi[100..].iter().all(Option::is_none));
        assert!(coupling.relative[100..].iter().all(Option::is_none));
        // Without noise the tolerance is the parameter itself.
        assert!((coupling.tolerance - params.hold_tolerance_m).abs() < 1e-12);
    }
}
