//! Duet's driver: the pipeline from a recording to a checked plan as a library, the way
//! rustc's driver or Gleam's `compiler-core` sit under their command lines.
//!
//! A [`Session`] holds one recording's [`Options`] (from the command line) and its
//! [`Parameters`] (the [`registry`] of every stage's parameters: defaults, then the
//! manifest's). It has one method per stage, each returning that stage's IR checked by its
//! validator, and every rule between the stages. The `duet` command line, the evaluation, the
//! report, the benchmarks and the tests all compile through it; none assembles the stages by
//! hand.
//!
//! Architecture invariant: the driver does no IO (`clippy.toml`): files come in through the
//! caller's [`FileSource`] and `kit::Folder`, diagnostics go out as values.
//!
//! ```
//! use duet_driver::{Input, Session};
//!
//! let csv = std::fs::read(concat!(
//!     env!("CARGO_MANIFEST_DIR"),
//!     "/../../examples/demos/pan_cover.csv"
//! ))?;
//! let session = Session::new("pan_cover.csv");
//! let compiled = session.compile(Input::File(&csv))?;
//! let units = &compiled.analysis.actions.coordination.units;
//! assert!(units.iter().any(|unit| unit.mode == duet_ir::Mode::Sequential));
//! let xml = duet_backends::btcpp::emit(&compiled.plan);
//! assert!(xml.contains("BTCPP_format=\"4\""));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod registry;
pub mod session;

pub use registry::{Entry, Parameters, Stage};
pub use session::{
    Actions, Analysis, Compiled, FileSource, Input, Options, ReadRecording, Session, StillHeld,
    checked_plan, cut_hold_warnings, held_from_start, no_plan, still_held,
};
