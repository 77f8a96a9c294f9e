//! Lowering the syntax tree to the plan IR, with the type and name checks that need the
//! catalog: every call resolved (a catalog node, a subtree definition of the prelude or the
//! program), every argument typed, the coordination blocks given their exact control-node
//! shapes (those of `duet_passes::plan`), the arm of an arm's block filled in.
//!
//! The same code expands subtree calls: a [`Library`] holds the definitions (their syntax
//! trees), and expanding a call lowers its definition's body with the parameters bound to the
//! call's arguments. So the shape of every standard subtree is written once, in the prelude.
//!
//! While lowering, a span is recorded for every plan node made, in pre-order, so that the
//! checks on the lowered plan (`check.rs`) can point at the source.

use std::collections::{BTreeMap, BTreeSet};

use codespan_reporting::diagnostic::{Diagnostic, Label};
use duet_ir::{Plan, PlanNode, PlanTree, PortValue};
use duet_stdlib::catalog::{self, Direction, NodeId, PortType, port};

use crate::FileId;
use crate::ast::{self, Block, Body, Node, NodeKind, Role, Span, Value, ValueKind};
use crate::pose;
use crate::types::{self, ParamType};

/// A subtree definition: its parameters and its body.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Def {
    pub name: String,
    pub params: Vec<(String, ParamType)>,
    pub body: Body,
    pub file: FileId,
    pub span: Span,
}

/// The subtree definitions a plan's calls may use: the prelude's, and a program's own.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Library {
    pub(crate) defs: Vec<Def>,
}

/// A call that cannot be expanded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExpandError {
    /// The called subtree.
    pub tree: String,
    /// What is wrong.
    pub problem: String,
}

impl std::fmt::Display for ExpandError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "call of subtree '{}': {}", self.tree, self.problem)
    }
}

impl std::error::Error for ExpandError {}

impl Library {
    /// The standard subtrees of `duet_stdlib::prelude::PRELUDE`.
    pub fn prelude() -> &'static Library {
        static PRELUDE: std::sync::OnceLock<Library> = std::sync::OnceLock::new();
        PRELUDE.get_or_init(|| {
            crate::check::check_with_prelude(
                "prelude.duet",
                duet_stdlib::prelude::PRELUDE,
                &mut crate::NoImports,
                None,
                false,
            )
            .map(|checked| checked.library)
            .unwrap_or_default()
        })
    }

    /// The names of the subtrees defined, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.defs.iter().map(|def| def.name.as_str())
    }

    /// The parameters of a subtree, with their types, in order.
    pub fn params(&self, tree: &str) -> Option<&[(String, ParamType)]> {
        self.def(tree).map(|def| def.params.as_slice())
    }

    pub(crate) fn def(&self, tree: &str) -> Option<&Def> {
        self.defs.iter().find(|def| def.name == tree)
    }

    /// Replaces every [`PlanNode::Call`] by the body of its definition, the parameters bound
    /// to the arguments (a `Key` parameter takes a key, every other one a literal), then names
    /// the leaves ([`Plan::name_leaves`]).
    pub fn expand(&self, plan: Plan) -> Result<Plan, ExpandError> {
        let trees: BTreeSet<String> = plan.trees.iter().map(|tree| tree.id.clone()).collect();
        let mut lowerer = Lowerer::new(self, trees, None, true);
        lowerer.quiet = true;
        let mut out = Vec::with_capacity(plan.trees.len());
        for tree in plan.trees {
            let root = lowerer.expand_ir(tree.root, &mut Vec::new())?;
            out.push(PlanTree { id: tree.id, root });
        }
        let mut plan = Plan { trees: out };
        plan.name_leaves();
        Ok(plan)
    }
}

impl<'l> Lowerer<'l> {
    /// A lowerer that expands calls of `library` as [`Library::expand`] does in a plan whose
    /// trees are `trees` ([`Lowerer::expand_node`], for `fold`).
    pub(crate) fn expander(library: &'l Library, trees: BTreeSet<String>) -> Lowerer<'l> {
        let mut lowerer = Lowerer::new(library, trees, None, true);
        lowerer.quiet = true;
        lowerer
    }

    /// Expands the calls of one node, its leaves left unnamed (`fold` names them where they
    /// stand).
    pub(crate) fn expand_node(&mut self, node: PlanNode) -> Result<PlanNode, ExpandError> {
        self.spans.clear();
        self.diagnostics.clear();
        self.expand_ir(node, &mut Vec::new())
    }
}

/// An arm's block: nodes in it without an `arm` get this one.
#[derive(Debug, Clone)]
pub(crate) struct Scope {
    pub arm: String,
    /// Whether every arm in the block must be this one (`one_arm`, an arm's branch), or only
    /// the default (`handover`: the taking arm).
    pub strict: bool,
    pub header: (FileId, Span),
    pub what: &'static str,
}

/// Where lowering is.
#[derive(Debug, Clone)]
pub(crate) struct Ctx<'a> {
    pub file: FileId,
    pub scope: Option<Scope>,
    /// The arguments of the subtree being expanded.
    pub env: Option<&'a BTreeMap<String, PortValue>>,
    /// The parameters of the definition being lowered.
    pub params: Option<&'a [(String, ParamType)]>,
    /// The outermost call being expanded: what expanded nodes point at.
    pub site: Option<(FileId, Span)>,
    /// The definitions being expanded, outermost first.
    pub stack: Vec<String>,
}

impl Ctx<'_> {
    pub fn top(file: FileId) -> Ctx<'static> {
        Ctx {
            file,
            scope: None,
            env: None,
            params: None,
            site: None,
            stack: Vec::new(),
        }
    }
}

/// What a value is expected to be.
#[derive(Debug, Clone, Copy)]
enum Expect {
    Port { kind: PortType, output: bool },
    Param(ParamType),
}

pub(crate) struct Lowerer<'l> {
    pub library: &'l Library,
    /// The trees of the plan, by name.
    pub trees: BTreeSet<String>,
    /// The ID of each tree of the plan whose ID is not its name (`tree Unit_1 as "Unit 1"`).
    pub tree_ids: BTreeMap<String, String>,
    /// The declared objects, if any file declares them, and where the first declaration is.
    pub objects: Option<(BTreeSet<String>, FileId, Span)>,
    /// Expand calls (else keep them as `PlanNode::Call`).
    pub expand: bool,
    /// Say nothing (the nodes were checked before).
    pub quiet: bool,
    /// Also refuse what the IR can hold but BehaviorTree.CPP refuses: empty control nodes,
    /// impossible success counts, zero attempts, zero timeouts.
    pub strict: bool,
    pub diagnostics: Vec<Diagnostic<FileId>>,
    /// One span per plan node made, in pre-order.
    pub spans: Vec<(FileId, Span)>,
}

/// The closest of `candidates` to `name`, if it is close.
pub(crate) fn suggest<'c>(
    name: &str,
    candidates: impl IntoIterator<Item = &'c str>,
) -> Option<&'c str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|candidate| (strsim::levenshtein(name, candidate), candidate))
        .filter(|(distance, _)| *distance <= limit)
        .min()
        .map(|(_, candidate)| candidate)
}

fn leaf_ports(id: &str) -> Option<&'static catalog::Node> {
    catalog::node(id)
}

pub(crate) fn error(
    file: FileId,
    span: Span,
    message: impl Into<String>,
    label: impl Into<String>,
    help: impl Into<String>,
) -> Diagnostic<FileId> {
    let label = label.into();
    let mut primary = Label::primary(file, span.range());
    if !label.is_empty() {
        primary = primary.with_message(label);
    }
    Diagnostic::error()
        .with_message(message.into())
        .with_labels(vec![primary])
        .with_notes(vec![format!("help: {}", help.into())])
}

impl<'l> Lowerer<'l> {
    pub fn new(
        library: &'l Library,
        trees: BTreeSet<String>,
        objects: Option<(BTreeSet<String>, FileId, Span)>,
        expand: bool,
    ) -> Lowerer<'l> {
        Lowerer {
            library,
            trees,
            tree_ids: BTreeMap::new(),
            objects,
            expand,
            quiet: false,
            strict: true,
            diagnostics: Vec::new(),
            spans: Vec::new(),
        }
    }

    fn report(&mut self, diagnostic: Diagnostic<FileId>) {
        if !self.quiet {
            self.diagnostics.push(diagnostic);
        }
    }

    fn err(
        &mut self,
        ctx: &Ctx<'_>,
        span: Span,
        message: impl Into<String>,
        label: impl Into<String>,
        help: impl Into<String>,
    ) {
        self.report(error(ctx.file, span, message, label, help));
    }

    fn record(&mut self, ctx: &Ctx<'_>, span: Span) {
        self.spans.push(ctx.site.unwrap_or((ctx.file, span)));
    }

    /// A tree's body: `{ … }` is a sequence.
    pub fn body(&mut self, body: &Body, ctx: &Ctx<'_>) -> PlanNode {
        match body {
            Body::Block(block) => {
                self.record(ctx, block.span);
                PlanNode::Sequence(self.block(block, ctx))
            }
            Body::Node(node) => self.node(node, ctx),
        }
    }

    fn block(&mut self, block: &Block, ctx: &Ctx<'_>) -> Vec<PlanNode> {
        if block.nodes.is_empty() && self.strict {
            self.err(
                ctx,
                block.span,
                "an empty block",
                "nothing to run here",
                "BehaviorTree.CPP refuses a control node without children: add a node, or remove the block",
            );
        }
        block
            .nodes
            .iter()
            .map(|node| self.node(node, ctx))
            .collect()
    }

    /// The child of a decorator: a block of one node is that node, of several a sequence.
    fn decorated(&mut self, block: &Block, ctx: &Ctx<'_>) -> PlanNode {
        match block.nodes.as_slice() {
            [only] => self.node(only, ctx),
            _ => {
                self.record(ctx, block.span);
                PlanNode::Sequence(self.block(block, ctx))
            }
        }
    }

    fn arm_name(&mut self, ctx: &Ctx<'_>, arm: &ast::Ident) {
        if arm.text != "arm_x" && arm.text != "arm_y" {
            self.err(
                ctx,
                arm.span,
                format!("unknown arm `{}`", arm.text),
                "not an arm",
                "the arms are arm_x and arm_y",
            );
        }
    }

    fn scoped<'c>(
        &mut self,
        ctx: &Ctx<'c>,
        arm: &ast::Ident,
        strict: bool,
        header: Span,
        what: &'static str,
    ) -> Ctx<'c> {
        self.arm_name(ctx, arm);
        let mut inner = ctx.clone();
        inner.scope = Some(Scope {
            arm: arm.text.clone(),
            strict,
            header: (ctx.file, header),
            what,
        });
        inner
    }

    pub fn node(&mut self, node: &Node, ctx: &Ctx<'_>) -> PlanNode {
        match &node.kind {
            NodeKind::Sequence(block) => {
                self.record(ctx, node.span);
                PlanNode::Sequence(self.block(block, ctx))
            }
            NodeKind::Fallback(block) => {
                self.record(ctx, node.span);
                PlanNode::Fallback(self.block(block, ctx))
            }
            NodeKind::Parallel { success, body } => {
                self.record(ctx, node.span);
                let children = self.block(body, ctx);
                let success = match success {
                    None => children.len(),
                    Some(number) => {
                        let parsed = number.text.parse::<usize>();
                        let count = parsed.clone().unwrap_or(usize::MAX);
                        if parsed.is_err()
                            || (self.strict && (count == 0 || count > children.len()))
                        {
                            self.err(
                                ctx,
                                number.span,
                                format!(
                                    "a parallel of {} nodes cannot need {} successes",
                                    children.len(),
                                    number.text
                                ),
                                "the success count",
                                format!(
                                    "write a count from 1 to {} (or leave it out: all must succeed)",
                                    children.len()
                                ),
                            );
                        }
                        count
                    }
                };
                PlanNode::Parallel { success, children }
            }
            NodeKind::Retry { attempts, body } => {
                self.record(ctx, node.span);
                let attempts = attempts
                    .as_ref()
                    .map(|number| match number.text.parse::<u32>() {
                        Ok(n) if n > 0 || !self.strict => n,
                        Ok(_) | Err(_) => {
                            self.err(
                                ctx,
                                number.span,
                                format!("cannot retry {} times", number.text),
                                "the number of attempts",
                                "write a count from 1 to 4294967295, or `retry forever`",
                            );
                            1
                        }
                    });
                let child = Box::new(self.decorated(body, ctx));
                PlanNode::Retry { attempts, child }
            }
            NodeKind::Timeout { amount, unit, body } => {
                self.record(ctx, node.span);
                let factor = match unit.text.as_str() {
                    "ms" => Some(1.0),
                    "s" => Some(1000.0),
                    "min" => Some(60_000.0),
                    _ => None,
                };
                let msec = match factor {
                    None => {
                        self.err(
                            ctx,
                            unit.span,
                            format!("`{}` is not a unit of time", unit.text),
                            "unknown unit",
                            "the units of time are ms, s and min",
                        );
                        1
                    }
                    Some(factor) => {
                        let ms = amount.text.parse::<f64>().unwrap_or(f64::NAN) * factor;
                        let whole = ms.round();
                        let least = if self.strict { 1.0 } else { 0.0 };
                        if !(ms.is_finite() && (least..1e15).contains(&whole))
                            || (ms - whole).abs() > 1e-6 * ms.abs().max(1.0)
                        {
                            self.err(
                                ctx,
                                Span::new(amount.span.start, unit.span.end),
                                "a timeout is a whole number of milliseconds, at least 1",
                                "not a valid timeout",
                                "write e.g. timeout 500 ms, timeout 5 s or timeout 2 min",
                            );
                            1
                        } else {
                            whole as u64
                        }
                    }
                };
                let child = Box::new(self.decorated(body, ctx));
                PlanNode::Timeout { msec, child }
            }
            NodeKind::Run(tree) => {
                self.record(ctx, node.span);
                if !self.trees.contains(&tree.text) {
                    if self.library.def(&tree.text).is_some() {
                        self.err(
                            ctx,
                            tree.span,
                            format!("`{}` is a subtree with parameters", tree.text),
                            "not a tree of the plan",
                            format!("call it with its arguments: {}(…)", tree.text),
                        );
                    } else {
                        let hint = suggest(&tree.text, self.trees.iter().map(String::as_str))
                            .map_or_else(
                                || "define it with `tree NAME { … }`".to_owned(),
                                |close| format!("did you mean `{close}`?"),
                            );
                        self.err(
                            ctx,
                            tree.span,
                            format!("unknown tree `{}`", tree.text),
                            "no tree has this name",
                            hint,
                        );
                    }
                }
                PlanNode::SubTree(self.tree_ids.get(&tree.text).unwrap_or(&tree.text).clone())
            }
            NodeKind::OneArm { arm, body } => {
                let header = Span::new(node.span.start, arm.span.end);
                let inner = self.scoped(ctx, arm, true, header, "one_arm");
                self.record(ctx, node.span);
                PlanNode::Sequence(self.block(body, &inner))
            }
            NodeKind::Synchronous(block) => {
                let mut inner = ctx.clone();
                inner.scope = None;
                self.record(ctx, node.span);
                PlanNode::Sequence(self.block(block, &inner))
            }
            NodeKind::Uncoordinated { branches, braces } => {
                if branches.len() != 2 {
                    self.err(
                        ctx,
                        *braces,
                        format!(
                            "an uncoordinated block has one branch per arm, not {}",
                            branches.len()
                        ),
                        "here",
                        "write uncoordinated { arm_x { … } arm_y { … } }",
                    );
                }
                self.distinct_arms(ctx, branches.iter().map(|b| &b.arm), "uncoordinated");
                self.record(ctx, node.span);
                let children = branches
                    .iter()
                    .map(|branch| {
                        let inner = self.scoped(ctx, &branch.arm, true, branch.arm.span, "branch");
                        self.record(ctx, branch.span);
                        PlanNode::Sequence(self.block(&branch.body, &inner))
                    })
                    .collect::<Vec<_>>();
                PlanNode::Parallel {
                    success: children.len(),
                    children,
                }
            }
            NodeKind::Sequential { roles, braces } => {
                self.sequential_roles(ctx, node.span, roles, *braces);
                self.distinct_arms(ctx, roles.iter().map(|r| &r.arm), "sequential");
                self.record(ctx, node.span);
                let children = roles
                    .iter()
                    .map(|role| {
                        let header = Span::new(role.span.start, role.arm.span.end);
                        let inner = self.scoped(ctx, &role.arm, true, header, role.role.as_str());
                        self.record(ctx, role.span);
                        PlanNode::Sequence(self.block(&role.body, &inner))
                    })
                    .collect::<Vec<_>>();
                PlanNode::Parallel {
                    success: children.len(),
                    children,
                }
            }
            NodeKind::Handover {
                object,
                from,
                to,
                body,
            } => {
                self.arm_name(ctx, from);
                if from.text == to.text {
                    self.err(
                        ctx,
                        to.span,
                        format!("{} cannot hand over to itself", to.text),
                        "the same arm as `from`",
                        "a handover goes from one arm to the other: from arm_x to arm_y, or from arm_y to arm_x",
                    );
                }
                let object_text =
                    self.literal_text(ctx, object.span, &word_value(object), PortType::Object);
                let header = Span::new(node.span.start, to.span.end);
                let inner = self.scoped(ctx, to, false, header, "handover");
                self.record(ctx, node.span);
                let children = self.block(body, &inner);
                let grasped = children.iter().any(|child| {
                    matches!(child, PlanNode::Leaf { id, ports, .. }
                        if NodeId::parse(id) == Some(NodeId::Grasp)
                            && port(ports, port::ARM) == Some(&to.text)
                            && port(ports, port::OBJECT) == Some(&object_text))
                });
                if !grasped && !body.nodes.is_empty() {
                    self.err(
                        ctx,
                        header,
                        format!(
                            "this handover never grasps {} with {}",
                            object.text, to.text
                        ),
                        "the handover",
                        format!(
                            "the taking arm grasps the object in the block: add Grasp(object: {})",
                            crate::print::word(&object.text)
                        ),
                    );
                }
                PlanNode::Sequence(children)
            }
            NodeKind::Call(call) => self.call(call, node.span, ctx),
        }
    }

    fn distinct_arms<'a>(
        &mut self,
        ctx: &Ctx<'_>,
        arms: impl Iterator<Item = &'a ast::Ident>,
        block: &str,
    ) {
        let mut seen: Vec<&ast::Ident> = Vec::new();
        for arm in arms {
            if let Some(first) = seen.iter().find(|seen| seen.text == arm.text) {
                let diagnostic = error(
                    ctx.file,
                    arm.span,
                    format!("{} is used twice at once in this {block} block", arm.text),
                    "used again here",
                    "each arm does one thing at a time: give the other part the other arm",
                )
                .with_labels(vec![
                    Label::secondary(ctx.file, first.span.range()).with_message("first used here"),
                ]);
                self.report(diagnostic);
            } else {
                seen.push(arm);
            }
        }
    }

    fn sequential_roles(
        &mut self,
        ctx: &Ctx<'_>,
        node: Span,
        roles: &[ast::RoleBlock],
        braces: Span,
    ) {
        let keyword = Span::new(node.start, node.start + "sequential".len());
        let dominant = roles.iter().filter(|r| r.role == Role::Dominant).count();
        let reference = roles.iter().filter(|r| r.role == Role::Reference).count();
        if reference == 0 {
            self.err(
                ctx,
                keyword,
                "a sequential block needs a reference arm",
                "no `reference` part",
                "add `reference arm_y { hold_until(…) }`: the arm that holds the reference object while the dominant arm brings its object to it",
            );
        }
        if dominant == 0 {
            self.err(
                ctx,
                keyword,
                "a sequential block needs a dominant arm",
                "no `dominant` part",
                "add `dominant arm_x { … }`: the arm that brings its object to the reference object",
            );
        }
        if dominant > 1 || reference > 1 || roles.len() > 2 {
            self.err(
                ctx,
                braces,
                "a sequential block has one dominant and one reference part",
                "too many parts",
                "write sequential { dominant arm_x { … } reference arm_y { … } }",
            );
        } else if let [first, _] = roles
            && first.role == Role::Reference
        {
            self.err(
                ctx,
                first.span,
                "the dominant part of a sequential block comes first",
                "the reference part is first",
                "swap the two parts: dominant, then reference",
            );
        }
    }

    /// A value checked against what is expected, as a port value.
    fn value(&mut self, value: &Value, expect: Expect, ctx: &Ctx<'_>) -> PortValue {
        let expected_key = matches!(
            expect,
            Expect::Param(ParamType::Key) | Expect::Port { output: true, .. }
        );
        match &value.kind {
            ValueKind::Key { name, .. } => {
                if let Expect::Param(ParamType::Port(kind)) = expect {
                    self.err(
                        ctx,
                        value.span,
                        format!(
                            "a {} parameter takes a literal, not a blackboard key",
                            types::port_type_name(kind)
                        ),
                        "a key",
                        types::how_to_write(kind),
                    );
                }
                PortValue::Key(name.clone())
            }
            ValueKind::Param(name) => self.param_ref(value.span, name, expect, ctx),
            ValueKind::Ident(_)
            | ValueKind::Str(_)
            | ValueKind::Quantity { .. }
            | ValueKind::Pose(_)
                if expected_key =>
            {
                let message = match expect {
                    Expect::Port { .. } => {
                        "an output port is written to the blackboard: it takes a key"
                    }
                    Expect::Param(_) => "a Key parameter takes a blackboard key",
                };
                self.err(
                    ctx,
                    value.span,
                    message,
                    "not a key",
                    "write a blackboard key like {pan_pose}",
                );
                PortValue::Key(String::new())
            }
            ValueKind::Ident(_)
            | ValueKind::Str(_)
            | ValueKind::Quantity { .. }
            | ValueKind::Pose(_) => {
                let kind = match expect {
                    Expect::Port { kind, .. } | Expect::Param(ParamType::Port(kind)) => kind,
                    Expect::Param(ParamType::Key) => PortType::Object,
                };
                PortValue::Literal(self.literal_text(ctx, value.span, value, kind))
            }
        }
    }

    fn param_ref(&mut self, span: Span, name: &str, expect: Expect, ctx: &Ctx<'_>) -> PortValue {
        let Some(params) = ctx.params else {
            self.err(
                ctx,
                span,
                format!("`${name}` outside a subtree with parameters"),
                "no parameters here",
                "`$name` is the argument of a parameter; define one with `tree NAME(name: Type) { … }`",
            );
            return PortValue::Literal(String::new());
        };
        let Some((_, ty)) = params.iter().find(|(param, _)| param == name) else {
            let hint = suggest(name, params.iter().map(|(p, _)| p.as_str())).map_or_else(
                || {
                    format!(
                        "the parameters are {}",
                        params
                            .iter()
                            .map(|(p, _)| format!("${p}"))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                },
                |close| format!("did you mean `${close}`?"),
            );
            self.err(
                ctx,
                span,
                format!("unknown parameter `${name}`"),
                "not a parameter of this subtree",
                hint,
            );
            return PortValue::Literal(String::new());
        };
        let ty = *ty;
        let fits = match (expect, ty) {
            (Expect::Port { .. }, ParamType::Key) => true,
            (Expect::Port { kind, output }, ParamType::Port(given)) => !output && kind == given,
            (Expect::Param(wanted), given) => wanted == given,
        };
        if !fits {
            let wanted = match expect {
                Expect::Port { output: true, .. } => "Key (an output port)".to_owned(),
                Expect::Port { kind, .. } => types::port_type_name(kind).to_owned(),
                Expect::Param(wanted) => wanted.name().to_owned(),
            };
            self.err(
                ctx,
                span,
                format!("`${name}` is {} but {wanted} is wanted here", ty.name()),
                "of the wrong type",
                format!("declare the parameter as `{name}: {wanted}`, or pass another value"),
            );
        }
        match ctx.env {
            Some(env) => env
                .get(name)
                .cloned()
                .unwrap_or_else(|| PortValue::Literal(String::new())),
            None if ty == ParamType::Key => PortValue::Key(format!("${name}")),
            None => PortValue::Literal(format!("${name}")),
        }
    }

    /// The literal text of a value of `kind`.
    pub(crate) fn literal_text(
        &mut self,
        ctx: &Ctx<'_>,
        span: Span,
        value: &Value,
        kind: PortType,
    ) -> String {
        let what = types::a_value_of(kind);
        let text = match &value.kind {
            ValueKind::Ident(text) => match kind {
                PortType::Arm if text != "arm_x" && text != "arm_y" => {
                    self.err(
                        ctx,
                        span,
                        format!("unknown arm `{text}`"),
                        "not an arm",
                        "the arms are arm_x and arm_y",
                    );
                    text.clone()
                }
                PortType::Arm | PortType::Object | PortType::Pattern => text.clone(),
                PortType::Pose | PortType::Metres | PortType::Newtons => {
                    self.err(
                        ctx,
                        span,
                        format!("`{text}` is not {what}"),
                        format!("{what} is wanted here"),
                        types::how_to_write(kind),
                    );
                    text.clone()
                }
            },
            ValueKind::Str(text) => {
                if !types::literal_fits(kind, text) {
                    self.err(
                        ctx,
                        span,
                        format!("{} is not {what}", crate::parse::quote(text)),
                        format!("{what} is wanted here"),
                        types::how_to_write(kind),
                    );
                }
                text.clone()
            }
            ValueKind::Quantity { number, unit } => {
                let units: &[(&str, f64)] = match kind {
                    PortType::Metres => &[("m", 1.0), ("cm", 100.0), ("mm", 1000.0)],
                    PortType::Newtons => &[("N", 1.0)],
                    PortType::Arm | PortType::Object | PortType::Pose | PortType::Pattern => &[],
                };
                let v = number.text.parse::<f64>().ok().filter(|v| v.is_finite());
                match (units, unit, v) {
                    ([], _, _) => {
                        self.err(
                            ctx,
                            span,
                            format!("a number is not {what}"),
                            format!("{what} is wanted here"),
                            types::how_to_write(kind),
                        );
                        number.text.clone()
                    }
                    (_, None, _) => {
                        self.err(
                            ctx,
                            span,
                            format!("{what} needs its unit"),
                            "no unit",
                            types::how_to_write(kind),
                        );
                        number.text.clone()
                    }
                    (_, _, None) => {
                        self.err(
                            ctx,
                            number.span,
                            "this number is too large",
                            "not finite",
                            types::how_to_write(kind),
                        );
                        number.text.clone()
                    }
                    (units, Some(unit), Some(v)) => {
                        match units.iter().position(|(name, _)| *name == unit.text) {
                            // The base unit keeps the digits as written.
                            Some(0) => number.text.clone(),
                            Some(index) => {
                                let scaled = v / units[index].1;
                                let rounded = (scaled * 1e9).round() / 1e9;
                                let rounded = if rounded == 0.0 { 0.0 } else { rounded };
                                format!("{rounded}")
                            }
                            None => {
                                self.err(
                                    ctx,
                                    unit.span,
                                    format!("`{}` is not a unit of {what}", unit.text),
                                    "unknown unit",
                                    types::how_to_write(kind),
                                );
                                number.text.clone()
                            }
                        }
                    }
                }
            }
            ValueKind::Pose(literal) => {
                if kind == PortType::Pose {
                    match pose::text_of(literal) {
                        Ok(text) => text,
                        Err(problem) => {
                            self.err(ctx, problem.span, problem.message, "", problem.help);
                            String::new()
                        }
                    }
                } else {
                    self.err(
                        ctx,
                        span,
                        format!("a pose is not {what}"),
                        format!("{what} is wanted here"),
                        types::how_to_write(kind),
                    );
                    String::new()
                }
            }
            ValueKind::Key { .. } | ValueKind::Param(_) => String::new(),
        };
        if kind == PortType::Object
            && let Some((declared, file, at)) = &self.objects
            && !declared.contains(&text)
        {
            let hint = suggest(&text, declared.iter().map(String::as_str)).map_or_else(
                || "add it to the `objects` line, or use a declared object".to_owned(),
                |close| format!("did you mean `{close}`?"),
            );
            let diagnostic = error(
                ctx.file,
                span,
                format!("unknown object `{text}`"),
                "not among the declared objects",
                hint,
            )
            .with_labels(vec![
                Label::secondary(*file, at.range()).with_message("the objects are declared here"),
            ]);
            self.report(diagnostic);
        }
        text
    }

    /// Checks the arm values of a node against the arm's block it is in.
    fn check_scope(&mut self, ctx: &Ctx<'_>, arms: &[(Span, String)]) {
        let Some(scope) = &ctx.scope else { return };
        if !scope.strict {
            return;
        }
        let scope = scope.clone();
        for (span, arm) in arms {
            if *arm != scope.arm {
                let diagnostic = error(
                    ctx.file,
                    *span,
                    format!(
                        "{arm} in a block of {}: one arm's block has one arm",
                        scope.arm
                    ),
                    format!("{arm} here"),
                    format!(
                        "leave `arm` out (it is {}), or move the node to a block of {arm}",
                        scope.arm
                    ),
                )
                .with_labels(vec![
                    Label::secondary(scope.header.0, scope.header.1.range())
                        .with_message(format!("the {} block of {}", scope.what, scope.arm)),
                ]);
                self.report(diagnostic);
            }
        }
    }

    fn call(&mut self, call: &ast::Call, span: Span, ctx: &Ctx<'_>) -> PlanNode {
        let name = &call.name.text;
        if let Some(node) = leaf_ports(name) {
            return self.leaf(node, call, span, ctx);
        }
        if let Some(def) = self.library.def(name) {
            return self.subtree_call(def, call, span, ctx);
        }
        self.record(ctx, span);
        if self.trees.contains(name) {
            self.err(
                ctx,
                call.name.span,
                format!("`{name}` is a tree of the plan, not a subtree with parameters"),
                "a tree",
                format!("run it: `run {name}`"),
            );
        } else {
            let candidates = catalog::NODES
                .iter()
                .map(|node| node.id)
                .chain(self.library.names())
                .collect::<Vec<_>>();
            let hint = suggest(name, candidates.iter().copied()).map_or_else(
                || {
                    format!(
                        "the catalog's nodes are {}; the subtrees are {}",
                        catalog::NODES
                            .iter()
                            .map(|node| node.id)
                            .collect::<Vec<_>>()
                            .join(", "),
                        self.library.names().collect::<Vec<_>>().join(", ")
                    )
                },
                |close| format!("did you mean `{close}`?"),
            );
            self.err(
                ctx,
                call.name.span,
                format!("unknown node `{name}`"),
                "neither a node of the catalog nor a subtree",
                hint,
            );
        }
        PlanNode::Sequence(Vec::new())
    }

    fn duplicate_args(&mut self, ctx: &Ctx<'_>, call: &ast::Call) {
        for (index, arg) in call.args.iter().enumerate() {
            if let Some(first) = call.args[..index]
                .iter()
                .find(|earlier| earlier.name.text == arg.name.text)
            {
                let diagnostic = error(
                    ctx.file,
                    arg.name.span,
                    format!("`{}` is given twice", arg.name.text),
                    "again here",
                    "give each argument once",
                )
                .with_labels(vec![
                    Label::secondary(ctx.file, first.name.span.range())
                        .with_message("first given here"),
                ]);
                self.report(diagnostic);
            }
        }
    }

    fn leaf(
        &mut self,
        node: &'static catalog::Node,
        call: &ast::Call,
        span: Span,
        ctx: &Ctx<'_>,
    ) -> PlanNode {
        self.record(ctx, span);
        self.duplicate_args(ctx, call);
        let mut ports = Vec::with_capacity(call.args.len() + 1);
        let mut arms = Vec::new();
        for arg in &call.args {
            let Some(port) = node.ports.iter().find(|port| port.name == arg.name.text) else {
                let names: Vec<&str> = node.ports.iter().map(|port| port.name).collect();
                let hint = suggest(&arg.name.text, names.iter().copied()).map_or_else(
                    || format!("the ports of {} are {}", node.id, names.join(", ")),
                    |close| format!("did you mean `{close}`?"),
                );
                self.err(
                    ctx,
                    arg.name.span,
                    format!("{} has no port `{}`", node.id, arg.name.text),
                    "unknown port",
                    hint,
                );
                continue;
            };
            let value = self.value(
                &arg.value,
                Expect::Port {
                    kind: port.kind,
                    output: port.direction == Direction::Output,
                },
                ctx,
            );
            if port.kind == PortType::Arm
                && let PortValue::Literal(arm) = &value
            {
                arms.push((arg.value.span, arm.clone()));
            }
            ports.push((port.name.to_owned(), value));
        }
        if node.port(port::ARM).is_some()
            && !ports.iter().any(|(name, _)| name == port::ARM)
            && let Some(scope) = &ctx.scope
        {
            ports.insert(
                0,
                (port::ARM.to_owned(), PortValue::Literal(scope.arm.clone())),
            );
        }
        self.check_scope(ctx, &arms);
        for port in node.ports {
            if port.default.is_none() && !ports.iter().any(|(name, _)| name == port.name) {
                let help = if port.name == port::ARM {
                    "give `arm: arm_x` (or arm_y), or put the node in an arm's block like `one_arm arm_x { … }`".to_owned()
                } else {
                    format!("add `{}: …` ({})", port.name, port.description)
                };
                self.err(
                    ctx,
                    call.name.span,
                    format!("{} needs its port `{}`", node.id, port.name),
                    format!("`{}` is missing", port.name),
                    help,
                );
            }
        }
        let name = match &call.label {
            Some(label) if label.text.is_empty() => {
                self.err(
                    ctx,
                    label.span,
                    "a node's name cannot be empty",
                    "empty",
                    "leave `as …` out for the default name",
                );
                String::new()
            }
            Some(label) => label.text.clone(),
            None => String::new(),
        };
        PlanNode::Leaf {
            id: node.id.to_owned(),
            name,
            ports,
        }
    }

    fn subtree_call(&mut self, def: &Def, call: &ast::Call, span: Span, ctx: &Ctx<'_>) -> PlanNode {
        self.duplicate_args(ctx, call);
        if let Some(label) = &call.label {
            self.err(
                ctx,
                label.span,
                "a subtree call has no name",
                "only catalog nodes are named",
                "remove `as …`; the nodes of the subtree get their default names",
            );
        }
        let mut args: Vec<(String, PortValue)> = Vec::with_capacity(call.args.len() + 1);
        let mut arms = Vec::new();
        for arg in &call.args {
            let Some((_, ty)) = def.params.iter().find(|(param, _)| *param == arg.name.text) else {
                let names: Vec<&str> = def.params.iter().map(|(p, _)| p.as_str()).collect();
                let hint = suggest(&arg.name.text, names.iter().copied()).map_or_else(
                    || format!("the parameters of {} are {}", def.name, names.join(", ")),
                    |close| format!("did you mean `{close}`?"),
                );
                self.err(
                    ctx,
                    arg.name.span,
                    format!("{} has no parameter `{}`", def.name, arg.name.text),
                    "unknown parameter",
                    hint,
                );
                continue;
            };
            let value = self.value(&arg.value, Expect::Param(*ty), ctx);
            if *ty == ParamType::Port(PortType::Arm)
                && let PortValue::Literal(arm) = &value
            {
                arms.push((arg.value.span, arm.clone()));
            }
            args.push((arg.name.text.clone(), value));
        }
        if def
            .params
            .iter()
            .any(|(name, ty)| name == port::ARM && *ty == ParamType::Port(PortType::Arm))
            && !args.iter().any(|(name, _)| name == port::ARM)
            && let Some(scope) = &ctx.scope
        {
            args.insert(
                0,
                (port::ARM.to_owned(), PortValue::Literal(scope.arm.clone())),
            );
        }
        self.check_scope(ctx, &arms);
        for (param, ty) in &def.params {
            if !args.iter().any(|(name, _)| name == param) {
                let help = if param == port::ARM {
                    "give `arm: arm_x` (or arm_y), or call it in an arm's block like `one_arm arm_x { … }`".to_owned()
                } else {
                    format!("add `{param}: …` ({})", ty.name())
                };
                self.err(
                    ctx,
                    call.name.span,
                    format!("{} needs its argument `{param}`", def.name),
                    format!("`{param}` is missing"),
                    help,
                );
            }
        }
        if !self.expand {
            self.record(ctx, span);
            return PlanNode::Call {
                tree: def.name.clone(),
                args,
            };
        }
        if ctx.stack.contains(&def.name) {
            self.record(ctx, span);
            self.err(
                ctx,
                call.name.span,
                format!("`{}` calls itself", def.name),
                "a recursive call",
                "a subtree cannot expand into itself: use `retry` to repeat",
            );
            return PlanNode::Sequence(Vec::new());
        }
        let env: BTreeMap<String, PortValue> = args.into_iter().collect();
        let mut inner = Ctx {
            file: def.file,
            scope: None,
            env: Some(&env),
            params: Some(&def.params),
            site: ctx.site.or(Some((ctx.file, span))),
            stack: ctx.stack.clone(),
        };
        inner.stack.push(def.name.clone());
        // The definition's body was checked on its own: say nothing twice.
        let quiet = std::mem::replace(&mut self.quiet, true);
        let body = self.body(&def.body, &inner);
        self.quiet = quiet;
        body
    }

    /// Expands the calls of an IR node (for [`Library::expand`]).
    fn expand_ir(
        &mut self,
        node: PlanNode,
        stack: &mut Vec<String>,
    ) -> Result<PlanNode, ExpandError> {
        Ok(match node {
            PlanNode::Sequence(children) => PlanNode::Sequence(self.expand_all(children, stack)?),
            PlanNode::Fallback(children) => PlanNode::Fallback(self.expand_all(children, stack)?),
            PlanNode::Parallel { success, children } => PlanNode::Parallel {
                success,
                children: self.expand_all(children, stack)?,
            },
            PlanNode::Retry { attempts, child } => PlanNode::Retry {
                attempts,
                child: Box::new(self.expand_ir(*child, stack)?),
            },
            PlanNode::Timeout { msec, child } => PlanNode::Timeout {
                msec,
                child: Box::new(self.expand_ir(*child, stack)?),
            },
            leaf @ (PlanNode::SubTree(_) | PlanNode::Leaf { .. }) => leaf,
            PlanNode::Call { tree, args } => {
                let library = self.library;
                let Some(def) = library.def(&tree) else {
                    return Err(ExpandError {
                        tree,
                        problem: "no such subtree".into(),
                    });
                };
                let bad = |problem: String| ExpandError {
                    tree: def.name.clone(),
                    problem,
                };
                let mut env = BTreeMap::new();
                for (name, value) in &args {
                    let Some((_, ty)) = def.params.iter().find(|(param, _)| param == name) else {
                        return Err(bad(format!("it has no parameter '{name}'")));
                    };
                    match (ty, value) {
                        (ParamType::Key, PortValue::Key(_)) => {}
                        (ParamType::Key, PortValue::Literal(_)) => {
                            return Err(bad(format!("parameter '{name}' takes a key")));
                        }
                        (ParamType::Port(_), PortValue::Literal(_)) => {}
                        (ParamType::Port(_), PortValue::Key(_)) => {
                            return Err(bad(format!("parameter '{name}' takes a literal")));
                        }
                    }
                    if env.insert(name.clone(), value.clone()).is_some() {
                        return Err(bad(format!("argument '{name}' is given twice")));
                    }
                }
                if let Some((missing, _)) = def.params.iter().find(|(p, _)| !env.contains_key(p)) {
                    return Err(bad(format!("argument '{missing}' is missing")));
                }
                if stack.contains(&def.name) || stack.len() > 64 {
                    return Err(bad("it calls itself".into()));
                }
                let ctx = Ctx {
                    file: def.file,
                    scope: None,
                    env: Some(&env),
                    params: Some(&def.params),
                    site: None,
                    stack: vec![def.name.clone()],
                };
                self.diagnostics.clear();
                self.quiet = false;
                let body = self.body(&def.body, &ctx);
                self.quiet = true;
                if let Some(problem) = self.diagnostics.first() {
                    return Err(bad(problem.message.clone()));
                }
                // The body may hold calls of other definitions (already expanded by `body`
                // when `expand` is set), or, kept, expand them now.
                stack.push(def.name.clone());
                let body = self.expand_ir(body, stack);
                stack.pop();
                body?
            }
        })
    }

    fn expand_all(
        &mut self,
        children: Vec<PlanNode>,
        stack: &mut Vec<String>,
    ) -> Result<Vec<PlanNode>, ExpandError> {
        children
            .into_iter()
            .map(|child| self.expand_ir(child, stack))
            .collect()
    }
}

fn port<'p>(ports: &'p [(String, PortValue)], name: &str) -> Option<&'p String> {
    ports.iter().find_map(|(port, value)| match value {
        PortValue::Literal(text) if port == name => Some(text),
        PortValue::Literal(_) | PortValue::Key(_) => None,
    })
}

/// A word as a value (bare: an identifier; quoted: a string).
pub(crate) fn word_value(word: &ast::Word) -> Value {
    Value {
        kind: if word.quoted {
            ValueKind::Str(word.text.clone())
        } else {
            ValueKind::Ident(word.text.clone())
        },
        span: word.span,
    }
}
