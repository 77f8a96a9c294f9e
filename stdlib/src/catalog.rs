//! The node catalog: every custom behaviour-tree node Duet's plans use, with its kind, its
//! ports (direction, type, default, meaning) and a one-line description.
//!
//! This is the single source of truth for the nodes: the BehaviorTree.CPP XML backend writes
//! its `<TreeNodesModel>` from it, and the DSL and Rust backends resolve names and ports
//! against it. `duet catalog --emit btcpp-model` prints it for a C++ team to check its node
//! registrations against.
//!
//! Poses travel as text, `x;y;z;qx;qy;qz;qw` (metres, unit quaternion), the separator
//! BehaviorTree.CPP's own `convertFromString` helpers split on.

use std::io;

use quick_xml::Writer;
use quick_xml::events::BytesText;

/// What kind of node a catalog entry is (BehaviorTree.CPP's model element).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Kind {
    /// Does something; may run over several ticks.
    Action,
    /// Tests something; never runs.
    Condition,
}

impl Kind {
    /// The element name in a `<TreeNodesModel>`.
    pub fn element(self) -> &'static str {
        match self {
            Kind::Action => "Action",
            Kind::Condition => "Condition",
        }
    }
}

/// Which way a port passes its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Direction {
    /// Read by the node.
    Input,
    /// Written by the node (always bound to a blackboard `{key}`).
    Output,
}

impl Direction {
    /// The element name in a `<TreeNodesModel>`.
    pub fn element(self) -> &'static str {
        match self {
            Direction::Input => "input_port",
            Direction::Output => "output_port",
        }
    }
}

/// The type of a port's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PortType {
    /// Which arm: `arm_x` or `arm_y`.
    Arm,
    /// The name of an object of the scene.
    Object,
    /// A rigid pose, `x;y;z;qx;qy;qz;qw`.
    Pose,
    /// A length in metres.
    Metres,
    /// A force in newtons.
    Newtons,
    /// A word naming a learned motion (`wipe`, `pour`, `stir`, …).
    Pattern,
}

impl PortType {
    /// The type name written in the model (the C++ type a registration should use).
    pub fn type_name(self) -> &'static str {
        match self {
            PortType::Arm | PortType::Object | PortType::Pattern => "std::string",
            PortType::Pose => "duet::Pose",
            PortType::Metres | PortType::Newtons => "double",
        }
    }
}

/// One port of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Port {
    /// Attribute name in the XML.
    pub name: &'static str,
    /// Input or output.
    pub direction: Direction,
    /// Value type.
    pub kind: PortType,
    /// Default value as XML text, if the port may be left out.
    pub default: Option<&'static str>,
    /// What it means.
    pub description: &'static str,
}

/// One custom node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Node {
    /// Registration ID in BehaviorTree.CPP and name in the DSL.
    pub id: &'static str,
    /// Action or condition.
    pub kind: Kind,
    /// What it does, in one line.
    pub description: &'static str,
    /// Its ports.
    pub ports: &'static [Port],
}

const fn input(name: &'static str, kind: PortType, description: &'static str) -> Port {
    Port {
        name,
        direction: Direction::Input,
        kind,
        default: None,
        description,
    }
}

const fn input_or(
    name: &'static str,
    kind: PortType,
    default: &'static str,
    description: &'static str,
) -> Port {
    Port {
        name,
        direction: Direction::Input,
        kind,
        default: Some(default),
        description,
    }
}

const fn output(name: &'static str, kind: PortType, description: &'static str) -> Port {
    Port {
        name,
        direction: Direction::Output,
        kind,
        default: None,
        description,
    }
}

const ARM: Port = input("arm", PortType::Arm, "the arm that acts: arm_x or arm_y");
const OBJECT: Port = input("object", PortType::Object, "the object acted on");
const TOLERANCE: Port = input_or(
    "tolerance_m",
    PortType::Metres,
    "0.01",
    "how close counts as there",
);

/// Every custom node, by ID.
pub const NODES: &[Node] = &[
    Node {
        id: "DetectObject",
        kind: Kind::Action,
        description: "Looks up an object's current pose in the robot's perception and writes it to the blackboard",
        ports: &[
            OBJECT,
            output(
                "pose",
                PortType::Pose,
                "the object's pose in the world frame",
            ),
        ],
    },
    Node {
        id: "AtPose",
        kind: Kind::Condition,
        description: "Succeeds when the arm's gripper is at target × offset",
        ports: &[
            ARM,
            input(
                "target",
                PortType::Pose,
                "the pose of the thing to be at (world frame)",
            ),
            input_or(
                "offset",
                PortType::Pose,
                "0;0;0;0;0;0;1",
                "the gripper's pose in the target's frame",
            ),
            TOLERANCE,
        ],
    },
    Node {
        id: "ExecuteTrajectory",
        kind: Kind::Action,
        description: "Plans and executes a jerk-limited trajectory of one arm to target × offset",
        ports: &[
            ARM,
            input(
                "target",
                PortType::Pose,
                "the pose of the thing to go to (world frame)",
            ),
            input_or(
                "offset",
                PortType::Pose,
                "0;0;0;0;0;0;1",
                "the gripper's pose in the target's frame",
            ),
        ],
    },
    Node {
        id: "ExecCoordinatedTrajectory",
        kind: Kind::Action,
        description: "Moves an object held by both arms (each the object or a part of an assembly) to target × relative along one path, each arm keeping its grasp offset",
        ports: &[
            input("arm_a", PortType::Arm, "one arm holding the object"),
            input("arm_b", PortType::Arm, "the other arm holding the object"),
            OBJECT,
            input(
                "target",
                PortType::Pose,
                "the pose of what the object goes onto (world frame)",
            ),
            input(
                "relative",
                PortType::Pose,
                "the object's final pose in the target's frame",
            ),
        ],
    },
    Node {
        id: "Grasp",
        kind: Kind::Action,
        description: "Closes the arm's gripper on the object",
        ports: &[
            ARM,
            OBJECT,
            input_or("force_n", PortType::Newtons, "20", "the grasp force"),
        ],
    },
    Node {
        id: "Release",
        kind: Kind::Action,
        description: "Opens the arm's gripper and lets the object go",
        ports: &[ARM, OBJECT],
    },
    Node {
        id: "KeepGrasp",
        kind: Kind::Action,
        description: "Holds the object still; succeeds at once, so that a retry loop keeps holding until its condition",
        ports: &[ARM, OBJECT],
    },
    Node {
        id: "ObjectAt",
        kind: Kind::Condition,
        description: "Succeeds when an object is at its pose relative to another (the dominant object at the reference)",
        ports: &[
            OBJECT,
            input("reference", PortType::Object, "the object it should be at"),
            input(
                "relative",
                PortType::Pose,
                "the object's pose in the reference's frame",
            ),
            TOLERANCE,
        ],
    },
    Node {
        id: "MotionPattern",
        kind: Kind::Action,
        description: "A slot for a learned motion (wiping, pouring, stirring): recognised in the demonstration, not replayed",
        ports: &[
            ARM,
            OBJECT,
            input(
                "pattern",
                PortType::Pattern,
                "the kind of motion: wipe, pour, stir, …",
            ),
            input("reference", PortType::Object, "what the motion acts on"),
        ],
    },
];

/// The node with this ID.
pub fn node(id: &str) -> Option<&'static Node> {
    NODES.iter().find(|node| node.id == id)
}

/// Writes the catalog as a BehaviorTree.CPP v4 `<TreeNodesModel>` element.
pub fn write_tree_nodes_model<W: io::Write>(writer: &mut Writer<W>) -> io::Result<()> {
    writer
        .create_element("TreeNodesModel")
        .write_inner_content(|writer| {
            for node in NODES {
                writer
                    .create_element(node.kind.element())
                    .with_attribute(("ID", node.id))
                    .write_inner_content(|writer| {
                        for port in node.ports {
                            let mut element = writer
                                .create_element(port.direction.element())
                                .with_attribute(("name", port.name))
                                .with_attribute(("type", port.kind.type_name()));
                            if let Some(default) = port.default {
                                element = element.with_attribute(("default", default));
                            }
                            element.write_text_content(BytesText::new(port.description))?;
                        }
                        Ok(())
                    })?;
            }
            Ok(())
        })?;
    Ok(())
}

/// The catalog as a stand-alone BehaviorTree.CPP v4 document holding only the model.
pub fn btcpp_model() -> String {
    let mut writer = Writer::new_with_indent(Vec::new(), b' ', 2);
    let written = writer
        .create_element("root")
        .with_attribute(("BTCPP_format", "4"))
        .write_inner_content(write_tree_nodes_model);
    // Writing into a Vec cannot fail.
    let _ = written;
    let mut text = String::from_utf8(writer.into_inner()).unwrap_or_default();
    text.push('\n');
    text
}

/// The catalog as a Markdown chapter: one section per node with its kind, description and a
/// table of its ports. The book's chapter "The node catalog" is this text, checked by a test,
/// so the book cannot drift from the catalog.
pub fn markdown() -> String {
    let mut text = String::from(
        "# The node catalog\n\n\
         Every custom node Duet's plans use, as `duet catalog --emit markdown` prints it from the\n\
         catalog in `stdlib/src/catalog.rs` (the single source of truth for the XML, DSL and Rust\n\
         backends; `duet catalog --emit btcpp-model` prints the same as a `<TreeNodesModel>`).\n\
         Poses are text, `x;y;z;qx;qy;qz;qw` (metres, unit quaternion); in the DSL they are written\n\
         in readable units (see \"The task DSL\").\n",
    );
    for node in NODES {
        let kind = match node.kind {
            Kind::Action => "action",
            Kind::Condition => "condition",
        };
        text.push_str(&format!(
            "\n## {}\n\n*{kind}* — {}.\n\n| port | direction | type | default | meaning |\n|---|---|---|---|---|\n",
            node.id, node.description
        ));
        for port in node.ports {
            let direction = match port.direction {
                Direction::Input => "in",
                Direction::Output => "out (a `{key}`)",
            };
            text.push_str(&format!(
                "| `{}` | {direction} | `{}` | {} | {} |\n",
                port.name,
                port.kind.type_name(),
                port.default
                    .map_or_else(|| "—".to_owned(), |value| format!("`{value}`")),
                port.description
            ));
        }
    }
    text.push_str(
        "\n## The standard subtrees\n\n\
         The prelude (`stdlib/prelude.duet`, embedded in `duet`): the subtrees every plan is built\n\
         from, written once in the DSL. Plans from demonstrations call them and the DSL expands\n\
         each call into its body before a backend sees the plan.\n\n```duet\n",
    );
    text.push_str(crate::prelude::PRELUDE.trim_end());
    text.push_str("\n```\n");
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_and_ports_are_unique() {
        let mut ids: Vec<&str> = NODES.iter().map(|node| node.id).collect();
        ids.sort_unstable();
        ids.dedup();
        assert_eq!(ids.len(), NODES.len());
        for node in NODES {
            let mut names: Vec<&str> = node.ports.iter().map(|port| port.name).collect();
            names.sort_unstable();
            names.dedup();
            assert_eq!(names.len(), node.ports.len(), "{}", node.id);
            // Outputs are bound to blackboard keys, never given a default literal.
            assert!(
                node.ports
                    .iter()
                    .all(|port| port.direction == Direction::Input || port.default.is_none())
            );
        }
    }

    #[test]
    fn the_model_lists_every_node_with_typed_ports() {
        let model = btcpp_model();
        assert!(
            model.starts_with("<root BTCPP_format=\"4\">\n  <TreeNodesModel>\n"),
            "{model}"
        );
        for node in NODES {
            assert!(
                model.contains(&format!("<{} ID=\"{}\">", node.kind.element(), node.id)),
                "{}",
                node.id
            );
        }
        assert!(model.contains(
            "<output_port name=\"pose\" type=\"duet::Pose\">the object&apos;s pose in the world frame</output_port>"
        ));
        assert!(
            model.contains("<input_port name=\"tolerance_m\" type=\"double\" default=\"0.01\">")
        );
        assert_eq!(btcpp_model(), model, "deterministic");
    }
}
