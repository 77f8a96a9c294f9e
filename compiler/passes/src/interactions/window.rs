//! Sliding-window statistics of 3-D signals in constant time per frame.
//!
//! Prefix sums of x and x xᵀ over the frames where a signal is valid give the mean and the
//! covariance of any window by two subtractions, so the cost per frame does not depend on the
//! window's length.

use nalgebra::{Matrix3, Vector3};

/// Prefix sums of a masked 3-D signal.
pub struct PrefixMoments {
    /// Reference subtracted from every value, for numerical range.
    origin: Vector3<f64>,
    count: Vec<u32>,
    sum: Vec<Vector3<f64>>,
    /// Upper triangle of Σ x xᵀ: xx, xy, xz, yy, yz, zz.
    squares: Vec<[f64; 6]>,
}

/// Mean and covariance of a window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moments {
    /// Valid frames in the window.
    pub count: u32,
    /// Mean (with the origin added back).
    pub mean: Vector3<f64>,
    /// Covariance (population).
    pub covariance: Matrix3<f64>,
}

impl PrefixMoments {
    /// Prefix sums of `values` where `valid`.
    pub fn new(values: impl ExactSizeIterator<Item = Option<Vector3<f64>>>) -> Self {
        let frames = values.len();
        let mut count = Vec::with_capacity(frames + 1);
        let mut sum = Vec::with_capacity(frames + 1);
        let mut squares = Vec::with_capacity(frames + 1);
        count.push(0);
        sum.push(Vector3::zeros());
        squares.push([0.0; 6]);
        let mut origin = None;
        let (mut n, mut s, mut q) = (0u32, Vector3::zeros(), [0.0f64; 6]);
        for value in values {
            if let Some(value) = value {
                let origin = *origin.get_or_insert(value);
                let x = value - origin;
                n += 1;
                s += x;
                q[0] += x.x * x.x;
                q[1] += x.x * x.y;
                q[2] += x.x * x.z;
                q[3] += x.y * x.y;
                q[4] += x.y * x.z;
                q[5] += x.z * x.z;
            }
            count.push(n);
            sum.push(s);
            squares.push(q);
        }
        PrefixMoments {
            origin: origin.unwrap_or_else(Vector3::zeros),
            count,
            sum,
            squares,
        }
    }

    /// Moments over frames `from..to` (clamped to the signal).
    pub fn window(&self, from: usize, to: usize) -> Moments {
        let last = self.count.len() - 1;
        let (from, to) = (from.min(last), to.min(last));
        let count = self.count[to] - self.count[from];
        if count == 0 {
            return Moments {
                count,
                mean: self.origin,
                covariance: Matrix3::zeros(),
            };
        }
        let n = f64::from(count);
        let mean = (self.sum[to] - self.sum[from]) / n;
        let q: [f64; 6] =
            std::array::from_fn(|i| (self.squares[to][i] - self.squares[from][i]) / n);
        let covariance = Matrix3::new(
            q[0] - mean.x * mean.x,
            q[1] - mean.x * mean.y,
            q[2] - mean.x * mean.z,
            q[1] - mean.x * mean.y,
            q[3] - mean.y * mean.y,
            q[4] - mean.y * mean.z,
            q[2] - mean.x * mean.z,
            q[4] - mean.y * mean.z,
            q[5] - mean.z * mean.z,
        );
        Moments {
            count,
            mean: mean + self.origin,
            covariance,
        }
    }
}

/// Differential entropy (bits) of a 3-D Gaussian with this covariance plus an isotropic noise
/// floor of standard deviation `floor`, relative to a cell of `floor`³: the number of
/// noise-sized cells the signal visits, in bits.
pub fn entropy_bits(covariance: &Matrix3<f64>, floor: f64) -> f64 {
    let regularised = covariance + Matrix3::identity() * (floor * floor);
    let determinant = regularised.determinant().max(f64::MIN_POSITIVE);
    0.5 * (determinant / floor.powi(6)).log2()
}

/// Mutual information (bits) between a hand's and an object's positions under the additive
/// model X_o = X_h + N: I = H(X_o) − H(X_o − X_h), from the object's covariance and the
/// covariance of its position relative to the hand, both with the noise floor. Clamped at 0.
pub fn additive_mutual_information(
    object: &Matrix3<f64>,
    relative: &Matrix3<f64>,
    floor: f64,
) -> f64 {
    (entropy_bits(object, floor) - entropy_bits(relative, floor)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_moments_match_direct_computation() {
        let values: Vec<Option<Vector3<f64>>> = (0..50)
            .map(|i| {
                if i % 7 == 3 {
                    None
                } else {
                    Some(Vector3::new(i as f64 * 0.01, (i as f64).sin(), 2.0))
                }
            })
            .collect();
        let prefix = PrefixMoments::new(values.iter().copied());
        let moments = prefix.window(10, 30);
        let window: Vec<Vector3<f64>> = values[10..30].iter().flatten().copied().collect();
        let mean = window.iter().sum::<Vector3<f64>>() / window.len() as f64;
        let covariance = window
            .iter()
            .map(|x| (x - mean) * (x - mean).transpose())
            .sum::<Matrix3<f64>>()
            / window.len() as f64;
        assert_eq!(moments.count as usize, window.len());
        assert!((moments.mean - mean).norm() < 1e-12);
        assert!((moments.covariance - covariance).norm() < 1e-12);
    }

    #[test]
    fn a_carried_object_shares_information_and_a_still_one_does_not() {
        let floor = 0.005;
        // The object moves 20 cm in a line (std ≈ 5.8 cm) and keeps its place in the hand.
        let moving = Matrix3::from_diagonal(&Vector3::new(0.058f64.powi(2), 0.0, 0.0));
        let still = Matrix3::zeros();
        let carried = additive_mutual_information(&moving, &still, floor);
        assert!(carried > 3.0, "{carried}");
        // A still object while the hand moves: the relative position varies as much as the hand.
        assert_eq!(additive_mutual_information(&still, &moving, floor), 0.0);
    }
}
