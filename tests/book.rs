//! The book's examples still work: every `duet …` command of its `sh` and `console` blocks that
//! runs on shipped files runs (exit status 0; 1 only for `simulate` and `fmt --check`, which
//! may report a failed replica or an unformatted file, never a crash), and every complete DSL
//! program of its `duet` blocks passes `duet check`.
//!
//! Commands run chapter by chapter in a scratch folder where `examples/` and `tests/` point at
//! the repository's, so a command may use what an earlier one of its chapter wrote. A command
//! whose input is not there (a user's own recording, `bench.csv` of the speed chapter, which
//! takes minutes in a debug build) is skipped; the test fails if too few ran.

// A test that cannot set up its scratch folder should stop right there.
#![allow(clippy::expect_used)]

mod common;

use std::path::{Path, PathBuf};

use common::{duet_in, root, scratch_folder};

/// The fenced blocks of a Markdown text: (language, lines).
fn blocks(text: &str) -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    let mut open: Option<(String, Vec<String>)> = None;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if let Some(fence) = trimmed.strip_prefix("```") {
            match open.take() {
                Some(block) => out.push(block),
                None => open = Some((fence.trim().to_owned(), Vec::new())),
            }
        } else if let Some((_, lines)) = open.as_mut() {
            lines.push(line.to_owned());
        }
    }
    out
}

/// The words of a command line, without a trailing `# comment` and a `> file` redirection
/// (returned apart).
fn words(line: &str) -> (Vec<String>, Option<String>) {
    let line = line.split(" #").next().unwrap_or_default();
    let (command, redirect) = match line.split_once(" > ") {
        Some((command, file)) => (command, Some(file.trim().to_owned())),
        None => (line, None),
    };
    (
        command.split_whitespace().map(str::to_owned).collect(),
        redirect,
    )
}

#[cfg(unix)]
fn link(from: &Path, to: &Path) {
    std::os::unix::fs::symlink(from, to).expect("link into the scratch folder");
}

#[test]
fn the_books_commands_and_programs_work() {
    let book = root().join("book/src");
    let mut chapters: Vec<PathBuf> = std::fs::read_dir(&book)
        .expect("book sources")
        .flatten()
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "md"))
        .collect();
    chapters.sort();
    let scratch = scratch_folder("book");
    let (mut ran, mut programs, mut skipped) = (0, 0, Vec::new());
    let mut failures = Vec::new();
    for chapter in &chapters {
        let name = chapter
            .file_name()
            .map(|name| name.to_string_lossy().into_owned())
            .unwrap_or_default();
        let dir = scratch.join(&name);
        std::fs::create_dir_all(&dir).expect("scratch folder");
        for shared in ["examples", "tests"] {
            link(&root().join(shared), &dir.join(shared));
        }
        let text = std::fs::read_to_string(chapter).expect("read the chapter");
        for (language, lines) in blocks(&text) {
            if language == "duet" {
                let program = lines.join("\n");
                if !program.contains("tree Main") || program.contains("import ") {
                    continue;
                }
                programs += 1;
                let file = dir.join(format!("program_{programs}.duet"));
                std::fs::write(&file, &program).expect("write the program");
                let run = duet_in(&dir, &["check", &file.to_string_lossy()]);
                if run.status != 0 {
                    failures.push(format!(
                        "{name}: a DSL program does not check:\n{program}\n{}",
                        run.stderr
                    ));
                }
                continue;
            }
            if language != "sh" && language != "console" {
                continue;
            }
            for line in &lines {
                let line = line.trim();
                let line = line.strip_prefix("$ ").unwrap_or(line);
                let Some(rest) = line.strip_prefix("duet ") else {
                    continue;
                };
                let command = rest.split(" #").next().unwrap_or_default();
                if command.contains('…') || command.contains("bench") || command.contains('<') {
                    skipped.push(format!("{name}: {line}"));
                    continue;
                }
                let (words, redirect) = words(rest);
                // Inputs: the words that name a file, except what `-o` writes.
                let mut inputs = Vec::new();
                let mut after_output = false;
                for word in &words {
                    if after_output {
                        after_output = false;
                    } else if word == "-o" || word == "--output" || word == "--stdlib" {
                        after_output = true;
                    } else if !word.starts_with('-') && (word.contains('/') || word.contains('.')) {
                        inputs.push(word.clone());
                    }
                }
                let globbed: Vec<String> = words
                    .iter()
                    .flat_map(|word| {
                        if word.contains('*') {
                            glob(&dir, word)
                        } else {
                            vec![word.clone()]
                        }
                    })
                    .collect();
                if inputs
                    .iter()
                    .any(|input| !input.contains('*') && !dir.join(input).exists())
                {
                    skipped.push(format!("{name}: {line}"));
                    continue;
                }
                ran += 1;
                let args: Vec<&str> = globbed.iter().map(String::as_str).collect();
                let run = duet_in(&dir, &args);
                if let Some(file) = &redirect {
                    std::fs::write(dir.join(file), &run.stdout).expect("write the redirect");
                }
                let may_fail = words.first().is_some_and(|command| command == "simulate")
                    || words.iter().any(|word| word == "--check");
                let fine = run.status == 0 || (may_fail && run.status == 1);
                if !fine || run.stderr.contains("panicked") {
                    failures.push(format!(
                        "{name}: `{line}` exited {}: {}",
                        run.status, run.stderr
                    ));
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&scratch);
    eprintln!(
        "{ran} commands ran, {programs} programs checked; skipped:\n{}",
        skipped.join("\n")
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(ran >= 25, "only {ran} of the book's commands ran");
    assert!(programs >= 1, "no DSL program of the book was checked");
}

/// The files of `dir` that `pattern` (one `*` in its last component) matches, sorted.
fn glob(dir: &Path, pattern: &str) -> Vec<String> {
    let (folder, file) = pattern.rsplit_once('/').unwrap_or(("", pattern));
    let (prefix, suffix) = file.split_once('*').unwrap_or((file, ""));
    let mut found: Vec<String> = std::fs::read_dir(dir.join(folder))
        .map(|entries| {
            entries
                .flatten()
                .filter_map(|entry| {
                    let name = entry.file_name().to_string_lossy().into_owned();
                    (name.starts_with(prefix) && name.ends_with(suffix)).then(|| {
                        if folder.is_empty() {
                            name
                        } else {
                            format!("{folder}/{name}")
                        }
                    })
                })
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found
}
