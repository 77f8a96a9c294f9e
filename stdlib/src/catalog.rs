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

/// The names of the catalog's ports, for the code that reads or writes a port by name: each is
/// spelt once, here (the catalog's entries use them too), so a misspelt port is a build error.
pub mod port {
    /// The arm that acts.
    pub const ARM: &str = "arm";
    /// One arm of a two-arm carry.
    pub const ARM_A: &str = "arm_a";
    /// The other arm of a two-arm carry.
    pub const ARM_B: &str = "arm_b";
    /// The object acted on.
    pub const OBJECT: &str = "object";
    /// A pose a node writes (`DetectObject`'s output).
    pub const POSE: &str = "pose";
    /// The pose of what an arm or a carried object goes to.
    pub const TARGET: &str = "target";
    /// The gripper's pose in the target's frame.
    pub const OFFSET: &str = "offset";
    /// An object's pose in the frame of what it goes onto or is checked against.
    pub const RELATIVE: &str = "relative";
    /// The object another is checked against, or that a motion acts on.
    pub const REFERENCE: &str = "reference";
    /// The kind of a learned motion.
    pub const PATTERN: &str = "pattern";
    /// A grasp force.
    pub const FORCE_N: &str = "force_n";
    /// How close counts as there.
    pub const TOLERANCE_M: &str = "tolerance_m";
}

const ARM: Port = input(
    port::ARM,
    PortType::Arm,
    "the arm that acts: arm_x or arm_y",
);
const OBJECT: Port = input(port::OBJECT, PortType::Object, "the object acted on");
const TOLERANCE: Port = input_or(
    port::TOLERANCE_M,
    PortType::Metres,
    "0.01",
    "how close counts as there",
);

/// Defines the catalog once: the typed [`NodeId`] of every node (its variant name is the
/// node's ID) and the [`NODES`] table in the same order.
macro_rules! catalog {
    ($($id:ident: $kind:ident, $description:literal, [$($port:expr),* $(,)?];)*) => {
        /// A node of the catalog, typed. Code that dispatches on a node resolves its ID once
        /// ([`NodeId::parse`]) and matches on this without a wildcard, so a node added to the
        /// catalog fails to build until every such place handles it.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub enum NodeId {
            $(
                #[doc = $description]
                $id,
            )*
        }

        impl NodeId {
            /// Every node, in catalog order (the order of [`NODES`]).
            pub const ALL: &'static [NodeId] = &[$(NodeId::$id),*];
        }

        /// Every custom node, by ID, in the order of [`NodeId::ALL`].
        pub const NODES: &[Node] = &[$(
            Node {
                id: stringify!($id),
                kind: Kind::$kind,
                description: $description,
                ports: &[$($port),*],
            },
        )*];
    };
}

catalog! {
    DetectObject: Action,
        "Looks up an object's current pose in the robot's perception and writes it to the blackboard",
        [
            OBJECT,
            output(
                port::POSE,
                PortType::Pose,
                "the object's pose in the world frame",
            ),
        ];
    AtPose: Condition,
        "Succeeds when the arm's gripper is at target × offset",
        [
            ARM,
            input(
                port::TARGET,
                PortType::Pose,
                "the pose of the thing to be at (world frame)",
            ),
            input_or(
                port::OFFSET,
                PortType::Pose,
                "0;0;0;0;0;0;1",
                "the gripper's pose in the target's frame",
            ),
            TOLERANCE,
        ];
    ExecuteTrajectory: Action,
        "Plans and executes a jerk-limited trajectory of one arm to target × offset",
        [
            ARM,
            input(
                port::TARGET,
                PortType::Pose,
                "the pose of the thing to go to (world frame)",
            ),
            input_or(
                port::OFFSET,
                PortType::Pose,
                "0;0;0;0;0;0;1",
                "the gripper's pose in the target's frame",
            ),
        ];
    ExecCoordinatedTrajectory: Action,
        "Moves an object held by both arms (each the object or a part of an assembly) to target × relative along one path, each arm keeping its grasp offset",
        [
            input(port::ARM_A, PortType::Arm, "one arm holding the object"),
            input(port::ARM_B, PortType::Arm, "the other arm holding the object"),
            OBJECT,
            input(
                port::TARGET,
                PortType::Pose,
                "the pose of what the object goes onto (world frame)",
            ),
            input(
                port::RELATIVE,
                PortType::Pose,
                "the object's final pose in the target's frame",
            ),
        ];
    Grasp: Action,
        "Closes the arm's gripper on the object",
        [
            ARM,
            OBJECT,
            input_or(port::FORCE_N, PortType::Newtons, "20", "the grasp force"),
        ];
    Release: Action,
        "Opens the arm's gripper and lets the object go",
        [ARM, OBJECT];
    KeepGrasp: Action,
        "Holds the object still; succeeds at once, so that a retry loop keeps holding until its condition",
        [ARM, OBJECT];
    ObjectAt: Condition,
        "Succeeds when an object is at its pose relative to another (the dominant object at the reference)",
        [
            OBJECT,
            input(port::REFERENCE, PortType::Object, "the object it should be at"),
            input(
                port::RELATIVE,
                PortType::Pose,
                "the object's pose in the reference's frame",
            ),
            TOLERANCE,
        ];
    MotionPattern: Action,
        "A slot for a learned motion (wiping, pouring, stirring): recognised in the demonstration, not replayed",
        [
            ARM,
            OBJECT,
            input(
                port::PATTERN,
                PortType::Pattern,
                "the kind of motion: wipe, pour, stir, …",
            ),
            input(port::REFERENCE, PortType::Object, "what the motion acts on"),
        ];
}

impl NodeId {
    /// The node with this ID (`None`: not a node of the catalog).
    pub fn parse(id: &str) -> Option<NodeId> {
        NodeId::ALL.iter().copied().find(|node| node.as_str() == id)
    }

    /// Its entry in the catalog.
    pub fn node(self) -> &'static Node {
        // The macro writes `NODES` in the order of the variants.
        &NODES[self as usize]
    }

    /// Its ID, as BehaviorTree.CPP registers it and the DSL and the plan IR spell it.
    pub fn as_str(self) -> &'static str {
        self.node().id
    }
}

impl std::fmt::Display for NodeId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl Node {
    /// Its port of this name.
    pub fn port(&self, name: &str) -> Option<&'static Port> {
        self.ports.iter().find(|port| port.name == name)
    }
}

/// The node with this ID.
pub fn node(id: &str) -> Option<&'static Node> {
    NodeId::parse(id).map(NodeId::node)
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
    fn every_typed_node_is_its_catalog_entry_and_round_trips_its_id() {
        assert_eq!(NodeId::ALL.len(), NODES.len());
        for (index, &node) in NodeId::ALL.iter().enumerate() {
            assert_eq!(node as usize, index);
            assert_eq!(node.node(), &NODES[index]);
            // The variant is named as the ID it stands for.
            assert_eq!(format!("{node:?}"), node.as_str());
            assert_eq!(node.to_string(), node.as_str());
            assert_eq!(NodeId::parse(node.as_str()), Some(node));
            assert_eq!(crate::catalog::node(node.as_str()), Some(node.node()));
        }
        assert_eq!(NodeId::parse("Grasp "), None);
        assert_eq!(NodeId::parse("grasp"), None);
        assert_eq!(crate::catalog::node("Sequence"), None);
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
