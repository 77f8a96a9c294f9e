//! The one error type of every reader is the IR's [`Diagnostic`]: which file, where in it, what
//! is wrong, what was expected. Readers build it as `ReadError::new(file, place, message)`.

pub use duet_ir::{Diagnostic, Place};

/// A recording, manifest or folder that cannot be read: a [`Diagnostic`] of severity error.
pub type ReadError = Diagnostic;
