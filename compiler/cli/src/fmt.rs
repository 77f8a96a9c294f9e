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
    crate::check::each_program(&args.files, |file, name, text| {
        let formatted = match duet_dsl::format(name, &text) {
            Ok(formatted) => formatted,
            Err(report) => {
                eprint!("{}", report.render());
                return false;
            }
        };
        if formatted == text {
            return true;
        }
        if args.check {
            println!("{name}");
            false
        } else if let Err(error) = std::fs::write(file, formatted) {
            eprintln!("error: {name}: {error}");
            false
        } else {
            true
        }
    })
}
