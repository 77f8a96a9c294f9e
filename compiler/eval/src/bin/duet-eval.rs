//! Prints the accuracy of interaction detection on the synthetic sweep, per scenario and
//! noise profile: the table in the book's chapter "How interactions are detected".
//!
//! `cargo run --release -p duet-eval --bin duet-eval -- [--seeds N] [--verbose]`

use duet_eval::{SceneScore, run_case, score_scene, sweep};
use duet_passes::AnalysisParams;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args
        .iter()
        .position(|arg| arg == "--seeds")
        .and_then(|index| args.get(index + 1))
        .and_then(|value| value.parse().ok())
        .unwrap_or(2);
    let verbose = args.iter().any(|arg| arg == "--verbose");
    let only: Option<&String> = args
        .iter()
        .position(|arg| arg == "--scenario")
        .and_then(|index| args.get(index + 1));
    let seed_list: Vec<u64> = (1..=seeds).collect();
    let mut params = AnalysisParams::default();
    for pair in args.windows(2).filter(|pair| pair[0] == "--set") {
        let parsed = pair[1]
            .split_once('=')
            .and_then(|(name, value)| Some((name, value.parse::<f64>().ok()?)));
        match parsed {
            Some((name, value)) if params.set(name, value) => {}
            _ => {
                eprintln!(
                    "error: --set {}: expected NAME=VALUE with NAME one of {}",
                    pair[1],
                    AnalysisParams::NAMES.join(", ")
                );
                std::process::exit(2);
            }
        }
    }
    let mut rows: Vec<(String, SceneScore)> = Vec::new();
    let mut failures = 0;
    let mut stdout = std::io::stdout().lock();
    let _ = &mut stdout;
    for case in sweep(&seed_list) {
        if only.is_some_and(|scenario| scenario != case.scenario) {
            continue;
        }
        let analysed = match run_case(&case, &params) {
            Ok(analysed) => analysed,
            Err(error) => {
                eprintln!("error: {error}");
                failures += 1;
                continue;
            }
        };
        let score = score_scene(&analysed);
        if args.iter().any(|arg| arg == "--debug") {
            println!("== {}", case.label());
            for unit in &analysed.demo.truth().units {
                println!(
                    "  truth {:7.3}-{:7.3} {:?} r={:?} l={:?} dom={:?} ref={:?}",
                    unit.start,
                    unit.end,
                    unit.mode,
                    unit.right,
                    unit.left,
                    unit.dominant,
                    unit.reference
                );
            }
            for event in &analysed.demo.truth().events {
                println!(
                    "  event {:7.3} {} {:?} {} on={:?}",
                    event.time, event.kind, event.hand, event.object, event.on
                );
            }
            for interaction in &analysed.graphs.interactions {
                let t = |k: usize| analysed.sampled.clock.time(k);
                let what = match interaction.kind {
                    duet_ir::InteractionKind::HandObject { hand, object } => format!(
                        "{} -> {}",
                        hand.as_str(),
                        duet_eval::node_name(object, &analysed.graphs, &analysed.sampled)
                    ),
                    duet_ir::InteractionKind::ObjectObject {
                        hand,
                        object,
                        background,
                    } => format!(
                        "{}: {} rests on {}",
                        hand.as_str(),
                        duet_eval::node_name(object, &analysed.graphs, &analysed.sampled),
                        analysed.sampled.entities[background.index()].name
                    ),
                };
                println!(
                    "  found {:7.3}-{:7.3} {what} mi={:?} holds={:?}",
                    t(interaction.start),
                    t(interaction.end),
                    interaction.mi_bits.map(|mi| (mi * 100.0).round() / 100.0),
                    interaction
                        .holds
                        .iter()
                        .map(|(a, b)| (t(*a), t(*b)))
                        .collect::<Vec<_>>()
                );
            }
        }
        if verbose {
            println!(
                "{:<48} HO {:6.2}%  placements {}/{}  spurious {}",
                case.label(),
                100.0 * score.ho_accuracy(),
                score.placements_found,
                score.placements,
                score.spurious_placements
            );
        }
        let key = format!("{} {}", case.scenario, case.noise.as_str());
        match rows.iter_mut().find(|(name, _)| *name == key) {
            Some((_, total)) => total.add(&score),
            None => rows.push((key, score)),
        }
    }
    println!("| scenario | noise | HO per frame | placements found | spurious OO |");
    println!("|---|---|---|---|---|");
    for (key, score) in &rows {
        let (scenario, noise) = key.split_once(' ').unwrap_or((key, ""));
        println!(
            "| {scenario} | {noise} | {:.2} % | {}/{} | {} |",
            100.0 * score.ho_accuracy(),
            score.placements_found,
            score.placements,
            score.spurious_placements
        );
    }
    for noise in ["mocap", "markerless"] {
        let mut total = SceneScore::default();
        for (key, score) in &rows {
            if key.ends_with(&format!(" {noise}")) {
                total.add(score);
            }
        }
        println!(
            "| all | {noise} | {:.2} % | {}/{} ({:.1} %) | {} |",
            100.0 * total.ho_accuracy(),
            total.placements_found,
            total.placements,
            100.0 * total.placement_recall(),
            total.spurious_placements
        );
    }
    if failures > 0 {
        std::process::exit(1);
    }
}
