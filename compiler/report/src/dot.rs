//! Graphviz DOT of a [`Diagram`]: one `subgraph cluster_…` with generated node ids, so names
//! from recordings appear only inside escaped labels.

use crate::diagram::{Diagram, Shape};
use crate::text::dot as escape;

/// The fill colour of a style class in DOT (the report's stylesheet uses the same).
fn fill(class: &str) -> &'static str {
    match class {
        "arm_x" => "#f4b6b7",
        "arm_y" => "#b9dcd9",
        "ctl" => "#e8e8e8",
        "sub" => "#fff3c4",
        "hand-r" => "#f4b6b7",
        "hand-l" => "#b9dcd9",
        "unity" => "#e3d3f0",
        _ => "#ffffff",
    }
}

fn style(class: &str) -> &'static str {
    match class {
        "holds" => "dashed",
        "rests" => "dotted",
        _ => "solid",
    }
}

/// Appends `diagram` as a cluster named `cluster_{id}` labelled `title`, indented `depth`
/// levels.
pub fn cluster(out: &mut String, id: &str, title: &str, diagram: &Diagram, depth: usize) {
    let pad = "  ".repeat(depth);
    out.push_str(&format!(
        "{pad}subgraph cluster_{id} {{\n{pad}  label=\"{}\";\n",
        escape(title)
    ));
    for (index, node) in diagram.nodes.iter().enumerate() {
        let shape = match node.shape {
            Shape::Box => "box",
            Shape::Ellipse => "ellipse",
        };
        // Each line of a label is escaped on its own and joined by DOT's centred line break.
        let label = node
            .label
            .split('\n')
            .map(escape)
            .collect::<Vec<_>>()
            .join("\\n");
        out.push_str(&format!(
            "{pad}  {id}_{index} [label=\"{label}\", shape={shape}, fillcolor=\"{}\"];\n",
            fill(node.class)
        ));
    }
    for edge in &diagram.edges {
        if edge.from >= diagram.nodes.len() || edge.to >= diagram.nodes.len() {
            continue;
        }
        let label = if edge.label.is_empty() {
            String::new()
        } else {
            format!("label=\"{}\", ", escape(&edge.label))
        };
        out.push_str(&format!(
            "{pad}  {id}_{} -> {id}_{} [{label}style={}];\n",
            edge.from,
            edge.to,
            style(edge.class)
        ));
    }
    out.push_str(&format!("{pad}}}\n"));
}
