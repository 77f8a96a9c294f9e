//! The plan IR: a behaviour tree of control nodes and catalog leaves, in named subtrees.
//!
//! Leaves name a node of the catalog (`duet-stdlib`) by its ID and give its ports as literals
//! or blackboard keys; backends check them against the catalog before they print anything.

/// A port's value.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum PortValue {
    /// A literal, as text (poses as `x;y;z;qx;qy;qz;qw`).
    Literal(String),
    /// A blackboard entry, by key (printed `{key}`).
    Key(String),
}

/// A node of a plan.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanNode {
    /// Runs its children in order until one fails.
    Sequence(Vec<PlanNode>),
    /// Runs its children in order until one succeeds.
    Fallback(Vec<PlanNode>),
    /// Ticks all children; succeeds when `success` of them have.
    Parallel {
        /// Children that must succeed.
        success: usize,
        /// Children.
        children: Vec<PlanNode>,
    },
    /// Repeats its child until it succeeds, without limit.
    RetryUntilSuccess(Box<PlanNode>),
    /// Runs the named subtree.
    SubTree(String),
    /// A catalog node.
    Leaf {
        /// Catalog ID.
        id: String,
        /// Unique name within the plan.
        name: String,
        /// Ports, by name.
        ports: Vec<(String, PortValue)>,
    },
}

/// A named subtree.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanTree {
    /// Its ID.
    pub id: String,
    /// Its root.
    pub root: PlanNode,
}

/// A whole plan: the main tree first.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Every tree; `trees[0]` is executed.
    pub trees: Vec<PlanTree>,
}

impl Plan {
    /// Every leaf of every tree, in depth-first order.
    pub fn leaves(&self) -> Vec<&PlanNode> {
        fn walk<'a>(node: &'a PlanNode, out: &mut Vec<&'a PlanNode>) {
            match node {
                PlanNode::Sequence(children)
                | PlanNode::Fallback(children)
                | PlanNode::Parallel { children, .. } => {
                    for child in children {
                        walk(child, out);
                    }
                }
                PlanNode::RetryUntilSuccess(child) => walk(child, out),
                PlanNode::SubTree(_) => {}
                PlanNode::Leaf { .. } => out.push(node),
            }
        }
        let mut out = Vec::new();
        for tree in &self.trees {
            walk(&tree.root, &mut out);
        }
        out
    }
}
