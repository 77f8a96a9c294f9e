//! Where a coupling starts and ends. Evidence of coupling (a seed) says *that* two bodies move
//! together; the extent says *for how long* they keep their places: the grasp starts when the
//! hand arrives, before the lift, and ends when the hand leaves. The same growth bounds grasps
//! and attachments.

use nalgebra::Vector3;

use super::context::Timing;
use super::signals::median_of;

/// The interval a seed `start..end` stands for: grown from the seed's most typical frame (the
/// one closest to its median relative position) while the relative position stays within
/// `tolerance` of that median. A window centred on a frame sees motion up to half a window
/// away, so a seed overlaps the approach and the retreat; growing from its core does not.
/// `None` when the relative position is unknown over the whole seed.
pub(super) fn grow_from_seed(
    relative: &[Option<Vector3<f64>>],
    start: usize,
    end: usize,
    tolerance: f64,
    timing: &Timing,
) -> Option<(usize, usize)> {
    let reference = median_of(&relative[start..end])?;
    let core = (start..end)
        .filter_map(|k| relative[k].map(|r| (k, (r - reference).norm())))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(k, _)| k)?;
    Some(grow(
        relative,
        reference,
        core,
        core + 1,
        Growth {
            tolerance,
            max_gap: timing.max_occlusion,
            patience: timing.leave,
        },
    ))
}

/// How an extent grows.
#[derive(Debug, Clone, Copy)]
struct Growth {
    /// Largest distance from the reference of a consistent frame (m).
    tolerance: f64,
    /// Most unobserved frames in a row that growing bridges.
    max_gap: usize,
    /// Inconsistent frames in a row that stop growing.
    patience: usize,
}

/// Grows `start..end` both ways while the relative position stays within the tolerance of
/// `reference`.
fn grow(
    relative: &[Option<Vector3<f64>>],
    reference: Vector3<f64>,
    start: usize,
    end: usize,
    growth: Growth,
) -> (usize, usize) {
    let consistent = |k: usize| relative[k].map(|r| (r - reference).norm() <= growth.tolerance);
    // One frame beyond the tolerance is noise, not the hand leaving: growing stops after
    // `patience` inconsistent frames in a row (or a gap longer than `max_gap`), and the
    // interval ends at the last consistent frame.
    let walk = |frames: &mut dyn Iterator<Item = usize>, boundary: &mut usize| {
        let (mut gap, mut misses) = (0, 0);
        for k in frames {
            match consistent(k) {
                Some(true) => {
                    *boundary = k;
                    gap = 0;
                    misses = 0;
                }
                Some(false) => {
                    misses += 1;
                    if misses >= growth.patience {
                        break;
                    }
                }
                None => {
                    gap += 1;
                    if gap > growth.max_gap {
                        break;
                    }
                }
            }
        }
    };
    let mut from = start;
    walk(&mut (0..start).rev(), &mut from);
    let mut last = end.saturating_sub(1);
    walk(&mut (end..relative.len()), &mut last);
    (from, (last + 1).max(end))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GROWTH: Growth = Growth {
        tolerance: 0.02,
        max_gap: 3,
        patience: 2,
    };

    /// A relative position from a pattern: '.' at the reference, 'x' 5 cm off, ' ' unknown.
    fn relative(pattern: &str) -> Vec<Option<Vector3<f64>>> {
        pattern
            .chars()
            .map(|c| match c {
                '.' => Some(Vector3::zeros()),
                'x' => Some(Vector3::new(0.05, 0.0, 0.0)),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn an_extent_grows_until_the_relative_position_leaves_for_good() {
        //            0         1         2
        //            0123456789012345678901234
        let signal = relative("xxx.....x.....  ....xx.xxx");
        // From frame 10: one stray frame (8) and a short gap (14, 15) do not stop it; two
        // misses in a row (20, 21) do, the extent ending at the last consistent frame (19).
        assert_eq!(grow(&signal, Vector3::zeros(), 10, 11, GROWTH), (3, 20));
        // The same seen from frame 5 (both ways, one stray frame on the way).
        assert_eq!(grow(&signal, Vector3::zeros(), 5, 6, GROWTH), (3, 20));
    }

    #[test]
    fn a_long_occlusion_ends_the_extent() {
        let signal = relative("....     ....");
        assert_eq!(grow(&signal, Vector3::zeros(), 1, 2, GROWTH), (0, 4));
        assert_eq!(grow(&signal, Vector3::zeros(), 10, 11, GROWTH), (9, 13));
    }

    #[test]
    fn a_seed_grows_from_its_core_not_its_edges() {
        // A window centred on a frame sees motion half a window away: this seed overlaps the
        // approach (frames 0..4, far off), but the extent is only where the object keeps its
        // place.
        let mut signal: Vec<Option<Vector3<f64>>> = (0..4)
            .map(|k| Some(Vector3::new(0.2 - 0.05 * k as f64, 0.0, 0.0)))
            .collect();
        signal.extend(relative("..........xxxx"));
        let timing = crate::interactions::context::Timing::new(
            &crate::interactions::AnalysisParams::default(),
            20.0,
        );
        let grown = grow_from_seed(&signal, 0, 10, 0.02, &timing);
        assert_eq!(grown, Some((4, 14)));
        assert_eq!(grow_from_seed(&relative("   "), 0, 3, 0.02, &timing), None);
    }
}
