//! Diagnostics: the one type for every error and warning Duet reports, from reading a file to
//! checking a plan. Each has a [`Code`] that names the rule (tests match on it, not on the
//! text), a [`Severity`], the file and the [`Place`] in it, a message and what was expected.
//!
//! Rendering is fixed here (`file:place: message; expected …` for errors, the message alone for
//! warnings, whose messages name their entity and time); the CLI prefixes `error:` or
//! `warning:`. DSL diagnostics, which have source spans ([`Place::Span`]), are rendered with
//! codespan by the DSL (`duet_dsl::Report`), which also gives them as this type.

use std::fmt;

/// A place in an input file.
#[derive(Debug, Clone, PartialEq)]
pub enum Place {
    /// The file as a whole (it is empty, it is not this format, …).
    File,
    /// A line of a text file (1-based).
    Line(u64),
    /// A field of a line of a text file (1-based line, field named by its header).
    Field {
        /// 1-based line.
        line: u64,
        /// Header name of the column.
        column: String,
    },
    /// A byte offset in a binary file.
    Byte(u64),
    /// A record of a binary container (1-based), e.g. the n-th MCAP message.
    Record {
        /// 1-based record number.
        number: u64,
        /// Byte offset of the record, when known.
        offset: Option<u64>,
        /// The channel or topic of the record, when it has one.
        channel: Option<String>,
    },
    /// An entity at a time, for problems found after parsing.
    Entity {
        /// Entity name as in the file.
        name: String,
        /// Seconds from the first sample.
        time_s: Option<f64>,
    },
    /// A key of a TOML document, as a dotted path.
    Key(String),
    /// A span of a source text (a task program): where it starts, 1-based, and its bytes.
    Span {
        /// 1-based line of its start.
        line: u64,
        /// 1-based column (in characters) of its start.
        column: u64,
        /// Its byte range in the text.
        bytes: std::ops::Range<usize>,
    },
}

/// How bad a diagnostic is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    /// The input is rejected: exit status 1.
    Error,
    /// The input is accepted; the user should hear about this.
    Warning,
}

impl Severity {
    /// `error` or `warning`, as the CLI prefixes it.
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

/// Which rule a diagnostic reports. Stable names: tests and tools match on [`Code::as_str`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Code {
    /// Input that cannot be read, from a reader that gave no finer code.
    Input,
    /// A file cannot be opened, read or written.
    Io,
    /// Malformed canonical CSV.
    Csv,
    /// Malformed MCAP, or messages that cannot be decoded.
    Mcap,
    /// A malformed OptiTrack Motive export.
    Motive,
    /// A malformed KIT Bimanual Actions take.
    Kit,
    /// A malformed BVH file or BVH take folder.
    Bvh,
    /// A malformed scene manifest, or a key it does not know.
    Manifest,
    /// A parameter out of its range (command line or manifest).
    Parameter,
    /// A reader noticed something about the file (skipped, merged or guessed data).
    ReadNote,
    /// A hand named nowhere and not recognised by its entity name.
    HandNotFound,
    /// Samples of one entity that share a timestamp with different poses.
    DuplicateTimestamp,
    /// Samples dropped as impossible jumps, or a jump kept as a relocation.
    Jump,
    /// An entity without samples for longer than `max_gap_s`.
    Gap,
    /// A recording that cannot be put on one clock: too many entities, or mostly empty time.
    Clock,
    /// A pose that no arm reaches.
    Unreachable,
    /// A grasp that no swing brings within the joint limits.
    GraspOutsideLimits,
    /// Two arms that hold at the same time closer than the runtime allows.
    ArmsTooClose,
    /// A truth file beside the recording that cannot be read.
    Truth,
    /// An object in the air that no hand holds and that is not falling: the analysis lost a
    /// hold (or the recording misses a support).
    Unheld,
    /// A demonstration in which no hand grasps anything.
    NoPlan,
    /// A demonstration that ends with a hand still holding an object (cut mid-hold).
    EndsHolding,
    /// A demonstration that starts with a hand already holding an object (cut mid-hold).
    StartsHolding,
    /// A plan file (DSL program or BehaviorTree.CPP XML) that does not check.
    PlanFile,
    /// A plan that the catalog rejects, or a malformed control node or subtree.
    InvalidPlan,
    /// A DSL program that does not parse.
    Syntax,
    /// A plan input that reads a blackboard key before any node writes it.
    ReadBeforeWrite,
    /// One arm used by two branches of a parallel at once.
    ArmInTwoBranches,
    /// A release or kept grasp of an object the arm does not hold.
    NotHeld,
    /// A tree that runs itself.
    TreeRunsItself,
    /// Two nodes of a plan with one name.
    DuplicateName,
    /// An output that needs a demonstration, asked of a plan file.
    NeedsDemonstration,
    /// A replica that did not reproduce the demonstration.
    ReplicaFailed,
    /// A simulation engine that this build of Duet does not have, or that cannot start.
    EngineUnavailable,
    /// A bug of Duet: a pass produced IR its validator rejects.
    Internal,
}

impl Code {
    /// The code's stable name.
    pub fn as_str(self) -> &'static str {
        match self {
            Code::Input => "input",
            Code::Io => "io",
            Code::Csv => "csv",
            Code::Mcap => "mcap",
            Code::Motive => "motive",
            Code::Kit => "kit",
            Code::Bvh => "bvh",
            Code::Manifest => "manifest",
            Code::Parameter => "parameter",
            Code::ReadNote => "read-note",
            Code::HandNotFound => "hand-not-found",
            Code::DuplicateTimestamp => "duplicate-timestamp",
            Code::Jump => "jump",
            Code::Gap => "gap",
            Code::Clock => "clock",
            Code::Unreachable => "unreachable",
            Code::GraspOutsideLimits => "grasp-outside-limits",
            Code::ArmsTooClose => "arms-too-close",
            Code::Truth => "truth",
            Code::Unheld => "unheld",
            Code::NoPlan => "no-plan",
            Code::EndsHolding => "ends-holding",
            Code::StartsHolding => "starts-holding",
            Code::PlanFile => "plan-file",
            Code::InvalidPlan => "invalid-plan",
            Code::Syntax => "syntax",
            Code::ReadBeforeWrite => "read-before-write",
            Code::ArmInTwoBranches => "arm-in-two-branches",
            Code::NotHeld => "not-held",
            Code::TreeRunsItself => "tree-runs-itself",
            Code::DuplicateName => "duplicate-name",
            Code::NeedsDemonstration => "needs-demonstration",
            Code::ReplicaFailed => "replica-failed",
            Code::EngineUnavailable => "engine-unavailable",
            Code::Internal => "internal",
        }
    }
}

/// An error or a warning: which rule, how bad, which file, where in it, what, and what was
/// expected.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// The rule.
    pub code: Code,
    /// Error or warning.
    pub severity: Severity,
    /// The file (or folder) as the user named it; empty for a warning about the recording in
    /// hand.
    pub file: String,
    /// Where in the file.
    pub place: Place,
    /// What is wrong, as a sentence fragment without a final period.
    pub message: String,
    /// What would have been accepted, when that helps (boxed: errors travel in `Result`s and
    /// stay small).
    pub expected: Option<Box<str>>,
}

impl Diagnostic {
    /// An error at a place in a file, of the generic code [`Code::Input`] until a finer one
    /// is given ([`Diagnostic::with_code`], [`Diagnostic::or_code`]).
    pub fn new(file: impl Into<String>, place: Place, message: impl Into<String>) -> Self {
        Diagnostic {
            code: Code::Input,
            severity: Severity::Error,
            file: file.into(),
            place,
            message: message.into(),
            expected: None,
        }
    }

    /// An error of rule `code` at a place in a file.
    pub fn error(
        code: Code,
        file: impl Into<String>,
        place: Place,
        message: impl Into<String>,
    ) -> Self {
        Diagnostic::new(file, place, message).with_code(code)
    }

    /// A warning of rule `code` about the recording in hand; the message names the entity,
    /// time or place concerned.
    pub fn warning(code: Code, message: impl Into<String>) -> Self {
        Diagnostic {
            code,
            severity: Severity::Warning,
            file: String::new(),
            place: Place::File,
            message: message.into(),
            expected: None,
        }
    }

    /// Adds what was expected.
    pub fn expected(mut self, expected: impl Into<String>) -> Self {
        self.expected = Some(expected.into().into_boxed_str());
        self
    }

    /// The same with rule `code`.
    pub fn with_code(mut self, code: Code) -> Self {
        self.code = code;
        self
    }

    /// The same with rule `code` if it has only the generic [`Code::Input`].
    pub fn or_code(self, code: Code) -> Self {
        if self.code == Code::Input {
            self.with_code(code)
        } else {
            self
        }
    }

    /// The same at `place`.
    pub fn at(mut self, place: Place) -> Self {
        self.place = place;
        self
    }

    /// True for an error.
    pub fn is_error(&self) -> bool {
        self.severity == Severity::Error
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.severity == Severity::Warning {
            return write!(f, "{}", self.message);
        }
        write!(f, "{}", self.file)?;
        match &self.place {
            Place::File => {}
            Place::Line(line) => write!(f, ":{line}")?,
            Place::Field { line, column } => write!(f, ":{line}: column '{column}'")?,
            Place::Byte(offset) => write!(f, ": byte {offset}")?,
            Place::Record {
                number,
                offset,
                channel,
            } => {
                write!(f, ": record {number}")?;
                if let Some(offset) = offset {
                    write!(f, " (byte {offset})")?;
                }
                if let Some(channel) = channel {
                    write!(f, " on '{channel}'")?;
                }
            }
            Place::Entity { name, time_s } => {
                write!(f, ": entity '{name}'")?;
                if let Some(time) = time_s {
                    write!(f, " at t = {} s", readable_fixed(*time, 3))?;
                }
            }
            Place::Key(key) => write!(f, ": {key}")?,
            Place::Span { line, column, .. } => write!(f, ":{line}:{column}")?,
        }
        write!(f, ": {}", self.message)?;
        if let Some(expected) = &self.expected {
            write!(f, "; expected {expected}")?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostic {}

/// A number for a message: as Rust prints it shortest (`0.5`, `100000`), but in scientific
/// notation with four significant digits when it is huge or tiny (`1e300`, not 301 digits).
pub fn readable(value: f64) -> String {
    if is_extreme(value) {
        scientific(value)
    } else {
        let fixed = format!("{value:.6}");
        let trimmed = fixed.trim_end_matches('0').trim_end_matches('.');
        if trimmed == "-0" {
            "0".to_owned()
        } else {
            trimmed.to_owned()
        }
    }
}

/// A number for a message with `decimals` decimals (`1.250`), in scientific notation when it
/// is huge or tiny, as [`readable`].
pub fn readable_fixed(value: f64, decimals: usize) -> String {
    if is_extreme(value) {
        scientific(value)
    } else {
        format!("{value:.decimals$}")
    }
}

fn is_extreme(value: f64) -> bool {
    value.is_finite() && value != 0.0 && !(1e-4..1e9).contains(&value.abs())
}

fn scientific(value: f64) -> String {
    let text = format!("{value:.3e}");
    match text.split_once('e') {
        Some((mantissa, exponent)) => {
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            format!("{mantissa}e{exponent}")
        }
        None => text,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_stay_short() {
        assert_eq!(readable(0.5), "0.5");
        assert_eq!(readable(100000.0), "100000");
        assert_eq!(readable(1e300), "1e300");
        assert_eq!(readable(-2.5e-9), "-2.5e-9");
        assert_eq!(readable(1.0 / 3.0), "0.333333");
        assert_eq!(readable_fixed(12.3456, 3), "12.346");
        assert_eq!(readable_fixed(f64::MAX, 3), "1.798e308");
        let far = Diagnostic::error(
            Code::Clock,
            "t.csv",
            Place::Entity {
                name: "cup".into(),
                time_s: Some(1e300),
            },
            "no sample",
        );
        assert_eq!(
            far.to_string(),
            "t.csv: entity 'cup' at t = 1e300 s: no sample"
        );
    }

    #[test]
    fn a_warning_renders_as_its_message_and_keeps_its_code() {
        let warning = Diagnostic::warning(Code::Jump, "entity 'cup': jumped at t = 1.000 s");
        assert_eq!(warning.to_string(), "entity 'cup': jumped at t = 1.000 s");
        assert_eq!(warning.code.as_str(), "jump");
        assert!(!warning.is_error());
    }

    #[test]
    fn a_finer_code_replaces_only_the_generic_one() {
        let error = Diagnostic::new("a.csv", Place::Line(3), "bad").or_code(Code::Csv);
        assert_eq!(error.code, Code::Csv);
        assert_eq!(error.or_code(Code::Mcap).code, Code::Csv);
    }

    #[test]
    fn display_names_file_place_and_expectation() {
        let error = Diagnostic::new(
            "demo.csv",
            Place::Field {
                line: 7,
                column: "qw".into(),
            },
            "'abc' is not a number",
        )
        .expected("a decimal number");
        assert_eq!(
            error.to_string(),
            "demo.csv:7: column 'qw': 'abc' is not a number; expected a decimal number"
        );
    }
}
