//! Plans given as files rather than recordings: DSL programs (`.duet`) and BehaviorTree.CPP
//! XML documents (`.xml`), read, checked and validated against the catalog; and, for the
//! commands that run a plan, the demonstration that seeds its world.

use std::path::Path;

use duet_backends::ValidPlan;
use duet_frontend::{Place, ReadError};
use duet_ir::Code;

use crate::RecordingArgs;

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
pub fn read_plan_file(path: &std::path::Path, kind: PlanFile) -> Result<ValidPlan, ReadError> {
    let source = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| {
        ReadError::error(
            Code::Io,
            &source,
            Place::File,
            format!("cannot read: {error}"),
        )
    })?;
    let plan = match kind {
        PlanFile::Dsl => {
            duet_dsl::compile(&source, &text, &mut crate::check::load_import).map_err(
                |rendered| {
                    ReadError::error(
                        Code::PlanFile,
                        &source,
                        Place::File,
                        format!("the program does not check:\n{}", rendered.trim_end()),
                    )
                },
            )?
        }
        PlanFile::Xml => duet_dsl::import_xml(&text).map_err(|error| {
            ReadError::error(
                Code::PlanFile,
                &source,
                Place::Line(error.line as u64),
                format!("<{}>: {}", error.node, error.problem),
            )
            .expected("a BehaviorTree.CPP v4 document that uses only those nodes (`duet catalog --emit btcpp-model` lists the catalog's ports)")
        })?,
    };
    duet_backends::validate(plan).map_err(|error| {
        ReadError::error(
            error.code,
            &source,
            Place::File,
            format!("the plan is invalid: {error}"),
        )
    })
}

/// A demonstration compiled for a command that runs its plan: the session, the conditioned
/// recording, its scene graphs and robots.
pub struct Demonstration {
    /// The session that compiled it.
    pub session: duet_driver::Session,
    /// The conditioned recording.
    pub sampled: duet_ir::SampledRecording,
    /// Its scene graphs.
    pub scene: duet_ir::SceneGraphs,
    /// The two arms (the manifest's `[robots]`, else side by side on the table).
    pub robots: duet_ir::Robots,
}

/// Reads, analyses and compiles a demonstration into its plan, with the driver's rules.
pub fn compile_demonstration(
    args: &RecordingArgs,
) -> Result<(Demonstration, ValidPlan), ReadError> {
    let mut progress = crate::progress::Stages::new(3);
    let loaded = crate::load::load(args)?;
    progress.input(loaded.sampled.clock.frames, loaded.sampled.entities.len());
    progress.stage("detecting interactions");
    let session = loaded.session;
    let scene = session.detect(&loaded.sampled)?;
    progress.stage("planning");
    let actions = session.actions(&loaded.sampled, &scene);
    crate::print_warnings(&actions.warnings);
    let plan = session.plan(&actions.coordination, &scene, &loaded.sampled)?;
    progress.finish();
    Ok((
        Demonstration {
            session,
            sampled: loaded.sampled,
            scene,
            robots: actions.robots,
        },
        plan,
    ))
}

/// The demonstration to seed the world from and the plan to run: the demonstration's own, or
/// a plan file (`.duet`, `.xml`) run in the world of `--demo RECORDING`.
pub fn demonstration_and_plan(
    args: &RecordingArgs,
    demo: Option<&Path>,
) -> Result<(Demonstration, ValidPlan), ReadError> {
    let Some(kind) = PlanFile::of(&args.path) else {
        return compile_demonstration(args);
    };
    let Some(demo) = demo else {
        return Err(ReadError::error(
            Code::NeedsDemonstration,
            args.path.display().to_string(),
            Place::File,
            "a plan file needs a demonstration to seed the world from (where the objects and the arms start, where the objects should end)",
        )
        .expected("--demo RECORDING"));
    };
    let plan = read_plan_file(&args.path, kind)?;
    let mut demo_args = args.clone();
    demo_args.path = demo.to_path_buf();
    let (demonstration, _) = compile_demonstration(&demo_args)?;
    Ok((demonstration, plan))
}
