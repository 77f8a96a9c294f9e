//! The one validator of plans, whatever their source (lowered from a demonstration, a DSL
//! program, imported BehaviorTree.CPP XML): [`validate`] checks a plan against the node
//! catalog and against the rules of a plan as it runs ([`flow`]), and only then makes it a
//! [`ValidPlan`], the one type the backends take.
//!
//! [`flow`] locates each problem by node ([`NodeRef`]: a tree and a node's pre-order index in
//! it), so the DSL checker can point at the source span of the same problem instead of
//! checking the rules again.

use std::collections::{BTreeMap, BTreeSet};

use duet_ir::{Code, Plan, PlanNode, PortValue};
use duet_stdlib::catalog::{self, Direction, NodeId, PortType, port};

/// A plan that [`validate`] accepted.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidPlan(Plan);

impl ValidPlan {
    /// The plan.
    pub fn plan(&self) -> &Plan {
        &self.0
    }
}

/// A plan that breaks a rule of the catalog or of BehaviorTree.CPP.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("plan node '{node}': {problem}")]
pub struct PlanError {
    /// The rule: [`Code::InvalidPlan`] for the catalog's and BehaviorTree.CPP's, a finer code
    /// for each rule of [`flow`].
    pub code: Code,
    /// The node's name (or ID).
    pub node: String,
    /// What is wrong.
    pub problem: String,
}

/// Checks every leaf against the catalog (known ID; every port declared; every required port
/// given; outputs bound to keys; literals of the declared type), every control node well
/// formed and every subtree defined; then the rules of [`flow`]: blackboard keys written
/// before they are read, no arm in two branches of a parallel at once, nothing released or
/// kept that its arm does not hold, names unique.
pub fn validate(plan: Plan) -> Result<ValidPlan, PlanError> {
    for leaf in plan.leaves() {
        let PlanNode::Leaf { id, name, ports } = leaf else {
            continue;
        };
        let bad = |problem: String| PlanError {
            code: Code::InvalidPlan,
            node: name.clone(),
            problem,
        };
        let Some(node) = catalog::node(id) else {
            return Err(bad(format!("'{id}' is not a node of the catalog")));
        };
        if name.is_empty() {
            return Err(bad(format!("the {id} has no name")));
        }
        for (port_name, value) in ports {
            let Some(port) = node.ports.iter().find(|port| port.name == port_name) else {
                return Err(bad(format!("{id} has no port '{port_name}'")));
            };
            match (port.direction, value) {
                (Direction::Output, PortValue::Literal(_)) => {
                    return Err(bad(format!(
                        "output port '{port_name}' must be bound to a blackboard key"
                    )));
                }
                (Direction::Input, PortValue::Literal(text)) if !literal_fits(port.kind, text) => {
                    return Err(bad(format!(
                        "'{text}' is not a {} for port '{port_name}'",
                        port.kind.type_name()
                    )));
                }
                _ => {}
            }
        }
        if let Some(port) = node
            .ports
            .iter()
            .find(|port| port.default.is_none() && !ports.iter().any(|(n, _)| n == port.name))
        {
            return Err(bad(format!("{id} needs its port '{}'", port.name)));
        }
    }
    check_structure(&plan)?;
    if let Some(problem) = flow(&plan).into_iter().next() {
        return Err(problem.plan_error(&plan));
    }
    Ok(ValidPlan(plan))
}

/// Whether `text` is a valid literal of a port of type `kind`: an arm's name, a non-empty
/// object or pattern, a finite number, or a pose `x;y;z;qw;qx;qy;qz` with a unit quaternion.
pub fn literal_fits(kind: PortType, text: &str) -> bool {
    match kind {
        PortType::Arm => text == "arm_x" || text == "arm_y",
        PortType::Object | PortType::Pattern => !text.is_empty(),
        PortType::Metres | PortType::Newtons => text.parse::<f64>().is_ok_and(f64::is_finite),
        PortType::Pose => {
            let values: Vec<f64> = text
                .split(';')
                .filter_map(|part| part.parse().ok())
                .collect();
            values.len() == 7
                && values.iter().all(|v| v.is_finite())
                && (values[3..].iter().map(|v| v * v).sum::<f64>().sqrt() - 1.0).abs() < 1e-3
        }
    }
}

/// Walks the trees as they execute (subtrees expanded) and checks every control node is one
/// BehaviorTree.CPP accepts, every call expanded and every subtree defined and finite.
fn check_structure(plan: &Plan) -> Result<(), PlanError> {
    fn walk(node: &PlanNode, plan: &TreeIndex<'_>, depth: usize) -> Result<(), PlanError> {
        match node {
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => {
                if children.is_empty() {
                    return Err(PlanError {
                        code: Code::InvalidPlan,
                        node: "a control node".into(),
                        problem:
                            "it needs at least one child (BehaviorTree.CPP refuses empty ones)"
                                .into(),
                    });
                }
                if let PlanNode::Parallel { success, children } = node
                    && *success > children.len()
                {
                    return Err(PlanError {
                        code: Code::InvalidPlan,
                        node: "Parallel".into(),
                        problem: format!(
                            "success_count {success} exceeds its {} children",
                            children.len()
                        ),
                    });
                }
                children
                    .iter()
                    .try_for_each(|child| walk(child, plan, depth))
            }
            PlanNode::Retry { attempts, child } => {
                if *attempts == Some(0) {
                    return Err(PlanError {
                        code: Code::InvalidPlan,
                        node: "RetryUntilSuccessful".into(),
                        problem: "it needs at least one attempt".into(),
                    });
                }
                walk(child, plan, depth)
            }
            PlanNode::Timeout { child, .. } => walk(child, plan, depth),
            PlanNode::Call { tree, .. } => Err(PlanError {
                code: Code::InvalidPlan,
                node: tree.clone(),
                problem: "the call of a standard subtree was not expanded".into(),
            }),
            PlanNode::SubTree(id) => {
                let Some(tree) = plan.tree(id) else {
                    return Err(PlanError {
                        code: Code::InvalidPlan,
                        node: id.clone(),
                        problem: "the subtree is not defined".into(),
                    });
                };
                if depth > plan.plan.trees.len() {
                    return Err(PlanError {
                        code: Code::InvalidPlan,
                        node: id.clone(),
                        problem: "the subtree includes itself".into(),
                    });
                }
                walk(&tree.root, plan, depth + 1)
            }
            PlanNode::Leaf { .. } => Ok(()),
        }
    }
    let Some(main) = plan.trees.first() else {
        return Err(PlanError {
            code: Code::InvalidPlan,
            node: "Main".into(),
            problem: "the plan has no tree".into(),
        });
    };
    walk(&main.root, &TreeIndex::new(plan), 0)
}

/// A plan's trees by ID, so that a plan of thousands of subtrees (an imported Groot2 project)
/// is checked in O(n log n), not by a scan per call. The first tree of an ID counts, as a scan
/// finds it (two of one ID are refused elsewhere).
struct TreeIndex<'p> {
    plan: &'p Plan,
    by_id: BTreeMap<&'p str, usize>,
}

impl<'p> TreeIndex<'p> {
    fn new(plan: &'p Plan) -> Self {
        let mut by_id = BTreeMap::new();
        for (index, tree) in plan.trees.iter().enumerate() {
            by_id.entry(tree.id.as_str()).or_insert(index);
        }
        TreeIndex { plan, by_id }
    }

    fn position(&self, id: &str) -> Option<usize> {
        self.by_id.get(id).copied()
    }

    fn tree(&self, id: &str) -> Option<&'p duet_ir::PlanTree> {
        self.position(id).map(|index| &self.plan.trees[index])
    }
}

/// A node of a plan: its tree (index into `Plan::trees`) and its index in that tree's
/// pre-order walk (the root is 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct NodeRef {
    /// The tree.
    pub tree: usize,
    /// The node's pre-order index in the tree.
    pub node: usize,
}

/// A rule of a plan as it runs that the plan breaks, at the node that breaks it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FlowProblem {
    /// An input port reads a blackboard key that no earlier node writes.
    ReadBeforeWrite {
        /// The reading leaf.
        at: NodeRef,
        /// The port that reads.
        port: String,
        /// The key.
        key: String,
    },
    /// One arm used by two branches of a parallel at once.
    ArmInTwoBranches {
        /// The use in the later branch (a leaf, or the `SubTree` that reaches it).
        at: NodeRef,
        /// The use in an earlier branch.
        first: NodeRef,
        /// The arm.
        arm: String,
    },
    /// A `Release` or `KeepGrasp` of an object its arm does not hold there.
    NotHeld {
        /// The leaf.
        at: NodeRef,
        /// `Release` or `KeepGrasp`.
        node: NodeId,
        /// The arm.
        arm: String,
        /// The object.
        object: String,
        /// The arm that holds the object there, if one does.
        holder: Option<String>,
    },
    /// A tree that runs itself (through its subtrees).
    TreeRunsItself {
        /// The `SubTree` node that runs it again.
        at: NodeRef,
        /// The tree's ID.
        id: String,
    },
    /// Two leaves with one name.
    DuplicateName {
        /// The second leaf.
        at: NodeRef,
        /// The first.
        first: NodeRef,
        /// The name.
        name: String,
    },
}

impl FlowProblem {
    /// The rule the problem breaks.
    pub fn code(&self) -> Code {
        match self {
            FlowProblem::ReadBeforeWrite { .. } => Code::ReadBeforeWrite,
            FlowProblem::ArmInTwoBranches { .. } => Code::ArmInTwoBranches,
            FlowProblem::NotHeld { .. } => Code::NotHeld,
            FlowProblem::TreeRunsItself { .. } => Code::TreeRunsItself,
            FlowProblem::DuplicateName { .. } => Code::DuplicateName,
        }
    }

    /// The node the problem is at.
    pub fn at(&self) -> NodeRef {
        match self {
            FlowProblem::ReadBeforeWrite { at, .. }
            | FlowProblem::ArmInTwoBranches { at, .. }
            | FlowProblem::NotHeld { at, .. }
            | FlowProblem::TreeRunsItself { at, .. }
            | FlowProblem::DuplicateName { at, .. } => *at,
        }
    }

    /// The problem as a [`PlanError`] naming the node of `plan` it is at.
    pub fn plan_error(&self, plan: &Plan) -> PlanError {
        let node = match node_at(plan, self.at()) {
            Some(PlanNode::Leaf { name, .. }) => name.clone(),
            Some(PlanNode::SubTree(id)) => id.clone(),
            _ => plan
                .trees
                .get(self.at().tree)
                .map_or_else(String::new, |tree| tree.id.clone()),
        };
        let problem = match self {
            FlowProblem::ReadBeforeWrite { port, key, .. } => {
                format!("port '{port}' reads {{{key}}} before any node writes it")
            }
            FlowProblem::ArmInTwoBranches { arm, .. } => {
                format!("{arm} is used by two branches of a parallel at once")
            }
            FlowProblem::NotHeld {
                node: which,
                arm,
                object,
                holder,
                ..
            } => {
                let verb = if *which == NodeId::Release {
                    "releases"
                } else {
                    "keeps a grasp on"
                };
                match holder {
                    Some(holder) => {
                        format!("{arm} {verb} '{object}', which {holder} holds, not {arm}")
                    }
                    None => format!("{arm} {verb} '{object}', which it does not hold"),
                }
            }
            FlowProblem::TreeRunsItself { .. } => "the subtree includes itself".into(),
            FlowProblem::DuplicateName { .. } => "the name is used twice".into(),
        };
        PlanError {
            code: self.code(),
            node,
            problem,
        }
    }
}

/// The node `at` of `plan`, if there is one.
pub fn node_at(plan: &Plan, at: NodeRef) -> Option<&PlanNode> {
    fn find<'p>(node: &'p PlanNode, target: usize, cursor: &mut usize) -> Option<&'p PlanNode> {
        if *cursor == target {
            return Some(node);
        }
        *cursor += 1;
        let children: &[PlanNode] = match node {
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => children,
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
                std::slice::from_ref(child.as_ref())
            }
            PlanNode::SubTree(_) | PlanNode::Call { .. } | PlanNode::Leaf { .. } => &[],
        };
        children
            .iter()
            .find_map(|child| find(child, target, cursor))
    }
    find(&plan.trees.get(at.tree)?.root, at.node, &mut 0)
}

/// Every problem of `plan` as it runs, in the order it runs (the first tree, its subtrees
/// where they run), then the duplicate names in tree order:
///
/// - an input reads a key no earlier node wrote (each key said once);
/// - an arm is used by two branches of one parallel (its leaves' literal arm ports, through
///   the subtrees they run);
/// - a `Release` or `KeepGrasp` of an object its arm does not hold, holds followed along
///   sequences, through subtrees; after a fallback, what any child may have left held; after
///   a parallel, what the children together took and let go;
/// - a tree that runs itself;
/// - two leaves with one name.
pub fn flow(plan: &Plan) -> Vec<FlowProblem> {
    let mut walk = Walk {
        plan,
        trees: TreeIndex::new(plan),
        problems: Vec::new(),
        written: BTreeSet::new(),
        holding: BTreeSet::new(),
        stack: Vec::new(),
    };
    if let Some(root) = plan.trees.first() {
        walk.stack.push(0);
        walk.node(0, &root.root, &mut 0);
    }
    walk.unique_names();
    walk.problems
}

/// The state of [`flow`]'s walk.
struct Walk<'p> {
    plan: &'p Plan,
    trees: TreeIndex<'p>,
    problems: Vec<FlowProblem>,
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

/// The arms a leaf names in its literal arm ports.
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

impl Walk<'_> {
    fn tree_index(&self, id: &str) -> Option<usize> {
        self.trees.position(id)
    }

    fn node(&mut self, tree: usize, node: &PlanNode, cursor: &mut usize) {
        let here = NodeRef {
            tree,
            node: *cursor,
        };
        *cursor += 1;
        match node {
            PlanNode::Sequence(children) => {
                for child in children {
                    self.node(tree, child, cursor);
                }
            }
            PlanNode::Fallback(children) => {
                let start = self.holding.clone();
                let mut after = BTreeSet::new();
                for child in children {
                    self.holding = start.clone();
                    self.node(tree, child, cursor);
                    after.extend(self.holding.iter().cloned());
                }
                self.holding = if children.is_empty() { start } else { after };
            }
            PlanNode::Parallel { children, .. } => {
                self.parallel_arms(tree, children, *cursor);
                let start = self.holding.clone();
                let mut added = BTreeSet::new();
                let mut removed = BTreeSet::new();
                for child in children {
                    self.holding = start.clone();
                    self.node(tree, child, cursor);
                    added.extend(self.holding.difference(&start).cloned());
                    removed.extend(start.difference(&self.holding).cloned());
                }
                self.holding = start.difference(&removed).cloned().chain(added).collect();
            }
            PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
                self.node(tree, child, cursor);
            }
            PlanNode::SubTree(id) => {
                let Some(index) = self.tree_index(id) else {
                    return;
                };
                if self.stack.contains(&index) {
                    self.problems.push(FlowProblem::TreeRunsItself {
                        at: here,
                        id: id.clone(),
                    });
                    return;
                }
                let Some(root) = self.plan.trees.get(index).map(|tree| &tree.root) else {
                    return;
                };
                self.stack.push(index);
                self.node(index, root, &mut 0);
                self.stack.pop();
            }
            PlanNode::Call { .. } => {}
            PlanNode::Leaf { id, ports, .. } => {
                self.keys(id, ports, here);
                self.holds(id, ports, here);
            }
        }
    }

    /// Each arm used by more than one branch of the parallel whose first child is at
    /// `first_child`: a problem at each later branch's first use.
    fn parallel_arms(&mut self, tree: usize, children: &[PlanNode], first_child: usize) {
        let mut seen: Vec<(String, NodeRef)> = Vec::new();
        let mut probe = first_child;
        for child in children {
            let mut used = Vec::new();
            self.arms(tree, child, &mut probe, &mut used, &mut self.stack.clone());
            let mut mine: Vec<(String, NodeRef)> = Vec::new();
            for (arm, at) in used {
                if mine.iter().any(|(seen_arm, _)| *seen_arm == arm) {
                    continue;
                }
                if let Some((_, first)) = seen.iter().find(|(seen_arm, _)| *seen_arm == arm) {
                    self.problems.push(FlowProblem::ArmInTwoBranches {
                        at,
                        first: *first,
                        arm: arm.clone(),
                    });
                }
                mine.push((arm, at));
            }
            seen.extend(mine);
        }
    }

    /// The arms `node` uses (literal arm ports), each with where: the leaf, or, inside a
    /// tree it runs, the `SubTree` node.
    fn arms(
        &self,
        tree: usize,
        node: &PlanNode,
        cursor: &mut usize,
        out: &mut Vec<(String, NodeRef)>,
        stack: &mut Vec<usize>,
    ) {
        let here = NodeRef {
            tree,
            node: *cursor,
        };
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
                out.extend(inner.into_iter().map(|(arm, _)| (arm, here)));
            }
            PlanNode::Call { .. } => {}
            PlanNode::Leaf { id, ports, .. } => {
                out.extend(arm_ports(id, ports).into_iter().map(|arm| (arm, here)));
            }
        }
    }

    fn keys(&mut self, id: &str, ports: &[(String, PortValue)], at: NodeRef) {
        let node = catalog::node(id);
        for (port_name, value) in ports {
            let PortValue::Key(key) = value else { continue };
            let output = node
                .and_then(|node| node.ports.iter().find(|port| port.name == port_name))
                .is_some_and(|port| port.direction == Direction::Output);
            if !output && !self.written.contains(key) {
                self.problems.push(FlowProblem::ReadBeforeWrite {
                    at,
                    port: port_name.clone(),
                    key: key.clone(),
                });
            }
            // Written, or said once.
            self.written.insert(key.clone());
        }
    }

    fn holds(&mut self, id: &str, ports: &[(String, PortValue)], at: NodeRef) {
        let (Some(arm), Some(object)) = (literal(ports, port::ARM), literal(ports, port::OBJECT))
        else {
            return;
        };
        let Some(which) = NodeId::parse(id) else {
            return;
        };
        let key = (arm.to_owned(), object.to_owned());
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
                self.problems.push(FlowProblem::NotHeld {
                    at,
                    node: which,
                    arm: arm.to_owned(),
                    object: object.to_owned(),
                    holder,
                });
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
        let mut first: BTreeMap<&str, NodeRef> = BTreeMap::new();
        for (tree, plan_tree) in self.plan.trees.iter().enumerate() {
            let mut cursor = 0;
            let mut leaves = Vec::new();
            collect_leaves(&plan_tree.root, &mut cursor, &mut leaves);
            for (name, node) in leaves {
                let at = NodeRef { tree, node };
                match first.get(name) {
                    Some(earlier) => self.problems.push(FlowProblem::DuplicateName {
                        at,
                        first: *earlier,
                        name: name.to_owned(),
                    }),
                    None => {
                        first.insert(name, at);
                    }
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
