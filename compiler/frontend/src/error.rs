//! The one error type of every reader: which file, where in it, what is wrong, what was
//! expected.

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
}

/// A recording, manifest or folder that cannot be read.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadError {
    /// The file (or folder) as the user named it.
    pub file: String,
    /// Where in the file.
    pub place: Place,
    /// What is wrong, as a sentence fragment without a final period.
    pub message: String,
    /// What would have been accepted, when that helps.
    pub expected: Option<String>,
}

impl ReadError {
    /// An error at a place in a file.
    pub fn new(file: impl Into<String>, place: Place, message: impl Into<String>) -> Self {
        ReadError {
            file: file.into(),
            place,
            message: message.into(),
            expected: None,
        }
    }

    /// Adds what was expected.
    pub fn expected(mut self, expected: impl Into<String>) -> Self {
        self.expected = Some(expected.into());
        self
    }
}

impl fmt::Display for ReadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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
                    write!(f, " at t = {time:.3} s")?;
                }
            }
            Place::Key(key) => write!(f, ": {key}")?,
        }
        write!(f, ": {}", self.message)?;
        if let Some(expected) = &self.expected {
            write!(f, "; expected {expected}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ReadError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_names_file_place_and_expectation() {
        let error = ReadError::new(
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
