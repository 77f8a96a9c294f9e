//! `duet fmt [--check] FILE…`: rewrites task programs in the canonical layout, comments kept.
//! With `--check` nothing is written: the files that would change are listed on stdout and the
//! exit status is 1. A file that does not parse is an error (its diagnostic on stderr, status 1).

use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `duet fmt`.
#[derive(Debug, Clone, clap::Args)]
pub struct FmtArgs {
    /// Write nothing; list the files that are not formatted and exit with status 1 if any.
    #[arg(long)]
    pub check: bool,
    /// The programs to format.
    #[arg(required = true, value_name = "FILE.duet")]
    pub files: Vec<PathBuf>,
}

/// Runs `duet fmt`.
pub fn run(args: &FmtArgs) -> ExitCode {
    let mut failed = false;
    for file in &args.files {
        let name = file.display().to_string();
        let text = match std::fs::read_to_string(file) {
            Ok(text) => text,
            Err(error) => {
                eprintln!("error: {name}: {error}");
                failed = true;
                continue;
            }
        };
        let formatted = match duet_dsl::format(&name, &text) {
            Ok(formatted) => formatted,
            Err(report) => {
                eprint!("{}", report.render());
                failed = true;
                continue;
            }
        };
        if formatted == text {
            continue;
        }
        if args.check {
            println!("{name}");
            failed = true;
        } else if let Err(error) = std::fs::write(file, formatted) {
            eprintln!("error: {name}: {error}");
            failed = true;
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}
