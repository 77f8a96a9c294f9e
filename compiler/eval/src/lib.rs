//! Measures Duet's analysis against the exact ground truth of synthetic demonstrations.
//!
//! A [`Case`] names one demonstration (scenario, noise, rate, mirroring, seed). [`run_case`]
//! generates it with `duet-synth`, conditions it and detects its interactions through the
//! driver, exactly as the compiler does, and scores the scene graphs against the truth ([`SceneScore`]). The book's
//! accuracy tables and the accuracy tests (`tests/accuracy.rs`) are both made from here, so
//! the figures printed and the bars enforced cannot drift apart.

pub mod real;
pub mod replica;
pub mod roundtrip;

use duet_driver::Session;
use duet_ir::timeline::TimelineUnit;
use duet_ir::{InteractionKind, Node, SampledRecording, SceneGraphs, Side};
use duet_passes::AnalysisParams;
use duet_synth::truth::{Truth, Unit};
use duet_synth::{Demo, Noise, Params};

/// Truth transitions are fuzzy by this much either way (s): frames this close to one are not
/// scored.
pub const TRANSITION_MARGIN_S: f64 = 0.25;

/// A placement is found when an object–object interaction of the right pair starts this close
/// to the truth's `place` event (s).
pub const PLACEMENT_TOLERANCE_S: f64 = 0.5;

/// One synthetic demonstration.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Scenario name.
    pub scenario: &'static str,
    /// Noise profile.
    pub noise: Noise,
    /// Frame rate (Hz).
    pub rate_hz: f64,
    /// Hands swapped.
    pub mirror: bool,
    /// Seed.
    pub seed: u64,
}

impl Case {
    /// The generator's parameters.
    pub fn params(&self) -> Params {
        Params {
            scenario: self.scenario.into(),
            seed: self.seed,
            noise: self.noise,
            rate_hz: self.rate_hz,
            mirror: self.mirror,
            bench: None,
        }
    }

    /// A short label.
    pub fn label(&self) -> String {
        format!(
            "{}{} {} {} Hz seed {}",
            self.scenario,
            if self.mirror { " (mirrored)" } else { "" },
            self.noise.as_str(),
            self.rate_hz,
            self.seed
        )
    }
}

/// Every scenario × noise (mocap, markerless) × rate (30, 60, 120 Hz) × mirroring, for `seeds`.
pub fn sweep(seeds: &[u64]) -> Vec<Case> {
    sweep_at(seeds, &[30.0, 60.0, 120.0])
}

/// Every scenario × noise (mocap, markerless) × one of `rates` × mirroring, for `seeds`.
pub fn sweep_at(seeds: &[u64], rates: &[f64]) -> Vec<Case> {
    sweep_of(duet_synth::scenarios::SCENARIOS.iter(), seeds, rates)
}

/// [`sweep`] with the extended set too (`duet_synth::scenarios::EXTENDED`: the situations
/// of the real takes), which the accuracy bars can switch to once the detector copes with
/// them.
pub fn sweep_extended(seeds: &[u64]) -> Vec<Case> {
    sweep_extended_at(seeds, &[30.0, 60.0, 120.0])
}

/// [`sweep_at`] with the extended set too.
pub fn sweep_extended_at(seeds: &[u64], rates: &[f64]) -> Vec<Case> {
    sweep_of(duet_synth::scenarios::all(), seeds, rates)
}

fn sweep_of<'a>(
    scenarios: impl Iterator<Item = &'a duet_synth::scenarios::ScenarioInfo>,
    seeds: &[u64],
    rates: &[f64],
) -> Vec<Case> {
    let mut cases = Vec::new();
    for info in scenarios {
        for noise in [Noise::Mocap, Noise::Markerless] {
            for &rate_hz in rates {
                for mirror in [false, true] {
                    for &seed in seeds {
                        cases.push(Case {
                            scenario: info.name,
                            noise,
                            rate_hz,
                            mirror,
                            seed,
                        });
                    }
                }
            }
        }
    }
    cases
}

/// How well the scene graphs of one demonstration match its truth.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SceneScore {
    /// Hand-frames scored (two per frame away from truth transitions).
    pub hand_frames: usize,
    /// Of those, the ones whose HO (object, unity, or none) is right.
    pub hand_frames_correct: usize,
    /// Truth placements onto a tracked object.
    pub placements: usize,
    /// Of those, the ones found as an object–object interaction.
    pub placements_found: usize,
    /// Object–object interactions that match no placement.
    pub spurious_placements: usize,
}

impl SceneScore {
    /// Fraction of hand-frames right.
    pub fn ho_accuracy(&self) -> f64 {
        ratio(self.hand_frames_correct, self.hand_frames)
    }

    /// Fraction of placements found.
    pub fn placement_recall(&self) -> f64 {
        ratio(self.placements_found, self.placements)
    }

    /// Adds another score's counts.
    pub fn add(&mut self, other: &SceneScore) {
        self.hand_frames += other.hand_frames;
        self.hand_frames_correct += other.hand_frames_correct;
        self.placements += other.placements;
        self.placements_found += other.placements_found;
        self.spurious_placements += other.spurious_placements;
    }
}

fn ratio(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        1.0
    } else {
        part as f64 / whole as f64
    }
}

/// A demonstration, analysed.
pub struct Analysed {
    /// The generated demonstration (truth included).
    pub demo: Demo,
    /// Its conditioned recording.
    pub sampled: SampledRecording,
    /// Its scene graphs.
    pub graphs: SceneGraphs,
}

/// The driver session a case is compiled in: the defaults, with `analysis` for the
/// interaction analysis.
pub fn session_of(case: &Case, analysis: &AnalysisParams) -> Session {
    let mut session = Session::new(case.label());
    session.parameters_mut().analysis = *analysis;
    session
}

/// Generates, conditions and analyses one case, through the driver as `duet compile` does
/// (the conditioned samples and the scene graphs checked by their validators).
pub fn run_case(case: &Case, params: &AnalysisParams) -> Result<Analysed, String> {
    let demo = duet_synth::generate(&case.params())
        .map_err(|error| format!("{}: {error}", case.label()))?;
    let session = session_of(case, params);
    let recording = demo.recording();
    let sampled = session
        .condition(&recording)
        .map_err(|error| error.to_string())?;
    let graphs = session
        .detect(&sampled)
        .map_err(|error| error.to_string())?;
    Ok(Analysed {
        demo,
        sampled,
        graphs,
    })
}

/// What `side` manipulates at frame `k` according to the graphs.
pub fn predicted_object(
    graphs: &SceneGraphs,
    sampled: &SampledRecording,
    side: Side,
    k: usize,
) -> Option<String> {
    let run = graphs.run_at(k)?;
    let graph = run.graph(side);
    graph
        .edges(Node::Hand(side))
        .find(|(_, _, edge)| edge.relation.is_hand_object())
        .map(|(_, to, _)| graphs.node_name(to, sampled))
}

/// What `side` manipulates at time `t` according to the truth.
pub fn truth_object(truth: &Truth, side: Side, t: f64) -> Option<String> {
    let unit = truth
        .units
        .iter()
        .find(|unit| unit.start <= t && t < unit.end)
        .or(truth.units.last())?;
    match side {
        Side::Right => unit.right.clone(),
        Side::Left => unit.left.clone(),
    }
}

/// Scores one analysed demonstration.
pub fn score_scene(analysed: &Analysed) -> SceneScore {
    let Analysed {
        demo,
        sampled,
        graphs,
    } = analysed;
    let truth = demo.truth();
    let mut score = SceneScore::default();
    for side in Side::BOTH {
        let changes: Vec<f64> = truth
            .units
            .windows(2)
            .filter(|pair| side_object(&pair[0], side) != side_object(&pair[1], side))
            .map(|pair| pair[1].start)
            .collect();
        for k in 0..sampled.clock.frames {
            let t = sampled.clock.time(k);
            if changes
                .iter()
                .any(|change| (t - change).abs() <= TRANSITION_MARGIN_S)
            {
                continue;
            }
            score.hand_frames += 1;
            if predicted_object(graphs, sampled, side, k) == truth_object(truth, side, t) {
                score.hand_frames_correct += 1;
            }
        }
    }

    let mut rests: Vec<(String, String, f64, [f64; 3])> = graphs
        .interactions
        .iter()
        .filter_map(|interaction| match interaction.kind {
            InteractionKind::ObjectObject {
                object, background, ..
            } => Some((
                graphs.node_name(object, sampled),
                sampled.entity_name(background).to_owned(),
                sampled.clock.time(interaction.start),
                interaction.relative_pose.translation.vector.into(),
            )),
            InteractionKind::HandObject { .. } => None,
        })
        .collect();
    // Both hands of a synchronous carry see the same rest; it is one placement.
    rests.dedup_by(|a, b| a.0 == b.0 && a.1 == b.1 && (a.2 - b.2).abs() < 1e-9);
    let tracked = |name: &str| sampled.entities.iter().any(|entity| entity.name == name);
    let placements: Vec<(&str, &str, f64)> = truth
        .events
        .iter()
        .filter(|event| event.kind == "place")
        .filter_map(|event| {
            event
                .on
                .as_deref()
                .filter(|on| tracked(on))
                .map(|on| (event.object.as_str(), on, event.time))
        })
        .collect();
    let matches = |rest: &(String, String, f64, [f64; 3]), place: &(&str, &str, f64)| {
        rest.0.split('+').any(|member| member == place.0)
            && rest.1 == place.1
            && (rest.2 - place.2).abs() <= PLACEMENT_TOLERANCE_S
    };
    // Object–object interactions of the truth (approach … leave, pour, stir, assemble): an OO
    // edge over one of them is right even though it is not a placement.
    let mut contacts: Vec<(&str, &str, f64, f64)> = Vec::new();
    for event in &truth.events {
        let Some(on) = event.on.as_deref() else {
            continue;
        };
        if event.kind == "approach" {
            let end = truth
                .events
                .iter()
                .filter(|later| later.time >= event.time && later.object == event.object)
                .find(|later| later.kind == "leave" || later.kind == "release")
                .map_or(f64::INFINITY, |later| later.time);
            contacts.push((event.object.as_str(), on, event.time, end));
        }
    }
    let during_contact = |rest: &(String, String, f64, [f64; 3])| {
        contacts.iter().any(|&(object, on, from, to)| {
            rest.0.split('+').any(|member| member == object)
                && rest.1 == on
                && rest.2 >= from - PLACEMENT_TOLERANCE_S
                && rest.2 <= to
        })
    };
    score.placements = placements.len();
    score.placements_found = placements
        .iter()
        .filter(|place| rests.iter().any(|rest| matches(rest, place)))
        .count();
    let spurious: Vec<&(String, String, f64, [f64; 3])> = rests
        .iter()
        .filter(|rest| {
            !placements.iter().any(|place| matches(rest, place)) && !during_contact(rest)
        })
        .collect();
    if std::env::var_os("DUET_EVAL_SPURIOUS").is_some() {
        for place in placements
            .iter()
            .filter(|place| !rests.iter().any(|rest| matches(rest, place)))
        {
            let near: Vec<String> = rests
                .iter()
                .filter(|rest| rest.0.split('+').any(|member| member == place.0))
                .map(|rest| format!("{} on {} at {:.2}", rest.0, rest.1, rest.2))
                .collect();
            eprintln!(
                "missed: {} on {} at {:.2} s; found for it: {near:?}",
                place.0, place.1, place.2
            );
        }
        for (object, background, time, [x, y, z]) in &spurious {
            eprintln!(
                "spurious: {object} on {background} at {time:.2} s, offset ({x:.3}, {y:.3}, {z:.3}) m"
            );
        }
    }
    score.spurious_placements = spurious.len();
    score
}

fn side_object(unit: &Unit, side: Side) -> Option<&str> {
    match side {
        Side::Right => unit.right.as_deref(),
        Side::Left => unit.left.as_deref(),
    }
}

/// The compiler's Interaction Units in the truth files' schema, as `duet compile --emit
/// timeline` writes them (times in seconds rounded as there, objects by name), so that
/// `duet_synth::score` compares them with a truth directly.
pub fn units_as_truth(
    coordination: &duet_ir::Coordination,
    graphs: &SceneGraphs,
    sampled: &SampledRecording,
) -> Vec<Unit> {
    coordination
        .units
        .iter()
        .map(|unit| TimelineUnit::new(unit, graphs, sampled).unit)
        .collect()
}

/// Infers the coordination of an analysed demonstration and scores it against its truth.
pub fn score_coordination(analysed: &Analysed) -> duet_synth::score::Score {
    let coordination = infer_coordination(analysed);
    let prediction = duet_synth::score::Segmentation {
        units: units_as_truth(&coordination, &analysed.graphs, &analysed.sampled),
        events: Some(predicted_events(analysed, &coordination)),
    };
    let truth = analysed.demo.truth();
    let truth_events = truth
        .events
        .iter()
        .filter(|event| matches!(event.kind.as_str(), "grasp" | "release" | "place"))
        .map(|event| duet_synth::score::ScoredEvent {
            time: event.time,
            kind: event.kind.clone(),
            hand: event.hand,
            object: Some(event.object.clone()),
        })
        .collect();
    let truth = duet_synth::score::Segmentation {
        units: truth.units.clone(),
        events: Some(truth_events),
    };
    duet_synth::score::score(&prediction, &truth)
}

/// The Interaction Units of an analysed demonstration, with the default parameters (as
/// `duet compile` infers them).
pub fn infer_coordination(analysed: &Analysed) -> duet_ir::Coordination {
    duet_passes::infer_coordination(
        &analysed.sampled,
        &analysed.graphs,
        &duet_passes::CoordinationParams::default(),
    )
}

/// For every true grasp and release of an analysed demonstration, the signed error of the
/// nearest predicted one (`duet_synth::score::event_timing`; the predictions are the
/// primitives of its timeline, as [`score_coordination`] reads them).
pub fn score_event_timing(analysed: &Analysed) -> Vec<duet_synth::score::TimingMatch> {
    let coordination = infer_coordination(analysed);
    let predicted = predicted_events(analysed, &coordination);
    let truth = duet_synth::score::timed_truth_events(analysed.demo.truth());
    duet_synth::score::event_timing(&predicted, &truth)
}

/// The events of the compiler's primitives, as `duet score` reads a timeline: grasp → grasp,
/// release → release, a move with a target or a place → place.
pub fn predicted_events(
    analysed: &Analysed,
    coordination: &duet_ir::Coordination,
) -> Vec<duet_synth::score::ScoredEvent> {
    let primitives =
        duet_passes::extract_primitives(coordination, &analysed.graphs, &analysed.sampled);
    primitives
        .iter()
        .filter_map(|primitive| {
            let kind = match (primitive.action, primitive.target) {
                (duet_ir::Action::Grasp, _) => "grasp",
                (duet_ir::Action::Release, _) => "release",
                (duet_ir::Action::Move, Some(_)) | (duet_ir::Action::Place, _) => "place",
                (duet_ir::Action::Move, None)
                | (duet_ir::Action::KeepGrasp | duet_ir::Action::MotionPattern(_), _) => {
                    return None;
                }
            };
            Some(duet_synth::score::ScoredEvent {
                time: analysed.sampled.clock.time(primitive.frame),
                kind: kind.to_owned(),
                hand: Some(primitive.hand),
                object: Some(
                    analysed
                        .graphs
                        .node_name(primitive.object, &analysed.sampled),
                ),
            })
        })
        .collect()
}

/// How the recognised motion patterns of one demonstration compare with its truth.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PatternScore {
    /// Patterns (pour, stir, wipe) in the truth.
    pub truth: usize,
    /// Of those, recognised: same pattern, hand, object and object acted on, with the truth's
    /// start inside the recognised stretch give or take a second.
    pub found: usize,
    /// Recognised patterns that match nothing in the truth.
    pub spurious: usize,
}

/// Recognises the motion patterns of an analysed demonstration and scores them.
pub fn score_patterns(analysed: &Analysed, params: &duet_passes::PatternParams) -> PatternScore {
    let recognised = duet_passes::recognise_patterns(&analysed.graphs, &analysed.sampled, params);
    let truth = analysed.demo.truth();
    let clock = &analysed.sampled.clock;
    let mut used = vec![false; recognised.len()];
    let mut score = PatternScore::default();
    for event in truth
        .events
        .iter()
        .filter(|event| matches!(event.kind.as_str(), "pour" | "stir" | "wipe"))
    {
        score.truth += 1;
        let matched = recognised.iter().enumerate().position(|(index, found)| {
            !used[index]
                && found.pattern.as_str() == event.kind
                && Some(found.hand) == event.hand
                && analysed.graphs.node_name(found.object, &analysed.sampled) == event.object
                && event.on.as_deref() == Some(analysed.sampled.entity_name(found.reference))
                && clock.time(found.start) - 1.0 <= event.time
                && event.time <= clock.time(found.end) + 1.0
        });
        if let Some(index) = matched {
            used[index] = true;
            score.found += 1;
        }
    }
    score.spurious = used.iter().filter(|used| !**used).count();
    score
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extended_sweep_adds_the_situations_of_the_real_takes_to_the_standard_one() {
        use duet_synth::scenarios::{EXTENDED, SCENARIOS, is_extended};
        let standard = sweep(&[1]);
        let extended = sweep_extended(&[1]);
        assert!(standard.iter().all(|case| !is_extended(case.scenario)));
        assert_eq!(extended[..standard.len()], standard[..]);
        for info in &EXTENDED {
            assert!(extended.iter().any(|case| case.scenario == info.name));
        }
        assert_eq!(
            extended.len(),
            standard.len() / SCENARIOS.len() * (SCENARIOS.len() + EXTENDED.len())
        );
    }

    #[test]
    fn every_true_grasp_and_release_but_the_cut_is_timed() {
        let case = Case {
            scenario: "cut_start",
            noise: Noise::Mocap,
            rate_hz: 60.0,
            mirror: false,
            seed: 1,
        };
        let Ok(analysed) = run_case(&case, &AnalysisParams::default()) else {
            panic!("{} does not run", case.label());
        };
        let truth = analysed.demo.truth();
        let matches = score_event_timing(&analysed);
        let grasps_and_releases = truth
            .events
            .iter()
            .filter(|event| matches!(event.kind.as_str(), "grasp" | "release"))
            .count();
        // The cup's grasp at t = 0 is where the take was cut.
        assert_eq!(matches.len(), grasps_and_releases - 1);
        assert!(matches.iter().all(|timing| timing.time > 0.0));
        for timing in &matches {
            let error = timing.error.unwrap_or(f64::INFINITY);
            assert!(error.abs() < 0.5, "{timing:?}");
        }
    }
}
