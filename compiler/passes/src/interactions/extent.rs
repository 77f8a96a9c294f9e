//! Where a coupling starts and ends. Evidence of coupling (a seed) says *that* two bodies move
//! together; the extent says *for how long* they keep their places: the grasp starts when the
//! hand arrives, before the lift, and ends when the hand leaves. The same growth bounds grasps
//! and attachments. The tolerance that bounds an extent is met before the hand arrives and
//! after it leaves, so each end is then fitted to the arrival or departure itself
//! ([`settle_ends`]).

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

/// The arrival laws that [`settle_time`] tries, as the distance still to go at a time before
/// arrival (in frames), relative to the approach's size.
#[derive(Debug, Clone, Copy)]
enum ArrivalLaw {
    /// A body that stops dead: the distance shrinks in proportion to the time left.
    Linear,
    /// A reach of this many frames that ends as human reaches do, with minimum jerk (Flash and
    /// Hogan): the distance left is 10u³ − 15u⁴ + 6u⁵ of the reach's, u the fraction of its
    /// time left. Near the end it shrinks with the cube of the time left, so the last
    /// centimetres take a good part of the reach's time.
    MinimumJerk(f64),
}

impl ArrivalLaw {
    fn distance_left(self, frames_left: f64) -> f64 {
        let before = frames_left.max(0.0);
        match self {
            ArrivalLaw::Linear => before,
            ArrivalLaw::MinimumJerk(frames) => {
                let u = (before / frames).min(1.0);
                u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
            }
        }
    }
}

/// The durations of the minimum-jerk reaches tried (s): the final approach of a human reach
/// into a grasp takes a few tenths of a second.
const REACH_DURATIONS_S: [f64; 6] = [0.2, 0.3, 0.4, 0.5, 0.6, 0.8];

/// How far out the approach is fitted, in tolerances from where the hand comes to rest.
const APPROACH_TOLERANCES: f64 = 3.0;

/// Sub-frame steps at which [`settle_time`] tries arrival times.
const STEPS_PER_FRAME: usize = 4;

/// When a relative position comes to rest: the time `t0` (in frames) that best fits
/// `r(x) = c + v · law(t0 − x)` to `samples` by least squares over the place `c`, the
/// approach `v` and the law ([`ArrivalLaw`]: a dead stop, or a minimum-jerk reach of any of
/// [`REACH_DURATIONS_S`] at `rate` frames per second), `t0` tried at every quarter frame from
/// `earliest` to `latest`. Samples are `(x, r)`, `x` in frames growing towards the rest.
///
/// The tolerance that bounds an extent is met before the hand arrives (a reach brakes
/// smoothly into its grasp), so the extent starts early by the time the last tolerance's worth
/// of approach takes; the fit finds the arrival itself, from every sample of the approach and
/// the rest at once, which averages sensor noise out. `None` when no law fits any time.
fn settle_time(
    samples: &[(f64, Vector3<f64>)],
    earliest: f64,
    latest: f64,
    rate: f64,
) -> Option<Fit> {
    let laws = std::iter::once(ArrivalLaw::Linear).chain(
        REACH_DURATIONS_S
            .iter()
            .map(|seconds| ArrivalLaw::MinimumJerk((seconds * rate).max(1.0))),
    );
    let laws: Vec<ArrivalLaw> = laws.collect();
    let count = samples.len() as f64;
    let sum: Vector3<f64> = samples.iter().map(|(_, r)| r).sum();
    let squares: f64 = samples.iter().map(|(_, r)| r.norm_squared()).sum();
    let steps = ((latest - earliest) * STEPS_PER_FRAME as f64)
        .floor()
        .max(0.0) as usize;
    let mut best: Option<Fit> = None;
    for step in 0..=steps {
        let t0 = earliest + step as f64 / STEPS_PER_FRAME as f64;
        for &law in &laws {
            let (mut g_sum, mut g_squares, mut g_r) = (0.0, 0.0, Vector3::zeros());
            for &(x, r) in samples {
                let g = law.distance_left(t0 - x);
                g_sum += g;
                g_squares += g * g;
                g_r += g * r;
            }
            let det = count * g_squares - g_sum * g_sum;
            if det <= 1e-12 * count * g_squares {
                continue;
            }
            // The normal equations of c and v, one axis at a time.
            let place = (g_squares * sum - g_sum * g_r) / det;
            let approach = (count * g_r - g_sum * sum) / det;
            let residual = squares - place.dot(&sum) - approach.dot(&g_r);
            if best.is_none_or(|fit| residual < fit.residual) {
                best = Some(Fit { t0, residual });
            }
        }
    }
    best
}

/// The best fit of [`settle_time`].
#[derive(Debug, Clone, Copy)]
struct Fit {
    /// The arrival (frames).
    t0: f64,
    /// The sum of squared residuals (m²).
    residual: f64,
}

/// Where the recording shows a hand arrive at and depart from an extent (frames, fractional),
/// as [`settle_ends`] fits them; `None` where it does not show the hand come or go.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Settled {
    /// The fitted arrival.
    pub arrival: Option<f64>,
    /// The fitted departure.
    pub departure: Option<f64>,
}

impl Settled {
    /// The extent `from..to` with its ends moved to the arrival and departure, never past the
    /// extent's own ends (the fit refines the tolerance's edges, it does not grow a grasp).
    pub fn apply(self, (from, to): (usize, usize)) -> (usize, usize) {
        let frame = |time: f64| time.round().max(0.0) as usize;
        let start = self
            .arrival
            .map_or(from, |t0| frame(t0).clamp(from, to - 1));
        let end = self
            .departure
            .map_or(to, |t1| frame(t1).clamp(start + 1, to));
        (start, end)
    }
}

/// The hand's arrival at the extent `from..to` and its departure ([`settle_time`] on each
/// end, the departure as an arrival in reversed time). An end is not fitted when the
/// recording does not show the hand come or go there: the relative position never leaves
/// `tolerance` just outside it (a hold seen from its first frame, an occlusion).
pub(super) fn settle_ends(
    relative: &[Option<Vector3<f64>>],
    (from, to): (usize, usize),
    tolerance: f64,
    fit: usize,
    rate: f64,
) -> Settled {
    let rest = fit.min((to - from) / 2);
    if rest < 3 {
        return Settled::default();
    }
    Settled {
        arrival: settle_end(relative, from, rest, tolerance, fit, 1.0, rate),
        departure: settle_end(relative, to - 1, rest, tolerance, fit, -1.0, rate),
    }
}

/// The arrival at `boundary` (the extent's first frame, `direction` 1) or the departure from
/// it (its last, `direction` −1), in frames: fitted over up to `fit` frames of the approach
/// outside and `rest` frames of the hold inside.
fn settle_end(
    relative: &[Option<Vector3<f64>>],
    boundary: usize,
    rest: usize,
    tolerance: f64,
    fit: usize,
    direction: f64,
    rate: f64,
) -> Option<f64> {
    let frame = |step: isize| -> Option<usize> {
        let k = boundary as isize + step * direction as isize;
        usize::try_from(k).ok().filter(|&k| k < relative.len())
    };
    let inside: Vec<Option<Vector3<f64>>> = (0..rest as isize)
        .map(|step| relative[frame(step)?])
        .collect();
    let place = median_of(&inside)?;
    let mut samples: Vec<(f64, Vector3<f64>)> = Vec::with_capacity(fit + rest);
    let mut left_tolerance = false;
    for step in 1..=fit as isize {
        let Some(r) = frame(-step).and_then(|k| relative[k]) else {
            break;
        };
        // Only the final approach: farther out, how the hand came (a straight reach, a
        // curve, the median's steps) says nothing of when it arrives, and would outweigh it.
        let off = (r - place).norm();
        if off > APPROACH_TOLERANCES * tolerance {
            break;
        }
        left_tolerance |= off > tolerance;
        samples.push((-(step as f64), r));
    }
    if !left_tolerance {
        return None;
    }
    samples.reverse();
    samples
        .extend((0..rest as isize).filter_map(|step| Some((step as f64, relative[frame(step)?]?))));
    let fit = settle_time(&samples, -1.0, rest as f64 - 2.0, rate)?;
    Some(boundary as f64 + fit.t0 * direction)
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

    /// A relative position that arrives at the origin at frame `arrival` (60 Hz) from 8 cm
    /// away along x, by a minimum-jerk reach of `reach_s`, and then rests; `frames` long.
    fn arriving(arrival: f64, reach_s: f64, frames: usize) -> Vec<Option<Vector3<f64>>> {
        let law = ArrivalLaw::MinimumJerk(reach_s * 60.0);
        (0..frames)
            .map(|k| {
                Some(Vector3::new(
                    0.08 * law.distance_left(arrival - k as f64),
                    0.0,
                    0.0,
                ))
            })
            .collect()
    }

    #[test]
    fn the_fit_finds_the_arrival_of_a_minimum_jerk_reach_between_frames() {
        let signal = arriving(20.5, 0.4, 60);
        let samples: Vec<(f64, Vector3<f64>)> = signal
            .iter()
            .enumerate()
            .map(|(k, r)| (k as f64, r.expect("known")))
            .collect();
        let fit = settle_time(&samples, 0.0, 50.0, 60.0).expect("fits");
        assert!((fit.t0 - 20.5).abs() <= 0.25, "arrival at {}", fit.t0);
        assert!(fit.residual < 1e-6, "residual {}", fit.residual);
    }

    #[test]
    fn an_extent_starts_at_the_arrival_not_where_the_tolerance_is_met() {
        // The tolerance of 2 cm is met some frames before the hand arrives: the last 2 cm of
        // a minimum-jerk reach take a good part of its time.
        let signal = arriving(40.0, 0.4, 120);
        let within = signal
            .iter()
            .position(|r| r.is_some_and(|r| r.norm() <= 0.02))
            .expect("arrives");
        assert!(within + 5 < 40, "the tolerance is met at {within}");
        let settled = settle_ends(&signal, (within, 120), 0.02, 18, 60.0);
        let (start, end) = settled.apply((within, 120));
        assert!((39..=41).contains(&start), "starts at {start}");
        // The hold is still on at the recording's end: nothing to fit there.
        assert_eq!((settled.departure, end), (None, 120));
    }

    #[test]
    fn an_end_the_hand_is_not_seen_to_reach_stays_where_it_is() {
        // At rest from the first frame: a take cut mid-hold.
        let signal = relative(&".".repeat(80));
        assert_eq!(
            settle_ends(&signal, (0, 80), 0.02, 18, 60.0),
            Settled::default()
        );
        // Too short to fit.
        assert_eq!(
            settle_ends(&arriving(10.0, 0.3, 30), (8, 12), 0.02, 18, 60.0),
            Settled::default()
        );
    }

    #[test]
    fn fitted_ends_never_grow_the_extent() {
        let settled = Settled {
            arrival: Some(3.2),
            departure: Some(120.0),
        };
        assert_eq!(settled.apply((10, 100)), (10, 100));
        let inside = Settled {
            arrival: Some(14.6),
            departure: Some(90.4),
        };
        assert_eq!(inside.apply((10, 100)), (15, 90));
    }
}
