//! The helpers the end-to-end tests share: where the repository is, running the `duet`
//! binary and the snapshot document of a run, the recordings and programs the repository
//! ships, scratch folders, what a test does when a tool it needs (BehaviorTree.CPP in
//! `.venv`, Chromium) is missing, and the mutation tests' random numbers.
//!
//! The test targets of `tests/*.rs` include it as `mod common;`; crates whose tests live beside
//! them include it by path (`#[path = "../../tests/common/mod.rs"] mod common;`).

// Every test target compiles this whole module and uses only some of its helpers.
#![allow(dead_code)]
// A helper that cannot do its job (run a command, read a folder) should stop the test there.
#![allow(clippy::expect_used)]
// Tests read files and print; the crates that forbid IO (the DSL) forbid it in their own code.
#![allow(clippy::disallowed_methods, clippy::disallowed_macros)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

/// The repository root: the nearest folder above the crate under test that holds the
/// workspace's `Cargo.lock` (the same for every crate, however deep it lies).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|folder| folder.join("Cargo.lock").is_file())
        .expect("the workspace root above the crate")
        .canonicalize()
        .expect("repository root")
}

/// One run of the `duet` binary: its arguments, exit status (-1 when a signal ended it),
/// stdout and stderr.
pub struct Run {
    pub args: Vec<String>,
    pub status: i32,
    pub stdout: String,
    pub stderr: String,
}

impl Run {
    /// The run as a snapshot document: the command, its exit status, its stderr and stdout.
    pub fn document(&self) -> String {
        self.document_of("stdout", &self.stdout)
    }

    /// The same document with `summary` in place of what the run printed on stdout.
    pub fn summarised(&self, summary: &str) -> String {
        self.document_of("stdout, summarised", summary)
    }

    fn document_of(&self, label: &str, stdout: &str) -> String {
        format!(
            "$ duet {}\nexit status {}\n--- stderr\n{}--- {label}\n{stdout}",
            self.args.join(" "),
            self.status,
            self.stderr,
        )
    }
}

/// Runs `duet ARGS` in the repository root, so that paths (and snapshots) read like a user's
/// terminal.
pub fn duet(args: &[&str]) -> Run {
    duet_in(&root(), args)
}

/// Runs `duet ARGS` in `folder`. A backtrace setting of the caller's is removed, so that a
/// panic prints the same wherever the test runs.
pub fn duet_in(folder: &Path, args: &[&str]) -> Run {
    // Only duet-cli's test targets have the binary (`env!` would not compile in the other
    // crates that share this module, which never call this).
    #[allow(clippy::option_env_unwrap)]
    let binary = option_env!("CARGO_BIN_EXE_duet").expect("a test target of duet-cli");
    let output = Command::new(binary)
        .args(args)
        .current_dir(folder)
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("run duet");
    Run {
        args: args.iter().map(|arg| (*arg).to_owned()).collect(),
        status: output.status.code().unwrap_or(-1),
        stdout: String::from_utf8_lossy(&output.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&output.stderr).into_owned(),
    }
}

/// Recordings under `dir` (relative to the root): recording files, and folders holding a
/// `3d_objects` folder (KIT takes). Sorted, so the order of snapshots is stable.
pub fn recordings(dir: &str) -> Vec<String> {
    let root = root();
    let mut found = Vec::new();
    let mut stack = vec![root.join(dir)];
    while let Some(folder) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            let relative = path
                .strip_prefix(&root)
                .expect("under root")
                .to_string_lossy()
                .into_owned();
            if path.is_dir() {
                // A KIT take is a folder; under tests/data/kit every folder is one (some broken).
                // A folder of .bvh files is a BVH take, except the format folders right below
                // `dir` (`examples/bvh`, `tests/data/bvh`), which hold single-file recordings.
                let depth = path
                    .strip_prefix(root.join(dir))
                    .map_or(0, |inside| inside.components().count());
                if path.join("3d_objects").is_dir()
                    || folder.ends_with("kit")
                    || (depth >= 2 && holds_bvh(&path))
                {
                    found.push(relative);
                } else if path
                    .file_name()
                    .is_some_and(|name| name != "tools" && name != "3d_objects")
                {
                    stack.push(path);
                }
            } else if relative.ends_with(".csv")
                || relative.ends_with(".mcap")
                || relative.ends_with(".bvh")
            {
                found.push(relative);
            }
        }
    }
    found.sort();
    found
}

fn holds_bvh(folder: &Path) -> bool {
    std::fs::read_dir(folder).is_ok_and(|entries| {
        entries
            .flatten()
            .any(|entry| entry.file_name().to_string_lossy().ends_with(".bvh"))
    })
}

/// The shipped demonstrations, `examples/demos/*` (one per scenario of `duet synth`).
pub fn demos() -> Vec<String> {
    recordings("examples/demos")
}

/// The files of `dir` (relative to the root, not its subfolders) whose names end in
/// `ending`, sorted, as paths relative to the root.
pub fn files_ending(dir: &str, ending: &str) -> Vec<String> {
    let mut found: Vec<String> = std::fs::read_dir(root().join(dir))
        .expect("the folder")
        .flatten()
        .map(|entry| entry.file_name().to_string_lossy().into_owned())
        .filter(|name| name.ends_with(ending))
        .map(|name| format!("{dir}/{name}"))
        .collect();
    found.sort();
    found
}

/// A path as part of a snapshot's name: `examples/demos/cups.csv` → `examples_demos_cups_csv`.
pub fn snapshot_name(path: &str) -> String {
    path.replace(['/', '.'], "_")
}

/// A fresh folder `duet-PURPOSE-PID` in the system's temporary folder; the test removes it.
pub fn scratch_folder(purpose: &str) -> PathBuf {
    let folder = std::env::temp_dir().join(format!("duet-{purpose}-{}", std::process::id()));
    std::fs::create_dir_all(&folder).expect("scratch folder");
    folder
}

/// Whether this is a CI run: `CI` set to anything but empty, `0` or `false` (insta's rule,
/// under which a new snapshot fails instead of being written).
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|value| !matches!(value.as_str(), "" | "0" | "false"))
}

/// What a test does when a tool it needs is missing: under CI it fails (CI must run every
/// test), elsewhere it says it skipped. The caller returns right after.
pub fn missing_tool(what: &str) {
    assert!(!in_ci(), "{what} is missing; bash tests/run.sh installs it");
    eprintln!("skipped: {what} is missing (bash tests/run.sh installs it)");
}

/// The folder of real recordings beside the repository (`../shared/real/<relative>`), or
/// `None` after saying the test skipped; under CI its absence fails the test (CI always has it).
pub fn real_data(relative: &str) -> Option<PathBuf> {
    let path = root().join("../shared/real").join(relative);
    if path.exists() {
        return Some(path);
    }
    assert!(
        !in_ci(),
        "{} is missing: CI always has ../shared/real",
        path.display()
    );
    eprintln!(
        "skipped: {} is absent (the real recordings are not in this checkout)",
        path.display()
    );
    None
}

/// The Python of the repository's `.venv`, if it imports `module`.
pub fn venv_python(module: &str) -> Option<PathBuf> {
    let python = root().join(".venv/bin/python");
    Command::new(&python)
        .args(["-c", &format!("import {module}")])
        .status()
        .is_ok_and(|status| status.success())
        .then_some(python)
}

/// The Chromium (or Chrome) binary on the `PATH`, if there is one.
pub fn chromium() -> Option<PathBuf> {
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            let output = Command::new("sh")
                .args(["-c", &format!("command -v {name}")])
                .output()
                .ok()?;
            let path = String::from_utf8_lossy(&output.stdout).trim().to_owned();
            (output.status.success() && !path.is_empty()).then(|| PathBuf::from(path))
        })
}

/// A tiny deterministic PRNG (xorshift64*), so that mutation tests make the same mutations on
/// every run.
pub struct Prng(pub u64);

impl Prng {
    /// The next number of the sequence.
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// A number below `n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    /// Mutates `bytes` by operator `kind` (0 to 3): cut it short, flip 1 to 8 bits, set 1 to 4
    /// bytes to `interesting` ones, or take out up to `max_cut` bytes.
    pub fn mutate(&mut self, bytes: &mut Vec<u8>, kind: usize, interesting: &[u8], max_cut: usize) {
        match kind {
            0 => bytes.truncate(self.below(bytes.len())),
            1 => {
                for _ in 0..1 + self.below(8) {
                    let at = self.below(bytes.len());
                    bytes[at] ^= 1 << self.below(8);
                }
            }
            2 => {
                for _ in 0..1 + self.below(4) {
                    let at = self.below(bytes.len());
                    bytes[at] = interesting[self.below(interesting.len())];
                }
            }
            3 => {
                let from = self.below(bytes.len());
                let to = (from + self.below(max_cut)).min(bytes.len());
                bytes.drain(from..to);
            }
            _ => panic!("mutation operator {kind} of 0 to 3"),
        }
    }
}

/// The verdict of a mutation test over `outcomes` (`[rejected, accepted]` inputs, counted
/// since `started`): both outcomes occur, so the mutations reach past the first check, and
/// every input was read within 5 s, so none makes a reader hang.
pub fn assert_mutations_were_read(outcomes: [usize; 2], started: Instant) {
    assert!(
        outcomes[0] > 0 && outcomes[1] > 0,
        "both outcomes occur: {outcomes:?}"
    );
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "took {:?}",
        started.elapsed()
    );
}
