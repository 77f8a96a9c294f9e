//! `duet`: compiles recorded bimanual demonstrations into dual-arm robot plans.
//!
//! This file is only the command line: it parses arguments, calls a command, prints its error
//! and sets the exit status (1 for bad input). The commands live in their own modules; all
//! file IO of the program happens in [`load`] and in the commands' output code.

mod check;
mod compile;
mod emit_rust;
mod fmt;
mod inspect;
mod load;
mod plan_file;
mod progress;
mod report;
mod score;
mod simulate;
mod synth;

use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

/// Compile a recorded human bimanual demonstration into a plan for two robot arms.
#[derive(Debug, Parser)]
#[command(name = "duet", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Show what a recording holds: format, frame, rate, entities, coverage, gaps, warnings.
    Inspect {
        #[command(flatten)]
        recording: RecordingArgs,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Compile a recording to a BehaviorTree.CPP v4 plan (`--emit bt`, the default), its
    /// Interaction Units and primitives (`--emit timeline`) or its scene graphs (`--emit scene`).
    Compile {
        #[command(flatten)]
        recording: RecordingArgs,
        /// What to write.
        #[arg(long, value_enum, default_value = "bt")]
        emit: compile::Emit,
        /// Write here instead of standard output.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<std::path::PathBuf>,
        /// `--emit rust`: the path of duet-stdlib that the project depends on, written as given
        /// (default: the stdlib this duet was built from, relative to the project's folder).
        #[arg(long, value_name = "PATH")]
        stdlib: Option<String>,
        /// `--emit rust` of a plan file: the demonstration whose world the project starts in.
        #[arg(long, value_name = "RECORDING")]
        demo: Option<std::path::PathBuf>,
        /// `--emit dsl` of a plan file: a library of subtree definitions whose shapes fold
        /// back into calls, as the prelude's do (repeatable; read relative to the current
        /// folder, imported by the printed program as written).
        #[arg(long = "import", value_name = "FILE.duet")]
        imports: Vec<String>,
    },
    /// Compile a demonstration and run its plan on two simulated Pandas: per object the final
    /// pose against the demonstration's, the robots' time against the human's, any safety
    /// stop. Exit status 1 when the replica fails.
    Simulate {
        #[command(flatten)]
        recording: RecordingArgs,
        /// For a plan file (`.duet`, `.xml`): the demonstration to seed the world from and to
        /// compare the replica with.
        #[arg(long, value_name = "RECORDING")]
        demo: Option<std::path::PathBuf>,
        /// The world that judges the replica: mujoco (physics, the default in a build with the
        /// `mujoco` feature), kinematic (the default otherwise) or both, side by side.
        #[arg(long, value_enum, value_name = "ENGINE")]
        engine: Option<simulate::EngineChoice>,
        /// Print the verdict as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Draw what Duet saw and made of a recording as one self-contained HTML page: the
    /// segmentation (beside <stem>.truth.json when there is one), the evidence over time, the
    /// scene graphs, the behaviour tree, the parameters and the warnings.
    Report {
        #[command(flatten)]
        recording: RecordingArgs,
        /// Write here instead of standard output.
        #[arg(short = 'o', long = "output", value_name = "FILE")]
        output: Option<std::path::PathBuf>,
    },
    /// Check task programs (`.duet`): syntax, names, types, arms, grasps. Exit status 1
    /// on any error.
    Check(check::CheckArgs),
    /// Rewrite task programs in the canonical layout (`--check`: list the files that
    /// would change, exit status 1).
    Fmt(fmt::FmtArgs),
    /// Print the catalog of custom behaviour-tree nodes that Duet's plans use.
    Catalog {
        /// The form: a BehaviorTree.CPP v4 `<TreeNodesModel>` to check node registrations
        /// against.
        #[arg(long, value_enum, default_value = "btcpp-model")]
        emit: CatalogForm,
    },
    /// Print every parameter of the pipeline and the runtime, with its unit, default and meaning
    /// (the book's chapter "Parameters", as Markdown).
    Parameters,
    /// Generate a synthetic demonstration with its scene manifest and ground truth.
    Synth(synth::SynthArgs),
    /// Score a predicted timeline against a truth file.
    Score {
        /// The prediction: units (and optionally events or primitives) in the truth schema.
        prediction: std::path::PathBuf,
        /// The truth file (`<stem>.truth.json`).
        truth: std::path::PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// The forms `duet catalog` prints.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum CatalogForm {
    /// A BehaviorTree.CPP v4 document holding the `<TreeNodesModel>`.
    BtcppModel,
    /// A Markdown chapter with one section per node (the book's "The node catalog").
    Markdown,
}

/// How to find and read a recording; shared by every command that reads one.
#[derive(Debug, Clone, Args)]
pub struct RecordingArgs {
    /// The recording: a .csv, .mcap or Motive .csv file, or a KIT take folder.
    pub path: std::path::PathBuf,
    /// The scene manifest (default: <stem>.scene.toml beside the recording, or scene.toml in
    /// its folder).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<std::path::PathBuf>,
    /// MCAP: the fixed frame to express every pose in (default: the root of the tf tree).
    #[arg(long, value_name = "NAME")]
    pub frame: Option<String>,
    /// MCAP: read only this topic (repeatable).
    #[arg(long = "topic", value_name = "TOPIC")]
    pub topics: Vec<String>,
    /// Rate of the uniform clock in Hz (default: the native rate). For a KIT take, which has
    /// no timestamps, this is its frame rate (default 30).
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// The entity that is the right hand (overrides the manifest).
    #[arg(long, value_name = "NAME")]
    pub right_hand: Option<String>,
    /// The entity that is the left hand (overrides the manifest).
    #[arg(long, value_name = "NAME")]
    pub left_hand: Option<String>,
    /// Longest gap in seconds that is still interpolated (default 0.25).
    #[arg(long, value_name = "SECONDS")]
    pub max_gap: Option<f64>,
    /// Samples implying a faster motion in m/s are dropped (default 5).
    #[arg(long, value_name = "M_PER_S")]
    pub max_speed: Option<f64>,
}

/// Prints warnings on stderr, one a line.
pub fn print_warnings(warnings: &[duet_ir::Diagnostic]) {
    for warning in warnings {
        eprintln!("{}: {warning}", warning.severity.as_str());
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Inspect { recording, json } => inspect::run(recording, *json),
        Command::Compile {
            recording,
            emit: compile::Emit::Rust,
            output,
            stdlib,
            demo,
            imports,
        } => compile::imports_allowed(recording, compile::Emit::Rust, imports).and_then(|()| {
            emit_rust::emit_rust(
                recording,
                output.as_deref(),
                stdlib.as_deref(),
                demo.as_deref(),
            )
        }),
        Command::Compile {
            recording,
            emit,
            output,
            imports,
            ..
        } => compile::run(recording, *emit, output.as_deref(), imports),
        Command::Simulate {
            recording,
            demo,
            engine,
            json,
        } => simulate::run(recording, demo.as_deref(), *engine, *json),
        Command::Report { recording, output } => report::run(recording, output.as_deref()),
        Command::Check(args) => return check::run(args),
        Command::Fmt(args) => return fmt::run(args),
        Command::Catalog { emit } => {
            use std::io::Write as _;
            let text = match emit {
                CatalogForm::BtcppModel => duet_stdlib::catalog::btcpp_model(),
                CatalogForm::Markdown => duet_stdlib::catalog::markdown(),
            };
            // A closed pipe is not an error of the catalog.
            let _ = std::io::stdout().write_all(text.as_bytes());
            Ok(())
        }
        Command::Parameters => {
            use std::io::Write as _;
            // A closed pipe is not an error of the registry.
            let _ = std::io::stdout().write_all(duet_driver::Parameters::markdown().as_bytes());
            Ok(())
        }
        Command::Synth(args) => return synth::exit(synth::run(args)),
        Command::Score {
            prediction,
            truth,
            json,
        } => return synth::exit(score::run(prediction, truth, *json)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::from(1)
        }
    }
}
