//! The generator's error type, and the "did you mean" helper for names.

/// Everything that can go wrong while generating or writing a demonstration.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// The scenario name is not in the catalogue.
    #[error("unknown scenario '{name}'{}; `duet synth --list` lists the scenarios", suggestion.as_ref().map(|s| format!(" (did you mean '{s}'?)")).unwrap_or_default())]
    UnknownScenario {
        /// The name given.
        name: String,
        /// The closest scenario name, when one is close.
        suggestion: Option<String>,
    },
    /// The noise profile is not one of none, mocap, markerless.
    #[error("unknown noise profile '{0}'; expected none, mocap or markerless")]
    UnknownNoise(String),
    /// The MCAP message encoding is not one of json, protobuf, cdr.
    #[error("unknown encoding '{0}'; expected json, protobuf or cdr")]
    UnknownEncoding(String),
    /// A parameter is out of range.
    #[error("{0}")]
    BadParameter(String),
    /// A scenario's script is inconsistent (a bug in the catalogue, never the user's input).
    #[error("internal error in a scenario script: {0}")]
    Script(String),
    /// Writing the output failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The MCAP writer failed.
    #[error("cannot write the MCAP file: {0}")]
    Mcap(String),
}

/// The candidate closest to `name` by edit distance, if it is close enough to be a typo.
pub fn closest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<String> {
    candidates
        .into_iter()
        .map(|candidate| (levenshtein(name, candidate), candidate))
        .filter(|(distance, candidate)| *distance <= (candidate.len().max(name.len()) / 2).max(2))
        .min_by_key(|(distance, _)| *distance)
        .map(|(_, candidate)| candidate.to_owned())
}

fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut previous: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut current = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let cost = usize::from(ca != *cb);
            current[j + 1] = (previous[j] + cost)
                .min(previous[j + 1] + 1)
                .min(current[j] + 1);
        }
        previous = current;
    }
    previous[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggests_the_closest_name() {
        let names = ["pan_cover", "pan_cotransport", "pour"];
        assert_eq!(closest("pan_cvoer", names).as_deref(), Some("pan_cover"));
        assert_eq!(closest("zzzzzzzzzzzzzzzzzz", names), None);
    }
}
