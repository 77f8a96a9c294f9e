//! Folding an expanded plan back into calls of subtree definitions: the inverse of
//! [`Library::expand`], for plans that come back from BehaviorTree.CPP XML (which holds every
//! call inline, as its expansion) so that they print as the program they were made from.
//!
//! Each definition of the library becomes a pattern: its body, expanded, with every parameter
//! a variable. The plan is walked from the roots down; a node that matches a pattern binds
//! every parameter to one value (a parameter used twice must get the same value twice, a `Key`
//! parameter a key, any other a literal), and becomes the call with those arguments, in the
//! definition's order, **only if expanding that call gives exactly the node again, names
//! included** (a leaf inside a call has its default name, numbered where it stands in the
//! whole plan, since a call's leaves are unnamed until the plan is named). Otherwise its
//! children are tried. Leaves left outside calls lose a name that is their default one, so a
//! printed program writes `as …` only for a name someone gave. A name of the default form
//! numbered for another place (a node was added or removed before it in Groot2) is taken for
//! a default name too, and the leaf renumbered: otherwise one edit would keep every shape
//! after it from folding. A whole-plan check ends it: the folded plan expands to the plan
//! given (named, stale names renumbered), or that plan is given back unfolded.
//!
//! What is never folded: a definition whose body is a single catalog leaf or `run` (an alias:
//! every such leaf would become a call), one with a parameter its body does not use (its
//! argument cannot be recovered), a shape a leaf of which was renamed or whose ports differ.
//! Between definitions that match the same node, the program's own come before the prelude's,
//! and the outermost match wins (a `pick` that calls `reach` folds as `pick`).

use std::cell::RefCell;
use std::collections::{BTreeMap, BTreeSet};

use duet_ir::{Plan, PlanNode, PlanTree, PortValue, leaf_name};

use crate::lower::{Ctx, Def, Library, Lowerer};
use crate::types::ParamType;

/// Marks a parameter in a pattern: XML text cannot hold it, so no imported value looks like
/// one (and the expansion check would catch it if one did).
const VAR: char = '\u{0}';

/// One definition as a pattern: its body expanded with its parameters as variables.
struct Pattern<'l> {
    def: &'l Def,
    body: PlanNode,
}

/// The plan with every node that is the expansion of a call of `library` folded back into
/// that call (see the module documentation). The plan given is named first
/// ([`Plan::name_leaves`]), a leaf whose name is a default name for another place
/// (`Grasp_mug_4` where it is the fifth leaf: a node was added or removed before it in
/// Groot2) taking the default name of where it stands; `library.expand` of the result gives
/// that plan back.
pub fn fold(mut plan: Plan, library: &Library) -> Plan {
    for tree in &mut plan.trees {
        forget_stale_names(&mut tree.root);
    }
    plan.name_leaves();
    let trees: BTreeSet<String> = plan.trees.iter().map(|tree| tree.id.clone()).collect();
    let patterns = patterns(library, &trees);
    if patterns.is_empty() {
        return blank_default_names(plan);
    }
    let folder = Folder {
        expander: RefCell::new(Lowerer::expander(library, trees.clone())),
        patterns,
    };
    let folded = folder.plan(&plan);
    // Each fold was checked where it stands; this checks that together they give the plan.
    match library.expand(folded.clone()) {
        Ok(expanded) if expanded == plan => folded,
        Ok(_) | Err(_) => blank_default_names(plan),
    }
}

/// The patterns of `library`: the program's definitions first, then the prelude's, each in
/// the order defined.
fn patterns<'l>(library: &'l Library, trees: &BTreeSet<String>) -> Vec<Pattern<'l>> {
    let prelude = Library::prelude();
    let (standard, own): (Vec<&Def>, Vec<&Def>) = library
        .defs
        .iter()
        .partition(|def| prelude.def(&def.name).is_some_and(|p| p == *def));
    own.into_iter()
        .chain(standard)
        .filter_map(|def| {
            let body = pattern_body(library, def, trees)?;
            let aliases = matches!(body, PlanNode::Leaf { .. } | PlanNode::SubTree(_));
            let recoverable = def
                .params
                .iter()
                .all(|(name, _)| uses(&body, &variable(name)));
            (!aliases && recoverable).then_some(Pattern { def, body })
        })
        .collect()
}

fn variable(name: &str) -> String {
    format!("{VAR}{name}")
}

/// The body of `def` expanded with each parameter bound to its variable; `None` if it does
/// not lower cleanly (a definition that calls itself, say).
fn pattern_body(library: &Library, def: &Def, trees: &BTreeSet<String>) -> Option<PlanNode> {
    let env: BTreeMap<String, PortValue> = def
        .params
        .iter()
        .map(|(name, ty)| {
            let value = match ty {
                ParamType::Key => PortValue::Key(variable(name)),
                ParamType::Port(_) => PortValue::Literal(variable(name)),
            };
            (name.clone(), value)
        })
        .collect();
    let mut lowerer = Lowerer::new(library, trees.clone(), None, true);
    lowerer.strict = false;
    let ctx = Ctx {
        file: def.file,
        scope: None,
        env: Some(&env),
        params: Some(&def.params),
        site: None,
        stack: vec![def.name.clone()],
    };
    let body = lowerer.body(&def.body, &ctx);
    lowerer.diagnostics.is_empty().then_some(body)
}

/// Whether some port value under `node` is exactly `text` (a key or a literal).
fn uses(node: &PlanNode, text: &str) -> bool {
    match node {
        PlanNode::Sequence(children)
        | PlanNode::Fallback(children)
        | PlanNode::Parallel { children, .. } => children.iter().any(|child| uses(child, text)),
        PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => uses(child, text),
        PlanNode::Leaf { ports: args, .. } | PlanNode::Call { args, .. } => {
            args.iter().any(|(_, value)| match value {
                PortValue::Key(value) | PortValue::Literal(value) => value == text,
            })
        }
        PlanNode::SubTree(_) => false,
    }
}

struct Folder<'l> {
    /// Expands the candidate calls: one for the whole plan, so that a plan of many trees and
    /// many shapes costs the sum of them, not their product.
    expander: RefCell<Lowerer<'l>>,
    patterns: Vec<Pattern<'l>>,
}

impl Folder<'_> {
    /// Every tree of `plan` folded, one leaf counter across the plan.
    fn plan(&self, plan: &Plan) -> Plan {
        let mut count = 0;
        Plan {
            trees: plan
                .trees
                .iter()
                .map(|tree| PlanTree {
                    id: tree.id.clone(),
                    root: self.node(&tree.root, &mut count),
                })
                .collect(),
        }
    }

    /// `node` folded; `count` is the number of leaves of the plan before it, and after it on
    /// return.
    fn node(&self, node: &PlanNode, count: &mut usize) -> PlanNode {
        let start = *count;
        if let Some(call) = self
            .patterns
            .iter()
            .find_map(|pattern| self.call(pattern, node, start))
        {
            *count += leaves(node);
            return call;
        }
        let mut all = |children: &[PlanNode]| -> Vec<PlanNode> {
            children
                .iter()
                .map(|child| self.node(child, count))
                .collect()
        };
        match node {
            PlanNode::Sequence(children) => PlanNode::Sequence(all(children)),
            PlanNode::Fallback(children) => PlanNode::Fallback(all(children)),
            PlanNode::Parallel { success, children } => PlanNode::Parallel {
                success: *success,
                children: all(children),
            },
            PlanNode::Retry { attempts, child } => PlanNode::Retry {
                attempts: *attempts,
                child: Box::new(self.node(child, count)),
            },
            PlanNode::Timeout { msec, child } => PlanNode::Timeout {
                msec: *msec,
                child: Box::new(self.node(child, count)),
            },
            PlanNode::Leaf { id, name, ports } => {
                *count += 1;
                let name = if *name == leaf_name(id, ports, *count) {
                    String::new()
                } else {
                    name.clone()
                };
                PlanNode::Leaf {
                    id: id.clone(),
                    name,
                    ports: ports.clone(),
                }
            }
            PlanNode::SubTree(_) | PlanNode::Call { .. } => node.clone(),
        }
    }

    /// The call of `pattern` that `node` is the expansion of, its first leaf the plan's
    /// `start + 1`-th; `None` when there is none.
    fn call(&self, pattern: &Pattern<'_>, node: &PlanNode, start: usize) -> Option<PlanNode> {
        let mut bound = BTreeMap::new();
        if !bind(&pattern.body, node, &pattern.def.params, &mut bound) {
            return None;
        }
        let args = pattern
            .def
            .params
            .iter()
            .map(|(name, _)| Some((name.clone(), bound.remove(name)?)))
            .collect::<Option<Vec<_>>>()?;
        let call = PlanNode::Call {
            tree: pattern.def.name.clone(),
            args,
        };
        let mut expanded = self.expander.borrow_mut().expand_node(call.clone()).ok()?;
        let mut count = start;
        name_from(&mut expanded, &mut count);
        (expanded == *node).then_some(call)
    }
}

/// Matches `node` against `pattern`, binding the variables of `params` in `bound`.
fn bind(
    pattern: &PlanNode,
    node: &PlanNode,
    params: &[(String, ParamType)],
    bound: &mut BTreeMap<String, PortValue>,
) -> bool {
    let all = |a: &[PlanNode], b: &[PlanNode], bound: &mut BTreeMap<String, PortValue>| {
        a.len() == b.len() && a.iter().zip(b).all(|(p, n)| bind(p, n, params, bound))
    };
    match (pattern, node) {
        (PlanNode::Sequence(a), PlanNode::Sequence(b))
        | (PlanNode::Fallback(a), PlanNode::Fallback(b)) => all(a, b, bound),
        (
            PlanNode::Parallel {
                success: s,
                children: a,
            },
            PlanNode::Parallel {
                success: t,
                children: b,
            },
        ) => s == t && all(a, b, bound),
        (
            PlanNode::Retry {
                attempts: s,
                child: a,
            },
            PlanNode::Retry {
                attempts: t,
                child: b,
            },
        ) => s == t && bind(a, b, params, bound),
        (PlanNode::Timeout { msec: s, child: a }, PlanNode::Timeout { msec: t, child: b }) => {
            s == t && bind(a, b, params, bound)
        }
        (PlanNode::SubTree(a), PlanNode::SubTree(b)) => a == b,
        (
            PlanNode::Leaf {
                id: a, ports: p, ..
            },
            PlanNode::Leaf {
                id: b, ports: q, ..
            },
        ) => {
            a == b
                && p.len() == q.len()
                && p.iter()
                    .zip(q)
                    .all(|((x, v), (y, w))| x == y && bind_value(v, w, params, bound))
        }
        _ => false,
    }
}

/// Matches one port value: a variable binds (once, to a key for a `Key` parameter, else to a
/// literal), anything else must be equal.
fn bind_value(
    pattern: &PortValue,
    value: &PortValue,
    params: &[(String, ParamType)],
    bound: &mut BTreeMap<String, PortValue>,
) -> bool {
    let text = match pattern {
        PortValue::Key(text) | PortValue::Literal(text) => text,
    };
    let Some((name, ty)) = text
        .strip_prefix(VAR)
        .and_then(|name| params.iter().find(|(param, _)| param == name))
    else {
        return pattern == value;
    };
    let fits = matches!(
        (ty, value),
        (ParamType::Key, PortValue::Key(_)) | (ParamType::Port(_), PortValue::Literal(_))
    );
    if !fits {
        return false;
    }
    match bound.get(name) {
        Some(earlier) => earlier == value,
        None => {
            bound.insert(name.clone(), value.clone());
            true
        }
    }
}

/// The catalog leaves under `node`.
fn leaves(node: &PlanNode) -> usize {
    match node {
        PlanNode::Sequence(children)
        | PlanNode::Fallback(children)
        | PlanNode::Parallel { children, .. } => children.iter().map(leaves).sum(),
        PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => leaves(child),
        PlanNode::Leaf { .. } => 1,
        PlanNode::SubTree(_) | PlanNode::Call { .. } => 0,
    }
}

/// Names the unnamed leaves under `node` as [`Plan::name_leaves`] does, `count` leaves of the
/// plan coming before it.
fn name_from(node: &mut PlanNode, count: &mut usize) {
    match node {
        PlanNode::Sequence(children)
        | PlanNode::Fallback(children)
        | PlanNode::Parallel { children, .. } => {
            for child in children {
                name_from(child, count);
            }
        }
        PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => name_from(child, count),
        PlanNode::Leaf { id, name, ports } => {
            *count += 1;
            if name.is_empty() {
                *name = leaf_name(id, ports, *count);
            }
        }
        PlanNode::SubTree(_) | PlanNode::Call { .. } => {}
    }
}

/// Clears the name of every leaf under `node` that has the form of a default name
/// ([`leaf_name`] with some number), so that it is numbered where it stands now.
fn forget_stale_names(node: &mut PlanNode) {
    match node {
        PlanNode::Sequence(children)
        | PlanNode::Fallback(children)
        | PlanNode::Parallel { children, .. } => children.iter_mut().for_each(forget_stale_names),
        PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
            forget_stale_names(child);
        }
        PlanNode::Leaf { id, name, ports } => {
            let stale = name
                .rsplit_once('_')
                .and_then(|(_, number)| number.parse::<usize>().ok())
                .is_some_and(|number| *name == leaf_name(id, ports, number));
            if stale {
                name.clear();
            }
        }
        PlanNode::SubTree(_) | PlanNode::Call { .. } => {}
    }
}

/// The plan with each leaf's name removed where it is the default one (nothing folded).
fn blank_default_names(plan: Plan) -> Plan {
    let folder = Folder {
        expander: RefCell::new(Lowerer::expander(Library::prelude(), BTreeSet::new())),
        patterns: Vec::new(),
    };
    folder.plan(&plan)
}
