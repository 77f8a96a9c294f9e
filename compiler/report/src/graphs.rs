//! The diagrams the report and `--emit dot` draw: the scene graphs G_R, G_L and G_B of each
//! Interaction Unit at its representative frame, and each tree of the plan.

use duet_ir::{
    Coordination, HandGraph, InteractionUnit, Node, Plan, PlanNode, PlanTree, PortValue, Relation,
    SampledRecording, SceneGraphs, Side,
};

use crate::diagram::{Diagram, Shape};
use crate::text::num;

/// Trees with more nodes than this are listed, not drawn: a layered layout of thousands of
/// nodes is neither fast nor readable.
pub const MAX_TREE_NODES: usize = 400;

/// The frame whose scene graphs stand for a unit: its middle.
pub fn representative_frame(unit: &InteractionUnit) -> usize {
    unit.start + (unit.end.saturating_sub(unit.start)) / 2
}

/// The name of a node in diagrams: the hand's entity (or `right hand`), an object's name, a
/// unity's members joined by `+`.
pub fn node_label(node: Node, scene: &SceneGraphs, sampled: &SampledRecording) -> String {
    match node {
        Node::Hand(side) => match scene.hand_name(side, sampled) {
            Some(entity) => format!("{} hand\n{entity}", side.as_str()),
            None => format!("{} hand", side.as_str()),
        },
        Node::Object(_) | Node::Unity(_) => scene.node_name(node, sampled),
    }
}

fn edge_label(relation: Relation, mi_bits: Option<f64>) -> String {
    match (relation, mi_bits) {
        (Relation::Moves | Relation::Holds, Some(mi)) => {
            format!("{} {} b", relation.as_str(), num(mi, 1))
        }
        (Relation::Moves | Relation::Holds | Relation::RestsOn, _) => {
            relation.as_str().replace('_', " ")
        }
    }
}

fn edge_class(relation: Relation) -> &'static str {
    match relation {
        Relation::Moves => "moves",
        Relation::Holds => "holds",
        Relation::RestsOn => "rests",
    }
}

/// One diagram of the union of `graphs` (one graph: G_R or G_L; both: G_B).
pub fn scene_diagram(
    graphs: &[&HandGraph],
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> Diagram {
    let mut diagram = Diagram::default();
    let mut index: Vec<(Node, usize)> = Vec::new();
    let mut add = |diagram: &mut Diagram, node: Node| -> usize {
        if let Some(&(_, at)) = index.iter().find(|(known, _)| *known == node) {
            return at;
        }
        let (shape, class) = match node {
            Node::Hand(Side::Right) => (Shape::Ellipse, "hand-r"),
            Node::Hand(Side::Left) => (Shape::Ellipse, "hand-l"),
            Node::Object(_) => (Shape::Box, "obj"),
            Node::Unity(_) => (Shape::Box, "unity"),
        };
        let at = diagram.node(node_label(node, scene, sampled), shape, class);
        index.push((node, at));
        at
    };
    for graph in graphs {
        for node in graph.nodes() {
            add(&mut diagram, node);
        }
    }
    for graph in graphs {
        for (from, to, edge) in graph.all_edges() {
            let (a, b) = (add(&mut diagram, from), add(&mut diagram, to));
            diagram.edge(
                a,
                b,
                edge_label(edge.relation, edge.mi_bits),
                edge_class(edge.relation),
            );
        }
    }
    diagram
}

/// G_R, G_L and G_B of a unit at its representative frame; empty graphs (the hand alone) when
/// no run covers the frame.
pub fn unit_graphs(
    unit: &InteractionUnit,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> [Diagram; 3] {
    let frame = representative_frame(unit);
    match scene.run_at(frame) {
        Some(run) => [
            scene_diagram(&[&run.right], scene, sampled),
            scene_diagram(&[&run.left], scene, sampled),
            scene_diagram(&[&run.right, &run.left], scene, sampled),
        ],
        None => {
            let lone = |side| {
                let mut graph = HandGraph::new();
                graph.add_node(Node::Hand(side));
                graph
            };
            let (right, left) = (lone(Side::Right), lone(Side::Left));
            [
                scene_diagram(&[&right], scene, sampled),
                scene_diagram(&[&left], scene, sampled),
                scene_diagram(&[&right, &left], scene, sampled),
            ]
        }
    }
}

/// Which arm a leaf drives, from its `arm` port.
fn arm_class(ports: &[(String, PortValue)]) -> &'static str {
    for (port, value) in ports {
        if port == "arm"
            && let PortValue::Literal(arm) = value
        {
            return match arm.as_str() {
                "arm_x" => "arm_x",
                "arm_y" => "arm_y",
                _ => "leaf",
            };
        }
    }
    "leaf"
}

/// The subject of a leaf, for its label: its object, else its reference, else its target.
fn leaf_subject(ports: &[(String, PortValue)]) -> Option<String> {
    ["object", "reference", "target"].iter().find_map(|wanted| {
        ports
            .iter()
            .find(|(port, _)| port == wanted)
            .map(|(_, value)| {
                let text = value.text();
                // Poses are long numbers; the key or object name is what a reader wants.
                if text.matches(';').count() >= 6 {
                    "(pose)".to_owned()
                } else {
                    text
                }
            })
    })
}

/// Number of nodes of a plan node.
pub fn tree_size(node: &PlanNode) -> usize {
    match node {
        PlanNode::Sequence(children)
        | PlanNode::Fallback(children)
        | PlanNode::Parallel { children, .. } => 1 + children.iter().map(tree_size).sum::<usize>(),
        PlanNode::Retry { child, .. } | PlanNode::Timeout { child, .. } => 1 + tree_size(child),
        PlanNode::SubTree(_) | PlanNode::Call { .. } | PlanNode::Leaf { .. } => 1,
    }
}

/// One tree of a plan as a diagram: control nodes as ellipses, leaves as boxes shaded by the
/// arm they drive, subtree references and calls as boxes of their own.
pub fn tree_diagram(tree: &PlanTree) -> Diagram {
    fn walk(node: &PlanNode, diagram: &mut Diagram, depth: usize) -> usize {
        // The plan IR is finite; a depth this large is not a plan anyone draws.
        if depth > 200 {
            return diagram.node("…", Shape::Box, "leaf");
        }
        let (at, children): (usize, Vec<&PlanNode>) = match node {
            PlanNode::Sequence(children) => (
                diagram.node("Sequence", Shape::Ellipse, "ctl"),
                children.iter().collect(),
            ),
            PlanNode::Fallback(children) => (
                diagram.node("Fallback", Shape::Ellipse, "ctl"),
                children.iter().collect(),
            ),
            PlanNode::Parallel { success, children } => (
                diagram.node(
                    format!("Parallel\nsuccess {success}/{}", children.len()),
                    Shape::Ellipse,
                    "ctl",
                ),
                children.iter().collect(),
            ),
            PlanNode::Retry { attempts, child } => (
                diagram.node(
                    match attempts {
                        Some(count) => format!("Retry\n{count} times"),
                        None => "RetryUntilSuccessful\nno limit".to_owned(),
                    },
                    Shape::Ellipse,
                    "ctl",
                ),
                vec![child.as_ref()],
            ),
            PlanNode::Timeout { msec, child } => (
                diagram.node(format!("Timeout\n{msec} ms"), Shape::Ellipse, "ctl"),
                vec![child.as_ref()],
            ),
            PlanNode::SubTree(id) => (
                diagram.node(format!("SubTree\n{id}"), Shape::Box, "sub"),
                Vec::new(),
            ),
            PlanNode::Call { tree, args } => {
                let mut label = format!("call {tree}");
                for (name, value) in args.iter().take(4) {
                    label.push_str(&format!("\n{name} = {}", value.text()));
                }
                (diagram.node(label, Shape::Box, "sub"), Vec::new())
            }
            PlanNode::Leaf { id, ports, .. } => {
                let label = match leaf_subject(ports) {
                    Some(subject) => format!("{id}\n{subject}"),
                    None => id.clone(),
                };
                (
                    diagram.node(label, Shape::Box, arm_class(ports)),
                    Vec::new(),
                )
            }
        };
        for child in children {
            let child_at = walk(child, diagram, depth + 1);
            diagram.edge(at, child_at, "", "tree");
        }
        at
    }
    let mut diagram = Diagram::default();
    walk(&tree.root, &mut diagram, 0);
    diagram
}

/// The plan and the scene graphs as Graphviz DOT: `digraph plan` (one cluster per tree, leaves
/// filled by arm) and `digraph scene` (one cluster per unit holding G_R, G_L and G_B at its
/// representative frame).
pub fn dot(
    plan: Option<&Plan>,
    coordination: &Coordination,
    scene: &SceneGraphs,
    sampled: &SampledRecording,
) -> String {
    let mut out = String::new();
    if let Some(plan) = plan {
        out.push_str(
            "digraph plan {\n  graph [rankdir=TB, fontname=\"Helvetica\"];\n  node [fontname=\"Helvetica\", fontsize=10, style=filled, fillcolor=\"#ffffff\"];\n",
        );
        for (index, tree) in plan.trees.iter().enumerate() {
            let diagram = tree_diagram(tree);
            crate::dot::cluster(
                &mut out,
                &format!("t{index}"),
                &format!("BehaviorTree {}", tree.id),
                &diagram,
                1,
            );
        }
        out.push_str("}\n");
    }
    out.push_str(
        "digraph scene {\n  graph [rankdir=TB, fontname=\"Helvetica\"];\n  node [fontname=\"Helvetica\", fontsize=10, style=filled, fillcolor=\"#ffffff\"];\n  edge [fontname=\"Helvetica\", fontsize=9];\n",
    );
    for (index, unit) in coordination.units.iter().enumerate() {
        let frame = representative_frame(unit);
        out.push_str(&format!(
            "  subgraph cluster_u{index} {{\n    label=\"unit {} {} s to {} s, {} (frame {frame})\";\n",
            index + 1,
            num(sampled.clock.time(unit.start), 2),
            num(sampled.clock.time(unit.end), 2),
            unit.mode.as_str(),
        ));
        let [right, left, both] = unit_graphs(unit, scene, sampled);
        for (name, title, diagram) in [("r", "G_R", right), ("l", "G_L", left), ("b", "G_B", both)]
        {
            crate::dot::cluster(&mut out, &format!("u{index}{name}"), title, &diagram, 2);
        }
        out.push_str("  }\n");
    }
    out.push_str("}\n");
    out
}
