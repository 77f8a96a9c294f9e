//! Printing a plan as DSL text: the plan becomes a syntax tree in the most readable form
//! that lowers back to exactly the same plan, and the formatter lays it out.
//!
//! - The tree of a unit prints as its coordination block when its id says the mode and its
//!   root has the block's shape: `…_one_arm` a sequence of one arm's nodes, `…_uncoordinated`
//!   and `…_sequential` a parallel of two one-arm sequences, `…_synchronous` a sequence (a
//!   handover when the taking arm grasps the object and the giving arm keeps its grasp, or
//!   does nothing in the unit); anything else prints as plain control nodes.
//! - Any other tree (a program's own), and each of its nodes outside an arm's block, prints
//!   as the block its shape reads as ([`ToAst::shaped`]): what a hand-written program wrote
//!   comes back from the XML, which keeps no blocks, as it was written.
//! - In an arm's block, a node's `arm` is left out when it is the block's arm and comes first.
//! - Poses print in millimetres and degrees when that gives back the same text, else as the
//!   quaternion, else quoted; lengths with `m`, forces with `N`.
//! - A leaf's name prints (`as …`) only when it differs from its default `leaf_name`, or
//!   when the plan still holds calls (whose expansion would renumber the defaults).
//! - An `objects` line lists every object the plan names, so a hand edit is checked.
//! - A tree whose ID is no identifier (`Unit 1`, from Groot2) prints under one, with its ID:
//!   `tree Unit_1 as "Unit 1"`.

use std::collections::{BTreeMap, BTreeSet};

use duet_ir::{Plan, PlanNode, PortValue, leaf_name};
use duet_stdlib::catalog::{self, NodeId, PortType, port};

use crate::ast::{
    Arg, ArmBlock, Block, Body, Call, File, Ident, Import, Item, Node, NodeKind, Number, Objects,
    Role, RoleBlock, Span, Tree, Value, ValueKind, Word,
};
use crate::lower::Library;
use crate::types::ParamType;

/// Words that would read as something else where a value is expected.
const RESERVED: [&str; 1] = ["identity"];

/// Whether `text` can be written bare: an identifier that is no keyword of values.
pub fn is_ident(text: &str) -> bool {
    let mut chars = text.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        && !RESERVED.contains(&text)
}

/// `text` bare when it can be, else quoted.
pub fn word(text: &str) -> String {
    if is_ident(text) {
        text.to_owned()
    } else {
        crate::parse::quote(text)
    }
}

/// Whether `text` is a number as the grammar writes one.
fn is_number(text: &str) -> bool {
    let digits = text.strip_prefix('-').unwrap_or(text);
    let (mantissa, exponent) = match digits.find(['e', 'E']) {
        Some(at) => (&digits[..at], Some(&digits[at + 1..])),
        None => (digits, None),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, "0"));
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    all_digits(int)
        && all_digits(frac)
        && exponent.is_none_or(|e| all_digits(e.strip_prefix(['+', '-']).unwrap_or(e)))
        && text.parse::<f64>().is_ok_and(f64::is_finite)
}

/// The plan as DSL text; calls resolve against the prelude.
pub fn print(plan: &Plan) -> String {
    print_with(plan, Library::prelude())
}

/// The plan as DSL text; calls resolve against `library` (their parameter types decide how
/// their arguments print).
pub fn print_with(plan: &Plan, library: &Library) -> String {
    crate::format::format_file(&to_ast(plan, library), "")
}

/// The plan as a program that first imports `imports` (paths as `import "…"` writes them):
/// how a plan whose calls use a user library's definitions prints, so that it checks.
pub fn print_program(plan: &Plan, library: &Library, imports: &[String]) -> String {
    let mut file = to_ast(plan, library);
    let imports = imports.iter().map(|path| {
        Item::Import(Import {
            path: Word {
                text: path.clone(),
                quoted: true,
                span: Span::default(),
            },
            span: Span::default(),
        })
    });
    file.items.splice(0..0, imports);
    crate::format::format_file(&file, "")
}

/// Whether `text` can name a tree of the program: an identifier.
fn is_tree_name(text: &str) -> bool {
    let mut chars = text.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The name each tree of `plan` prints with, in plan order: its ID, unless that cannot name a
/// tree of a program (not an identifier, like `Unit 1` from Groot2, or the name of a catalog
/// node or of a definition of `library`). Then every character but ASCII letters, digits and
/// `_` becomes `_` (a leading digit gets a `_` before it) and `_2`, `_3`, … is added until
/// the name is no other tree's, node's or definition's: the same plan always gets the same
/// names, no two trees one name, and every `run` of the tree the new one. Such a tree prints
/// with its ID (`tree Unit_1 as "Unit 1"`), so the program gives back the same plan.
fn tree_names(plan: &Plan, library: &Library) -> BTreeMap<String, String> {
    let taken_by_others = |name: &str| {
        catalog::node(name).is_some() || library.names().any(|defined| defined == name)
    };
    let keeps = |id: &str| is_tree_name(id) && !taken_by_others(id);
    let mut taken: BTreeSet<String> = plan
        .trees
        .iter()
        .filter(|tree| keeps(&tree.id))
        .map(|tree| tree.id.clone())
        .collect();
    let mut next: BTreeMap<String, usize> = BTreeMap::new();
    plan.trees
        .iter()
        .map(|tree| {
            if keeps(&tree.id) {
                return (tree.id.clone(), tree.id.clone());
            }
            let base = tree_name_of(&tree.id);
            let mut name = base.clone();
            // Each base counts on from where it stopped: many IDs with one base cost linear time.
            let n = next.entry(base.clone()).or_insert(2);
            while taken.contains(&name) || taken_by_others(&name) {
                name = format!("{base}_{n}");
                *n += 1;
            }
            taken.insert(name.clone());
            (tree.id.clone(), name)
        })
        .collect()
}

/// The suffixes of the IDs of the trees plan lowering makes, one per mode.
const MODES: [&str; 6] = [
    "_one_arm",
    "_idle",
    "_uncoordinated",
    "_sequential",
    "_synchronous",
    "_handover",
];

/// Whether `node` moves an object held by both arms along one path.
fn coordinated(node: &PlanNode) -> bool {
    match node {
        PlanNode::Leaf { id, .. } => NodeId::parse(id) == Some(NodeId::ExecCoordinatedTrajectory),
        PlanNode::Call { tree, .. } => tree == "carry" || tree == "carry_to",
        PlanNode::Sequence(_)
        | PlanNode::Fallback(_)
        | PlanNode::Parallel { .. }
        | PlanNode::Retry { .. }
        | PlanNode::Timeout { .. }
        | PlanNode::SubTree(_) => false,
    }
}

/// Whether a branch holds on: a `hold_until` call, or a `retry forever` of a `KeepGrasp`.
fn holds_on(branch: &PlanNode) -> bool {
    let keeps = |node: &PlanNode| matches!(node, PlanNode::Leaf { id, .. } if NodeId::parse(id) == Some(NodeId::KeepGrasp));
    let holds = |node: &PlanNode| match node {
        PlanNode::Call { tree, .. } => tree == "hold_until",
        PlanNode::Retry {
            attempts: None,
            child,
        } => match child.as_ref() {
            PlanNode::Sequence(children) => children.first().is_some_and(keeps),
            leaf @ PlanNode::Leaf { .. } => keeps(leaf),
            PlanNode::Fallback(_)
            | PlanNode::Parallel { .. }
            | PlanNode::Retry { .. }
            | PlanNode::Timeout { .. }
            | PlanNode::SubTree(_)
            | PlanNode::Call { .. } => false,
        },
        PlanNode::Retry { .. }
        | PlanNode::Sequence(_)
        | PlanNode::Fallback(_)
        | PlanNode::Parallel { .. }
        | PlanNode::Timeout { .. }
        | PlanNode::SubTree(_)
        | PlanNode::Leaf { .. } => false,
    };
    match branch {
        PlanNode::Sequence(children) => children.iter().any(holds),
        node @ (PlanNode::Call { .. } | PlanNode::Retry { .. }) => holds(node),
        PlanNode::Fallback(_)
        | PlanNode::Parallel { .. }
        | PlanNode::Timeout { .. }
        | PlanNode::SubTree(_)
        | PlanNode::Leaf { .. } => false,
    }
}

/// For each tree the main tree runs (its root a sequence of `run`s), the (arm, object) of the
/// `Release` leaves that open the tree run after it: how plan lowering ends a handover, the
/// giver letting go at the start of the next unit.
fn let_go_after(plan: &Plan) -> BTreeMap<String, Vec<(String, String)>> {
    let Some(PlanNode::Sequence(runs)) = plan.trees.first().map(|tree| &tree.root) else {
        return BTreeMap::new();
    };
    let roots: BTreeMap<&str, &PlanNode> = plan
        .trees
        .iter()
        .map(|tree| (tree.id.as_str(), &tree.root))
        .collect();
    let ids: Vec<&str> = runs
        .iter()
        .filter_map(|run| match run {
            PlanNode::SubTree(id) => Some(id.as_str()),
            PlanNode::Sequence(_)
            | PlanNode::Fallback(_)
            | PlanNode::Parallel { .. }
            | PlanNode::Retry { .. }
            | PlanNode::Timeout { .. }
            | PlanNode::Call { .. }
            | PlanNode::Leaf { .. } => None,
        })
        .collect();
    let release = |node: &PlanNode| match node {
        PlanNode::Leaf { id, ports, .. } if NodeId::parse(id) == Some(NodeId::Release) => {
            let text = |name: &str| {
                ports.iter().find_map(|(port, value)| match value {
                    PortValue::Literal(text) if port == name => Some(text.clone()),
                    PortValue::Literal(_) | PortValue::Key(_) => None,
                })
            };
            Some((text(port::ARM)?, text(port::OBJECT)?))
        }
        PlanNode::Leaf { .. }
        | PlanNode::Sequence(_)
        | PlanNode::Fallback(_)
        | PlanNode::Parallel { .. }
        | PlanNode::Retry { .. }
        | PlanNode::Timeout { .. }
        | PlanNode::SubTree(_)
        | PlanNode::Call { .. } => None,
    };
    ids.windows(2)
        .map(|pair| {
            let releases = match roots.get(pair[1]).copied() {
                Some(PlanNode::Sequence(children)) => children.iter().map_while(release).collect(),
                Some(root) => release(root).into_iter().collect(),
                None => Vec::new(),
            };
            (pair[0], releases)
        })
        .fold(BTreeMap::new(), |mut after, (tree, releases)| {
            // A tree run twice: what follows either run.
            after
                .entry(tree.to_owned())
                .or_insert_with(Vec::new)
                .extend(releases);
            after
        })
}

/// `id` made an identifier: other characters become `_`, a leading digit (or nothing) gets a
/// `_` before it.
fn tree_name_of(id: &str) -> String {
    let safe: String = id
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if safe.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_') {
        safe
    } else {
        format!("_{safe}")
    }
}

/// The syntax tree [`print`] lays out.
pub fn to_ast(plan: &Plan, library: &Library) -> File {
    let mut printer = ToAst {
        library,
        has_calls: has_calls(plan),
        leaves: 0,
        objects: Vec::new(),
        tree_names: tree_names(plan, library),
        let_go_after: let_go_after(plan),
        shapes: false,
    };
    let trees: Vec<Item> = plan
        .trees
        .iter()
        .map(|tree| {
            let name = printer.tree_name(&tree.id);
            Item::Tree(Tree {
                // The XML's ID when the name is another (`tree Unit_1 as "Unit 1"`).
                id: (name != tree.id).then(|| to_word(&tree.id)),
                name: ident(&name),
                params: None,
                body: printer.tree_body(&tree.id, &tree.root),
                span: Span::default(),
            })
        })
        .collect();
    let mut items = Vec::new();
    if !printer.objects.is_empty() {
        items.push(Item::Objects(Objects {
            names: printer.objects.iter().map(|name| to_word(name)).collect(),
            span: Span::default(),
        }));
    }
    items.extend(trees);
    File {
        items,
        comments: Vec::new(),
    }
}

fn has_calls(plan: &Plan) -> bool {
    fn walk(node: &PlanNode) -> bool {
        match node {
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => children.iter().any(walk),
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => walk(child),
            PlanNode::Call { .. } => true,
            PlanNode::SubTree(_) | PlanNode::Leaf { .. } => false,
        }
    }
    plan.trees.iter().any(|tree| walk(&tree.root))
}

fn ident(text: &str) -> Ident {
    Ident {
        text: text.to_owned(),
        span: Span::default(),
    }
}

fn to_word(text: &str) -> Word {
    Word {
        text: text.to_owned(),
        quoted: !is_ident(text),
        span: Span::default(),
    }
}

fn number(text: String) -> Number {
    Number {
        text,
        span: Span::default(),
    }
}

fn node(kind: NodeKind) -> Node {
    Node {
        kind,
        span: Span::default(),
    }
}

fn block(nodes: Vec<Node>) -> Block {
    Block {
        nodes,
        span: Span::default(),
    }
}

fn value(kind: ValueKind) -> Value {
    Value {
        kind,
        span: Span::default(),
    }
}

struct ToAst<'l> {
    library: &'l Library,
    has_calls: bool,
    /// Leaves printed so far (the default names' index).
    leaves: usize,
    /// Objects named, in order of first appearance.
    objects: Vec<String>,
    /// Each tree's ID and the name it prints with ([`tree_names`]).
    tree_names: BTreeMap<String, String>,
    /// Per tree the main tree runs, the (arm, object) releases the tree run after it opens
    /// with ([`let_go_after`]).
    let_go_after: BTreeMap<String, Vec<(String, String)>>,
    /// Whether the tree being printed is a program's own, whose nodes print as the blocks
    /// their shapes read as ([`ToAst::shaped`]); a unit's nested nodes are its calls'.
    shapes: bool,
}

impl ToAst<'_> {
    /// The name tree `id` prints with (a tree the plan does not define: `id` made an
    /// identifier, so the checker can say that it is unknown).
    fn tree_name(&self, id: &str) -> String {
        self.tree_names
            .get(id)
            .map_or_else(|| tree_name_of(id), Clone::clone)
    }

    /// The types of a node's arguments: the catalog's ports, a definition's parameters.
    fn arg_type(&self, node: &PlanNode, name: &str) -> Option<ParamType> {
        match node {
            PlanNode::Leaf { id, .. } => catalog::node(id)
                .and_then(|node| node.ports.iter().find(|port| port.name == name))
                .map(|port| ParamType::Port(port.kind)),
            PlanNode::Call { tree, .. } => self
                .library
                .params(tree)
                .and_then(|params| params.iter().find(|(param, _)| param == name))
                .map(|(_, ty)| *ty),
            PlanNode::Sequence(_)
            | PlanNode::Fallback(_)
            | PlanNode::Parallel { .. }
            | PlanNode::Retry { .. }
            | PlanNode::Timeout { .. }
            | PlanNode::SubTree(_) => None,
        }
    }

    /// Whether the node takes an `arm` that an arm's block fills in.
    fn takes_arm(&self, node: &PlanNode) -> bool {
        self.arg_type(node, port::ARM) == Some(ParamType::Port(PortType::Arm))
    }

    /// The one arm every node under `node` uses, if there is exactly one and every node that
    /// takes an arm names it.
    fn single_arm(&self, node: &PlanNode) -> Option<String> {
        let mut arms = Vec::new();
        if !self.collect_arms(node, &mut arms) {
            return None;
        }
        arms.dedup();
        match arms.as_slice() {
            [one] => Some(one.clone()),
            _ => None,
        }
    }

    /// Every literal arm under `node`; false if a node that takes an arm has none, or a key.
    fn collect_arms(&self, node: &PlanNode, arms: &mut Vec<String>) -> bool {
        match node {
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => {
                children.iter().all(|child| self.collect_arms(child, arms))
            }
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
                self.collect_arms(child, arms)
            }
            PlanNode::SubTree(_) => true,
            PlanNode::Leaf { ports: args, .. } | PlanNode::Call { args, .. } => {
                // An unknown subtree: its arms are unknown.
                if let PlanNode::Call { tree, .. } = node
                    && self.library.params(tree).is_none()
                {
                    return false;
                }
                if self.takes_arm(node) && !args.iter().any(|(name, _)| name == port::ARM) {
                    return false;
                }
                for (name, value) in args {
                    if self.arg_type(node, name) == Some(ParamType::Port(PortType::Arm)) {
                        match value {
                            PortValue::Literal(arm) => {
                                if !arms.contains(arm) {
                                    arms.push(arm.clone());
                                }
                            }
                            PortValue::Key(_) => return false,
                        }
                    }
                }
                true
            }
        }
    }

    fn tree_body(&mut self, id: &str, root: &PlanNode) -> Body {
        let mode = |suffix: &str| id.ends_with(suffix);
        // A tree that is no unit of Duet's (a program's own): its shape says the blocks.
        self.shapes = !MODES.iter().any(|suffix| mode(suffix));
        if self.shapes {
            return match root {
                PlanNode::Sequence(children) => match self.shaped(root) {
                    Some(block) => Body::Node(block),
                    None => Body::Block(self.block(children, None)),
                },
                PlanNode::Fallback(_)
                | PlanNode::Parallel { .. }
                | PlanNode::Retry { .. }
                | PlanNode::Timeout { .. }
                | PlanNode::SubTree(_)
                | PlanNode::Call { .. }
                | PlanNode::Leaf { .. } => Body::Node(self.node(root, None)),
            };
        }
        match root {
            PlanNode::Sequence(children) => {
                // A unit of one arm's nodes (an uncoordinated or sequential unit whose other
                // arm had nothing to do reads the same).
                if (mode("_one_arm")
                    || mode("_idle")
                    || mode("_uncoordinated")
                    || mode("_sequential"))
                    && let Some(arm) = self.single_arm(root)
                {
                    let body = self.block(children, Some(&arm));
                    return Body::Node(node(NodeKind::OneArm {
                        arm: ident(&arm),
                        body,
                    }));
                }
                if (mode("_synchronous") || mode("_handover"))
                    && let Some((object, from, to)) = self.handover(id, children)
                {
                    let body = self.block(children, Some(&to));
                    return Body::Node(node(NodeKind::Handover {
                        object: to_word(&object),
                        from: ident(&from),
                        to: ident(&to),
                        body,
                    }));
                }
                if mode("_synchronous") {
                    let body = self.block(children, None);
                    return Body::Node(node(NodeKind::Synchronous(body)));
                }
                Body::Block(self.block(children, None))
            }
            PlanNode::Parallel {
                success: 2,
                children,
            } if mode("_sequential") || mode("_uncoordinated") => {
                match self.arm_pair(children, mode("_sequential")) {
                    Some(kind) => Body::Node(node(kind)),
                    None => Body::Node(self.node(root, None)),
                }
            }
            PlanNode::Fallback(_)
            | PlanNode::Parallel { .. }
            | PlanNode::Retry { .. }
            | PlanNode::Timeout { .. }
            | PlanNode::SubTree(_)
            | PlanNode::Call { .. }
            | PlanNode::Leaf { .. } => Body::Node(self.node(root, None)),
        }
    }

    /// The coordination block `node` reads as, outside any arm's block and a unit's tree
    /// (whose ID says its mode): a sequence is a `handover` when the giver keeps its grasp
    /// while the taker grasps, `one_arm` when every node is one arm's, `synchronous` when both
    /// arms move one object on one path; a parallel of two arms' sequences is `sequential`
    /// when the second arm holds until the first is done (`hold_until`, or a `retry forever`
    /// of its `KeepGrasp`), else `uncoordinated`.
    fn shaped(&mut self, plan_node: &PlanNode) -> Option<Node> {
        match plan_node {
            PlanNode::Sequence(children) => {
                if let Some((object, from, to)) = self.handover("", children) {
                    let body = self.block(children, Some(&to));
                    return Some(node(NodeKind::Handover {
                        object: to_word(&object),
                        from: ident(&from),
                        to: ident(&to),
                        body,
                    }));
                }
                if let Some(arm) = self.single_arm(plan_node) {
                    let body = self.block(children, Some(&arm));
                    return Some(node(NodeKind::OneArm {
                        arm: ident(&arm),
                        body,
                    }));
                }
                let mut arms = Vec::new();
                if self.collect_arms(plan_node, &mut arms) && children.iter().any(coordinated) {
                    let body = self.block(children, None);
                    return Some(node(NodeKind::Synchronous(body)));
                }
                None
            }
            PlanNode::Parallel {
                success: 2,
                children,
            } => {
                let holds = children.get(1).is_some_and(holds_on);
                self.arm_pair(children, holds).map(node)
            }
            PlanNode::Parallel { .. }
            | PlanNode::Fallback(_)
            | PlanNode::Retry { .. }
            | PlanNode::Timeout { .. }
            | PlanNode::SubTree(_)
            | PlanNode::Call { .. }
            | PlanNode::Leaf { .. } => None,
        }
    }

    /// Two sequences of one arm each, different arms, as `sequential` (the first dominant) or
    /// `uncoordinated`.
    fn arm_pair(&mut self, children: &[PlanNode], sequential: bool) -> Option<NodeKind> {
        let [PlanNode::Sequence(first), PlanNode::Sequence(second)] = children else {
            return None;
        };
        let (Some(a), Some(b)) = (self.single_arm(&children[0]), self.single_arm(&children[1]))
        else {
            return None;
        };
        if a == b {
            return None;
        }
        let first_block = self.block(first, Some(&a));
        let second_block = self.block(second, Some(&b));
        Some(if sequential {
            NodeKind::Sequential {
                roles: vec![
                    RoleBlock {
                        role: Role::Dominant,
                        arm: ident(&a),
                        body: first_block,
                        span: Span::default(),
                    },
                    RoleBlock {
                        role: Role::Reference,
                        arm: ident(&b),
                        body: second_block,
                        span: Span::default(),
                    },
                ],
                braces: Span::default(),
            }
        } else {
            NodeKind::Uncoordinated {
                branches: vec![
                    ArmBlock {
                        arm: ident(&a),
                        body: first_block,
                        span: Span::default(),
                    },
                    ArmBlock {
                        arm: ident(&b),
                        body: second_block,
                        span: Span::default(),
                    },
                ],
                braces: Span::default(),
            }
        })
    }

    /// (object, giving arm, taking arm) when `children` read as a handover: every node names
    /// its arm, one arm (the taker) grasps the object, and the other (the giver) does not:
    /// it keeps its grasp of the object (`KeepGrasp`, before or after the taker's nodes, as
    /// plan lowering orders the arms), or it does nothing in the block at all (it holds the
    /// object from the unit before, and the unit run next opens with its release of it).
    fn handover(&self, tree: &str, children: &[PlanNode]) -> Option<(String, String, String)> {
        let literal = |ports: &[(String, PortValue)], name: &str| {
            ports.iter().find_map(|(port, value)| match value {
                PortValue::Literal(text) if port == name => Some(text.clone()),
                PortValue::Literal(_) | PortValue::Key(_) => None,
            })
        };
        // (node, arm, object) of each leaf of the block.
        let leaves: Vec<(NodeId, String, String)> = children
            .iter()
            .filter_map(|child| match child {
                PlanNode::Leaf { id, ports, .. } => Some((
                    NodeId::parse(id)?,
                    literal(ports, port::ARM)?,
                    literal(ports, port::OBJECT)?,
                )),
                PlanNode::Sequence(_)
                | PlanNode::Fallback(_)
                | PlanNode::Parallel { .. }
                | PlanNode::Retry { .. }
                | PlanNode::Timeout { .. }
                | PlanNode::SubTree(_)
                | PlanNode::Call { .. } => None,
            })
            .collect();
        let mut arms = Vec::new();
        let complete = children
            .iter()
            .all(|child| self.collect_arms(child, &mut arms));
        if !complete {
            return None;
        }
        let other = |arm: &str| match arm {
            "arm_x" => Some("arm_y"),
            "arm_y" => Some("arm_x"),
            _ => None,
        };
        let has = |node: NodeId, arm: &str, object: &str| {
            leaves
                .iter()
                .any(|(id, a, o)| *id == node && a == arm && o == object)
        };
        leaves.iter().find_map(|(id, to, object)| {
            let from = other(to)?;
            let lets_go = || {
                self.let_go_after
                    .get(tree)
                    .is_some_and(|releases| releases.iter().any(|(a, o)| a == from && o == object))
            };
            let gives = has(NodeId::KeepGrasp, from, object)
                || (!arms.iter().any(|a| a == from) && lets_go());
            (*id == NodeId::Grasp && gives && !has(NodeId::Grasp, from, object))
                .then(|| (object.clone(), from.to_owned(), to.clone()))
        })
    }

    fn block(&mut self, children: &[PlanNode], scope: Option<&str>) -> Block {
        block(
            children
                .iter()
                .map(|child| self.node(child, scope))
                .collect(),
        )
    }

    /// A decorator's block: a sequence of several children prints as its children.
    fn decorated(&mut self, child: &PlanNode, scope: Option<&str>) -> Block {
        match child {
            PlanNode::Sequence(children) if children.len() != 1 => self.block(children, scope),
            PlanNode::Sequence(_)
            | PlanNode::Fallback(_)
            | PlanNode::Parallel { .. }
            | PlanNode::Retry { .. }
            | PlanNode::Timeout { .. }
            | PlanNode::SubTree(_)
            | PlanNode::Call { .. }
            | PlanNode::Leaf { .. } => block(vec![self.node(child, scope)]),
        }
    }

    fn node(&mut self, plan_node: &PlanNode, scope: Option<&str>) -> Node {
        if self.shapes
            && scope.is_none()
            && let Some(block) = self.shaped(plan_node)
        {
            return block;
        }
        match plan_node {
            PlanNode::Sequence(children) => node(NodeKind::Sequence(self.block(children, scope))),
            PlanNode::Fallback(children) => node(NodeKind::Fallback(self.block(children, scope))),
            PlanNode::Parallel { success, children } => {
                let success = (*success != children.len()).then(|| number(success.to_string()));
                node(NodeKind::Parallel {
                    success,
                    body: self.block(children, scope),
                })
            }
            PlanNode::Retry { attempts, child } => node(NodeKind::Retry {
                attempts: attempts.map(|n| number(n.to_string())),
                body: self.decorated(child, scope),
            }),
            PlanNode::Timeout { msec, child } => {
                let (amount, unit) = if *msec > 0 && msec % 60_000 == 0 {
                    (msec / 60_000, "min")
                } else if *msec > 0 && msec % 1000 == 0 {
                    (msec / 1000, "s")
                } else {
                    (*msec, "ms")
                };
                node(NodeKind::Timeout {
                    amount: number(amount.to_string()),
                    unit: ident(unit),
                    body: self.decorated(child, scope),
                })
            }
            PlanNode::SubTree(id) => node(NodeKind::Run(ident(&self.tree_name(id)))),
            PlanNode::Call { tree, args } => {
                let args = self.args(plan_node, args, scope);
                node(NodeKind::Call(Call {
                    name: ident(tree),
                    args,
                    parens: Span::default(),
                    label: None,
                }))
            }
            PlanNode::Leaf { id, name, ports } => {
                self.leaves += 1;
                let label = (!name.is_empty()
                    && (self.has_calls || *name != leaf_name(id, ports, self.leaves)))
                .then(|| to_word(name));
                let args = self.args(plan_node, ports, scope);
                node(NodeKind::Call(Call {
                    name: ident(id),
                    args,
                    parens: Span::default(),
                    label,
                }))
            }
        }
    }

    fn args(
        &mut self,
        plan_node: &PlanNode,
        args: &[(String, PortValue)],
        scope: Option<&str>,
    ) -> Vec<Arg> {
        let mut out = Vec::with_capacity(args.len());
        for (index, (name, port_value)) in args.iter().enumerate() {
            let ty = self.arg_type(plan_node, name);
            if index == 0
                && name == port::ARM
                && ty == Some(ParamType::Port(PortType::Arm))
                && scope.is_some_and(|arm| *port_value == PortValue::Literal(arm.to_owned()))
            {
                continue;
            }
            out.push(Arg {
                name: ident(name),
                value: self.value(port_value, ty),
                span: Span::default(),
            });
        }
        out
    }

    fn value(&mut self, port_value: &PortValue, ty: Option<ParamType>) -> Value {
        let text = match port_value {
            PortValue::Key(key) => {
                let plain =
                    !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
                return value(ValueKind::Key {
                    name: key.clone(),
                    quoted: !plain,
                });
            }
            PortValue::Literal(text) => text,
        };
        let string = || value(ValueKind::Str(text.clone()));
        match ty {
            Some(ParamType::Port(PortType::Object)) => {
                if !self.objects.contains(text) && !text.is_empty() {
                    self.objects.push(text.clone());
                }
                if is_ident(text) {
                    value(ValueKind::Ident(text.clone()))
                } else {
                    string()
                }
            }
            Some(ParamType::Port(PortType::Arm | PortType::Pattern)) | None => {
                if is_ident(text) {
                    value(ValueKind::Ident(text.clone()))
                } else {
                    string()
                }
            }
            Some(ParamType::Port(kind @ (PortType::Metres | PortType::Newtons))) => {
                if is_number(text) {
                    let unit = if kind == PortType::Metres { "m" } else { "N" };
                    value(ValueKind::Quantity {
                        number: number(text.clone()),
                        unit: Some(ident(unit)),
                    })
                } else {
                    string()
                }
            }
            Some(ParamType::Port(PortType::Pose)) => match crate::pose::readable(text) {
                Some(literal) => value(ValueKind::Pose(literal)),
                None => string(),
            },
            Some(ParamType::Key) => string(),
        }
    }
}
