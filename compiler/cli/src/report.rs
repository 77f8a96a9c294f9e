//! `duet report`: a recording through the whole pipeline into one self-contained HTML page
//! (`duet-report` draws it; this module does the IO): the segmentation timeline beside the
//! ground truth when a `<stem>.truth.json` lies next to the recording, the evidence over time,
//! the scene graphs, the behaviour tree and its DSL text, the parameters and every warning.
//!
//! A recording that yields no plan still gets its report: the page says why.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use duet_frontend::{Place, ReadError};
use duet_ir::{Code, Diagnostic};

use crate::RecordingArgs;
use crate::load::load;
use crate::progress::Stages;

/// Runs `duet report`.
pub fn run(args: &RecordingArgs, output: Option<&Path>) -> Result<(), ReadError> {
    let mut progress = Stages::new(5);
    let loaded = load(args)?;
    let session = &loaded.session;
    let source = session.source().to_owned();
    progress.input(loaded.sampled.clock.frames, loaded.sampled.entities.len());
    progress.stage("detecting interactions");
    let scene = session.detect(&loaded.sampled)?;
    progress.stage("planning");
    let actions = session.actions(&loaded.sampled, &scene);
    let coordination = &actions.coordination;
    let mut warnings = actions.warnings.clone();

    let mut plan_note = None;
    let mut plan = None;
    let mut dsl = None;
    if coordination.primitives.is_empty() {
        plan_note =
            Some("No hand grasps anything in the demonstration, so it yields no plan.".to_owned());
    } else {
        // The last hand still holding names the note (the left when both do).
        if let Some(held) = duet_driver::still_held(coordination).last() {
            plan_note = Some(format!(
                "The {} hand still holds an object at the end of the recording: the plan ends with its arm holding it at its last pose.",
                held.side.as_str()
            ));
        }
        // The DSL text is the plan as lowered, its standard subtrees still calls; the tree is
        // the plan as `duet compile --emit bt` prints it.
        let lowered = session.lower(coordination, &scene, &loaded.sampled);
        dsl = Some(duet_dsl::print(&lowered));
        match session.check(lowered) {
            Ok(valid) => plan = Some(valid.plan().clone()),
            Err(error) => plan_note = Some(error.message),
        }
    }

    let (truth, truth_warning) = match find_truth(&args.path) {
        Some(path) => match read_truth(&path) {
            Ok(truth) => (Some(truth), None),
            Err(message) => (None, Some(message)),
        },
        None => (None, None),
    };
    if let Some(message) = truth_warning {
        let warning = Diagnostic::warning(Code::Truth, message);
        crate::print_warnings(std::slice::from_ref(&warning));
        warnings.push(warning);
    }

    progress.stage("drawing");
    let parameters: Vec<duet_report::ParameterRow> = duet_driver::Parameters::registry()
        .into_iter()
        .filter(|entry| entry.stage != duet_driver::Stage::Conditioning)
        .map(|entry| duet_report::ParameterRow {
            stage: entry.stage.as_str(),
            name: entry.parameter.name,
            value: session.parameters().get(entry.parameter.name),
            default: entry.parameter.default,
        })
        .collect();
    let html = duet_report::html(&duet_report::Report {
        source: &source,
        sampled: &loaded.sampled,
        scene: &scene,
        coordination,
        plan: plan.as_ref(),
        plan_note: plan_note.as_deref(),
        analysis: &session.parameters().analysis,
        plan_params: &session.parameters().plan,
        parameters: &parameters,
        truth: truth.as_ref(),
        warnings: &warnings,
        dsl: dsl.as_deref(),
    });

    progress.stage("writing");
    match output {
        Some(path) => std::fs::write(path, &html).map_err(|error| {
            ReadError::new(
                path.display().to_string(),
                Place::File,
                format!("cannot write: {error}"),
            )
        })?,
        // A closed pipe is not an error of the recording.
        None => drop(std::io::stdout().write_all(html.as_bytes())),
    }
    progress.finish();
    eprintln!(
        "{source}: report of {} units{}{}",
        coordination.units.len(),
        if truth.is_some() {
            " beside the truth"
        } else {
            ""
        },
        output.map_or(String::new(), |path| format!(
            ", written to {} ({} kB)",
            path.display(),
            html.len().div_ceil(1024)
        ))
    );
    Ok(())
}

/// The truth file beside a recording: `<stem>.truth.json`, where `demo.motive.csv` looks for
/// `demo.motive.truth.json`, then `demo.truth.json`.
fn find_truth(path: &Path) -> Option<PathBuf> {
    let folder = path.parent().unwrap_or_else(|| Path::new(""));
    let name = path.file_name()?.to_string_lossy().into_owned();
    let mut candidates = Vec::new();
    if let Some((stem, _)) = name.rsplit_once('.') {
        candidates.push(folder.join(format!("{stem}.truth.json")));
    }
    if let Some((base, _)) = name.split_once('.') {
        candidates.push(folder.join(format!("{base}.truth.json")));
    }
    if path.is_dir() {
        candidates.push(path.join("truth.json"));
    }
    candidates.into_iter().find(|candidate| candidate.is_file())
}

fn read_truth(path: &Path) -> Result<duet_ir::Truth, String> {
    let display = path.display();
    let bytes = std::fs::read(path).map_err(|error| format!("{display}: cannot read: {error}"))?;
    serde_json::from_slice(&bytes)
        .map_err(|error| format!("{display}: not a truth file, left out of the report: {error}"))
}
