//! The object–object series of the report, which the IR does not store: the distance between a
//! manipulated object and each object it comes near, and the steadiness of that distance.
//!
//! They are computed the way the rest test of `duet_passes::interactions` sees them: from the
//! outlier-free (running-median) positions, over the forward window of `rest_window_s` from each
//! frame. Steadiness is the scatter σ of the distance about its least-squares line over that
//! window, shown as its Gaussian entropy h = log2(σ √(2πe)) bits (σ in metres), the paper's
//! "entropy of the object–object distance"; the test calls the distance steady when σ is below
//! `rest_distance_std_m` plus twice the filtered noise of the two objects.

use duet_ir::{EntityId, InteractionKind, Node, SampledRecording, SceneGraphs};
use duet_passes::AnalysisParams;
use duet_passes::interactions::signals::{EntitySignals, entity_signals};

/// σ below this (m) is shown as this: a perfectly still synthetic distance would be −∞ bits.
const SIGMA_FLOOR_M: f64 = 1e-4;

/// One object pair's series.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectPair {
    /// The manipulated object.
    pub object: EntityId,
    /// The other object.
    pub background: EntityId,
    /// Centre distance per frame (m); NaN where either is unobserved.
    pub distance_m: Vec<f32>,
    /// Entropy of the distance over the forward window per frame (bits); NaN where the window
    /// has too few observed frames.
    pub entropy_bits: Vec<f32>,
    /// σ below which the rest test calls the distance steady, for this pair (m).
    pub steady_std_m: f64,
}

/// The Gaussian entropy in bits of a distance with standard deviation `sigma` metres.
pub fn entropy_bits(sigma: f64) -> f64 {
    let sigma = sigma.max(SIGMA_FLOOR_M);
    (sigma * (2.0 * std::f64::consts::PI * std::f64::consts::E).sqrt()).log2()
}

/// The pairs worth plotting: every (member of a manipulated object or unity, other object)
/// that comes within `object_object_distance_m` during the grasp, or that the analysis found
/// resting; in entity order.
pub fn object_pairs(
    sampled: &SampledRecording,
    scene: &SceneGraphs,
    params: &AnalysisParams,
) -> Vec<ObjectPair> {
    let rate = sampled.clock.rate_hz;
    let median = AnalysisParams::frames(params.median_s, rate) | 1;
    let signals = entity_signals(sampled, median);
    let objects: Vec<EntityId> = (0..sampled.entities.len())
        .filter(|&index| sampled.entities[index].role == duet_ir::Role::Object)
        .map(|index| EntityId(index as u32))
        .collect();
    let mut wanted: Vec<(EntityId, EntityId)> = Vec::new();
    for interaction in &scene.interactions {
        match interaction.kind {
            InteractionKind::HandObject { object, .. } => {
                for member in members(object, scene) {
                    for &other in &objects {
                        if other == member || members(object, scene).contains(&other) {
                            continue;
                        }
                        let near = (interaction.start..interaction.end.min(sampled.clock.frames))
                            .any(|k| {
                                distance(&signals, member, other, k)
                                    .is_some_and(|d| d <= params.object_object_distance_m)
                            });
                        if near {
                            wanted.push((member, other));
                        }
                    }
                }
            }
            InteractionKind::ObjectObject {
                object, background, ..
            } => {
                if let Some(&member) = members(object, scene).first() {
                    wanted.push((member, background));
                }
            }
        }
    }
    wanted.sort();
    wanted.dedup();
    let window = AnalysisParams::frames(params.rest_window_s, rate);
    wanted
        .into_iter()
        .filter(|(a, b)| a.index() < signals.len() && b.index() < signals.len())
        .map(|(object, background)| {
            let distance_m: Vec<f32> = (0..sampled.clock.frames)
                .map(|k| distance(&signals, object, background, k).map_or(f32::NAN, |d| d as f32))
                .collect();
            let entropy = steadiness(&distance_m, window);
            let noise = 1.25
                * signals[object.index()]
                    .noise_m
                    .hypot(signals[background.index()].noise_m)
                / (median as f64).sqrt();
            ObjectPair {
                object,
                background,
                distance_m,
                entropy_bits: entropy,
                steady_std_m: params.rest_distance_std_m + 2.0 * noise,
            }
        })
        .collect()
}

/// The entities of an object or unity.
pub fn members(node: Node, scene: &SceneGraphs) -> Vec<EntityId> {
    match node {
        Node::Object(id) => vec![id],
        Node::Unity(unity) => scene
            .unities
            .get(unity.0 as usize)
            .map(|unity| unity.members.clone())
            .unwrap_or_default(),
        Node::Hand(_) => Vec::new(),
    }
}

fn distance(signals: &[EntitySignals], a: EntityId, b: EntityId, k: usize) -> Option<f64> {
    let pa = (*signals.get(a.index())?.position.get(k)?)?;
    let pb = (*signals.get(b.index())?.position.get(k)?)?;
    Some((pa - pb).norm())
}

/// Per frame, the entropy (bits) of the distance's scatter about its least-squares line over
/// the `window` frames from there on, by prefix sums (linear time).
fn steadiness(distance: &[f32], window: usize) -> Vec<f32> {
    let n = distance.len();
    // Prefix sums of count, t, t², d, d², t·d over observed frames.
    let mut prefix = vec![[0.0f64; 6]; n + 1];
    for (k, &d) in distance.iter().enumerate() {
        let mut row = prefix[k];
        if d.is_finite() {
            let (t, d) = (k as f64, f64::from(d));
            row[0] += 1.0;
            row[1] += t;
            row[2] += t * t;
            row[3] += d;
            row[4] += d * d;
            row[5] += t * d;
        }
        prefix[k + 1] = row;
    }
    (0..n)
        .map(|k| {
            let to = (k + window.max(1)).min(n);
            let sums: Vec<f64> = (0..6).map(|i| prefix[to][i] - prefix[k][i]).collect();
            let count = sums[0];
            if count < 3.0 || count * 2.0 < (to - k) as f64 {
                return f32::NAN;
            }
            let mean_t = sums[1] / count;
            let mean_d = sums[3] / count;
            let var_t = sums[2] / count - mean_t * mean_t;
            let var_d = (sums[4] / count - mean_d * mean_d).max(0.0);
            let cov = sums[5] / count - mean_t * mean_d;
            let slope = if var_t > 0.0 { cov / var_t } else { 0.0 };
            let scatter = (var_d - slope * slope * var_t).max(0.0).sqrt();
            entropy_bits(scatter) as f32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_steady_line_has_low_entropy_and_noise_raises_it() {
        let line: Vec<f32> = (0..100).map(|k| 0.1 + 0.001 * k as f32).collect();
        let steady = steadiness(&line, 20);
        assert!(steady[0] < entropy_bits(0.0002) as f32);
        let noisy: Vec<f32> = (0..100)
            .map(|k| 0.1 + if k % 2 == 0 { 0.02 } else { -0.02 })
            .collect();
        assert!(steadiness(&noisy, 20)[0] > entropy_bits(0.01) as f32);
        let gaps = vec![f32::NAN; 10];
        assert!(steadiness(&gaps, 5).iter().all(|v| v.is_nan()));
    }
}
