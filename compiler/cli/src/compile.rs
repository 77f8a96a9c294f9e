//! `duet compile`: a recording through the passes to an output: the scene-graph timeline
//! (`--emit scene`) or the Interaction Units (`--emit timeline`, in the truth files' schema, so
//! `duet score` compares them directly). Primitives, plans and their backends come with the
//! later passes.
//!
//! The scene timeline is JSON, run-length compressed: one record per run of frames over which
//! both hands' graphs stay the same, with each graph's nodes and edges (relation, mutual
//! information, relative pose). Keys come in a fixed order and numbers are rounded, so the
//! same recording gives the same bytes.

use std::io::Write as _;

use duet_frontend::{Place, ReadError};
use duet_ir::timeline::{Hands, Timeline, fixed, pose_array};
use duet_ir::{HandGraph, Node, SampledRecording, SceneGraphs, Side};
use duet_passes::{default_robots, detect_interactions, plan_actions};
use serde::Serialize;

use crate::RecordingArgs;
use crate::load::{Loaded, load};
use crate::progress::Stages;

/// What `duet compile` writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    /// The per-frame scene graphs of both hands, run-length compressed (JSON).
    Scene,
    /// The Interaction Units with their coordination modes and primitives (JSON, the truth
    /// files' schema).
    Timeline,
    /// The plan as a BehaviorTree.CPP v4 XML document.
    Bt,
    /// The plan's trees and the scene graphs at each unit's middle frame as Graphviz DOT.
    Dot,
    /// The plan as a Cargo project that runs it on the runtime (`-o DIR`; see `simulate.rs`).
    Rust,
    /// The plan as a program of the task DSL (from a recording: with the prelude's standard
    /// subtrees as calls).
    Dsl,
}

/// Runs `duet compile`.
pub fn run(
    args: &RecordingArgs,
    emit: Emit,
    output: Option<&std::path::Path>,
) -> Result<(), ReadError> {
    if let Some(kind) = PlanFile::of(&args.path) {
        return compile_plan_file(&args.path, kind, emit, output);
    }
    if emit == Emit::Rust {
        return crate::simulate::emit_rust(args, output, None, None);
    }
    let mut progress = Stages::new(4);
    let loaded = load(args)?;
    progress.input(loaded.sampled.clock.frames, loaded.sampled.entities.len());
    progress.stage("detecting interactions");
    let source = args.path.display().to_string();
    let scene = scene_of(&source, &loaded)?;
    progress.stage("planning");
    let (interactions, runs) = (scene.interactions.len(), scene.runs.len());
    let mut summary =
        format!("{interactions} interactions in {runs} runs of identical scene graphs");
    let text = match emit {
        Emit::Scene => scene_json(&source, &scene, &loaded.sampled),
        Emit::Timeline | Emit::Bt | Emit::Dot | Emit::Rust | Emit::Dsl => {
            let (coordination, _, warnings) = actions_of(&loaded, &scene);
            for warning in warnings {
                eprintln!("warning: {}", warning.message);
            }
            // Units per mode, in the order of the modes' table.
            let counts: Vec<String> = [
                duet_ir::Mode::OneArm,
                duet_ir::Mode::Uncoordinated,
                duet_ir::Mode::Synchronous,
                duet_ir::Mode::Sequential,
            ]
            .into_iter()
            .filter_map(|mode| {
                let count = coordination
                    .units
                    .iter()
                    .filter(|unit| unit.mode == mode)
                    .count();
                (count > 0).then(|| format!("{count} {}", mode.as_str()))
            })
            .collect();
            summary = format!(
                "{} units ({}), {} primitives",
                coordination.units.len(),
                counts.join(", "),
                coordination.primitives.len()
            );
            if matches!(emit, Emit::Bt | Emit::Dot) && coordination.primitives.is_empty() {
                return Err(no_plan(&source));
            }
            if matches!(emit, Emit::Bt | Emit::Dot)
                && let Some(last) = coordination.units.last()
            {
                for (side, held) in [(Side::Right, last.right), (Side::Left, last.left)] {
                    let Some(held) = held else { continue };
                    // Since when: the start of the run of units in which this hand holds it.
                    let since = coordination
                        .units
                        .iter()
                        .rev()
                        .take_while(|unit| {
                            if side == Side::Right {
                                unit.right.is_some()
                            } else {
                                unit.left.is_some()
                            }
                        })
                        .last()
                        .map_or(last.start, |unit| unit.start);
                    return Err(ReadError::new(
                        &source,
                        Place::Entity {
                            name: scene.node_name(held, &loaded.sampled),
                            time_s: Some(loaded.sampled.clock.time(since)),
                        },
                        format!(
                            "the {} hand holds it from here to the end of the recording and never releases it, so the plan would end with an arm still holding",
                            side.as_str()
                        ),
                    )
                    .expected("a demonstration that ends with both hands free"));
                }
            }
            if emit == Emit::Dsl {
                duet_dsl::print(&duet_passes::lower_plan(
                    &coordination,
                    &scene,
                    &loaded.sampled,
                ))
            } else if emit == Emit::Dot {
                let plan = demo_plan(&source, &coordination, &scene, &loaded.sampled)?;
                duet_report::dot(Some(plan.plan()), &coordination, &scene, &loaded.sampled)
            } else if emit == Emit::Bt {
                let plan = demo_plan(&source, &coordination, &scene, &loaded.sampled)?;
                duet_backends::btcpp::emit(&plan)
            } else {
                timeline_json(&source, &coordination, &scene, &loaded.sampled)
            }
        }
    };
    progress.stage("writing");
    write_output(output, &text)?;
    progress.finish();
    eprintln!(
        "{source}: {summary}{}",
        output.map_or(String::new(), |path| format!(
            ", written to {}",
            path.display()
        ))
    );
    Ok(())
}

/// Writes `text` to `output`, or to standard output.
fn write_output(output: Option<&std::path::Path>, text: &str) -> Result<(), ReadError> {
    match output {
        Some(path) => std::fs::write(path, text).map_err(|error| {
            ReadError::new(
                path.display().to_string(),
                Place::File,
                format!("cannot write: {error}"),
            )
        })?,
        // A closed pipe (`duet compile x | head`) is not an error of the recording.
        None => drop(std::io::stdout().write_all(text.as_bytes())),
    }
    Ok(())
}

/// A plan given as a file rather than a recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanFile {
    /// A program of the task DSL (`.duet`).
    Dsl,
    /// A BehaviorTree.CPP v4 document (`.xml`) that uses the catalog's nodes.
    Xml,
}

impl PlanFile {
    /// The kind of plan file `path` is, by its extension; `None` for a recording.
    pub fn of(path: &std::path::Path) -> Option<PlanFile> {
        match path.extension().and_then(|extension| extension.to_str()) {
            Some("duet") => Some(PlanFile::Dsl),
            Some("xml") => Some(PlanFile::Xml),
            _ => None,
        }
    }
}

/// Reads a plan file — a DSL program (checked, its calls expanded) or a BehaviorTree.CPP XML
/// document — and checks the plan against the catalog.
pub fn read_plan_file(
    path: &std::path::Path,
    kind: PlanFile,
) -> Result<duet_backends::ValidPlan, ReadError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|error| ReadError::new(&source, Place::File, format!("cannot read: {error}")))?;
    let plan = match kind {
        PlanFile::Dsl => {
            duet_dsl::compile(&source, &text, &mut crate::check::load_import).map_err(
                |rendered| {
                    ReadError::new(
                        &source,
                        Place::File,
                        format!("the program does not check:\n{}", rendered.trim_end()),
                    )
                },
            )?
        }
        PlanFile::Xml => duet_dsl::import_xml(&text).map_err(|error| {
            ReadError::new(
                &source,
                Place::Line(error.line as u64),
                format!("<{}>: {}", error.node, error.problem),
            )
            .expected("a BehaviorTree.CPP v4 document that uses only those nodes (`duet catalog --emit btcpp-model` lists the catalog's ports)")
        })?,
    };
    duet_backends::validate(plan).map_err(|error| {
        ReadError::new(
            &source,
            Place::File,
            format!("the plan is invalid: {error}"),
        )
    })
}

/// `duet compile PLAN.duet|PLAN.xml`: the plan checked against the catalog, written as a
/// behaviour tree (`--emit bt`) or a DSL program (`--emit dsl`). The other outputs need a
/// demonstration.
fn compile_plan_file(
    path: &std::path::Path,
    kind: PlanFile,
    emit: Emit,
    output: Option<&std::path::Path>,
) -> Result<(), ReadError> {
    let source = path.display().to_string();
    let plan = read_plan_file(path, kind)?;
    let text = match emit {
        Emit::Bt => duet_backends::btcpp::emit(&plan),
        Emit::Dsl => duet_dsl::print(plan.plan()),
        Emit::Scene | Emit::Timeline | Emit::Dot | Emit::Rust => {
            return Err(ReadError::new(
                &source,
                Place::File,
                "this output needs a demonstration (its scene graphs and units); a plan file gives only the plan",
            )
            .expected("--emit bt or --emit dsl for a plan file, or --emit rust with --demo RECORDING to seed the world from"));
        }
    };
    write_output(output, &text)?;
    let leaves = plan.plan().leaves().len();
    eprintln!(
        "{source}: {} trees, {leaves} leaves{}",
        plan.plan().trees.len(),
        output.map_or(String::new(), |path| format!(
            ", written to {}",
            path.display()
        ))
    );
    Ok(())
}

/// A demonstration's scene graphs, checked: where every command that analyses a recording
/// starts.
pub fn scene_of(source: &str, loaded: &Loaded) -> Result<SceneGraphs, ReadError> {
    let scene = detect_interactions(&loaded.sampled, &loaded.analysis);
    duet_ir::validate_scene(&scene, &loaded.sampled)
        .map_err(|error| ReadError::new(source, Place::File, format!("internal error: {error}")))?;
    Ok(scene)
}

/// A demonstration's units and primitives, allocated to the manifest's robots (or the default
/// ones), with the robots and a warning for every pose no arm reaches.
pub fn actions_of(
    loaded: &Loaded,
    scene: &SceneGraphs,
) -> (
    duet_ir::Coordination,
    duet_ir::Robots,
    Vec<duet_ir::Warning>,
) {
    let robots = loaded
        .robots
        .unwrap_or_else(|| default_robots(&loaded.sampled));
    let (coordination, warnings) = plan_actions(&loaded.sampled, scene, &loaded.plan, &robots);
    (coordination, robots, warnings)
}

/// The error of a demonstration in which nobody grasps anything.
pub fn no_plan(source: &str) -> ReadError {
    ReadError::new(
        source,
        Place::File,
        "no hand grasps anything in the demonstration, so it yields no plan",
    )
    .expected("a recording in which a hand manipulates an object (see `duet compile --emit scene`)")
}

/// A lowered plan with its standard subtrees expanded from the DSL prelude, checked against
/// the catalog; the problem as text.
pub fn checked_plan(lowered: duet_ir::Plan) -> Result<duet_backends::ValidPlan, String> {
    let plan = duet_dsl::expand(lowered).map_err(|error| error.to_string())?;
    duet_backends::validate(plan).map_err(|error| error.to_string())
}

/// The plan of a demonstration's units: lowered, expanded and checked ([`checked_plan`]).
pub fn demo_plan(
    source: &str,
    coordination: &duet_ir::Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Result<duet_backends::ValidPlan, ReadError> {
    checked_plan(duet_passes::lower_plan(coordination, scene, sampled)).map_err(|error| {
        ReadError::new(
            source,
            Place::File,
            format!("internal error: the plan is invalid: {error}"),
        )
    })
}

#[derive(Serialize)]
struct SceneFile<'a> {
    source: &'a str,
    rate_hz: f64,
    frames: usize,
    duration_s: f64,
    hands: Hands<Option<String>>,
    unities: Vec<UnityRecord>,
    runs: Vec<RunRecord>,
}

#[derive(Serialize)]
struct UnityRecord {
    name: String,
    members: Vec<String>,
    co_information_bits: f64,
}

#[derive(Serialize)]
struct RunRecord {
    start: f64,
    end: f64,
    start_frame: usize,
    end_frame: usize,
    right: GraphRecord,
    left: GraphRecord,
}

#[derive(Serialize)]
struct GraphRecord {
    nodes: Vec<String>,
    edges: Vec<EdgeRecord>,
}

#[derive(Serialize)]
struct EdgeRecord {
    from: String,
    to: String,
    relation: &'static str,
    mi_bits: Option<f64>,
    /// Tail pose in the tip's frame: x, y, z (m), qx, qy, qz, qw.
    pose: [f64; 7],
}

fn graph_record(graph: &HandGraph, scene: &SceneGraphs, sampled: &SampledRecording) -> GraphRecord {
    GraphRecord {
        nodes: graph
            .nodes()
            .map(|node| scene.node_name(node, sampled))
            .collect(),
        edges: graph
            .all_edges()
            .map(|(from, to, edge)| EdgeRecord {
                from: scene.node_name(from, sampled),
                to: scene.node_name(to, sampled),
                relation: edge.relation.as_str(),
                mi_bits: edge.mi_bits.map(fixed),
                pose: pose_array(&edge.relative_pose),
            })
            .collect(),
    }
}

fn timeline_json(
    source: &str,
    coordination: &duet_ir::Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> String {
    Timeline::new(source, coordination, scene, sampled).to_json()
}

fn scene_json(source: &str, scene: &SceneGraphs, sampled: &SampledRecording) -> String {
    let time =
        |frame: usize| fixed(frame.min(scene.frames.saturating_sub(1)) as f64 / scene.rate_hz);
    let hand = |side: Side| scene.hand_name(side, sampled).map(str::to_owned);
    let file = SceneFile {
        source,
        rate_hz: fixed(scene.rate_hz),
        frames: scene.frames,
        duration_s: fixed(sampled.duration_s()),
        hands: Hands {
            right: hand(Side::Right),
            left: hand(Side::Left),
        },
        unities: scene
            .unities
            .iter()
            .enumerate()
            .map(|(index, unity)| UnityRecord {
                name: scene.node_name(Node::Unity(duet_ir::UnityId(index as u32)), sampled),
                members: unity
                    .members
                    .iter()
                    .map(|&id| sampled.entity_name(id).to_owned())
                    .collect(),
                co_information_bits: fixed(unity.co_information_bits),
            })
            .collect(),
        runs: scene
            .runs
            .iter()
            .map(|run| RunRecord {
                start: time(run.start),
                end: time(run.end),
                start_frame: run.start,
                end_frame: run.end,
                right: graph_record(&run.right, scene, sampled),
                left: graph_record(&run.left, scene, sampled),
            })
            .collect(),
    };
    let mut text = serde_json::to_string_pretty(&file).unwrap_or_default();
    text.push('\n');
    text
}
