//! `duet inspect`: what a recording holds, as text for people or JSON for scripts.
//!
//! Output is deterministic: entities in recording order, numbers with fixed precision, and
//! names from the recording escaped so that a hostile name cannot forge lines of output.

use std::fmt::Write as _;
use std::io::Write as _;

use duet_frontend::ReadError;
use duet_ir::{Role, TimeSource};
use serde::Serialize;

use crate::RecordingArgs;
use crate::load::{Loaded, load};

/// Runs `duet inspect`.
pub fn run(args: &RecordingArgs, json: bool) -> Result<(), ReadError> {
    let mut progress = crate::progress::Stages::new(2);
    let loaded = load(args)?;
    progress.input(loaded.sampled.clock.frames, loaded.sampled.entities.len());
    progress.stage("summarising");
    let summary = summarise(&loaded);
    progress.finish();
    let text = if json {
        render_json(&summary)
    } else {
        render_text(&args.path.display().to_string(), &loaded, &summary)
    };
    // A closed pipe (`duet inspect x | head`) is not an error of the recording.
    let _ = std::io::stdout().write_all(text.as_bytes());
    Ok(())
}

/// The JSON form of `inspect`; field order is output order.
#[derive(Debug, Serialize)]
struct Summary {
    format: &'static str,
    frame: String,
    time_source: &'static str,
    rate_hz: f64,
    rate_origin: &'static str,
    duration_s: f64,
    frames: usize,
    manifest: Option<String>,
    hands: Hands,
    entities: Vec<EntitySummary>,
    conditioning: Conditioning,
    notes: Vec<String>,
    warnings: Vec<String>,
}

#[derive(Debug, Serialize)]
struct Hands {
    right: Option<String>,
    left: Option<String>,
}

#[derive(Debug, Serialize)]
struct Conditioning {
    max_gap_s: f64,
    max_speed_m_per_s: f64,
    duplicates_merged: usize,
    duplicates_conflicting: usize,
    ignored: Vec<String>,
}

#[derive(Debug, Serialize)]
struct EntitySummary {
    name: String,
    source_name: String,
    role: &'static str,
    samples: usize,
    first: Option<f64>,
    last: Option<f64>,
    coverage: f64,
    orientation_known: bool,
    dropped_jumps: usize,
    interpolated_frames: usize,
    gaps: Vec<[f64; 2]>,
}

/// Rounds to a microsecond / micrometre so that float noise never reaches the output.
fn fixed(value: f64) -> f64 {
    let rounded = (value * 1e6).round() / 1e6;
    if rounded == 0.0 { 0.0 } else { rounded }
}

fn summarise(loaded: &Loaded) -> Summary {
    let Loaded {
        recording,
        sampled,
        scene,
        manifest_path,
        ..
    } = loaded;
    let entities = recording
        .entities
        .iter()
        .zip(&recording.tracks)
        .zip(sampled.tracks.iter().zip(&sampled.report.entities))
        .map(|((entity, track), (samples, report))| EntitySummary {
            name: entity.name.clone(),
            source_name: entity.source_name.clone(),
            role: entity.role.as_str(),
            samples: track.len(),
            first: track.times.first().copied().map(fixed),
            last: track.times.last().copied().map(fixed),
            coverage: fixed(samples.coverage()),
            orientation_known: entity.orientation_known,
            dropped_jumps: report.dropped_jumps,
            interpolated_frames: report.interpolated_frames,
            gaps: report
                .gaps
                .iter()
                .map(|gap| [fixed(gap.start_s), fixed(gap.end_s)])
                .collect(),
        })
        .collect();
    let hand = |role| {
        recording
            .entity_with_role(role)
            .map(|id| recording.entities[id.index()].name.clone())
    };
    Summary {
        format: recording.format.as_str(),
        frame: recording.frame.clone(),
        time_source: match recording.time_source {
            TimeSource::TimeColumn => "time column",
            TimeSource::HeaderStamp => "message header stamps",
            TimeSource::FrameIndex { .. } => "frame index / frame rate",
            TimeSource::FrameTime => "frame index × the declared frame time",
        },
        rate_hz: fixed(sampled.clock.rate_hz),
        rate_origin: sampled.report.rate_origin.as_str(),
        duration_s: fixed(sampled.duration_s()),
        frames: sampled.clock.frames,
        manifest: manifest_path.clone(),
        hands: Hands {
            right: hand(Role::RightHand),
            left: hand(Role::LeftHand),
        },
        entities,
        conditioning: Conditioning {
            max_gap_s: sampled.report.max_gap_s,
            max_speed_m_per_s: sampled.report.max_speed_m_per_s,
            duplicates_merged: recording.duplicates_merged,
            duplicates_conflicting: recording.duplicates_conflicting,
            ignored: scene.ignored.clone(),
        },
        notes: recording.notes.clone(),
        warnings: sampled
            .warnings
            .iter()
            .map(|warning| warning.message.clone())
            .collect(),
    }
}

fn render_json(summary: &Summary) -> String {
    // Serialising plain structs of strings and numbers cannot fail.
    let mut text = serde_json::to_string_pretty(summary).unwrap_or_default();
    text.push('\n');
    text
}

/// Escapes control characters so that a name from a recording stays on its line.
fn shown(name: &str) -> String {
    if name.chars().any(char::is_control) {
        name.escape_debug().to_string()
    } else {
        name.to_owned()
    }
}

fn render_text(path: &str, loaded: &Loaded, summary: &Summary) -> String {
    let mut out = String::new();
    let scene = &loaded.scene;
    let recording = &loaded.recording;
    let _ = writeln!(out, "recording  {}", shown(path));
    let _ = writeln!(out, "format     {}", summary.format);
    let _ = writeln!(out, "frame      {}", shown(&summary.frame));
    let time = match recording.time_source {
        TimeSource::FrameIndex { rate_given: false } => {
            "frame index at the format's default rate".to_owned()
        }
        TimeSource::FrameIndex { rate_given: true } => "frame index at the given rate".to_owned(),
        TimeSource::TimeColumn | TimeSource::HeaderStamp | TimeSource::FrameTime => {
            summary.time_source.to_owned()
        }
    };
    let _ = writeln!(
        out,
        "time       {time}; t = 0 is {:.6} s on the source clock",
        recording.time_origin_s
    );
    let _ = writeln!(
        out,
        "rate       {} Hz ({})",
        summary.rate_hz, summary.rate_origin
    );
    let _ = writeln!(
        out,
        "duration   {:.3} s ({} frames)",
        summary.duration_s, summary.frames
    );
    let _ = writeln!(
        out,
        "manifest   {}",
        summary.manifest.as_deref().map_or("none".to_owned(), shown)
    );
    let _ = writeln!(
        out,
        "hands      right: {}; left: {}",
        shown(&scene.right.describe()),
        shown(&scene.left.describe())
    );
    out.push('\n');

    let width = summary
        .entities
        .iter()
        .map(|entity| shown(&entity.name).chars().count())
        .max()
        .unwrap_or(6)
        .max(6);
    let _ = writeln!(
        out,
        "{:<width$}  {:<10}  {:>7}  {:>9}  {:>9}  {:>8}  {:>7}  {:>6}  {:>4}",
        "entity", "role", "samples", "first s", "last s", "coverage", "dropped", "filled", "gaps"
    );
    for entity in &summary.entities {
        let time = |value: Option<f64>| value.map_or("-".to_owned(), |value| format!("{value:.3}"));
        let _ = writeln!(
            out,
            "{:<width$}  {:<10}  {:>7}  {:>9}  {:>9}  {:>7.1}%  {:>7}  {:>6}  {:>4}",
            shown(&entity.name),
            entity.role,
            entity.samples,
            time(entity.first),
            time(entity.last),
            entity.coverage * 100.0,
            entity.dropped_jumps,
            entity.interpolated_frames,
            entity.gaps.len(),
        );
    }
    let position_only: Vec<String> = summary
        .entities
        .iter()
        .filter(|entity| !entity.orientation_known)
        .map(|entity| shown(&entity.name))
        .collect();
    if !position_only.is_empty() {
        let _ = writeln!(
            out,
            "\norientation unknown (positions only): {}",
            position_only.join(", ")
        );
    }
    let gaps: Vec<String> = summary
        .entities
        .iter()
        .flat_map(|entity| {
            entity.gaps.iter().map(move |[start, end]| {
                format!(
                    "  {}: {start:.3} – {end:.3} s ({:.3} s)",
                    shown(&entity.name),
                    end - start
                )
            })
        })
        .collect();
    if !gaps.is_empty() {
        let _ = writeln!(
            out,
            "\ngaps longer than {} s (left unfilled):",
            summary.conditioning.max_gap_s
        );
        for gap in gaps {
            let _ = writeln!(out, "{gap}");
        }
    }
    let conditioning = &summary.conditioning;
    let _ = writeln!(
        out,
        "\nconditioning: max gap {} s, max speed {} m/s; {} duplicate samples merged, {} conflicting\n\
         (dropped: samples implying an impossible speed; filled: frames interpolated between samples)",
        conditioning.max_gap_s,
        conditioning.max_speed_m_per_s,
        conditioning.duplicates_merged,
        conditioning.duplicates_conflicting
    );
    if !conditioning.ignored.is_empty() {
        let ignored: Vec<String> = conditioning
            .ignored
            .iter()
            .map(|name| shown(name))
            .collect();
        let _ = writeln!(out, "ignored by the manifest: {}", ignored.join(", "));
    }
    if !summary.notes.is_empty() {
        let _ = writeln!(out, "\nnotes:");
        for note in &summary.notes {
            let _ = writeln!(out, "  - {}", shown(note));
        }
    }
    if summary.warnings.is_empty() {
        let _ = writeln!(out, "\nno warnings");
    } else {
        let _ = writeln!(out, "\nwarnings:");
        for warning in &summary.warnings {
            let _ = writeln!(out, "  - {}", shown(warning));
        }
    }
    out
}
