//! `duet simulate`: compiles a demonstration, runs its plan on two simulated Pandas in the world
//! seeded from the demonstration, and checks the replica (every manipulated object within 2 cm
//! and 10° of where the demonstration left it, no safety stop). Also `duet compile --emit
//! rust`, which writes the same plan and world as a Cargo project.
//!
//! The simulation takes a plan and a demonstration to seed the world from
//! ([`simulate_plan`]): today the plan is the demonstration's own; a DSL plan or a
//! BehaviorTree.CPP document plugs in beside it with the recording given by `--demo`.

use std::path::{Path, PathBuf};

use duet_backends::ValidPlan;
use duet_backends::rust::{RustOptions, StdlibDependency};
use duet_backends::simulate::{Replica, replica_text, simulate_demonstration};
use duet_frontend::{Place, ReadError};
use duet_ir::{SampledRecording, SceneGraphs};
use duet_stdlib::runtime::Config;

use crate::RecordingArgs;
use crate::load::load;

/// A demonstration, what the analysis made of it, and where the robots stand.
pub struct Demonstration {
    /// The recording's name as given.
    pub source: String,
    /// The conditioned recording.
    pub sampled: SampledRecording,
    /// Its scene graphs.
    pub scene: SceneGraphs,
    /// The two arms (the manifest's `[robots]`, else side by side on the table).
    pub robots: duet_ir::Robots,
}

/// Reads, analyses and compiles a demonstration into its plan.
pub fn compile_demonstration(
    args: &RecordingArgs,
) -> Result<(Demonstration, ValidPlan), ReadError> {
    let mut progress = crate::progress::Stages::new(3);
    let loaded = load(args)?;
    progress.input(loaded.sampled.clock.frames, loaded.sampled.entities.len());
    progress.stage("detecting interactions");
    let source = args.path.display().to_string();
    let scene = crate::compile::scene_of(&source, &loaded)?;
    progress.stage("planning");
    let (coordination, robots, warnings) = crate::compile::actions_of(&loaded, &scene);
    for warning in warnings {
        eprintln!("warning: {}", warning.message);
    }
    if coordination.primitives.is_empty() {
        return Err(crate::compile::no_plan(&source));
    }
    let plan = crate::compile::demo_plan(&source, &coordination, &scene, &loaded.sampled)?;
    progress.finish();
    Ok((
        Demonstration {
            source,
            sampled: loaded.sampled,
            scene,
            robots,
        },
        plan,
    ))
}

/// Runs `plan` in the world of `demonstration` and checks the replica against it.
pub fn simulate_plan(plan: &ValidPlan, demonstration: &Demonstration) -> Replica {
    simulate_demonstration(
        plan,
        &demonstration.sampled,
        &demonstration.scene,
        &demonstration.robots,
        Config::default(),
    )
}

/// The demonstration to seed the world from and the plan to run: the demonstration's own, or
/// a plan file (`.duet`, `.xml`) run in the world of `--demo RECORDING`.
fn demonstration_and_plan(
    args: &RecordingArgs,
    demo: Option<&Path>,
) -> Result<(Demonstration, ValidPlan), ReadError> {
    let Some(kind) = crate::compile::PlanFile::of(&args.path) else {
        return compile_demonstration(args);
    };
    let Some(demo) = demo else {
        return Err(ReadError::new(
            args.path.display().to_string(),
            Place::File,
            "a plan file needs a demonstration to seed the world from (where the objects and the arms start, where the objects should end)",
        )
        .expected("--demo RECORDING"));
    };
    let plan = crate::compile::read_plan_file(&args.path, kind)?;
    let mut demo_args = args.clone();
    demo_args.path = demo.to_path_buf();
    let (demonstration, _) = compile_demonstration(&demo_args)?;
    Ok((demonstration, plan))
}

/// Runs `duet simulate`: prints the replica; an error (exit status 1) when it fails.
pub fn run(args: &RecordingArgs, demo: Option<&Path>) -> Result<(), ReadError> {
    let (demonstration, plan) = demonstration_and_plan(args, demo)?;
    let replica = simulate_plan(&plan, &demonstration);
    let text = format!(
        "{}: the plan simulated on two Pandas\n{}",
        demonstration.source,
        replica_text(&replica)
    );
    {
        use std::io::Write as _;
        // A closed pipe is not an error of the simulation.
        let _ = std::io::stdout().write_all(text.as_bytes());
    }
    match replica.failures.as_slice() {
        [] => Ok(()),
        [first, rest @ ..] => Err(ReadError::new(
            &demonstration.source,
            Place::File,
            format!(
                "the replica failed: {first}{}",
                if rest.is_empty() {
                    String::new()
                } else {
                    format!(" (and {} more causes above)", rest.len())
                }
            ),
        )),
    }
}

/// Runs `duet compile --emit rust -o DIR`: writes the plan and its world as a Cargo project.
/// `stdlib` is the path of `duet-stdlib` the project depends on, written as given (default:
/// the `stdlib` folder this `duet` was built from, relative to DIR when it can be).
pub fn emit_rust(
    args: &RecordingArgs,
    output: Option<&Path>,
    stdlib: Option<&str>,
    demo: Option<&Path>,
) -> Result<(), ReadError> {
    let source = args.path.display().to_string();
    let Some(dir) = output else {
        return Err(ReadError::new(
            &source,
            Place::File,
            "--emit rust writes a Cargo project: give its folder with -o DIR",
        ));
    };
    let (demonstration, plan) = demonstration_and_plan(args, demo)?;
    let write_error = |path: &Path, error: std::io::Error| {
        ReadError::new(
            path.display().to_string(),
            Place::File,
            format!("cannot write: {error}"),
        )
    };
    std::fs::create_dir_all(dir.join("src")).map_err(|error| write_error(dir, error))?;
    let stdlib = match stdlib {
        Some(path) => path.to_owned(),
        None => default_stdlib(dir),
    };
    let name = args
        .path
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_default();
    let world = duet_backends::simulate::world(
        &demonstration.sampled,
        &demonstration.scene,
        &demonstration.robots,
    );
    let project = duet_backends::rust::emit(
        &plan,
        &world,
        &RustOptions {
            name: name.split('.').next().unwrap_or_default().to_owned(),
            source: source.clone(),
            stdlib: StdlibDependency::Path(stdlib),
        },
    );
    for (path, text) in &project.files {
        let path = dir.join(path);
        std::fs::write(&path, text).map_err(|error| write_error(&path, error))?;
    }
    eprintln!(
        "{source}: a Rust project of {} trees written to {} (run it with `cargo run --manifest-path {}`)",
        plan.plan().trees.len(),
        dir.display(),
        dir.join("Cargo.toml").display()
    );
    Ok(())
}

/// The `stdlib` folder this program was built from, relative to `dir` when both resolve.
fn default_stdlib(dir: &Path) -> String {
    let stdlib = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../stdlib"));
    let stdlib = stdlib.canonicalize().unwrap_or(stdlib);
    match dir.canonicalize() {
        Ok(dir) => relative(&dir, &stdlib).unwrap_or_else(|| stdlib.display().to_string()),
        Err(_) => stdlib.display().to_string(),
    }
}

/// `to` as a path relative to the folder `from` (both absolute), with `/` separators.
fn relative(from: &Path, to: &Path) -> Option<String> {
    let from: Vec<_> = from.components().collect();
    let to: Vec<_> = to.components().collect();
    let common = from.iter().zip(&to).take_while(|(a, b)| a == b).count();
    if common == 0 {
        return None;
    }
    let mut parts: Vec<String> = vec!["..".to_owned(); from.len() - common];
    for component in &to[common..] {
        parts.push(component.as_os_str().to_str()?.to_owned());
    }
    Some(if parts.is_empty() {
        ".".to_owned()
    } else {
        parts.join("/")
    })
}
