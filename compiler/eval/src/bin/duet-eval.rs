//! Prints the accuracy of interaction detection on the synthetic sweep: per scenario and noise
//! profile, or, with `--sweep`, as one parameter varies. These are the tables in the book's
//! chapter "How interactions are detected".
//!
//! ```text
//! cargo run --release -p duet-eval -- [--seeds N] [--scenario NAME] [--set NAME=VALUE]…
//!                                     [--sweep NAME=V1,V2,…] [--rates R1,R2,…] [--verbose] [--debug]
//! cargo run --release -p duet-eval -- --replicas [--seeds N] [--rates …] [--scenario NAME]
//!                                     [--set-plan NAME=VALUE]… [--engine kinematic|mujoco] [--true-shapes]
//! cargo run --release -p duet-eval -- --events [--seeds N] [--extended] [--scenario NAME] [--verbose]
//! cargo run --release -p duet-eval -- --roundtrip [--seeds N] [--rates …] [--extended] [--scenario NAME]
//! ```
//! `--roundtrip` counts the printed programs that come back byte-identical through
//! BehaviorTree.CPP XML (`duet_eval::roundtrip`) and lists the others, and the handover units
//! printed as `handover` blocks.
//! `--events` prints the timing of grasps and releases against the truth: per scenario and
//! noise, the median signed error (predicted − true) and the fraction within 0.1 s (mocap) or
//! 0.2 s (markerless). `--extended` adds the situations of the real takes
//! (`duet_synth::scenarios::EXTENDED`) to any table; their totals are the `new` rows, apart
//! from the standard set's `all` rows.
//! `--engine mujoco` judges the replicas in MuJoCo (build with `--features mujoco`; see the
//! book's "Simulation" chapter for the library), with shapes estimated from the recording and
//! the plan's grasps, or with `--true-shapes` the generator's true boxes.
//! `DUET_EVAL_SPURIOUS=1` lists every missed placement and spurious object–object interaction.
//!
//! `--real FOLDER [--sweep NAME=V1,…] [--set …]` runs the label-free check of real takes
//! (`duet_eval::real`) on every take folder under FOLDER: `--real ../shared/real/manipnet`.

use duet_eval::{Analysed, Case, SceneScore, run_case, score_scene, sweep_at, sweep_extended_at};
use duet_passes::AnalysisParams;
use duet_synth::scenarios::is_extended;
use duet_synth::score::{TimingMatch, TimingSummary, timing_tolerance};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let value_of = |flag: &str| {
        args.iter()
            .position(|arg| arg == flag)
            .and_then(|index| args.get(index + 1))
    };
    let seeds: u64 = value_of("--seeds")
        .and_then(|value| value.parse().ok())
        .unwrap_or(2);
    let verbose = args.iter().any(|arg| arg == "--verbose");
    let debug = args.iter().any(|arg| arg == "--debug");
    let only = value_of("--scenario");
    let mut params = AnalysisParams::default();
    for pair in args.windows(2).filter(|pair| pair[0] == "--set") {
        match parse_setting(&pair[1]) {
            Some((name, value)) if params.set(name, value) => {}
            _ => usage(&pair[1]),
        }
    }
    let seed_list: Vec<u64> = (1..=seeds).collect();
    let rates: Vec<f64> = value_of("--rates")
        .map(|list| {
            list.split(',')
                .filter_map(|rate| rate.parse().ok())
                .collect()
        })
        .unwrap_or_else(|| vec![30.0, 60.0, 120.0]);
    let extended = args.iter().any(|arg| arg == "--extended");
    let sweep = |seeds: &[u64]| -> Vec<Case> {
        if extended {
            sweep_extended_at(seeds, &rates)
        } else {
            sweep_at(seeds, &rates)
        }
    };

    if let Some(folder) = value_of("--real") {
        real_report(folder, &params, value_of("--sweep").map(String::as_str));
        return;
    }

    if args.iter().any(|arg| arg == "--paper") {
        paper_table(&params);
        return;
    }

    if args.iter().any(|arg| arg == "--patterns") {
        let mut pattern_params = duet_passes::PatternParams::default();
        for pair in args.windows(2).filter(|pair| pair[0] == "--set-pattern") {
            match parse_setting(&pair[1]) {
                Some((name, value)) if pattern_params.set(name, value) => {}
                _ => usage(&pair[1]),
            }
        }
        patterns_report(&sweep(&seed_list), &params, &pattern_params, verbose);
        return;
    }

    if args.iter().any(|arg| arg == "--replicas") {
        let mut plan_params = duet_passes::PlanParams::default();
        for pair in args.windows(2).filter(|pair| pair[0] == "--set-plan") {
            match parse_setting(&pair[1]) {
                Some((name, value)) if plan_params.set(name, value) => {}
                _ => usage(&pair[1]),
            }
        }
        let engine = match value_of("--engine").map(String::as_str) {
            None | Some("kinematic") => duet_backends::simulate::Engine::Kinematic,
            Some("mujoco") => duet_backends::simulate::Engine::Mujoco,
            Some(other) => usage(other),
        };
        let shapes = if args.iter().any(|arg| arg == "--true-shapes") {
            duet_eval::replica::ShapeSource::True
        } else {
            duet_eval::replica::ShapeSource::Estimated
        };
        replicas_report(&sweep(&seed_list), only, &plan_params, engine, shapes);
        return;
    }

    if args.iter().any(|arg| arg == "--roundtrip") {
        roundtrip_report(&sweep(&seed_list), only);
        return;
    }

    if args.iter().any(|arg| arg == "--events") {
        events_report(&sweep(&seed_list), only, &params, verbose);
        return;
    }

    if args.iter().any(|arg| arg == "--coordination") {
        coordination_report(&sweep(&seed_list), only, &params, verbose);
        return;
    }

    if let Some(spec) = value_of("--sweep") {
        let Some((name, values)) = spec.split_once('=') else {
            usage(spec)
        };
        println!(
            "| {name} | HO mocap | HO markerless | placements mocap | placements markerless | spurious OO (total, worst demo) |"
        );
        println!("|---|---|---|---|---|---|");
        for value in values.split(',') {
            let Ok(value) = value.parse::<f64>() else {
                usage(spec)
            };
            let mut varied = params;
            if !varied.set(name, value) {
                usage(spec);
            }
            let (totals, worst) = run(&sweep(&seed_list), only, &varied, false, false);
            let [mocap, markerless] = totals;
            println!(
                "| {value} | {:.2} % | {:.2} % | {:.1} % | {:.1} % | {}, {} |",
                100.0 * mocap.ho_accuracy(),
                100.0 * markerless.ho_accuracy(),
                100.0 * mocap.placement_recall(),
                100.0 * markerless.placement_recall(),
                mocap.spurious_placements + markerless.spurious_placements,
                worst
            );
        }
        return;
    }

    let mut rows: Vec<(String, SceneScore)> = Vec::new();
    for case in sweep(&seed_list) {
        if only.is_some_and(|scenario| scenario != case.scenario) {
            continue;
        }
        let analysed = analyse(&case, &params);
        let score = score_scene(&analysed);
        if debug {
            print_debug(&case.label(), &analysed);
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
    for (set, new) in [("all", false), ("new", true)] {
        for noise in ["mocap", "markerless"] {
            let mut total = SceneScore::default();
            let mut any = false;
            for (_, score) in rows.iter().filter(|(key, _)| {
                key.ends_with(&format!(" {noise}")) && is_extended(total_key(key)) == new
            }) {
                total.add(score);
                any = true;
            }
            if any {
                print_total(set, noise, &total);
            }
        }
    }
}

/// The scenario of a row's key (`scenario noise`).
fn total_key(key: &str) -> &str {
    key.split_once(' ').map_or(key, |(scenario, _)| scenario)
}

/// The key of a case's total row: `all` for the standard set, `new` for the extended one.
/// Where a row of a report goes: its scenarios first, then the standard set, the new
/// situations and the extended set as a whole.
fn set_rank(key: &str) -> Option<usize> {
    ["all ", "new ", "extended "]
        .iter()
        .position(|set| key.starts_with(set))
}

fn set_of(case: &Case) -> &'static str {
    if is_extended(case.scenario) {
        "new"
    } else {
        "all"
    }
}

fn print_total(set: &str, noise: &str, total: &SceneScore) {
    println!(
        "| {set} | {noise} | {:.2} % | {}/{} ({:.1} %) | {} |",
        100.0 * total.ho_accuracy(),
        total.placements_found,
        total.placements,
        100.0 * total.placement_recall(),
        total.spurious_placements
    );
}

/// The totals per noise profile (mocap, markerless) and the most spurious OO in one demo.
fn run(
    cases: &[Case],
    only: Option<&String>,
    params: &AnalysisParams,
    verbose: bool,
    debug: bool,
) -> ([SceneScore; 2], usize) {
    let mut totals = [SceneScore::default(), SceneScore::default()];
    let mut worst = 0;
    for case in cases {
        if only.is_some_and(|scenario| scenario != case.scenario) {
            continue;
        }
        let analysed = analyse(case, params);
        if debug {
            print_debug(&case.label(), &analysed);
        }
        let score = score_scene(&analysed);
        if verbose {
            println!("{} {:.4}", case.label(), score.ho_accuracy());
        }
        worst = worst.max(score.spurious_placements);
        totals[usize::from(case.noise == duet_synth::Noise::Markerless)].add(&score);
    }
    (totals, worst)
}

/// Coordination against the truth, per scenario and noise: frame-wise mode accuracy, how many
/// collapsed mode sequences match, and dominant/reference agreement.
/// Recall and spurious patterns per scenario and noise, over every case.
/// Replica success per scenario and noise profile, then every failure with its causes.
fn replicas_report(
    cases: &[Case],
    only: Option<&String>,
    params: &duet_passes::PlanParams,
    engine: duet_backends::simulate::Engine,
    shapes: duet_eval::replica::ShapeSource,
) {
    let cases: Vec<Case> = cases
        .iter()
        .filter(|case| only.is_none_or(|scenario| *scenario == case.scenario))
        .cloned()
        .collect();
    let mut rows: Vec<(String, usize, usize)> = Vec::new();
    let mut failures = Vec::new();
    for case in &cases {
        let (succeeded, failed) = duet_eval::replica::replica_table_with(
            engine,
            std::slice::from_ref(case),
            params,
            shapes,
        );
        failures.extend(failed);
        for key in [
            format!("{} {}", case.scenario, case.noise.as_str()),
            format!("all {}", case.noise.as_str()),
        ] {
            match rows.iter_mut().find(|(name, _, _)| *name == key) {
                Some((_, ok, total)) => {
                    *ok += succeeded;
                    *total += 1;
                }
                None => rows.push((key, succeeded, 1)),
            }
        }
    }
    rows.sort_by_key(|row| row.0.starts_with("all "));
    println!("| scenario, noise | replicas that succeed |");
    println!("|---|---|");
    for (name, ok, total) in &rows {
        println!(
            "| {name} | {ok} of {total} ({:.1} %) |",
            100.0 * *ok as f64 / *total as f64
        );
    }
    for failure in failures {
        println!("- {failure}");
    }
}

fn patterns_report(
    cases: &[Case],
    params: &AnalysisParams,
    pattern_params: &duet_passes::PatternParams,
    verbose: bool,
) {
    let mut rows: Vec<(String, duet_eval::PatternScore, usize)> = Vec::new();
    for case in cases {
        let analysed = analyse(case, params);
        let score = duet_eval::score_patterns(&analysed, pattern_params);
        if verbose && (score.found < score.truth || score.spurious > 0) {
            println!(
                "{:<48} truth {} found {} spurious {}",
                case.label(),
                score.truth,
                score.found,
                score.spurious
            );
            for found in
                duet_passes::recognise_patterns(&analysed.graphs, &analysed.sampled, pattern_params)
            {
                println!(
                    "    {} {} {:?} on {} {:.2}-{:.2} s",
                    found.pattern.as_str(),
                    found.hand.as_str(),
                    found.object,
                    analysed.sampled.entities[found.reference.index()].name,
                    analysed.sampled.clock.time(found.start),
                    analysed.sampled.clock.time(found.end)
                );
            }
        }
        for key in [
            format!("{} {}", case.scenario, case.noise.as_str()),
            format!("all {}", case.noise.as_str()),
        ] {
            let index = rows
                .iter()
                .position(|(name, _, _)| *name == key)
                .unwrap_or_else(|| {
                    rows.push((key, duet_eval::PatternScore::default(), 0));
                    rows.len() - 1
                });
            let row = &mut rows[index];
            row.1.truth += score.truth;
            row.1.found += score.found;
            row.1.spurious += score.spurious;
            row.2 += 1;
        }
    }
    println!("| scenario, noise | demos | patterns in truth | recognised | spurious |");
    println!("|---|---|---|---|---|");
    for (name, score, demos) in rows {
        println!(
            "| {name} | {demos} | {} | {} | {} |",
            score.truth, score.found, score.spurious
        );
    }
}

fn coordination_report(
    cases: &[Case],
    only: Option<&String>,
    params: &AnalysisParams,
    verbose: bool,
) {
    // With the extended set, its figures as a whole too: the bars hold on it.
    let whole = cases.iter().any(|case| is_extended(case.scenario));
    #[derive(Default, Clone, Copy)]
    struct Row {
        demos: usize,
        sequences: usize,
        frames: usize,
        frames_right: f64,
        sequential: usize,
        found: usize,
        agreed: usize,
        events_truth: usize,
        events_predicted: usize,
        events_matched: usize,
    }
    let mut rows: Vec<(String, Row)> = Vec::new();
    for case in cases {
        if only.is_some_and(|scenario| scenario != case.scenario) {
            continue;
        }
        let analysed = analyse(case, params);
        let score = duet_eval::score_coordination(&analysed);
        if verbose {
            let names = |modes: &[duet_synth::truth::Mode]| {
                modes
                    .iter()
                    .map(|mode| mode.as_str())
                    .collect::<Vec<_>>()
                    .join(",")
            };
            println!(
                "{:<48} frames {:6.2}%  sequence {}  {} vs {}",
                case.label(),
                100.0 * score.frame_accuracy.unwrap_or(0.0),
                if score.sequence_match { "ok " } else { "BAD" },
                names(&score.predicted_sequence),
                names(&score.truth_sequence)
            );
        }
        let keys = [
            Some(format!("{} {}", case.scenario, case.noise.as_str())),
            Some(format!("{} {}", set_of(case), case.noise.as_str())),
            whole.then(|| format!("extended {}", case.noise.as_str())),
        ];
        for key in keys.into_iter().flatten() {
            let index = rows
                .iter()
                .position(|(name, _)| *name == key)
                .unwrap_or_else(|| {
                    rows.push((key, Row::default()));
                    rows.len() - 1
                });
            let row = &mut rows[index].1;
            row.demos += 1;
            row.sequences += usize::from(score.sequence_match);
            row.frames += score.frames_scored;
            row.frames_right += score.frame_accuracy.unwrap_or(0.0) * score.frames_scored as f64;
            row.sequential += score.roles.truth_units;
            row.found += score.roles.found;
            row.agreed += score.roles.agreed;
            if let Some(events) = &score.events {
                row.events_truth += events.truth;
                row.events_predicted += events.predicted;
                row.events_matched += events.matched;
            }
        }
    }
    rows.sort_by_key(|(key, _)| set_rank(key));
    println!(
        "| scenario | noise | mode sequence right | frame-wise mode | sequential units found | dominant/reference right | events: precision, recall |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (key, row) in &rows {
        let (scenario, noise) = key.split_once(' ').unwrap_or((key, ""));
        println!(
            "| {scenario} | {noise} | {}/{} ({:.1} %) | {:.2} % | {}/{} | {}/{} | {:.1} %, {:.1} % |",
            row.sequences,
            row.demos,
            100.0 * row.sequences as f64 / row.demos.max(1) as f64,
            100.0 * row.frames_right / row.frames.max(1) as f64,
            row.found,
            row.sequential,
            row.agreed,
            row.found,
            100.0 * row.events_matched as f64 / row.events_predicted.max(1) as f64,
            100.0 * row.events_matched as f64 / row.events_truth.max(1) as f64
        );
    }
}

/// Timing of grasps and releases per scenario and noise: how many true events have a
/// predicted one of their kind, hand and object, the median signed error and the fraction
/// within the profile's tolerance; the standard set's totals (`all`) and the extended set's
/// (`new`) last.
fn events_report(cases: &[Case], only: Option<&String>, params: &AnalysisParams, verbose: bool) {
    let mut rows: Vec<(String, f64, Vec<TimingMatch>)> = Vec::new();
    // With the extended set, its figures as a whole too: the bars hold on it.
    let whole = cases.iter().any(|case| is_extended(case.scenario));
    for case in cases {
        if only.is_some_and(|scenario| scenario != case.scenario) {
            continue;
        }
        let analysed = analyse(case, params);
        let matches = duet_eval::score_event_timing(&analysed);
        let tolerance = timing_tolerance(case.noise);
        if verbose {
            let far: Vec<String> = matches
                .iter()
                .filter(|m| m.error.is_none_or(|error| error.abs() > tolerance))
                .map(|m| {
                    format!(
                        "{} {} {} at {:.2} s: {}",
                        m.kind,
                        m.hand.map_or("?", |hand| hand.as_str()),
                        m.object.as_deref().unwrap_or("?"),
                        m.time,
                        m.error
                            .map_or("missed".to_owned(), |error| format!("{error:+.3} s"))
                    )
                })
                .collect();
            println!("{:<48} {}", case.label(), far.join("; "));
        }
        let keys = [
            Some(format!("{} {}", case.scenario, case.noise.as_str())),
            Some(format!("{} {}", set_of(case), case.noise.as_str())),
            whole.then(|| format!("extended {}", case.noise.as_str())),
        ];
        for key in keys.into_iter().flatten() {
            match rows.iter_mut().find(|(name, _, _)| *name == key) {
                Some((_, _, all)) => all.extend(matches.iter().cloned()),
                None => rows.push((key, tolerance, matches.clone())),
            }
        }
    }
    rows.sort_by_key(|(key, _, _)| set_rank(key));
    println!(
        "| scenario | noise | grasps found | grasp median error | grasps within | releases found | release median error | releases within |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let cells = |summary: &TimingSummary| {
        format!(
            "{}/{} | {} | {:.1} % (±{} s)",
            summary.found,
            summary.events,
            summary
                .median_s
                .map_or("n/a".to_owned(), |median| format!("{median:+.3} s")),
            100.0 * summary.within_fraction().unwrap_or(0.0),
            summary.tolerance_s
        )
    };
    for (key, tolerance, matches) in &rows {
        let (scenario, noise) = key.split_once(' ').unwrap_or((key, ""));
        let of =
            |kind: &str| TimingSummary::of(matches.iter().filter(|m| m.kind == kind), *tolerance);
        println!(
            "| {scenario} | {noise} | {} | {} |",
            cells(&of("grasp")),
            cells(&of("release"))
        );
    }
}

/// The paper's qualitative results beside Duet's segmentation of the same tasks (mocap, 60 Hz,
/// seed 1): the modes in order, idle left out, sequential units with dominant → reference.
fn paper_table(params: &AnalysisParams) {
    let tasks = [
        ("cups", "kitchen 1", "two one-arm units in sequence"),
        ("profiles", "workshop 1", "uncoordinated"),
        (
            "pan_cotransport",
            "kitchen 2",
            "synchronous (an initial or final one-arm unit when the hands do not grasp or release together)",
        ),
        ("box_cotransport", "workshop 2", "synchronous (likewise)"),
        (
            "pan_cover",
            "kitchen 3",
            "one arm, uncoordinated, sequential (cover dominant, pan reference), one arm",
        ),
        (
            "assembly",
            "workshop 3",
            "sequential during the assembly, then synchronous",
        ),
        (
            "pour",
            "KIT pouring",
            "sequential (bottle dominant, cup reference), uncoordinated, one arm",
        ),
    ];
    println!("| task | the paper reports | Duet finds (right-handed) | Duet finds (mirrored) |");
    println!("|---|---|---|---|");
    for (scenario, task, paper) in tasks {
        let found = |mirror: bool| {
            let case = Case {
                scenario,
                noise: duet_synth::Noise::Mocap,
                rate_hz: 60.0,
                mirror,
                seed: 1,
            };
            let analysed = analyse(&case, params);
            let coordination = duet_passes::infer_coordination(
                &analysed.sampled,
                &analysed.graphs,
                &duet_passes::CoordinationParams::default(),
            );
            let units =
                duet_eval::units_as_truth(&coordination, &analysed.graphs, &analysed.sampled);
            let mut parts: Vec<String> = Vec::new();
            for unit in units
                .iter()
                .filter(|unit| unit.mode != duet_synth::truth::Mode::Idle)
            {
                let text = match (unit.dominant.as_deref(), unit.reference.as_deref()) {
                    (Some(dominant), Some(reference)) => {
                        format!("{} ({dominant} → {reference})", unit.mode.as_str())
                    }
                    _ => unit.mode.as_str().to_owned(),
                };
                if parts.last() != Some(&text) || unit.mode == duet_synth::truth::Mode::OneArm {
                    parts.push(text);
                }
            }
            parts.join(", ")
        };
        println!(
            "| {task} (`{scenario}`) | {paper} | {} | {} |",
            found(false),
            found(true)
        );
    }
}

fn analyse(case: &duet_eval::Case, params: &AnalysisParams) -> Analysed {
    match run_case(case, params) {
        Ok(analysed) => analysed,
        Err(error) => {
            eprintln!("error: {error}");
            std::process::exit(1);
        }
    }
}

fn parse_setting(text: &str) -> Option<(&str, f64)> {
    let (name, value) = text.split_once('=')?;
    Some((name, value.parse().ok()?))
}

/// The label-free check of the real takes under `folder` (each sub-folder a take, or the
/// folder itself): per take, or per value of one swept parameter, the worst take's figures.
fn real_report(folder: &str, params: &AnalysisParams, sweep: Option<&str>) {
    use duet_eval::real::{DiskFolder, RealScore, score_real_take};
    let root = std::path::PathBuf::from(folder);
    let mut takes: Vec<std::path::PathBuf> = std::fs::read_dir(&root)
        .map(|entries| {
            entries
                .filter_map(|entry| entry.ok().map(|entry| entry.path()))
                .filter(|path| path.is_dir())
                .collect()
        })
        .unwrap_or_default();
    takes.sort();
    if takes.is_empty() {
        takes.push(root);
    }
    let score = |params: &AnalysisParams| -> Vec<(String, RealScore)> {
        takes
            .iter()
            .flat_map(|take| {
                let name = take
                    .file_name()
                    .map_or_else(String::new, |name| name.to_string_lossy().into_owned());
                match score_real_take(&DiskFolder(take.clone()), params) {
                    Ok(scores) => scores
                        .into_iter()
                        .map(|score| (name.clone(), score))
                        .collect::<Vec<_>>(),
                    Err(error) => {
                        eprintln!("error: {error}");
                        std::process::exit(1);
                    }
                }
            })
            .collect()
    };
    let Some(spec) = sweep else {
        println!(
            "| take | object | off the table | unheld | in the air (analysis) | unheld | short holds inside longer |"
        );
        println!("|---|---|---|---|---|---|---|");
        for (take, score) in score(params) {
            println!(
                "| {take} | {} | {:.1} s | {:.1} % | {:.1} s | {:.1} % | {} |",
                score.object,
                score.off_table_s,
                100.0 * score.off_table_unheld(),
                score.airborne_s,
                100.0 * score.airborne_unheld(),
                score.flickers.len()
            );
        }
        return;
    };
    let Some((name, values)) = spec.split_once('=') else {
        usage(spec)
    };
    println!(
        "| {name} | off the table, unheld (worst take) | in the air, unheld (worst take) | short holds inside longer (all takes) |"
    );
    println!("|---|---|---|---|");
    for value in values.split(',') {
        let mut varied = *params;
        if !value
            .parse::<f64>()
            .is_ok_and(|value| varied.set(name, value))
        {
            usage(spec);
        }
        let scores = score(&varied);
        let worst = |measure: fn(&RealScore) -> f64| {
            scores
                .iter()
                .map(|(_, score)| measure(score))
                .fold(0.0, f64::max)
        };
        println!(
            "| {value} | {:.1} % | {:.1} % | {} |",
            100.0 * worst(RealScore::off_table_unheld),
            100.0 * worst(RealScore::airborne_unheld),
            scores
                .iter()
                .map(|(_, score)| score.flickers.len())
                .sum::<usize>()
        );
    }
}

fn roundtrip_report(cases: &[Case], only: Option<&String>) {
    let cases: Vec<Case> = cases
        .iter()
        .filter(|case| only.is_none_or(|name| case.scenario == name.as_str()))
        .cloned()
        .collect();
    let trips = duet_eval::roundtrip::round_trip_table(&cases);
    println!(
        "DSL → XML → DSL: {} of {} printed programs byte-identical ({} cases without a plan)",
        trips.identical, trips.programs, trips.skipped
    );
    for failure in &trips.failures {
        println!("- {failure}");
    }
    let handovers = duet_eval::roundtrip::handover_table(&cases);
    println!(
        "handover units printed as handover blocks: {} of {} ({} other units printed as one or missed)",
        handovers.printed,
        handovers.handovers,
        handovers.wrong.len()
    );
    for wrong in &handovers.wrong {
        println!("- {wrong}");
    }
}

fn usage(what: &str) -> ! {
    eprintln!(
        "error: '{what}': expected NAME=VALUE (--set) or NAME=V1,V2,… (--sweep) with NAME one of {}",
        AnalysisParams::parameters()
            .iter()
            .map(|parameter| parameter.name)
            .collect::<Vec<_>>()
            .join(", ")
    );
    std::process::exit(2);
}

fn print_debug(label: &str, analysed: &Analysed) {
    println!("== {label}");
    let truth = analysed.demo.truth();
    for unit in &truth.units {
        println!(
            "  truth {:7.3}-{:7.3} {:?} r={:?} l={:?} dom={:?} ref={:?}",
            unit.start, unit.end, unit.mode, unit.right, unit.left, unit.dominant, unit.reference
        );
    }
    for event in &truth.events {
        println!(
            "  event {:7.3} {} {:?} {} on={:?}",
            event.time, event.kind, event.hand, event.object, event.on
        );
    }
    let time = |k: usize| analysed.sampled.clock.time(k);
    for interaction in &analysed.graphs.interactions {
        let name = |node| analysed.graphs.node_name(node, &analysed.sampled);
        let what = match interaction.kind {
            duet_ir::InteractionKind::HandObject { hand, object } => {
                format!("{} -> {}", hand.as_str(), name(object))
            }
            duet_ir::InteractionKind::ObjectObject {
                hand,
                object,
                background,
            } => format!(
                "{}: {} rests on {}",
                hand.as_str(),
                name(object),
                analysed.sampled.entities[background.index()].name
            ),
        };
        println!(
            "  found {:7.3}-{:7.3} {what} mi={:?} holds={:?}",
            time(interaction.start),
            time(interaction.end),
            interaction.mi_bits.map(|mi| (mi * 100.0).round() / 100.0),
            interaction
                .holds
                .iter()
                .map(|(a, b)| (time(*a), time(*b)))
                .collect::<Vec<_>>()
        );
    }
}
