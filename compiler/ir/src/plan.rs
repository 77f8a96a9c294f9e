//! The plan IR: a behaviour tree of control nodes and catalog leaves, in named subtrees.
//!
//! Leaves name a node of the catalog (`duet-stdlib`) by its ID and give its ports as literals
//! or blackboard keys; backends check them against the catalog before they print anything.
//!
//! A plan may hold [`PlanNode::Call`]s of the standard subtrees (the DSL prelude in
//! `duet-stdlib`): the DSL expands them into their definitions before a backend sees the plan,
//! so the shape of each standard subtree is written once, in the prelude. Leaves left without a
//! name get [`leaf_name`]s from [`Plan::name_leaves`].

use nalgebra::{Quaternion, Translation3, UnitQuaternion};

use crate::Pose;

/// A pose as the catalog's text form, `x;y;z;qx;qy;qz;qw` (metres, unit quaternion), rounded to
/// a micrometre (and the quaternion to 1e-6), shortest decimal form, no `-0`: the runtime's
/// one definition, which generated plans and the simulator read back.
pub use duet_stdlib::runtime::pose_text;

/// Reads the text form of [`pose_text`] (seven finite numbers separated by `;`, spaces allowed);
/// the quaternion is normalised. `None` when it is not one.
pub fn parse_pose_text(text: &str) -> Option<Pose> {
    let values: Vec<f64> = text
        .split(';')
        .map(|part| part.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<_>>()?;
    let [x, y, z, qx, qy, qz, qw] = values.as_slice() else {
        return None;
    };
    let quaternion = Quaternion::new(*qw, *qx, *qy, *qz);
    if quaternion.norm() < 1e-9 {
        return None;
    }
    Some(Pose::from_parts(
        Translation3::new(*x, *y, *z),
        UnitQuaternion::from_quaternion(quaternion),
    ))
}

/// A port's value.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
pub enum PortValue {
    /// A literal, as text (poses as `x;y;z;qx;qy;qz;qw`).
    Literal(String),
    /// A blackboard entry, by key (printed `{key}`).
    Key(String),
}

impl PortValue {
    /// The value as BehaviorTree.CPP writes it in a port: a literal as it is, a key in
    /// braces. The XML, the interpreter, the generated Rust and the report all use this form.
    pub fn text(&self) -> String {
        match self {
            PortValue::Literal(text) => text.clone(),
            PortValue::Key(key) => format!("{{{key}}}"),
        }
    }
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
    /// Repeats its child until it succeeds: at most `attempts` times, or without limit.
    Retry {
        /// How many tries; `None` is without limit (BehaviorTree.CPP's `num_attempts="-1"`).
        attempts: Option<u32>,
        /// What is tried.
        child: Box<PlanNode>,
    },
    /// Fails its child when it has run longer than `msec` milliseconds.
    Timeout {
        /// The time allowed, in milliseconds.
        msec: u64,
        /// What is timed.
        child: Box<PlanNode>,
    },
    /// Runs the named subtree of this plan.
    SubTree(String),
    /// A call of a standard subtree (or a DSL user subtree) with its arguments, by parameter
    /// name; expanded into the subtree's body before validation.
    Call {
        /// The called subtree's name.
        tree: String,
        /// Arguments, by parameter name.
        args: Vec<(String, PortValue)>,
    },
    /// A catalog node.
    Leaf {
        /// Catalog ID.
        id: String,
        /// Unique name within the plan; empty until [`Plan::name_leaves`] gives it its
        /// [`leaf_name`].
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
                PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => walk(child, out),
                PlanNode::SubTree(_) | PlanNode::Call { .. } => {}
                PlanNode::Leaf { .. } => out.push(node),
            }
        }
        let mut out = Vec::new();
        for tree in &self.trees {
            walk(&tree.root, &mut out);
        }
        out
    }

    /// Gives every leaf without a name its [`leaf_name`], numbering the leaves of the whole plan
    /// depth-first from 1 (named leaves count too), so names are unique and reproducible.
    pub fn name_leaves(&mut self) {
        fn walk(node: &mut PlanNode, count: &mut usize) {
            match node {
                PlanNode::Sequence(children)
                | PlanNode::Fallback(children)
                | PlanNode::Parallel { children, .. } => {
                    for child in children {
                        walk(child, count);
                    }
                }
                PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => {
                    walk(child, count)
                }
                PlanNode::SubTree(_) | PlanNode::Call { .. } => {}
                PlanNode::Leaf { id, name, ports } => {
                    *count += 1;
                    if name.is_empty() {
                        *name = leaf_name(id, ports, *count);
                    }
                }
            }
        }
        let mut count = 0;
        for tree in &mut self.trees {
            walk(&mut tree.root, &mut count);
        }
    }
}

/// The default name of the `index`-th leaf of a plan (from 1, depth-first): its ID, the object
/// it acts on (its `object` port, else its `reference` port, when literal) with everything but
/// ASCII letters and digits made `_`, and the index: `Grasp_pan_4`, `AtPose_2`.
pub fn leaf_name(id: &str, ports: &[(String, PortValue)], index: usize) -> String {
    let subject = ["object", "reference"].iter().find_map(|wanted| {
        ports.iter().find_map(|(port, value)| match value {
            PortValue::Literal(text) if port == wanted => Some(text),
            PortValue::Literal(_) | PortValue::Key(_) => None,
        })
    });
    match subject {
        Some(subject) => {
            let safe: String = subject
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                .collect();
            format!("{id}_{safe}_{index}")
        }
        None => format!("{id}_{index}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn leaf(id: &str, ports: &[(&str, PortValue)]) -> PlanNode {
        PlanNode::Leaf {
            id: id.into(),
            name: String::new(),
            ports: ports
                .iter()
                .map(|(port, value)| ((*port).to_owned(), value.clone()))
                .collect(),
        }
    }

    #[test]
    fn pose_text_reads_back() {
        let text = "0.008243;0.231433;-0.013593;-0.000544;-0.014975;-0.722646;0.691056";
        let pose = parse_pose_text(text).expect("a pose");
        assert_eq!(pose_text(&pose), text);
        assert_eq!(
            parse_pose_text("0;0;0;0;0;0;1")
                .map(|p| pose_text(&p))
                .as_deref(),
            Some("0;0;0;0;0;0;1")
        );
        for bad in [
            "",
            "1;2;3",
            "0;0;0;0;0;0;0",
            "0;0;0;0;0;0;NaN",
            "a;0;0;0;0;0;1",
            "0;0;0;0;0;0;1;2",
        ] {
            assert!(parse_pose_text(bad).is_none(), "{bad}");
        }
    }

    #[test]
    fn leaves_are_named_depth_first_across_trees_and_named_ones_keep_their_names() {
        let object = PortValue::Literal("cup \"1\"".into());
        let mut plan = Plan {
            trees: vec![
                PlanTree {
                    id: "Main".into(),
                    root: PlanNode::Sequence(vec![
                        leaf("Grasp", &[("object", object.clone())]),
                        PlanNode::SubTree("Unit1".into()),
                    ]),
                },
                PlanTree {
                    id: "Unit1".into(),
                    root: PlanNode::Retry {
                        attempts: None,
                        child: Box::new(PlanNode::Sequence(vec![
                            PlanNode::Leaf {
                                id: "KeepGrasp".into(),
                                name: "mine".into(),
                                ports: vec![],
                            },
                            leaf("AtPose", &[("target", PortValue::Key("cup_pose".into()))]),
                            leaf("ObjectAt", &[("reference", object)]),
                        ])),
                    },
                },
            ],
        };
        plan.name_leaves();
        let names: Vec<&str> = plan
            .leaves()
            .into_iter()
            .filter_map(|node| {
                if let PlanNode::Leaf { name, .. } = node {
                    Some(name.as_str())
                } else {
                    None
                }
            })
            .collect();
        assert_eq!(
            names,
            ["Grasp_cup__1__1", "mine", "AtPose_3", "ObjectAt_cup__1__4"]
        );
    }
}
