//! Scoring a predicted timeline against a truth file (`duet score`).
//!
//! - **Frame-wise mode accuracy**: the fraction of instants, sampled at 100 Hz over the
//!   truth's span, where the predicted mode equals the true one; instants within ±0.25 s of a
//!   boundary between two truth units are not scored (a boundary's exact instant is a matter
//!   of definition). An instant no predicted unit covers counts as wrong.
//! - **Collapsed mode sequence**: idle units dropped, adjacent units of the same mode (and,
//!   for `one_arm`, the same hand) merged; the two sequences match or not.
//! - **Dominant and reference**: for each sequential truth unit, the predicted sequential unit
//!   that overlaps it most; it agrees when both names are equal.
//! - **Events**: `grasp`, `release` and `place` events, matched one to one (closest first)
//!   when kind and hand agree, the object agrees when both name one, and the times are within
//!   ±0.3 s. A prediction may give `events` (this schema) or `primitives` (the compiler's
//!   timeline: `grasp`, `release`, and `move` with a `target`, which counts as `place`).
//!
//! **Event timing** ([`event_timing`], `duet-eval --events`) is separate: for every true
//! `grasp` and `release`, the signed error (predicted − true, seconds) of the nearest
//! predicted event of the same kind, hand and object, whatever the distance. A grasp at the
//! first instant or a release at the last instant of a take is where the take was cut, not
//! an instant to time ([`timed_truth_events`]).

use std::fmt::Write as _;

use duet_ir::timeline::{ActionName, TimelinePrimitive, Unit};
use duet_ir::truth::Event;
use serde::{Deserialize, Serialize};

use crate::noise::Noise;
use crate::truth::{Mode, Side, Truth, collapsed};

/// Half-width of the window around truth boundaries that frame accuracy ignores, seconds.
pub const BOUNDARY_MARGIN_S: f64 = 0.25;
/// Largest time difference of two matching events, seconds.
pub const EVENT_TOLERANCE_S: f64 = 0.3;
/// Rate at which frame-wise accuracy is sampled, Hz.
pub const SCORING_RATE_HZ: f64 = 100.0;
/// The event kinds that are scored.
pub const SCORED_KINDS: [&str; 3] = ["grasp", "release", "place"];

/// A file that is not a timeline.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {message}; expected {expected}")]
pub struct ScoreError {
    /// The file.
    pub file: String,
    /// What is wrong, and where.
    pub message: String,
    /// What was expected.
    pub expected: String,
}

/// An event as scored: kind, time, hand, object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScoredEvent {
    /// Seconds.
    pub time: f64,
    /// `grasp`, `release` or `place`.
    pub kind: String,
    /// The hand, when given.
    pub hand: Option<Side>,
    /// The object, when given.
    pub object: Option<String>,
}

/// The units and events of a truth file or a prediction: what is scored.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmentation {
    /// Units in time order.
    pub units: Vec<Unit>,
    /// Scored events (`None` when the file has neither `events` nor `primitives`).
    pub events: Option<Vec<ScoredEvent>>,
}

/// What the scorer reads of a file: a truth file's units and events, or a compiler timeline's
/// units and primitives (other keys are left alone).
#[derive(Deserialize)]
struct ScoredFile {
    units: Vec<Unit>,
    events: Option<Vec<Event>>,
    primitives: Option<Vec<TimelinePrimitive>>,
}

const TIMELINE: &str = "a JSON object with \"units\": [{\"start\", \"end\", \"mode\", \"right\", \"left\", \"dominant\", \"reference\"}, …] (a truth file or a `duet compile --emit timeline` output)";

/// Parses a truth file or a prediction.
pub fn parse_timeline(file: &str, text: &str) -> Result<Segmentation, ScoreError> {
    let error = |message: String, expected: &str| ScoreError {
        file: file.to_owned(),
        message,
        expected: expected.to_owned(),
    };
    let parsed: ScoredFile = serde_json::from_str(text).map_err(|e| {
        let what = if e.is_data() {
            "not a timeline"
        } else {
            "not JSON"
        };
        error(
            format!("line {} column {}: {what} ({e})", e.line(), e.column()),
            TIMELINE,
        )
    })?;
    let mut units = parsed.units;
    for (index, unit) in units.iter().enumerate() {
        if unit.end < unit.start {
            return Err(error(
                format!(
                    "units[{index}] ends at {}, before its start {}",
                    unit.end, unit.start
                ),
                "units with start ≤ end",
            ));
        }
    }
    units.sort_by(|a, b| a.start.total_cmp(&b.start));

    let events = if let Some(events) = parsed.events {
        Some(
            events
                .into_iter()
                .filter(|event| SCORED_KINDS.contains(&event.kind.as_str()))
                .map(|event| ScoredEvent {
                    time: event.time,
                    kind: event.kind,
                    hand: event.hand,
                    object: Some(event.object),
                })
                .collect(),
        )
    } else {
        parsed.primitives.map(|primitives| {
            primitives
                .into_iter()
                .filter_map(|primitive| {
                    let kind = match primitive.action {
                        ActionName::Grasp => "grasp",
                        ActionName::Release => "release",
                        ActionName::Move if primitive.target.is_some() => "place",
                        ActionName::Move
                        | ActionName::Place
                        | ActionName::KeepGrasp
                        | ActionName::MotionPattern => return None,
                    };
                    Some(ScoredEvent {
                        time: primitive.time,
                        kind: kind.to_owned(),
                        hand: Some(primitive.hand),
                        object: Some(primitive.object),
                    })
                })
                .collect()
        })
    };
    Ok(Segmentation { units, events })
}

/// Agreement of dominant and reference objects over the sequential truth units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoleScore {
    /// Sequential units in the truth.
    pub truth_units: usize,
    /// Of those, how many a predicted sequential unit overlaps.
    pub found: usize,
    /// Of those, how many have the same dominant and reference.
    pub agreed: usize,
}

/// Event precision and recall.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventScore {
    /// Scored events in the truth.
    pub truth: usize,
    /// Scored events in the prediction.
    pub predicted: usize,
    /// Matched pairs.
    pub matched: usize,
    /// matched / predicted.
    pub precision: Option<f64>,
    /// matched / truth.
    pub recall: Option<f64>,
}

/// The score of a prediction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Score {
    /// Fraction of scored instants with the right mode.
    pub frame_accuracy: Option<f64>,
    /// Instants scored.
    pub frames_scored: usize,
    /// Instants within the boundary margin, not scored.
    pub frames_ignored: usize,
    /// Whether the collapsed mode sequences are equal.
    pub sequence_match: bool,
    /// The truth's collapsed mode sequence.
    pub truth_sequence: Vec<Mode>,
    /// The prediction's collapsed mode sequence.
    pub predicted_sequence: Vec<Mode>,
    /// Dominant and reference agreement.
    pub roles: RoleScore,
    /// Events, when the prediction has any.
    pub events: Option<EventScore>,
}

fn mode_at(units: &[Unit], t: f64) -> Option<Mode> {
    units
        .iter()
        .find(|unit| unit.start <= t && t < unit.end)
        .or_else(|| units.last().filter(|unit| t == unit.end))
        .map(|unit| unit.mode)
}

/// Scores `prediction` against `truth`.
pub fn score(prediction: &Segmentation, truth: &Segmentation) -> Score {
    let start = truth.units.first().map_or(0.0, |unit| unit.start);
    let end = truth.units.last().map_or(0.0, |unit| unit.end);
    let boundaries: Vec<f64> = truth.units.iter().skip(1).map(|unit| unit.start).collect();
    let samples = ((end - start) * SCORING_RATE_HZ).floor().max(0.0) as usize;
    let (mut scored, mut ignored, mut right) = (0usize, 0usize, 0usize);
    for k in 0..samples {
        let t = start + (k as f64 + 0.5) / SCORING_RATE_HZ;
        if boundaries
            .iter()
            .any(|b| (t - b).abs() <= BOUNDARY_MARGIN_S)
        {
            ignored += 1;
            continue;
        }
        scored += 1;
        if mode_at(&prediction.units, t).is_some()
            && mode_at(&prediction.units, t) == mode_at(&truth.units, t)
        {
            right += 1;
        }
    }

    let truth_sequence = collapsed(&truth.units);
    let predicted_sequence = collapsed(&prediction.units);

    let mut roles = RoleScore {
        truth_units: 0,
        found: 0,
        agreed: 0,
    };
    for unit in truth.units.iter().filter(|u| u.mode == Mode::Sequential) {
        roles.truth_units += 1;
        let best = prediction
            .units
            .iter()
            .filter(|p| p.mode == Mode::Sequential)
            .map(|p| (p.end.min(unit.end) - p.start.max(unit.start), p))
            .filter(|(overlap, _)| *overlap > 0.0)
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((_, p)) = best {
            roles.found += 1;
            if p.dominant == unit.dominant && p.reference == unit.reference {
                roles.agreed += 1;
            }
        }
    }

    let events = match (&prediction.events, &truth.events) {
        (Some(predicted), Some(actual)) => Some(match_events(predicted, actual)),
        _ => None,
    };
    Score {
        frame_accuracy: (scored > 0).then(|| right as f64 / scored as f64),
        frames_scored: scored,
        frames_ignored: ignored,
        sequence_match: truth_sequence == predicted_sequence,
        truth_sequence,
        predicted_sequence,
        roles,
        events,
    }
}

fn match_events(predicted: &[ScoredEvent], truth: &[ScoredEvent]) -> EventScore {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (i, p) in predicted.iter().enumerate() {
        for (j, t) in truth.iter().enumerate() {
            let gap = (p.time - t.time).abs();
            let compatible = p.kind == t.kind
                && (p.hand.is_none() || t.hand.is_none() || p.hand == t.hand)
                && (p.object.is_none() || t.object.is_none() || p.object == t.object);
            if compatible && gap <= EVENT_TOLERANCE_S + 1e-9 {
                pairs.push((gap, i, j));
            }
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut used_p = vec![false; predicted.len()];
    let mut used_t = vec![false; truth.len()];
    let mut matched = 0;
    for (_, i, j) in pairs {
        if !used_p[i] && !used_t[j] {
            used_p[i] = true;
            used_t[j] = true;
            matched += 1;
        }
    }
    EventScore {
        truth: truth.len(),
        predicted: predicted.len(),
        matched,
        precision: (!predicted.is_empty()).then(|| matched as f64 / predicted.len() as f64),
        recall: (!truth.is_empty()).then(|| matched as f64 / truth.len() as f64),
    }
}

/// The event kinds whose timing is measured.
pub const TIMED_KINDS: [&str; 2] = ["grasp", "release"];

/// How close a predicted grasp or release should be to the true one: 0.1 s with mocap noise
/// (or none), 0.2 s with markerless noise.
pub fn timing_tolerance(noise: Noise) -> f64 {
    match noise {
        Noise::None | Noise::Mocap => 0.1,
        Noise::Markerless => 0.2,
    }
}

/// One true grasp or release and how far from it the nearest predicted one is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimingMatch {
    /// `grasp` or `release`.
    pub kind: String,
    /// The hand.
    pub hand: Option<Side>,
    /// The object.
    pub object: Option<String>,
    /// The true instant, seconds.
    pub time: f64,
    /// Predicted − true, seconds; `None` when nothing of the same kind, hand and object was
    /// predicted.
    pub error: Option<f64>,
}

/// The grasps and releases of a truth whose timing is measured: all of them but a grasp at
/// the take's first instant or a release at its last (a hold open where the take was cut).
pub fn timed_truth_events(truth: &Truth) -> Vec<ScoredEvent> {
    let end = truth.units.last().map_or(0.0, |unit| unit.end);
    truth
        .events
        .iter()
        .filter(|event| TIMED_KINDS.contains(&event.kind.as_str()))
        .filter(|event| {
            !(event.kind == "grasp" && event.time <= 0.0
                || event.kind == "release" && event.time >= end)
        })
        .map(|event| ScoredEvent {
            time: event.time,
            kind: event.kind.clone(),
            hand: event.hand,
            object: Some(event.object.clone()),
        })
        .collect()
}

/// Whether a predicted object names the true one: the same name, or a unity (`a+b`) of which
/// it is a member.
fn names_object(predicted: Option<&str>, truth: Option<&str>) -> bool {
    match (predicted, truth) {
        (Some(predicted), Some(truth)) => predicted.split('+').any(|member| member == truth),
        (None, _) | (_, None) => true,
    }
}

/// For every true grasp and release (of [`TIMED_KINDS`]), the signed error of the nearest
/// predicted event of the same kind, hand and object. Not one to one: two true events may
/// share their nearest prediction.
pub fn event_timing(predicted: &[ScoredEvent], truth: &[ScoredEvent]) -> Vec<TimingMatch> {
    truth
        .iter()
        .filter(|event| TIMED_KINDS.contains(&event.kind.as_str()))
        .map(|event| {
            let error = predicted
                .iter()
                .filter(|p| {
                    p.kind == event.kind
                        && (p.hand.is_none() || event.hand.is_none() || p.hand == event.hand)
                        && names_object(p.object.as_deref(), event.object.as_deref())
                })
                .map(|p| p.time - event.time)
                .min_by(|a, b| a.abs().total_cmp(&b.abs()).then(a.total_cmp(b)));
            TimingMatch {
                kind: event.kind.clone(),
                hand: event.hand,
                object: event.object.clone(),
                time: event.time,
                error,
            }
        })
        .collect()
}

/// Timing figures of a set of true events.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimingSummary {
    /// True events.
    pub events: usize,
    /// Of those, how many have a predicted event of their kind, hand and object.
    pub found: usize,
    /// Median signed error of those found, seconds.
    pub median_s: Option<f64>,
    /// How many are found within the tolerance.
    pub within: usize,
    /// The tolerance, seconds.
    pub tolerance_s: f64,
}

impl TimingSummary {
    /// The figures of `matches` with this tolerance.
    pub fn of<'a>(matches: impl IntoIterator<Item = &'a TimingMatch>, tolerance_s: f64) -> Self {
        let mut events = 0;
        let mut errors: Vec<f64> = Vec::new();
        for timing in matches {
            events += 1;
            errors.extend(timing.error);
        }
        errors.sort_by(f64::total_cmp);
        let median_s = match errors.len() {
            0 => None,
            n if n % 2 == 1 => Some(errors[n / 2]),
            n => Some(0.5 * (errors[n / 2 - 1] + errors[n / 2])),
        };
        TimingSummary {
            events,
            found: errors.len(),
            median_s,
            within: errors
                .iter()
                .filter(|error| error.abs() <= tolerance_s + 1e-9)
                .count(),
            tolerance_s,
        }
    }

    /// The fraction of all true events found within the tolerance.
    pub fn within_fraction(&self) -> Option<f64> {
        (self.events > 0).then(|| self.within as f64 / self.events as f64)
    }
}

fn sequence(modes: &[Mode]) -> String {
    if modes.is_empty() {
        return "(none)".into();
    }
    modes
        .iter()
        .map(|m| m.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn percent(value: Option<f64>) -> String {
    value.map_or("n/a".into(), |v| format!("{:.1} %", v * 100.0))
}

impl Score {
    /// The score as text, one figure per line.
    pub fn to_text(&self, prediction: &str, truth: &str) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "prediction: {prediction}");
        let _ = writeln!(out, "truth:      {truth}");
        let _ = writeln!(
            out,
            "frame-wise mode accuracy: {} ({} instants at {} Hz; {} within ±{} s of a truth boundary not scored)",
            percent(self.frame_accuracy),
            self.frames_scored,
            SCORING_RATE_HZ,
            self.frames_ignored,
            BOUNDARY_MARGIN_S
        );
        let _ = writeln!(
            out,
            "collapsed mode sequence: {}",
            if self.sequence_match {
                "match"
            } else {
                "DIFFERENT"
            }
        );
        let _ = writeln!(out, "  truth:      {}", sequence(&self.truth_sequence));
        let _ = writeln!(out, "  prediction: {}", sequence(&self.predicted_sequence));
        let _ = writeln!(
            out,
            "dominant/reference: {} of {} sequential truth units agree ({} found)",
            self.roles.agreed, self.roles.truth_units, self.roles.found
        );
        match &self.events {
            Some(events) => {
                let _ = writeln!(
                    out,
                    "events (grasp, release, place; ±{} s): precision {} ({} of {}), recall {} ({} of {})",
                    EVENT_TOLERANCE_S,
                    percent(events.precision),
                    events.matched,
                    events.predicted,
                    percent(events.recall),
                    events.matched,
                    events.truth
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "events: not scored (the prediction has no events or primitives)"
                );
            }
        }
        out
    }

    /// The score as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default() + "\n"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TRUTH: &str = r#"{"units":[
        {"start":0,"end":1,"mode":"idle"},
        {"start":1,"end":3,"mode":"one_arm","left":"pan"},
        {"start":3,"end":5,"mode":"sequential","right":"cover","left":"pan","dominant":"cover","reference":"pan"},
        {"start":5,"end":6,"mode":"idle"}],
      "events":[{"time":1,"kind":"grasp","hand":"left","object":"pan","on":null},
                {"time":3,"kind":"approach","hand":"right","object":"cover","on":"pan"}]}"#;

    #[test]
    fn a_truth_scores_perfectly_against_itself() {
        let truth = parse_timeline("t.json", TRUTH).unwrap();
        let result = score(&truth, &truth);
        assert_eq!(result.frame_accuracy, Some(1.0));
        assert!(result.sequence_match);
        assert_eq!(result.roles.agreed, 1);
        let events = result.events.unwrap();
        assert_eq!((events.truth, events.matched), (1, 1));
    }

    #[test]
    fn primitives_count_as_events() {
        let truth = parse_timeline("t.json", TRUTH).unwrap();
        let prediction = parse_timeline(
            "p.json",
            r#"{"units":[{"start":0,"end":6,"mode":"one_arm","left":"pan"}],
                "primitives":[
                  {"unit":0,"time":1.2,"mode":"one_arm","action":"grasp","hand":"left","arm":"arm_y",
                   "object":"pan","target":null,"pose":[0,0,0,0,0,0,1]},
                  {"unit":0,"time":1.0,"mode":"one_arm","action":"move","hand":"left","arm":null,
                   "object":"pan","target":null,"pose":[0,0,0,0,0,0,1]}]}"#,
        )
        .unwrap();
        let result = score(&prediction, &truth);
        assert!(!result.sequence_match);
        assert_eq!(result.roles.found, 0);
        let events = result.events.unwrap();
        assert_eq!((events.predicted, events.matched), (1, 1));
        assert!(result.frame_accuracy.unwrap() < 0.6);
    }

    fn timed(time: f64, kind: &str, hand: Side, object: &str) -> ScoredEvent {
        ScoredEvent {
            time,
            kind: kind.into(),
            hand: Some(hand),
            object: Some(object.into()),
        }
    }

    #[test]
    fn event_timing_takes_the_nearest_prediction_of_the_same_kind_hand_and_object() {
        use Side::{Left, Right};
        let truth = [
            timed(1.0, "grasp", Left, "pan"),
            timed(3.0, "release", Left, "pan"),
            timed(2.0, "grasp", Right, "cover"),
            // Not timed.
            timed(2.5, "place", Right, "cover"),
            // Nothing predicted for it.
            timed(4.0, "grasp", Right, "spoon"),
        ];
        let predicted = [
            // Early by 0.2 s; a later grasp of the pan is farther.
            timed(0.8, "grasp", Left, "pan"),
            timed(5.0, "grasp", Left, "pan"),
            // The right hand's grasp of the pan at 1.0 is another hand's.
            timed(1.0, "grasp", Right, "pan"),
            // Late by 0.25 s, as the unity the pan is a member of.
            timed(3.25, "release", Left, "cover+pan"),
            // A release at 1.0 is not a grasp.
            timed(1.0, "release", Left, "pan"),
            // The cover's grasp 0.05 s late, and another 0.3 s early.
            timed(1.7, "grasp", Right, "cover"),
            timed(2.05, "grasp", Right, "cover"),
            // A spoon grasp by the other hand.
            timed(4.0, "grasp", Left, "spoon"),
        ];
        let matches = event_timing(&predicted, &truth);
        let errors: Vec<(&str, Option<f64>)> = matches
            .iter()
            .map(|m| {
                (
                    m.kind.as_str(),
                    m.error.map(|e| (e * 1000.0).round() / 1000.0),
                )
            })
            .collect();
        assert_eq!(
            errors,
            [
                ("grasp", Some(-0.2)),
                ("release", Some(0.25)),
                ("grasp", Some(0.05)),
                ("grasp", None)
            ]
        );
        let summary = TimingSummary::of(&matches, 0.1);
        assert_eq!((summary.events, summary.found, summary.within), (4, 3, 1));
        // The median of −0.2, 0.05 and 0.25.
        assert!((summary.median_s.unwrap() - 0.05).abs() < 1e-9);
        assert_eq!(summary.within_fraction(), Some(0.25));
        let grasps = TimingSummary::of(matches.iter().filter(|m| m.kind == "grasp"), 0.2);
        // −0.2 and 0.05: the median is their mean, both within 0.2 s.
        assert!((grasps.median_s.unwrap() + 0.075).abs() < 1e-9);
        assert_eq!(grasps.within, 2);
    }

    #[test]
    fn the_instants_a_take_is_cut_at_are_not_timed() {
        let truth: Truth = serde_json::from_str(
            r#"{"scenario":"cut","rate_hz":60.0,"noise":"none","hands":{"right":"r","left":"l"},
            "units":[{"start":0,"end":2,"mode":"one_arm","right":"cup"},
                     {"start":2,"end":3,"mode":"idle"},
                     {"start":3,"end":5,"mode":"one_arm","left":"mug"}],
            "events":[{"time":0,"kind":"grasp","hand":"right","object":"cup","on":null},
                      {"time":2,"kind":"release","hand":"right","object":"cup","on":null},
                      {"time":3,"kind":"grasp","hand":"left","object":"mug","on":null},
                      {"time":5,"kind":"release","hand":"left","object":"mug","on":null}],
            "final_poses":{}}"#,
        )
        .unwrap();
        let timed: Vec<(f64, &str)> = timed_truth_events(&truth)
            .iter()
            .map(|e| {
                (
                    e.time,
                    if e.kind == "grasp" {
                        "grasp"
                    } else {
                        "release"
                    },
                )
            })
            .collect();
        assert_eq!(timed, [(2.0, "release"), (3.0, "grasp")]);
    }

    #[test]
    fn bad_files_say_what_was_expected() {
        let error = parse_timeline("p.json", "{\"unit\":[]}").unwrap_err();
        assert!(
            error.to_string().contains("missing field `units`"),
            "{error}"
        );
        let error = parse_timeline("p.json", r#"{"units":[{"start":0,"end":1,"mode":"both"}]}"#)
            .unwrap_err();
        assert!(
            error.to_string().contains("unknown variant `both`"),
            "{error}"
        );
        let error = parse_timeline("p.json", r#"{"units":[{"start":2,"end":1,"mode":"idle"}]}"#)
            .unwrap_err();
        assert!(
            error
                .to_string()
                .contains("units[0] ends at 1, before its start 2"),
            "{error}"
        );
        let error = parse_timeline("p.json", "[1,").unwrap_err();
        assert!(error.to_string().starts_with("p.json: line 1 column"));
    }

    #[test]
    fn a_compiled_timeline_is_read_with_its_own_types() {
        use duet_ir::timeline::{Hands, Timeline, TimelineUnit};
        let unit = |start: f64, end: f64, mode: Mode, left: Option<&str>| TimelineUnit {
            unit: Unit {
                start,
                end,
                mode,
                right: None,
                left: left.map(str::to_owned),
                dominant: None,
                reference: None,
            },
            handover_from: None,
        };
        let primitive = |time: f64, action: ActionName, target: Option<&str>| TimelinePrimitive {
            unit: 1,
            time,
            mode: Mode::OneArm,
            action,
            hand: Side::Left,
            arm: None,
            object: "pan".into(),
            target: target.map(str::to_owned),
            pose: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0],
        };
        let timeline = Timeline {
            source: "demo.csv".into(),
            duration_s: 6.0,
            hands: Hands {
                right: None,
                left: Some("left_hand".into()),
            },
            units: vec![
                unit(0.0, 1.0, Mode::Idle, None),
                unit(1.0, 6.0, Mode::OneArm, Some("pan")),
            ],
            primitives: vec![
                primitive(1.0, ActionName::Grasp, None),
                primitive(2.0, ActionName::Move, Some("cooker")),
                primitive(2.5, ActionName::KeepGrasp, None),
            ],
            airborne: Vec::new(),
        };
        let read = parse_timeline("p.json", &timeline.to_json()).unwrap();
        assert_eq!(read.units.len(), 2);
        assert_eq!(read.units[1], timeline.units[1].unit);
        let kinds: Vec<&str> = read
            .events
            .iter()
            .flatten()
            .map(|event| event.kind.as_str())
            .collect();
        assert_eq!(kinds, ["grasp", "place"]);
    }
}
