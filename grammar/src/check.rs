//! Checking a program: parse it and its imports, resolve names (trees, subtree definitions,
//! the catalog, the prelude, declared objects), type every argument and lower it (`lower.rs`),
//! then check the lowered, expanded plan the way it runs: blackboard keys written before they
//! are read, no arm in two branches of a parallel at once, nothing released or held that the
//! arm does not hold (along sequences, through `run`), names unique.
//!
//! A program that passes lowers to a plan that `duet_backends::validate` accepts.

use std::collections::{BTreeMap, BTreeSet};

use codespan_reporting::diagnostic::{Diagnostic, Label};
use duet_ir::{Plan, PlanNode, PlanTree, PortValue};
use duet_stdlib::catalog::{self, Direction, NodeId, PortType, port};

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
                report.push(*diagnostic);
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
            id: tree.name.text.clone(),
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
    lowerer.quiet = true;
    lowerer.strict = run_checks;
    let mut expanded = Vec::new();
    let mut spans = Vec::new();
    for (file, tree) in &trees {
        lowerer.spans.clear();
        let root = lowerer.body(&tree.body, &Ctx::top(*file));
        spans.push(std::mem::take(&mut lowerer.spans));
        expanded.push(PlanTree {
            id: tree.name.text.clone(),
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
    let mut flow = Flow {
        plan: &plan,
        spans: &spans,
        fallback: (main, Span::default()),
        diagnostics: Vec::new(),
        written: BTreeSet::new(),
        holding: BTreeSet::new(),
        stack: Vec::new(),
    };
    if let Some(root) = plan.trees.first() {
        flow.stack.push(0);
        flow.walk(0, &root.root, &mut 0);
    }
    flow.unique_names();
    for diagnostic in flow.diagnostics {
        report.push(diagnostic);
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

/// The checks on the expanded plan, in the order it runs.
struct Flow<'p> {
    plan: &'p Plan,
    spans: &'p [Vec<(FileId, Span)>],
    fallback: (FileId, Span),
    diagnostics: Vec<Diagnostic<FileId>>,
    /// Keys some node has written so far.
    written: BTreeSet<String>,
    /// (arm, object) grasped and not released so far.
    holding: BTreeSet<(String, String)>,
    /// Trees being run, outermost first.
    stack: Vec<usize>,
}

fn literal<'p>(ports: &'p [(String, PortValue)], name: &str) -> Option<&'p str> {
    ports.iter().find_map(|(port, value)| match value {
        PortValue::Literal(text) if port == name => Some(text.as_str()),
        PortValue::Literal(_) | PortValue::Key(_) => None,
    })
}

fn arm_ports(id: &str, ports: &[(String, PortValue)]) -> Vec<String> {
    let Some(node) = catalog::node(id) else {
        return Vec::new();
    };
    ports
        .iter()
        .filter_map(|(name, value)| {
            let port = node.ports.iter().find(|port| port.name == name)?;
            match value {
                PortValue::Literal(arm) if port.kind == PortType::Arm => Some(arm.clone()),
                PortValue::Literal(_) | PortValue::Key(_) => None,
            }
        })
        .collect()
}

impl Flow<'_> {
    fn span(&self, tree: usize, index: usize) -> (FileId, Span) {
        self.spans
            .get(tree)
            .and_then(|spans| spans.get(index))
            .copied()
            .unwrap_or(self.fallback)
    }

    fn tree_index(&self, id: &str) -> Option<usize> {
        self.plan.trees.iter().position(|tree| tree.id == id)
    }

    fn walk(&mut self, tree: usize, node: &PlanNode, cursor: &mut usize) {
        let (file, here) = self.span(tree, *cursor);
        *cursor += 1;
        match node {
            PlanNode::Sequence(children) => {
                for child in children {
                    self.walk(tree, child, cursor);
                }
            }
            PlanNode::Fallback(children) => {
                let start = self.holding.clone();
                let mut after = BTreeSet::new();
                for child in children {
                    self.holding = start.clone();
                    self.walk(tree, child, cursor);
                    after.extend(self.holding.iter().cloned());
                }
                self.holding = if children.is_empty() { start } else { after };
            }
            PlanNode::Parallel { children, .. } => {
                let mut seen: Vec<(String, (FileId, Span))> = Vec::new();
                let mut probe = *cursor;
                for child in children {
                    let mut used = Vec::new();
                    self.arms(tree, child, &mut probe, &mut used, &mut self.stack.clone());
                    let mut mine: Vec<(String, (FileId, Span))> = Vec::new();
                    for (arm, at) in used {
                        if mine.iter().any(|(seen_arm, _)| *seen_arm == arm) {
                            continue;
                        }
                        if let Some((_, first)) = seen.iter().find(|(seen_arm, _)| *seen_arm == arm)
                        {
                            self.diagnostics.push(
                                error(
                                    at.0,
                                    at.1,
                                    format!("{arm} is used twice at once: by two branches of a parallel"),
                                    format!("{arm} here"),
                                    "each arm does one thing at a time: give the branches different arms, or run them one after the other in a sequence",
                                )
                                .with_labels(vec![
                                    Label::secondary(first.0, first.1.range())
                                        .with_message(format!("and {arm} here, in another branch")),
                                ]),
                            );
                        }
                        mine.push((arm, at));
                    }
                    seen.extend(mine);
                }
                let start = self.holding.clone();
                let mut added = BTreeSet::new();
                let mut removed = BTreeSet::new();
                for child in children {
                    self.holding = start.clone();
                    self.walk(tree, child, cursor);
                    added.extend(self.holding.difference(&start).cloned());
                    removed.extend(start.difference(&self.holding).cloned());
                }
                self.holding = start.difference(&removed).cloned().chain(added).collect();
            }
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
                self.walk(tree, child, cursor);
            }
            PlanNode::SubTree(id) => {
                let Some(index) = self.tree_index(id) else {
                    return;
                };
                if self.stack.contains(&index) {
                    self.diagnostics.push(error(
                        file,
                        here,
                        format!("tree `{id}` runs itself"),
                        "runs a tree that is already running",
                        "a tree cannot include itself: use `retry` to repeat",
                    ));
                    return;
                }
                let Some(root) = self.plan.trees.get(index).map(|tree| &tree.root) else {
                    return;
                };
                self.stack.push(index);
                self.walk(index, root, &mut 0);
                self.stack.pop();
            }
            PlanNode::Call { .. } => {}
            PlanNode::Leaf { id, ports, .. } => {
                self.keys(id, ports, (file, here));
                self.holds(id, ports, (file, here));
            }
        }
    }

    /// The arms `node` uses (literal arm ports), each with where.
    fn arms(
        &self,
        tree: usize,
        node: &PlanNode,
        cursor: &mut usize,
        out: &mut Vec<(String, (FileId, Span))>,
        stack: &mut Vec<usize>,
    ) {
        let here = self.span(tree, *cursor);
        *cursor += 1;
        match node {
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => {
                for child in children {
                    self.arms(tree, child, cursor, out, stack);
                }
            }
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
                self.arms(tree, child, cursor, out, stack);
            }
            PlanNode::SubTree(id) => {
                let Some(index) = self.tree_index(id) else {
                    return;
                };
                if stack.contains(&index) {
                    return;
                }
                let Some(root) = self.plan.trees.get(index).map(|tree| &tree.root) else {
                    return;
                };
                stack.push(index);
                let mut inner = Vec::new();
                self.arms(index, root, &mut 0, &mut inner, stack);
                stack.pop();
                // Inside another tree: point at the `run`.
                out.extend(inner.into_iter().map(|(arm, _)| (arm, here)));
            }
            PlanNode::Call { .. } => {}
            PlanNode::Leaf { id, ports, .. } => {
                out.extend(arm_ports(id, ports).into_iter().map(|arm| (arm, here)));
            }
        }
    }

    fn keys(&mut self, id: &str, ports: &[(String, PortValue)], at: (FileId, Span)) {
        let node = catalog::node(id);
        for (port_name, value) in ports {
            let PortValue::Key(key) = value else { continue };
            let output = node
                .and_then(|node| node.ports.iter().find(|port| port.name == port_name))
                .is_some_and(|port| port.direction == Direction::Output);
            if output {
                self.written.insert(key.clone());
            } else if !self.written.contains(key) {
                self.diagnostics.push(error(
                    at.0,
                    at.1,
                    format!("`{{{key}}}` is read before any node writes it"),
                    format!("`{port_name}` reads {{{key}}}"),
                    format!(
                        "write the key first, e.g. DetectObject(object: …, pose: {{{key}}}) earlier in the plan"
                    ),
                ));
                // Said once.
                self.written.insert(key.clone());
            }
        }
    }

    fn holds(&mut self, id: &str, ports: &[(String, PortValue)], at: (FileId, Span)) {
        let (Some(arm), Some(object)) = (literal(ports, port::ARM), literal(ports, port::OBJECT))
        else {
            return;
        };
        let Some(which) = NodeId::parse(id) else {
            return;
        };
        let key = (arm.to_owned(), object.to_owned());
        let word = crate::print::word(object);
        match which {
            NodeId::Grasp => {
                self.holding.insert(key);
            }
            NodeId::Release | NodeId::KeepGrasp if !self.holding.contains(&key) => {
                let holder = self
                    .holding
                    .iter()
                    .find(|(_, held)| held == object)
                    .map(|(holder, _)| holder.clone());
                let (message, label) = if which == NodeId::Release {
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
                self.diagnostics
                    .push(error(at.0, at.1, message, label, help));
                if which == NodeId::Release {
                    self.holding.remove(&key);
                }
            }
            NodeId::Release => {
                self.holding.remove(&key);
            }
            // Neither takes nor lets go of a grasp.
            NodeId::KeepGrasp
            | NodeId::DetectObject
            | NodeId::AtPose
            | NodeId::ExecuteTrajectory
            | NodeId::ExecCoordinatedTrajectory
            | NodeId::ObjectAt
            | NodeId::MotionPattern => {}
        }
    }

    fn unique_names(&mut self) {
        let mut first: BTreeMap<&str, (FileId, Span)> = BTreeMap::new();
        for (index, tree) in self.plan.trees.iter().enumerate() {
            let mut cursor = 0;
            let mut leaves = Vec::new();
            collect_leaves(&tree.root, &mut cursor, &mut leaves);
            for (name, at) in leaves {
                let at = self.span(index, at);
                if let Some(earlier) = first.get(name) {
                    self.diagnostics.push(
                        error(
                            at.0,
                            at.1,
                            format!("two nodes are named `{name}`"),
                            "this one",
                            "names are unique in a plan: rename one (`as …`), or leave `as …` out for the default name",
                        )
                        .with_labels(vec![
                            Label::secondary(earlier.0, earlier.1.range())
                                .with_message("and this one"),
                        ]),
                    );
                } else {
                    first.insert(name, at);
                }
            }
        }
    }
}

/// The leaves' names with their pre-order index.
fn collect_leaves<'p>(node: &'p PlanNode, cursor: &mut usize, out: &mut Vec<(&'p str, usize)>) {
    let index = *cursor;
    *cursor += 1;
    match node {
        PlanNode::Sequence(children)
        | PlanNode::Fallback(children)
        | PlanNode::Parallel { children, .. } => {
            for child in children {
                collect_leaves(child, cursor, out);
            }
        }
        PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
            collect_leaves(child, cursor, out);
        }
        PlanNode::SubTree(_) | PlanNode::Call { .. } => {}
        PlanNode::Leaf { name, .. } => out.push((name.as_str(), index)),
    }
}
