//! Duet's task DSL: the human face of the plan IR.
//!
//! ```text
//! source ──parse──▶ ast::File ──check──▶ Checked ──plan()──▶ Plan (calls expanded, leaves named)
//!                       ▲                    └──plan_with_calls()──▶ Plan (calls kept)
//!                       └──format (comments kept)
//! Plan ──print──▶ source          BehaviorTree.CPP XML ──import_xml──▶ Plan
//! Plan with calls ──expand──▶ Plan ──fold──▶ Plan with calls
//! ```
//!
//! - [`parse`]: text to a typed syntax tree ([`ast`]) with byte spans, or a syntax error.
//! - [`check`]: names resolved against the node catalog, the prelude
//!   (`duet_stdlib::prelude::PRELUDE`) and the program's own subtrees; every argument typed;
//!   the plan lowered and checked as it runs (keys, arms, grasps). Problems are
//!   codespan-reporting diagnostics in a [`Report`].
//! - [`compile`]: both, for the command line: a plan ready for `duet_backends::validate`, or
//!   the rendered diagnostics.
//! - [`expand`]: every [`duet_ir::PlanNode::Call`] replaced by its prelude definition.
//! - [`print`]: a plan as canonical DSL text; `parse` + `check` give the same plan back.
//! - [`format`]: a source in the canonical layout, comments kept; a fixpoint.
//! - [`import_xml`]: BehaviorTree.CPP v4 XML (as Duet emits it, or edited in Groot2) to a
//!   plan.
//! - [`fold`]: an expanded plan (imported XML) with every standard shape, and every shape of
//!   a user [`library`], back as its call, where re-expanding the call gives the same nodes;
//!   printed, it reads as the program it came from.
//!
//! **Architecture invariant:** this crate does no IO. Imports are read through the caller's
//! [`Loader`]; `grammar/clippy.toml` forbids file and console access.

pub mod ast;
mod check;
mod fold;
mod format;
mod lower;
mod parse;
mod pose;
mod print;
mod report;
mod types;
mod xml;

pub use check::{Checked, check, lower};
pub use fold::fold;
pub use lower::{ExpandError, Library};
pub use print::{print, print_program, print_with, to_ast};
pub use report::{FileId, Loaded, Loader, NoImports, Report};
pub use types::ParamType;
pub use xml::{XmlError, import_xml};

use duet_ir::Plan;

/// Parses `text` (named `name` in diagnostics) into its syntax tree, or the syntax error.
pub fn parse(name: &str, text: &str) -> Result<ast::File, Report> {
    let mut report = Report::default();
    let file = report.add_file(name, text);
    parse::parse_file(text, file).map_err(|diagnostic| {
        report.push_coded(duet_ir::Code::Syntax, *diagnostic);
        report
    })
}

/// `text` in the canonical layout, its comments kept. Formatting the result again gives the
/// same text.
pub fn format(name: &str, text: &str) -> Result<String, Report> {
    let file = parse(name, text)?;
    Ok(format::format_file(&file, text))
}

/// The prelude and the definitions of the files `imports` (paths as `import "…"` writes
/// them, read through `loader` as imports of a file named `importer`, with their own
/// imports): what [`fold`] folds and [`print_with`] prints calls of.
pub fn library(
    importer: &str,
    imports: &[String],
    loader: &mut dyn Loader,
) -> Result<Library, Report> {
    let text: String = imports
        .iter()
        .map(|path| format!("import {}\n", parse::quote(path)))
        .collect();
    check::lower(importer, &text, loader).map(|checked| checked.library)
}

/// Replaces every call of a prelude subtree by its definition, then names the leaves.
pub fn expand(plan: Plan) -> Result<Plan, ExpandError> {
    Library::prelude().expand(plan)
}

/// Checks a program and returns its plan, calls expanded and leaves named: what
/// `duet_backends::validate` takes. On any problem, the diagnostics rendered as text
/// (file:line:col, the source line with a caret, a help line; no colour).
pub fn compile(name: &str, text: &str, loader: &mut dyn Loader) -> Result<Plan, String> {
    let checked = check(name, text, loader).map_err(|report| report.render())?;
    if checked.plan().trees.is_empty() {
        let mut report = Report::default();
        let file = report.add_file(name, text);
        report.push(lower::error(
            file,
            ast::Span::new(0, 0),
            "the program has no tree to run",
            "",
            "add `tree Main { … }`: the first tree of the file runs",
        ));
        return Err(report.render());
    }
    Ok(checked.into_plan())
}
