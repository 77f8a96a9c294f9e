//! `duet score`: compares a predicted timeline (the same unit schema as a truth file, with
//! optional `events` or `primitives`) with a `<stem>.truth.json`. The scoring itself is
//! `duet_synth::score`; this module reads the files and prints.

use std::io::Write as _;
use std::path::Path;

use duet_synth::score::{parse_timeline, score};

/// Runs `duet score`.
pub fn run(prediction: &Path, truth: &Path, json: bool) -> Result<(), String> {
    let read = |path: &Path| -> Result<duet_synth::score::Segmentation, String> {
        let name = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("{name}: cannot read: {e}"))?;
        parse_timeline(&name, &text).map_err(|e| e.to_string())
    };
    let predicted = read(prediction)?;
    let actual = read(truth)?;
    let result = score(&predicted, &actual);
    let text = if json {
        result.to_json()
    } else {
        result.to_text(
            &prediction.display().to_string(),
            &truth.display().to_string(),
        )
    };
    let _ = std::io::stdout().write_all(text.as_bytes());
    Ok(())
}
