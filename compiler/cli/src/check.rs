//! `duet check FILE.duet…`: parses and checks task programs (names against the catalog and
//! the prelude, argument types, arms used twice at once, releases of what is not held, keys
//! read before written). Diagnostics go to stderr; the exit status is 1 when any file has an
//! error. Imports are read here, relative to the importing file (`duet-dsl` does no IO).

use std::path::{Component, Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `duet check`.
#[derive(Debug, Clone, clap::Args)]
pub struct CheckArgs {
    /// The programs to check.
    #[arg(required = true, value_name = "FILE.duet")]
    pub files: Vec<PathBuf>,
}

/// `importer`'s folder joined with `path`, `.` and `..` resolved where they can be, so that a
/// file imported twice by different routes is read once.
pub fn resolve(path: &str, importer: &str) -> PathBuf {
    let joined = Path::new(importer)
        .parent()
        .unwrap_or(Path::new(""))
        .join(path);
    let mut out = PathBuf::new();
    for component in joined.components() {
        match component {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            Component::Prefix(_) | Component::RootDir | Component::Normal(_) => {
                out.push(component.as_os_str());
            }
        }
    }
    out
}

/// The loader the commands give `duet-dsl`: reads an import relative to its importer.
pub fn load_import(path: &str, importer: &str) -> Result<duet_dsl::Loaded, String> {
    let resolved = resolve(path, importer);
    std::fs::read_to_string(&resolved)
        .map(|text| duet_dsl::Loaded {
            name: resolved.display().to_string(),
            text,
        })
        .map_err(|error| format!("{}: {error}", resolved.display()))
}

/// Runs `work` on each program of `files` (its path, its name as shown, its text) and exits
/// with status 1 when a file cannot be read or `work` says it failed; every file is tried.
pub fn each_program(
    files: &[PathBuf],
    mut work: impl FnMut(&Path, &str, String) -> bool,
) -> ExitCode {
    let mut failed = false;
    for file in files {
        let name = file.display().to_string();
        match std::fs::read_to_string(file) {
            Ok(text) => failed |= !work(file, &name, text),
            Err(error) => {
                eprintln!("error: {name}: {error}");
                failed = true;
            }
        }
    }
    if failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    }
}

/// Runs `duet check`.
pub fn run(args: &CheckArgs) -> ExitCode {
    each_program(&args.files, |_, name, text| {
        match duet_dsl::check(name, &text, &mut load_import) {
            Ok(checked) => {
                let plan = checked.plan();
                let count =
                    |n: usize, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
                println!(
                    "{name}: ok ({}, {})",
                    count(plan.trees.len(), "tree"),
                    count(plan.leaves().len(), "node")
                );
                true
            }
            Err(report) => {
                eprint!("{}", report.render());
                false
            }
        }
    })
}
