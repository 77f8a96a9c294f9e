//! Duet's backends. A plan is first checked against the node catalog ([`validate`]); only a
//! [`ValidPlan`] can be printed ([`btcpp::emit`], [`rust::emit`]) or run ([`simulate::run`]),
//! so no backend ever sees a plan that names a node or a port the catalog does not define.
//!
//! - [`btcpp`]: BehaviorTree.CPP v4 XML;
//! - [`rust`]: a Cargo project that runs the plan on the runtime of `duet-stdlib`;
//! - [`simulate`]: the interpreter of a plan on the simulated arms, the world seeded from a
//!   demonstration, and the replica check.
//!
//! The execution semantics that the interpreter and the generated Rust share are
//! `duet_stdlib::execution`, which a generated project calls as a dependency.

pub mod btcpp;
pub mod rust;
pub mod simulate;

use duet_ir::{Plan, PlanNode, PortValue};
use duet_stdlib::catalog::{self, Direction, PortType};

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
    /// The node's name (or ID).
    pub node: String,
    /// What is wrong.
    pub problem: String,
}

/// Checks every leaf against the catalog (known ID; every port declared; every required port
/// given; outputs bound to keys; literals of the declared type), names unique, subtrees
/// defined, and blackboard keys written before they are read.
pub fn validate(plan: Plan) -> Result<ValidPlan, PlanError> {
    let mut names: Vec<&str> = Vec::new();
    for leaf in plan.leaves() {
        let PlanNode::Leaf { id, name, ports } = leaf else {
            continue;
        };
        let bad = |problem: String| PlanError {
            node: name.clone(),
            problem,
        };
        let Some(node) = catalog::node(id) else {
            return Err(bad(format!("'{id}' is not a node of the catalog")));
        };
        if name.is_empty() {
            return Err(bad(format!("the {id} has no name")));
        }
        if names.contains(&name.as_str()) {
            return Err(bad("the name is used twice".into()));
        }
        names.push(name);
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
    check_subtrees_and_keys(&plan)?;
    Ok(ValidPlan(plan))
}

fn literal_fits(kind: PortType, text: &str) -> bool {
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

/// Walks the trees as they execute (subtrees expanded) and checks every key is written by an
/// earlier output before an input reads it.
fn check_subtrees_and_keys(plan: &Plan) -> Result<(), PlanError> {
    fn walk<'a>(
        node: &'a PlanNode,
        plan: &'a Plan,
        written: &mut Vec<&'a str>,
        depth: usize,
    ) -> Result<(), PlanError> {
        match node {
            PlanNode::Sequence(children)
            | PlanNode::Fallback(children)
            | PlanNode::Parallel { children, .. } => {
                if children.is_empty() {
                    return Err(PlanError {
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
                        node: "Parallel".into(),
                        problem: format!(
                            "success_count {success} exceeds its {} children",
                            children.len()
                        ),
                    });
                }
                children
                    .iter()
                    .try_for_each(|child| walk(child, plan, written, depth))
            }
            PlanNode::Retry { attempts, child } => {
                if *attempts == Some(0) {
                    return Err(PlanError {
                        node: "RetryUntilSuccessful".into(),
                        problem: "it needs at least one attempt".into(),
                    });
                }
                walk(child, plan, written, depth)
            }
            PlanNode::Timeout { child, .. } => walk(child, plan, written, depth),
            PlanNode::Call { tree, .. } => Err(PlanError {
                node: tree.clone(),
                problem: "the call of a standard subtree was not expanded".into(),
            }),
            PlanNode::SubTree(id) => {
                let Some(tree) = plan.trees.iter().find(|tree| tree.id == *id) else {
                    return Err(PlanError {
                        node: id.clone(),
                        problem: "the subtree is not defined".into(),
                    });
                };
                if depth > plan.trees.len() {
                    return Err(PlanError {
                        node: id.clone(),
                        problem: "the subtree includes itself".into(),
                    });
                }
                walk(&tree.root, plan, written, depth + 1)
            }
            PlanNode::Leaf { id, name, ports } => {
                let node = catalog::node(id);
                for (port_name, value) in ports {
                    let PortValue::Key(key) = value else { continue };
                    let output = node
                        .and_then(|node| node.ports.iter().find(|port| port.name == port_name))
                        .is_some_and(|port| port.direction == Direction::Output);
                    if output {
                        written.push(key);
                    } else if !written.contains(&key.as_str()) {
                        return Err(PlanError {
                            node: name.clone(),
                            problem: format!(
                                "port '{port_name}' reads {{{key}}} before any node writes it"
                            ),
                        });
                    }
                }
                Ok(())
            }
        }
    }
    let Some(main) = plan.trees.first() else {
        return Err(PlanError {
            node: "Main".into(),
            problem: "the plan has no tree".into(),
        });
    };
    walk(&main.root, plan, &mut Vec::new(), 0)
}
