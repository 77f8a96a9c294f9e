//! `duet compile --emit rust -o DIR`: the plan and the world of its demonstration as a Cargo
//! project that runs it on the runtime (simulated, or the real arms through franka-rs).

use std::path::{Path, PathBuf};

use duet_backends::rust::{RustOptions, StdlibDependency};
use duet_frontend::{Place, ReadError};
use duet_ir::Code;

use crate::RecordingArgs;
use crate::plan_file::demonstration_and_plan;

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
        return Err(ReadError::error(
            Code::Parameter,
            &source,
            Place::File,
            "--emit rust writes a Cargo project: give its folder with -o DIR",
        ));
    };
    let (demonstration, plan) = demonstration_and_plan(args, demo)?;
    let write_error = |path: &Path, error: std::io::Error| {
        ReadError::error(
            Code::Io,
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
