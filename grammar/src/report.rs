//! Diagnostics and the files they point into: a [`Report`] holds both and renders them as text
//! (codespan-reporting, no colour), and [`Loader`] is how the caller gives the checker the text
//! of an imported file (this crate does no IO).

use codespan_reporting::diagnostic::{Diagnostic, LabelStyle, Severity};
use codespan_reporting::files::{Files, SimpleFiles};
use codespan_reporting::term;
use duet_ir::{Code, Place};

/// A file of a [`Report`], as codespan-reporting numbers them.
pub type FileId = usize;

/// An imported file as the caller loaded it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Loaded {
    /// The name diagnostics show and that identifies the file (a file imported twice is read
    /// once): the resolved path, say.
    pub name: String,
    /// Its text.
    pub text: String,
}

/// Loads imported files for the checker.
pub trait Loader {
    /// The file that `import "path"` in the file named `importer` means, or why it cannot be
    /// read.
    fn load(&mut self, path: &str, importer: &str) -> Result<Loaded, String>;
}

impl<F> Loader for F
where
    F: FnMut(&str, &str) -> Result<Loaded, String>,
{
    fn load(&mut self, path: &str, importer: &str) -> Result<Loaded, String> {
        self(path, importer)
    }
}

/// A loader for programs without imports: every `import` is an error.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoImports;

impl Loader for NoImports {
    fn load(&mut self, _path: &str, _importer: &str) -> Result<Loaded, String> {
        Err("imports are not available here".into())
    }
}

/// Diagnostics with the files they point into.
#[derive(Debug, Clone, Default)]
pub struct Report {
    pub(crate) files: SimpleFiles<String, String>,
    pub(crate) diagnostics: Vec<Diagnostic<FileId>>,
    /// The rule of each diagnostic, as `duet_ir::Code` names the rules every source shares.
    pub(crate) codes: Vec<Code>,
}

impl Report {
    /// The diagnostics, in the order found.
    pub fn diagnostics(&self) -> &[Diagnostic<FileId>] {
        &self.diagnostics
    }

    /// The rule of each diagnostic, in the same order: [`Code::Syntax`], the plan rules that
    /// `duet_backends::validate` shares ([`Code::ReadBeforeWrite`], [`Code::ArmInTwoBranches`],
    /// [`Code::NotHeld`], [`Code::TreeRunsItself`], [`Code::DuplicateName`]), else
    /// [`Code::PlanFile`]. Tests and tools match on these, not on the text.
    pub fn codes(&self) -> &[Code] {
        &self.codes
    }

    /// The diagnostics as the one diagnostic type every source shares: the rule's code, the
    /// file and span of the primary label, the message, and the help as what was expected.
    /// (Rendered text, with carets and secondary labels, is [`Report::render`].)
    pub fn to_diagnostics(&self) -> Vec<duet_ir::Diagnostic> {
        self.diagnostics
            .iter()
            .zip(&self.codes)
            .map(|(diagnostic, &code)| {
                let primary = diagnostic
                    .labels
                    .iter()
                    .find(|label| label.style == LabelStyle::Primary);
                let (file, place) = match primary {
                    Some(label) => {
                        let name = self
                            .files
                            .get(label.file_id)
                            .map(|file| file.name().clone())
                            .unwrap_or_default();
                        let place = match self.files.location(label.file_id, label.range.start) {
                            Ok(location) => Place::Span {
                                line: location.line_number as u64,
                                column: location.column_number as u64,
                                bytes: label.range.clone(),
                            },
                            Err(_) => Place::File,
                        };
                        (name, place)
                    }
                    None => (String::new(), Place::File),
                };
                let mut typed = duet_ir::Diagnostic::error(code, file, place, &diagnostic.message);
                if diagnostic.severity < Severity::Error {
                    typed.severity = duet_ir::Severity::Warning;
                }
                if let Some(help) = diagnostic
                    .notes
                    .iter()
                    .find_map(|note| note.strip_prefix("help: "))
                {
                    typed = typed.expected(help);
                }
                typed
            })
            .collect()
    }

    /// Whether any diagnostic is an error.
    pub fn has_errors(&self) -> bool {
        self.diagnostics
            .iter()
            .any(|d| d.severity >= Severity::Error)
    }

    /// Every diagnostic as text, the way a terminal shows it without colour: `error: …`, the
    /// file:line:col, the source line with a caret under the span, and the help.
    pub fn render(&self) -> String {
        let config = term::Config::default();
        let mut out = String::new();
        for diagnostic in &self.diagnostics {
            match term::emit_into_string(&config, &self.files, diagnostic) {
                Ok(text) => out.push_str(&text),
                // A label outside its file: still say what is wrong.
                Err(_) => {
                    out.push_str(&format!("error: {}\n", diagnostic.message));
                }
            }
        }
        out
    }

    pub(crate) fn add_file(&mut self, name: &str, text: &str) -> FileId {
        self.files.add(name.to_owned(), text.to_owned())
    }

    pub(crate) fn push(&mut self, diagnostic: Diagnostic<FileId>) {
        self.push_coded(Code::PlanFile, diagnostic);
    }

    pub(crate) fn push_coded(&mut self, code: Code, diagnostic: Diagnostic<FileId>) {
        // The same problem reached twice (a tree run twice) is said once.
        if !self.diagnostics.contains(&diagnostic) {
            self.diagnostics.push(diagnostic);
            self.codes.push(code);
        }
    }
}

impl std::fmt::Display for Report {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.render())
    }
}

impl std::error::Error for Report {}
