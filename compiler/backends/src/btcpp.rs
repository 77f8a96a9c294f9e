//! The BehaviorTree.CPP v4 XML backend.
//!
//! `<root BTCPP_format="4" main_tree_to_execute="Main">`, one `<BehaviorTree>` per plan tree,
//! `<SubTree ID=… _autoremap="true"/>` so that blackboard keys are shared by name, built-in
//! control nodes of BehaviorTree.CPP 4.8 (`Sequence`, `Fallback`, `Parallel`,
//! `RetryUntilSuccessful num_attempts="-1"`), catalog leaves with their ports as attributes
//! and a unique `name`, and the catalog's `<TreeNodesModel>`. quick-xml escapes every name
//! that comes from a recording; the output is the same bytes for the same plan.

use std::io;

use duet_ir::PlanNode;
use quick_xml::Writer;

use crate::ValidPlan;

/// The plan as BehaviorTree.CPP v4 XML.
pub fn emit(plan: &ValidPlan) -> String {
    let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a Vec cannot fail.
    let _ = write(&mut writer, plan);
    let mut text = String::from_utf8(writer.into_inner()).unwrap_or_default();
    text.push('\n');
    text
}

fn write<W: io::Write>(writer: &mut Writer<W>, plan: &ValidPlan) -> io::Result<()> {
    let trees = &plan.plan().trees;
    let main = trees.first().map_or("Main", |tree| tree.id.as_str());
    writer
        .create_element("root")
        .with_attribute(("BTCPP_format", "4"))
        .with_attribute(("main_tree_to_execute", main))
        .write_inner_content(|writer| {
            for tree in trees {
                writer
                    .create_element("BehaviorTree")
                    .with_attribute(("ID", tree.id.as_str()))
                    .write_inner_content(|writer| node(writer, &tree.root))?;
            }
            duet_stdlib::catalog::write_tree_nodes_model(writer)
        })?;
    Ok(())
}

fn node<W: io::Write>(writer: &mut Writer<W>, plan_node: &PlanNode) -> io::Result<()> {
    let children = |writer: &mut Writer<W>, children: &[PlanNode]| -> io::Result<()> {
        children.iter().try_for_each(|child| node(writer, child))
    };
    match plan_node {
        PlanNode::Sequence(list) => {
            writer
                .create_element("Sequence")
                .write_inner_content(|writer| children(writer, list))?;
        }
        PlanNode::Fallback(list) => {
            writer
                .create_element("Fallback")
                .write_inner_content(|writer| children(writer, list))?;
        }
        PlanNode::Parallel {
            success,
            children: list,
        } => {
            writer
                .create_element("Parallel")
                .with_attribute(("success_count", success.to_string().as_str()))
                .with_attribute(("failure_count", "1"))
                .write_inner_content(|writer| children(writer, list))?;
        }
        PlanNode::Retry { attempts, child } => {
            let attempts = attempts.map_or_else(|| "-1".to_owned(), |n| n.to_string());
            writer
                .create_element("RetryUntilSuccessful")
                .with_attribute(("num_attempts", attempts.as_str()))
                .write_inner_content(|writer| node(writer, child))?;
        }
        PlanNode::Timeout { msec, child } => {
            writer
                .create_element("Timeout")
                .with_attribute(("msec", msec.to_string().as_str()))
                .write_inner_content(|writer| node(writer, child))?;
        }
        // `validate` refuses unexpanded calls, so a valid plan has none.
        PlanNode::Call { .. } => {}
        PlanNode::SubTree(id) => {
            writer
                .create_element("SubTree")
                .with_attribute(("ID", id.as_str()))
                .with_attribute(("_autoremap", "true"))
                .write_empty()?;
        }
        PlanNode::Leaf { id, name, ports } => {
            let values: Vec<(String, String)> = ports
                .iter()
                .map(|(port, value)| (port.clone(), value.text()))
                .collect();
            let mut element = writer
                .create_element(id.as_str())
                .with_attribute(("name", name.as_str()));
            for (port, text) in &values {
                element = element.with_attribute((port.as_str(), text.as_str()));
            }
            element.write_empty()?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::validate;
    use duet_ir::{Plan, PlanTree, PortValue};

    fn leaf(id: &str, name: &str, ports: &[(&str, PortValue)]) -> PlanNode {
        PlanNode::Leaf {
            id: id.into(),
            name: name.into(),
            ports: ports
                .iter()
                .map(|(n, v)| ((*n).to_owned(), v.clone()))
                .collect(),
        }
    }

    fn literal(text: &str) -> PortValue {
        PortValue::Literal(text.into())
    }

    fn one_grasp(object: &str) -> Plan {
        let root = PlanNode::Sequence(vec![
            leaf(
                "DetectObject",
                "detect",
                &[
                    ("object", literal(object)),
                    ("pose", PortValue::Key("cup_pose".into())),
                ],
            ),
            leaf(
                "ExecuteTrajectory",
                "go",
                &[
                    ("arm", literal("arm_x")),
                    ("target", PortValue::Key("cup_pose".into())),
                ],
            ),
            leaf(
                "Grasp",
                "grasp",
                &[("arm", literal("arm_x")), ("object", literal(object))],
            ),
        ]);
        Plan {
            trees: vec![
                PlanTree {
                    id: "Main".into(),
                    root: PlanNode::Sequence(vec![PlanNode::SubTree("Pick".into())]),
                },
                PlanTree {
                    id: "Pick".into(),
                    root,
                },
            ],
        }
    }

    #[test]
    fn a_plan_prints_as_btcpp_xml_with_names_escaped() {
        let xml = emit(&validate(one_grasp("cup \"<&>\"")).expect("valid"));
        assert!(
            xml.starts_with("<root BTCPP_format=\"4\" main_tree_to_execute=\"Main\">"),
            "{xml}"
        );
        assert!(
            xml.contains("<SubTree ID=\"Pick\" _autoremap=\"true\"/>"),
            "{xml}"
        );
        assert!(
            xml.contains("object=\"cup &quot;&lt;&amp;&gt;&quot;\""),
            "{xml}"
        );
        assert!(xml.contains("pose=\"{cup_pose}\""), "{xml}");
        assert!(xml.contains("<TreeNodesModel>"), "{xml}");
    }

    #[test]
    fn the_validator_refuses_what_the_catalog_does_not_allow() {
        let mut plan = one_grasp("cup");
        if let PlanNode::Sequence(nodes) = &mut plan.trees[1].root {
            nodes.swap(0, 1); // the trajectory now reads the key before the detection writes it
        }
        let error = validate(plan).expect_err("key read first");
        assert!(
            error
                .problem
                .contains("reads {cup_pose} before any node writes it"),
            "{error}"
        );
        let mut plan = one_grasp("cup");
        plan.trees[1].root = leaf("Teleport", "t", &[]);
        assert!(
            validate(plan)
                .expect_err("unknown")
                .problem
                .contains("not a node of the catalog")
        );
        let mut plan = one_grasp("cup");
        plan.trees[1].root = leaf(
            "Grasp",
            "g",
            &[("arm", literal("arm_z")), ("object", literal("cup"))],
        );
        assert!(
            validate(plan)
                .expect_err("bad arm")
                .problem
                .contains("'arm_z' is not a std::string")
        );
    }
}
