//! Runs of frames: where a per-frame test holds long enough to count, and where a per-frame
//! value stays the same. Every stage of interaction detection turns its evidence into
//! intervals with these.

/// Runs of frames where `test` holds, at least `min_len` long.
pub(super) fn runs_where(
    frames: usize,
    test: impl Fn(usize) -> bool,
    min_len: usize,
) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start = None;
    for k in 0..=frames {
        let inside = k < frames && test(k);
        match (inside, start) {
            (true, None) => start = Some(k),
            (false, Some(from)) => {
                if k - from >= min_len {
                    runs.push((from, k));
                }
                start = None;
            }
            _ => {}
        }
    }
    runs
}

/// Runs of frames where `test` is true, at least `min_len` long; frames where it is unknown
/// (`None`: data missing) continue a run when no more than `max_gap` of them follow each other.
pub(super) fn runs_bridging(
    frames: usize,
    test: impl Fn(usize) -> Option<bool>,
    min_len: usize,
    max_gap: usize,
) -> Vec<(usize, usize)> {
    let mut runs = Vec::new();
    let mut start: Option<usize> = None;
    let mut last_true = 0;
    for k in 0..=frames {
        let verdict = if k < frames { test(k) } else { Some(false) };
        match verdict {
            Some(true) => {
                start.get_or_insert(k);
                last_true = k;
            }
            None if start.is_some() && k - last_true <= max_gap => {}
            Some(false) | None => {
                if let Some(from) = start.take()
                    && last_true + 1 - from >= min_len
                {
                    runs.push((from, last_true + 1));
                }
            }
        }
    }
    runs
}

/// Maximal runs of equal, present values: (value, start, end).
pub(super) fn runs_of<T: Copy + PartialEq>(values: &[Option<T>]) -> Vec<(T, usize, usize)> {
    let mut runs = Vec::new();
    let mut k = 0;
    while k < values.len() {
        let Some(value) = values[k] else {
            k += 1;
            continue;
        };
        let start = k;
        while k < values.len() && values[k] == Some(value) {
            k += 1;
        }
        runs.push((value, start, k));
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_shorter_than_the_minimum_are_dropped() {
        let inside = [0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1, 1];
        let runs = runs_where(inside.len(), |k| inside[k] == 1, 3);
        // The run of two is too short; the last run reaches the end of the signal.
        assert_eq!(runs, vec![(4, 8), (9, 12)]);
        assert!(runs_where(0, |_| true, 1).is_empty());
    }

    #[test]
    fn unknown_frames_bridge_a_run_only_up_to_the_gap() {
        // t: true, f: false, '?': unknown.
        let verdicts = |pattern: &str| -> Vec<Option<bool>> {
            pattern
                .chars()
                .map(|c| match c {
                    't' => Some(true),
                    'f' => Some(false),
                    _ => None,
                })
                .collect()
        };
        let short_gap = verdicts("ftt??ttf");
        let runs = runs_bridging(short_gap.len(), |k| short_gap[k], 3, 2);
        assert_eq!(runs, vec![(1, 7)]);
        // Three unknown frames in a row end the run at its last true frame; neither half is
        // long enough on its own.
        let long_gap = verdicts("ftt???ttf");
        assert!(runs_bridging(long_gap.len(), |k| long_gap[k], 3, 2).is_empty());
        // A run never ends on unknown frames: trailing ones are not part of it.
        let trailing = verdicts("tttt??");
        assert_eq!(
            runs_bridging(trailing.len(), |k| trailing[k], 3, 5),
            vec![(0, 4)]
        );
    }

    #[test]
    fn runs_of_equal_values_skip_absent_frames() {
        let values = [None, Some(1), Some(1), Some(2), None, Some(2), Some(2)];
        assert_eq!(runs_of(&values), vec![(1, 1, 3), (2, 3, 4), (2, 5, 7)]);
    }
}
