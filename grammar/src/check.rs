//! Checking a program: parse it and its imports, resolve names (trees, subtree definitions,
//! the catalog, the prelude, declared objects), type every argument and lower it (`lower.rs`),
//! then check the lowered, expanded plan the way it runs with the backends' own rules
//! (`duet_backends::validate::flow`: blackboard keys written before they are read, no arm in
//! two branches of a parallel at once, nothing released or held that the arm does not hold,
//! names unique), shown at the span of the node that breaks them.
//!
//! A program that passes lowers to a plan that `duet_backends::validate` accepts.

use std::collections::{BTreeMap, BTreeSet};

use codespan_reporting::diagnostic::{Diagnostic, Label};
use duet_backends::validate::{FlowProblem, NodeRef};
use duet_ir::{Plan, PlanTree};
use duet_stdlib::catalog::{self, NodeId};

use crate::ast::{self, Body, Item, NodeKind, Span};
use crate::lower::{Ctx, Def, Library, Lowerer, error, suggest};
use crate::report::{FileId, Loader, Report};
use crate::types::ParamType;

/// Most files a program may import, in all.
const MAX_FILES: usize = 1000;

/// A program that passed every check, lowered.
#[derive(Debug, Clone)]
pub struct Checked {
    pub(crate) plan: Plan,
    pub(crate) plan_with_calls: Plan,
    pub(crate) library: Library,
    pub(crate) report: Report,
}

impl Checked {
    /// The plan, every subtree call expanded and every leaf named: what a backend validates
    /// and prints.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The plan with its subtree calls kept as [`PlanNode::Call`]s and the leaves not given a
    /// name (`as …`) left unnamed; [`Checked::library`] expands it.
    pub fn plan_with_calls(&self) -> &Plan {
        &self.plan_with_calls
    }

    /// The subtree definitions the program can call: the prelude's and its own.
    pub fn library(&self) -> &Library {
        &self.library
    }

    /// The files read (the prelude, the program, its imports), for rendering diagnostics of
    /// later stages against them.
    pub fn report(&self) -> &Report {
        &self.report
    }

    /// The expanded plan.
    pub fn into_plan(self) -> Plan {
        self.plan
    }
}

/// Parses and checks the program `text` (named `name` in diagnostics), reading its imports
/// through `loader`, and lowers it; or every problem found, as diagnostics.
pub fn check(name: &str, text: &str, loader: &mut dyn Loader) -> Result<Checked, Report> {
    check_with_prelude(name, text, loader, Some(Library::prelude()), true)
}

/// Like [`check`] without the checks of the plan as it runs (keys, arms at once, grasps,
/// unique names): names and types only. For plans that are not meant to run as they are: a
/// fragment, a tree edited in parts, a generated test plan.
pub fn lower(name: &str, text: &str, loader: &mut dyn Loader) -> Result<Checked, Report> {
    check_with_prelude(name, text, loader, Some(Library::prelude()), false)
}

struct Source {
    file: FileId,
    ast: ast::File,
}

pub(crate) fn check_with_prelude(
    name: &str,
    text: &str,
    loader: &mut dyn Loader,
    prelude: Option<&Library>,
    run_checks: bool,
) -> Result<Checked, Report> {
    let mut report = Report::default();
    if prelude.is_some() {
        // File 0, as when the prelude's own library was checked: its spans stay valid.
        report.add_file("prelude.duet", duet_stdlib::prelude::PRELUDE);
    }
    let main = report.add_file(name, text);
    let mut sources: Vec<Source> = Vec::new();
    let mut names: Vec<String> = vec![name.to_owned()];
    let mut queue: std::collections::VecDeque<(FileId, String, String)> =
        std::collections::VecDeque::from([(main, name.to_owned(), text.to_owned())]);
    while let Some((file, file_name, file_text)) = queue.pop_front() {
        let parsed = match crate::parse::parse_file(&file_text, file) {
            Ok(parsed) => parsed,
            Err(diagnostic) => {
                report.push_coded(duet_ir::Code::Syntax, *diagnostic);
                continue;
            }
        };
        for item in &parsed.items {
            let Item::Import(import) = item else { continue };
            match loader.load(&import.path.text, &file_name) {
                Ok(loaded) => {
                    if names.contains(&loaded.name) {
                        continue;
                    }
                    if names.len() >= MAX_FILES {
                        report.push(error(
                            file,
                            import.path.span,
                            format!("more than {MAX_FILES} files imported"),
                            "one too many",
                            "import fewer files",
                        ));
                        continue;
                    }
                    names.push(loaded.name.clone());
                    let id = report.add_file(&loaded.name, &loaded.text);
                    queue.push_back((id, loaded.name, loaded.text));
                }
                Err(problem) => report.push(error(
                    file,
                    import.path.span,
                    format!("cannot import {}", crate::parse::quote(&import.path.text)),
                    problem,
                    "the path is relative to the importing file",
                )),
            }
        }
        sources.push(Source { file, ast: parsed });
    }
    if report.has_errors() {
        return Err(report);
    }

    // Declared objects.
    let mut objects: Option<(BTreeSet<String>, FileId, Span)> = None;
    for source in &sources {
        for item in &source.ast.items {
            if let Item::Objects(declared) = item {
                let entry =
                    objects.get_or_insert_with(|| (BTreeSet::new(), source.file, declared.span));
                entry
                    .0
                    .extend(declared.names.iter().map(|word| word.text.clone()));
            }
        }
    }

    // Trees and definitions, and their names.
    let mut library = prelude.cloned().unwrap_or_default();
    let mut trees: Vec<(FileId, &ast::Tree)> = Vec::new();
    let mut defined: BTreeMap<String, (FileId, Span)> = library
        .defs
        .iter()
        .map(|def| (def.name.clone(), (def.file, def.span)))
        .collect();
    let mut user_defs: Vec<(FileId, &ast::Tree)> = Vec::new();
    for source in &sources {
        for item in &source.ast.items {
            let Item::Tree(tree) = item else { continue };
            let name = &tree.name;
            if catalog::node(&name.text).is_some() {
                report.push(error(
                    source.file,
                    name.span,
                    format!("`{}` is a node of the catalog", name.text),
                    "this name is taken",
                    "give the tree another name",
                ));
                continue;
            }
            if let Some((file, at)) = defined.get(&name.text) {
                report.push(
                    error(
                        source.file,
                        name.span,
                        format!("`{}` is defined twice", name.text),
                        "defined again here",
                        "give one of them another name",
                    )
                    .with_labels(vec![
                        Label::secondary(*file, at.range()).with_message("first defined here"),
                    ]),
                );
                continue;
            }
            defined.insert(name.text.clone(), (source.file, name.span));
            if let (Some(_), Some(id)) = (&tree.params, &tree.id) {
                report.push(error(
                    source.file,
                    id.span,
                    format!(
                        "`{}` is a subtree with parameters, which has no ID",
                        name.text
                    ),
                    "not a tree of the plan",
                    "only a tree of the plan has an ID in the XML: remove `as …`",
                ));
            }
            match &tree.params {
                None => trees.push((source.file, tree)),
                Some(params) => {
                    user_defs.push((source.file, tree));
                    let mut typed: Vec<(String, ParamType)> = Vec::new();
                    for param in params {
                        let Some(ty) = ParamType::from_name(&param.ty.text) else {
                            let hint = suggest(&param.ty.text, ParamType::NAMES).map_or_else(
                                || format!("the types are {}", ParamType::NAMES.join(", ")),
                                |close| format!("did you mean `{close}`?"),
                            );
                            report.push(error(
                                source.file,
                                param.ty.span,
                                format!("unknown type `{}`", param.ty.text),
                                "not a type",
                                hint,
                            ));
                            continue;
                        };
                        if typed.iter().any(|(name, _)| *name == param.name.text) {
                            report.push(error(
                                source.file,
                                param.name.span,
                                format!("parameter `{}` is declared twice", param.name.text),
                                "again here",
                                "give each parameter its own name",
                            ));
                            continue;
                        }
                        typed.push((param.name.text.clone(), ty));
                    }
                    library.defs.push(Def {
                        name: name.text.clone(),
                        params: typed,
                        body: tree.body.clone(),
                        file: source.file,
                        span: name.span,
                    });
                }
            }
        }
    }
    let tree_names: BTreeSet<String> = trees
        .iter()
        .map(|(_, tree)| tree.name.text.clone())
        .collect();
    // The IDs the trees have in the plan: each its own, none empty.
    let mut tree_ids: BTreeMap<String, String> = BTreeMap::new();
    let mut ids: BTreeMap<&str, (FileId, Span)> = BTreeMap::new();
    for (file, tree) in &trees {
        let (id, at) = tree
            .id
            .as_ref()
            .map_or((&tree.name.text, tree.name.span), |id| (&id.text, id.span));
        if id.trim().is_empty() {
            report.push(error(
                *file,
                at,
                "a tree's ID cannot be empty",
                "an empty ID",
                "give it a name, or remove `as …`",
            ));
        } else if let Some((first_file, first)) = ids.get(id.as_str()) {
            report.push(
                error(
                    *file,
                    at,
                    format!("two trees have the ID {}", crate::parse::quote(id)),
                    "the same ID again",
                    "give each tree of the plan its own ID",
                )
                .with_labels(vec![
                    Label::secondary(*first_file, first.range()).with_message("first here"),
                ]),
            );
        } else {
            ids.insert(id, (*file, at));
        }
        if *id != tree.name.text {
            tree_ids.insert(tree.name.text.clone(), id.clone());
        }
    }
    let tree_id = |tree: &ast::Tree| {
        tree.id
            .as_ref()
            .map_or_else(|| tree.name.text.clone(), |id| id.text.clone())
    };

    // Definitions that call themselves, directly or not.
    for (file, def) in &user_defs {
        if let Some(path) = cycle(&def.name.text, &library) {
            report.push(error(
                *file,
                def.name.span,
                format!("`{}` calls itself: {}", def.name.text, path.join(" → ")),
                "a recursive subtree",
                "a subtree cannot expand into itself: use `retry` to repeat",
            ));
        }
    }

    // Each definition's body, on its own, with its parameters' types.
    let mut lowerer = Lowerer::new(&library, tree_names.clone(), objects.clone(), false);
    lowerer.tree_ids = tree_ids.clone();
    lowerer.strict = run_checks;
    for def in library
        .defs
        .iter()
        .skip(prelude.map_or(0, |p| p.defs.len()))
    {
        let mut ctx = Ctx::top(def.file);
        ctx.params = Some(&def.params);
        let _ = lowerer.body(&def.body, &ctx);
    }
    // The plan, calls kept.
    let mut with_calls = Vec::new();
    for (file, tree) in &trees {
        let root = lowerer.body(&tree.body, &Ctx::top(*file));
        with_calls.push(PlanTree {
            id: tree_id(tree),
            root,
        });
    }
    for diagnostic in std::mem::take(&mut lowerer.diagnostics) {
        report.push(diagnostic);
    }
    if report.has_errors() {
        return Err(report);
    }

    // The plan, calls expanded, with the span of every node.
    let mut lowerer = Lowerer::new(&library, tree_names, objects, true);
    lowerer.tree_ids = tree_ids;
    lowerer.quiet = true;
    lowerer.strict = run_checks;
    let mut expanded = Vec::new();
    let mut spans = Vec::new();
    for (file, tree) in &trees {
        lowerer.spans.clear();
        let root = lowerer.body(&tree.body, &Ctx::top(*file));
        spans.push(std::mem::take(&mut lowerer.spans));
        expanded.push(PlanTree {
            id: tree_id(tree),
            root,
        });
    }
    let mut plan = Plan { trees: expanded };
    plan.name_leaves();
    if !run_checks {
        return Ok(Checked {
            plan,
            plan_with_calls: Plan { trees: with_calls },
            library,
            report,
        });
    }
    let located = Located {
        spans: &spans,
        fallback: (main, Span::default()),
    };
    for problem in duet_backends::validate::flow(&plan) {
        report.push_coded(problem.code(), located.diagnostic(&problem));
    }
    if report.has_errors() {
        return Err(report);
    }
    Ok(Checked {
        plan,
        plan_with_calls: Plan { trees: with_calls },
        library,
        report,
    })
}

/// The definitions a body calls, in order.
fn calls_in(body: &Body, out: &mut Vec<String>) {
    match body {
        Body::Block(block) => block.nodes.iter().for_each(|n| calls_in_node(n, out)),
        Body::Node(n) => calls_in_node(n, out),
    }
}

fn calls_in_node(node: &ast::Node, out: &mut Vec<String>) {
    let blocks: Vec<&ast::Block> = match &node.kind {
        NodeKind::Sequence(block)
        | NodeKind::Fallback(block)
        | NodeKind::Synchronous(block)
        | NodeKind::Parallel { body: block, .. }
        | NodeKind::Retry { body: block, .. }
        | NodeKind::Timeout { body: block, .. }
        | NodeKind::OneArm { body: block, .. }
        | NodeKind::Handover { body: block, .. } => vec![block],
        NodeKind::Uncoordinated { branches, .. } => branches.iter().map(|b| &b.body).collect(),
        NodeKind::Sequential { roles, .. } => roles.iter().map(|r| &r.body).collect(),
        NodeKind::Run(_) => Vec::new(),
        NodeKind::Call(call) => {
            out.push(call.name.text.clone());
            Vec::new()
        }
    };
    for block in blocks {
        for child in &block.nodes {
            calls_in_node(child, out);
        }
    }
}

/// The path by which `start` calls itself, if it does.
fn cycle(start: &str, library: &Library) -> Option<Vec<String>> {
    let mut stack: Vec<(String, Vec<String>)> = vec![(start.to_owned(), vec![start.to_owned()])];
    let mut seen: BTreeSet<String> = BTreeSet::new();
    while let Some((name, path)) = stack.pop() {
        let Some(def) = library.def(&name) else {
            continue;
        };
        let mut called = Vec::new();
        calls_in(&def.body, &mut called);
        for callee in called {
            if callee == start {
                let mut path = path.clone();
                path.push(callee);
                return Some(path);
            }
            if library.def(&callee).is_some() && seen.insert(callee.clone()) {
                let mut longer = path.clone();
                longer.push(callee.clone());
                stack.push((callee, longer));
            }
        }
    }
    None
}

/// The source spans of the expanded plan's nodes, by tree and pre-order index: where the
/// problems that `duet_backends::validate::flow` finds are shown.
struct Located<'p> {
    spans: &'p [Vec<(FileId, Span)>],
    fallback: (FileId, Span),
}

impl Located<'_> {
    fn span(&self, at: NodeRef) -> (FileId, Span) {
        self.spans
            .get(at.tree)
            .and_then(|spans| spans.get(at.node))
            .copied()
            .unwrap_or(self.fallback)
    }

    /// The problem as a diagnostic at its node's span.
    fn diagnostic(&self, problem: &FlowProblem) -> Diagnostic<FileId> {
        let (file, here) = self.span(problem.at());
        match problem {
            FlowProblem::ReadBeforeWrite { port, key, .. } => error(
                file,
                here,
                format!("`{{{key}}}` is read before any node writes it"),
                format!("`{port}` reads {{{key}}}"),
                format!(
                    "write the key first, e.g. DetectObject(object: …, pose: {{{key}}}) earlier in the plan"
                ),
            ),
            FlowProblem::ArmInTwoBranches { first, arm, .. } => {
                let first = self.span(*first);
                error(
                    file,
                    here,
                    format!("{arm} is used twice at once: by two branches of a parallel"),
                    format!("{arm} here"),
                    "each arm does one thing at a time: give the branches different arms, or run them one after the other in a sequence",
                )
                .with_labels(vec![
                    Label::secondary(first.0, first.1.range())
                        .with_message(format!("and {arm} here, in another branch")),
                ])
            }
            FlowProblem::NotHeld {
                node,
                arm,
                object,
                holder,
                ..
            } => {
                let word = crate::print::word(object);
                let (message, label) = if *node == NodeId::Release {
                    (
                        format!("{arm} releases {word}, which it does not hold"),
                        "released here",
                    )
                } else {
                    (
                        format!("{arm} keeps a grasp on {word}, which it does not hold"),
                        "held here",
                    )
                };
                let help = match holder {
                    Some(holder) => format!("{holder} holds {word} here: use {holder}"),
                    None => format!("grasp it first: Grasp(arm: {arm}, object: {word})"),
                };
                error(file, here, message, label, help)
            }
            FlowProblem::TreeRunsItself { id, .. } => error(
                file,
                here,
                format!("tree `{id}` runs itself"),
                "runs a tree that is already running",
                "a tree cannot include itself: use `retry` to repeat",
            ),
            FlowProblem::DuplicateName { first, name, .. } => {
                let earlier = self.span(*first);
                error(
                    file,
                    here,
                    format!("two nodes are named `{name}`"),
                    "this one",
                    "names are unique in a plan: rename one (`as …`), or leave `as …` out for the default name",
                )
                .with_labels(vec![
                    Label::secondary(earlier.0, earlier.1.range()).with_message("and this one"),
                ])
            }
        }
    }
}
