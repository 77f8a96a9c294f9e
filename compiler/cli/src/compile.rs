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

use duet_backends::btcpp;
use duet_frontend::{Place, ReadError};
use duet_ir::timeline::{Hands, Timeline, fixed, pose_array};
use duet_ir::{HandGraph, Node, SampledRecording, SceneGraphs, Side};
use serde::Serialize;

use crate::RecordingArgs;
use crate::load::load;
use crate::plan_file::{PlanFile, read_plan_file};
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

/// `--import` is for the DSL printed from a plan file only: anywhere else it would change
/// nothing, which is an error rather than silence.
pub fn imports_allowed(
    args: &RecordingArgs,
    emit: Emit,
    imports: &[String],
) -> Result<(), ReadError> {
    if imports.is_empty() || (emit == Emit::Dsl && PlanFile::of(&args.path).is_some()) {
        return Ok(());
    }
    Err(ReadError::new(
        args.path.display().to_string(),
        Place::File,
        "--import names a library whose shapes fold back into calls, which only the DSL printed from a plan file has",
    )
    .expected("--emit dsl with a plan file (.xml or .duet)"))
}

/// Runs `duet compile`.
pub fn run(
    args: &RecordingArgs,
    emit: Emit,
    output: Option<&std::path::Path>,
    imports: &[String],
) -> Result<(), ReadError> {
    imports_allowed(args, emit, imports)?;
    if let Some(kind) = PlanFile::of(&args.path) {
        return compile_plan_file(&args.path, kind, emit, output, imports);
    }
    let mut progress = Stages::new(4);
    let loaded = load(args)?;
    progress.input(loaded.sampled.clock.frames, loaded.sampled.entities.len());
    progress.stage("detecting interactions");
    let session = &loaded.session;
    let source = session.source().to_owned();
    let sampled = &loaded.sampled;
    let scene = session.detect(sampled)?;
    progress.stage("planning");
    let (interactions, runs) = (scene.interactions.len(), scene.runs.len());
    let mut summary =
        format!("{interactions} interactions in {runs} runs of identical scene graphs");
    let text = match emit {
        Emit::Scene => scene_json(&source, &scene, sampled),
        Emit::Timeline | Emit::Bt | Emit::Dot | Emit::Rust | Emit::Dsl => {
            let actions = session.actions(sampled, &scene);
            crate::print_warnings(&actions.warnings);
            let coordination = &actions.coordination;
            summary = units_summary(coordination);
            match emit {
                Emit::Dsl => duet_dsl::print(&session.lower(coordination, &scene, sampled)),
                Emit::Dot => {
                    let plan = session.plan(coordination, &scene, sampled)?;
                    duet_report::dot(Some(plan.plan()), coordination, &scene, sampled)
                }
                Emit::Bt | Emit::Rust => {
                    btcpp::emit(&session.plan(coordination, &scene, sampled)?)
                }
                Emit::Timeline | Emit::Scene => {
                    timeline_json(&source, coordination, &scene, sampled)
                }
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

/// Units per mode (idle time is not a unit of work), and the primitives.
fn units_summary(coordination: &duet_ir::Coordination) -> String {
    let counts: Vec<String> = coordination
        .units_per_mode()
        .into_iter()
        .filter(|&(mode, _)| mode != duet_ir::Mode::Idle)
        .map(|(mode, count)| format!("{count} {}", mode.as_str()))
        .collect();
    format!(
        "{} units ({}), {} primitives",
        coordination.units.len(),
        counts.join(", "),
        coordination.primitives.len()
    )
}

/// Writes `text` to `output`, or to standard output.
pub fn write_output(output: Option<&std::path::Path>, text: &str) -> Result<(), ReadError> {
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

/// `duet compile PLAN.duet|PLAN.xml`: the plan checked against the catalog, written as a
/// behaviour tree (`--emit bt`) or a DSL program (`--emit dsl`: the shapes of the prelude and
/// of the `--import` libraries, and of a program's own imports, folded back into calls). The
/// other outputs need a demonstration.
fn compile_plan_file(
    path: &std::path::Path,
    kind: PlanFile,
    emit: Emit,
    output: Option<&std::path::Path>,
    imports: &[String],
) -> Result<(), ReadError> {
    let source = path.display().to_string();
    let plan = read_plan_file(path, kind)?;
    let text = match emit {
        Emit::Bt => duet_backends::btcpp::emit(&plan),
        Emit::Dsl => program_of(path, kind, plan.plan(), imports)?,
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

/// The DSL program of a plan read from a file: folded with the prelude, the program's own
/// imports (a `.duet` file's, printed as it writes them) and the `--import` libraries (read
/// relative to the current folder, printed as given). A tree whose ID cannot name a tree of a
/// program (`Unit 1`) prints under a name that can, with its ID: `tree Unit_1 as "Unit 1"`.
fn program_of(
    path: &std::path::Path,
    kind: PlanFile,
    plan: &duet_ir::Plan,
    imports: &[String],
) -> Result<String, ReadError> {
    let source = path.display().to_string();
    let own = match kind {
        PlanFile::Dsl => own_imports(path)?,
        PlanFile::Xml => Vec::new(),
    };
    let loaded: Vec<String> = own
        .iter()
        .map(|import| crate::check::resolve(import, &source).display().to_string())
        .chain(imports.iter().cloned())
        .collect();
    let library =
        duet_dsl::library("", &loaded, &mut crate::check::load_import).map_err(|report| {
            ReadError::error(
                duet_ir::Code::PlanFile,
                &source,
                Place::File,
                format!(
                    "the libraries to fold with do not check:\n{}",
                    report.render().trim_end()
                ),
            )
        })?;
    let folded = duet_dsl::fold(plan.clone(), &library);
    let printed: Vec<String> = own.into_iter().chain(imports.iter().cloned()).collect();
    Ok(duet_dsl::print_program(&folded, &library, &printed))
}

/// The paths a program's file imports, as it writes them.
fn own_imports(path: &std::path::Path) -> Result<Vec<String>, ReadError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| {
        ReadError::error(
            duet_ir::Code::Io,
            &source,
            Place::File,
            format!("cannot read: {error}"),
        )
    })?;
    let file = duet_dsl::parse(&source, &text).map_err(|report| {
        ReadError::error(
            duet_ir::Code::Syntax,
            &source,
            Place::File,
            report.render().trim_end().to_owned(),
        )
    })?;
    Ok(file
        .items
        .iter()
        .filter_map(|item| match item {
            duet_dsl::ast::Item::Import(import) => Some(import.path.text.clone()),
            duet_dsl::ast::Item::Objects(_) | duet_dsl::ast::Item::Tree(_) => None,
        })
        .collect())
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
