//! Node–edge diagrams (behaviour trees, scene graphs) laid out by `layout-rs` and drawn as SVG.
//!
//! A [`Diagram`] is a plain list of labelled nodes and edges, each with a style class; the same
//! value is printed as Graphviz DOT by [`crate::dot`]. Layout is `layout-rs`'s layered
//! (Sugiyama) placement; drawing goes through [`Canvas`], this crate's own `RenderBackend`,
//! rather than the library's SVG writer, so that the markup is escaped, its ids are unique in a
//! page that holds many diagrams, its numbers are rounded, and its colours come from the page's
//! stylesheet.

use layout::core::base::Orientation;
use layout::core::format::{ClipHandle, RenderBackend};
use layout::core::geometry::Point;
use layout::core::style::StyleAttr;
use layout::std_shapes::shapes::{Arrow, Element, ShapeKind};
use layout::topo::layout::VisualGraph;

use crate::text::{num, xml};

/// The font size of diagram labels (px).
const FONT_PX: usize = 12;

/// The outline of a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A rectangle (objects, leaves).
    Box,
    /// An ellipse (hands, control nodes).
    Ellipse,
}

/// A node of a diagram.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramNode {
    /// Its label, one line per `\n`; untrusted text is fine (it is escaped when drawn).
    pub label: String,
    /// Its outline.
    pub shape: Shape,
    /// Its style class (a fixed identifier chosen by this crate, never from the input).
    pub class: &'static str,
}

/// An edge of a diagram, between node indices.
#[derive(Debug, Clone, PartialEq)]
pub struct DiagramEdge {
    /// Tail.
    pub from: usize,
    /// Head.
    pub to: usize,
    /// Label (may be empty).
    pub label: String,
    /// Style class.
    pub class: &'static str,
}

/// A diagram to lay out.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Diagram {
    /// Nodes.
    pub nodes: Vec<DiagramNode>,
    /// Edges; those naming a missing node are ignored.
    pub edges: Vec<DiagramEdge>,
}

impl Diagram {
    /// Adds a node and returns its index.
    pub fn node(&mut self, label: impl Into<String>, shape: Shape, class: &'static str) -> usize {
        self.nodes.push(DiagramNode {
            label: label.into(),
            shape,
            class,
        });
        self.nodes.len() - 1
    }

    /// Adds an edge.
    pub fn edge(&mut self, from: usize, to: usize, label: impl Into<String>, class: &'static str) {
        self.edges.push(DiagramEdge {
            from,
            to,
            label: label.into(),
            class,
        });
    }
}

/// The diagram as an inline `<svg>` element; `id` (letters, digits, `-`) keeps its ids unique
/// in the page.
pub fn svg(diagram: &Diagram, id: &str) -> String {
    if diagram.nodes.is_empty() {
        return "<svg class=\"diagram\" width=\"60\" height=\"24\" viewBox=\"0 0 60 24\" \
                xmlns=\"http://www.w3.org/2000/svg\"><text x=\"4\" y=\"16\" class=\"dl\">(empty)</text></svg>"
            .to_owned();
    }
    // layout-rs is a third-party library: should it ever panic on a graph, the report shows a
    // note instead of failing.
    let laid_out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut graph = VisualGraph::new(Orientation::TopToBottom);
        let handles: Vec<_> = diagram
            .nodes
            .iter()
            .map(|node| {
                let label = node.label.replace('\r', "");
                let lines = label.lines().count().max(1);
                let longest = label
                    .lines()
                    .map(|line| line.chars().count())
                    .max()
                    .unwrap_or(1)
                    .max(1);
                let font = FONT_PX as f64;
                let (pad_x, pad_y) = match node.shape {
                    Shape::Box => (14.0, 8.0),
                    Shape::Ellipse => (26.0, 14.0),
                };
                let size = Point::new(
                    longest as f64 * font * 0.62 + pad_x,
                    lines as f64 * font * 1.25 + pad_y,
                );
                let shape = match node.shape {
                    Shape::Box => ShapeKind::new_box(&label),
                    Shape::Ellipse => ShapeKind::new_circle(&label),
                };
                let mut look = StyleAttr::simple();
                look.font_size = FONT_PX;
                graph.add_node(Element::create_with_properties(
                    shape,
                    look,
                    Orientation::TopToBottom,
                    size,
                    node.class,
                ))
            })
            .collect();
        for edge in &diagram.edges {
            let (Some(&from), Some(&to)) = (handles.get(edge.from), handles.get(edge.to)) else {
                continue;
            };
            // A self-loop says nothing in these diagrams and is where layered layouts struggle.
            if edge.from == edge.to {
                continue;
            }
            let mut arrow = Arrow::simple_with_properties("", edge.class);
            arrow.look.font_size = FONT_PX;
            graph.add_edge(arrow, from, to);
        }
        let mut canvas = Canvas::new(id);
        graph.do_it(false, false, false, &mut canvas);
        canvas
    }));
    let canvas = match laid_out {
        Ok(canvas) => canvas,
        Err(_) => {
            return "<svg class=\"diagram\" width=\"160\" height=\"24\" viewBox=\"0 0 160 24\" \
                    xmlns=\"http://www.w3.org/2000/svg\"><text x=\"4\" y=\"16\" class=\"dl\">(layout failed)</text></svg>"
                .to_owned();
        }
    };
    // Edge labels go beside the middle of their edge, from the nodes' centres: labels given to
    // layout-rs would become nodes of their own and widen small diagrams.
    canvas.finish(diagram)
}

/// A `layout-rs` render backend that writes escaped, rounded SVG with page-unique ids.
struct Canvas {
    id: String,
    body: String,
    width: f64,
    height: f64,
    /// Centres of the nodes in drawing order (boxes and ellipses), for edge labels.
    centres: Vec<Point>,
}

impl Canvas {
    fn new(id: &str) -> Self {
        Canvas {
            id: id
                .chars()
                .filter(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect(),
            body: String::new(),
            width: 0.0,
            height: 0.0,
            centres: Vec::new(),
        }
    }

    fn grow(&mut self, x: f64, y: f64) {
        if x.is_finite() {
            self.width = self.width.max(x + 6.0);
        }
        if y.is_finite() {
            self.height = self.height.max(y + 6.0);
        }
    }

    fn class(properties: Option<String>) -> String {
        // Properties are the classes this crate set; keep only identifier characters anyway.
        properties
            .unwrap_or_default()
            .chars()
            .filter(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '_')
            .collect()
    }

    fn finish(mut self, diagram: &Diagram) -> String {
        // Edge labels at the midpoint of the two nodes' centres (nodes are drawn in order).
        for edge in &diagram.edges {
            if edge.label.is_empty() || edge.from == edge.to {
                continue;
            }
            let (Some(a), Some(b)) = (self.centres.get(edge.from), self.centres.get(edge.to))
            else {
                continue;
            };
            let (x, y) = ((a.x + b.x) / 2.0 + 4.0, (a.y + b.y) / 2.0);
            let width = edge.label.chars().count() as f64 * FONT_PX as f64 * 0.55;
            self.grow(x + width, y);
            self.body.push_str(&format!(
                "<text x=\"{}\" y=\"{}\" class=\"el\">{}</text>\n",
                num(x, 1),
                num(y, 1),
                xml(&edge.label)
            ));
        }
        let (w, h) = (num(self.width.ceil(), 0), num(self.height.ceil(), 0));
        format!(
            "<svg class=\"diagram\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
             xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">\n<defs><marker id=\"{id}-head\" \
             markerWidth=\"8\" markerHeight=\"6\" refX=\"8\" refY=\"3\" orient=\"auto\">\
             <polygon points=\"0 0, 8 3, 0 6\" class=\"ah\"/></marker></defs>\n{body}</svg>",
            id = self.id,
            body = self.body
        )
    }
}

impl RenderBackend for Canvas {
    fn draw_rect(
        &mut self,
        xy: Point,
        size: Point,
        _look: &StyleAttr,
        properties: Option<String>,
        _clip: Option<ClipHandle>,
    ) {
        self.grow(xy.x + size.x, xy.y + size.y);
        self.centres
            .push(Point::new(xy.x + size.x / 2.0, xy.y + size.y / 2.0));
        self.body.push_str(&format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" rx=\"3\" class=\"n {}\"/>\n",
            num(xy.x, 1),
            num(xy.y, 1),
            num(size.x, 1),
            num(size.y, 1),
            Self::class(properties)
        ));
    }

    fn draw_line(
        &mut self,
        start: Point,
        stop: Point,
        _look: &StyleAttr,
        properties: Option<String>,
    ) {
        self.grow(start.x.max(stop.x), start.y.max(stop.y));
        self.body.push_str(&format!(
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" class=\"e {}\"/>\n",
            num(start.x, 1),
            num(start.y, 1),
            num(stop.x, 1),
            num(stop.y, 1),
            Self::class(properties)
        ));
    }

    fn draw_circle(
        &mut self,
        xy: Point,
        size: Point,
        _look: &StyleAttr,
        properties: Option<String>,
    ) {
        self.grow(xy.x + size.x / 2.0, xy.y + size.y / 2.0);
        self.centres.push(xy);
        self.body.push_str(&format!(
            "<ellipse cx=\"{}\" cy=\"{}\" rx=\"{}\" ry=\"{}\" class=\"n {}\"/>\n",
            num(xy.x, 1),
            num(xy.y, 1),
            num(size.x / 2.0, 1),
            num(size.y / 2.0, 1),
            Self::class(properties)
        ));
    }

    fn draw_text(&mut self, xy: Point, text: &str, _look: &StyleAttr) {
        let lines: Vec<&str> = text.lines().collect();
        if lines.is_empty() {
            return;
        }
        let step = FONT_PX as f64 * 1.2;
        let first = xy.y - step * (lines.len() - 1) as f64 / 2.0;
        self.body.push_str("<text class=\"dl\">");
        for (index, line) in lines.iter().enumerate() {
            self.body.push_str(&format!(
                "<tspan x=\"{}\" y=\"{}\">{}</tspan>",
                num(xy.x, 1),
                num(first + step * index as f64, 1),
                xml(line)
            ));
        }
        self.body.push_str("</text>\n");
    }

    fn draw_arrow(
        &mut self,
        path: &[(Point, Point)],
        dashed: bool,
        head: (bool, bool),
        _look: &StyleAttr,
        properties: Option<String>,
        _text: &str,
    ) {
        let [first, second, rest @ ..] = path else {
            return;
        };
        for (a, b) in path {
            self.grow(a.x.max(b.x), a.y.max(b.y));
        }
        let p = |point: &Point| format!("{} {}", num(point.x, 1), num(point.y, 1));
        let mut d = format!(
            "M {} C {}, {}, {}",
            p(&first.0),
            p(&first.1),
            p(&second.0),
            p(&second.1)
        );
        for (a, b) in rest {
            d.push_str(&format!(" S {}, {}", p(a), p(b)));
        }
        let marker = if head.1 {
            format!(" marker-end=\"url(#{}-head)\"", self.id)
        } else {
            String::new()
        };
        self.body.push_str(&format!(
            "<path d=\"{d}\" class=\"e {}{}\"{marker}/>\n",
            Self::class(properties),
            if dashed { " dashed" } else { "" }
        ));
    }

    fn create_clip(&mut self, _xy: Point, _size: Point, _rounded_px: usize) -> ClipHandle {
        0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_tree_is_laid_out_and_escaped() {
        let mut diagram = Diagram::default();
        let root = diagram.node("Sequence", Shape::Ellipse, "ctl");
        let a = diagram.node("Grasp\n<pan>", Shape::Box, "arm_x");
        let b = diagram.node("Release", Shape::Box, "arm_y");
        diagram.edge(root, a, "", "tree");
        diagram.edge(root, b, "", "tree");
        let svg = svg(&diagram, "t1");
        assert!(svg.contains("&lt;pan&gt;"), "{svg}");
        assert!(svg.contains("t1-head"));
        assert_eq!(svg, super::svg(&diagram, "t1"), "deterministic");
        assert_eq!(svg.matches("<rect").count(), 2);
        assert_eq!(svg.matches("<ellipse").count(), 1);
    }

    #[test]
    fn empty_and_single_node_diagrams_draw() {
        assert!(svg(&Diagram::default(), "e").contains("(empty)"));
        let mut diagram = Diagram::default();
        diagram.node("right hand", Shape::Ellipse, "hand");
        diagram.edge(0, 0, "loop", "ho");
        diagram.edge(0, 7, "missing", "ho");
        assert!(svg(&diagram, "s").contains("right hand"));
    }
}
