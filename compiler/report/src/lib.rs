//! The demonstration report: what Duet saw in a recording and what it made of it, as one
//! self-contained HTML file, and the plan and scene graphs as Graphviz DOT.
//!
//! [`html`] takes the IR values of one compile (the sampled recording, its scene graphs, the
//! Interaction Units, the plan), the parameters in force, the warnings, and optionally the
//! ground truth and the plan's DSL text, and returns the page: the segmentation timeline, the
//! evidence over time (hand–object mutual information and distance, object–object distance
//! and its entropy, each with the detected interactions shaded), the scene graphs of every
//! unit, the behaviour tree, the parameters and the warnings. [`dot`] returns the DOT text of
//! `duet compile --emit dot`.
//!
//! Architecture invariant: no IO here (this crate's `clippy.toml` forbids it); the CLI reads
//! and writes. The page loads nothing (its Content-Security-Policy forbids every fetch), runs no
//! script, and is XHTML-compatible markup, so an XML parser checks it. Names from recordings
//! are escaped everywhere; numbers have fixed decimals; iteration follows the IR's order, so
//! the same input gives the same bytes.

mod diagram;
mod dot;
mod graphs;
mod plot;
mod series;
mod text;
mod timeline;

use duet_ir::{
    Action, Coordination, Diagnostic, EntityId, InteractionKind, Mode, Node, Plan, Role,
    SampledRecording, SceneGraphs, Side, Truth,
};
use duet_passes::{AnalysisParams, PlanParams};

pub use graphs::dot;
pub use text::{dot as escape_dot, xml as escape_xml};

use plot::{Chart, Line, Shade, Threshold};
use text::{num, xml};
use timeline::{Band, BandKind, Marker, Row, Segment};

/// One row of the report's parameter table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterRow {
    /// The stage it tunes (`analysis`, `coordination`, `runtime`).
    pub stage: &'static str,
    /// Its name, as the manifest spells it.
    pub name: &'static str,
    /// The value in force.
    pub value: Option<f64>,
    /// Its default.
    pub default: Option<f64>,
}

/// Everything a report shows.
#[derive(Debug, Clone, Copy)]
pub struct Report<'a> {
    /// The recording's name as the user gave it.
    pub source: &'a str,
    /// The recording on its clock (its warnings and conditioning report are shown).
    pub sampled: &'a SampledRecording,
    /// The scene graphs and their evidence series.
    pub scene: &'a SceneGraphs,
    /// The Interaction Units and primitives.
    pub coordination: &'a Coordination,
    /// The plan, when one was made.
    pub plan: Option<&'a Plan>,
    /// Why there is no plan, or what is wrong with it.
    pub plan_note: Option<&'a str>,
    /// The analysis parameters in force.
    pub analysis: &'a AnalysisParams,
    /// The coordination and pattern parameters in force.
    pub plan_params: &'a PlanParams,
    /// Every parameter of the passes after conditioning and of the runtime, from the
    /// driver's registry, with its value in force (conditioning's come from `sampled`).
    pub parameters: &'a [ParameterRow],
    /// The ground truth, when a truth file is beside the recording.
    pub truth: Option<&'a Truth>,
    /// Warnings of the passes (the recording's own come from `sampled`).
    pub warnings: &'a [Diagnostic],
    /// The plan in the task DSL, when the DSL printer made it.
    pub dsl: Option<&'a str>,
}

/// The object colours (Tableau 10), by entity index.
const PALETTE: [&str; 10] = [
    "#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f", "#edc948", "#b07aa1", "#ff9da7",
    "#9c755f", "#bab0ac",
];

/// The section ids, in page order (the tests check each is present and non-empty).
pub const SECTIONS: [&str; 9] = [
    "timeline",
    "mutual-information",
    "distance",
    "object-object",
    "scene-graphs",
    "behaviour-tree",
    "dsl",
    "parameters",
    "warnings",
];

/// At most this many units get their scene graphs drawn.
const MAX_UNIT_DIAGRAMS: usize = 80;

const STYLE: &str = include_str!("report.css");

fn colour(id: EntityId) -> &'static str {
    PALETTE[id.index() % PALETTE.len()]
}

struct Page<'a> {
    report: Report<'a>,
    duration: f64,
}

impl Page<'_> {
    fn name(&self, node: Node) -> String {
        self.report.scene.node_name(node, self.report.sampled)
    }

    fn entity(&self, id: EntityId) -> String {
        self.report.sampled.entity_name(id).to_owned()
    }

    fn time(&self, frame: usize) -> f64 {
        self.report.sampled.clock.time(frame)
    }

    fn header(&self, out: &mut String) {
        let sampled = self.report.sampled;
        let coordination = self.report.coordination;
        out.push_str(&format!(
            "<header><h1>Duet report: {}</h1>\n<p class=\"summary\">{} frames at {} Hz ({} s), {} entities; {} interactions; {} units",
            xml(self.report.source),
            sampled.clock.frames,
            num(sampled.clock.rate_hz, 2),
            num(sampled.duration_s(), 2),
            sampled.entities.len(),
            self.report.scene.interactions.len(),
            coordination.units.len(),
        ));
        let counts: Vec<String> = coordination
            .units_per_mode()
            .into_iter()
            .map(|(mode, count)| format!("{count} {}", mode.as_str()))
            .collect();
        if !counts.is_empty() {
            out.push_str(&format!(" ({})", xml(&counts.join(", "))));
        }
        out.push_str(&format!(
            "; {} primitives; {}.</p>\n<p class=\"entities\">",
            coordination.primitives.len(),
            if self.report.plan.is_some() {
                "a plan"
            } else {
                "no plan"
            }
        ));
        for (index, entity) in sampled.entities.iter().enumerate() {
            let role = match entity.role {
                Role::RightHand => "right hand",
                Role::LeftHand => "left hand",
                Role::Object => "object",
            };
            let swatch = if entity.role == Role::Object {
                format!(
                    "<span class=\"swatch\" style=\"background:{}\"></span>",
                    colour(EntityId(index as u32))
                )
            } else {
                String::new()
            };
            out.push_str(&format!(
                "<span class=\"entity\">{swatch}{} <small>({role})</small></span> ",
                xml(&entity.name)
            ));
        }
        out.push_str("</p>\n<nav>");
        for (id, title) in SECTIONS.iter().zip(TITLES) {
            out.push_str(&format!("<a href=\"#{id}\">{title}</a> "));
        }
        out.push_str("</nav></header>\n");
    }

    fn timeline(&self, out: &mut String) {
        let coordination = self.report.coordination;
        let scene = self.report.scene;
        let mut rows = Vec::new();
        let unit_title = |index: usize, unit: &duet_ir::InteractionUnit| {
            let mut title = format!(
                "unit {}: {} s to {} s, {}",
                index + 1,
                num(self.time(unit.start), 2),
                num(self.time(unit.end), 2),
                unit.mode.as_str()
            );
            for (word, node) in [
                ("right", unit.right),
                ("left", unit.left),
                ("dominant", unit.dominant),
                ("reference", unit.reference),
            ] {
                if let Some(node) = node {
                    title.push_str(&format!("; {word}: {}", self.name(node)));
                }
            }
            title
        };
        rows.push(Row {
            name: "mode".into(),
            segments: coordination
                .units
                .iter()
                .enumerate()
                .map(|(index, unit)| Segment {
                    start_s: self.time(unit.start),
                    end_s: self.time(unit.end),
                    mode: unit.mode,
                    label: unit.mode.as_str().replace('_', " "),
                    title: unit_title(index, unit),
                })
                .collect(),
            markers: Vec::new(),
            group_start: false,
            bands: Vec::new(),
        });
        for side in Side::BOTH {
            let mut markers = Vec::new();
            for primitive in coordination
                .primitives
                .iter()
                .filter(|primitive| primitive.hand == side)
            {
                let marker = match primitive.action {
                    Action::Grasp => Marker::Grasp,
                    Action::Release => Marker::Release,
                    Action::Place => Marker::Place,
                    Action::Move | Action::KeepGrasp | Action::MotionPattern(_) => continue,
                };
                markers.push((
                    self.time(primitive.frame),
                    marker,
                    format!(
                        "{} {} at {} s{}",
                        marker.as_str(),
                        self.name(primitive.object),
                        num(self.time(primitive.frame), 2),
                        primitive
                            .arm
                            .map_or(String::new(), |arm| format!(" ({})", arm.as_str()))
                    ),
                ));
            }
            for interaction in &scene.interactions {
                if let InteractionKind::ObjectObject {
                    hand,
                    object,
                    background,
                } = interaction.kind
                    && hand == side
                {
                    markers.push((
                        self.time(interaction.start),
                        Marker::Place,
                        format!(
                            "place: {} rests on {} from {} s",
                            self.name(object),
                            self.entity(background),
                            num(self.time(interaction.start), 2)
                        ),
                    ));
                }
            }
            rows.push(Row {
                name: format!("{} hand", side.as_str()),
                segments: coordination
                    .units
                    .iter()
                    .enumerate()
                    .filter_map(|(index, unit)| {
                        let held = match side {
                            Side::Right => unit.right,
                            Side::Left => unit.left,
                        }?;
                        Some(Segment {
                            start_s: self.time(unit.start),
                            end_s: self.time(unit.end),
                            mode: unit.mode,
                            label: self.name(held),
                            title: unit_title(index, unit),
                        })
                    })
                    .collect(),
                markers,
                group_start: false,
                bands: Vec::new(),
            });
        }
        // Each object's stretches in the air, and in red the parts no hand holds: at every
        // frame an object is supported, held or falling.
        for &object in &scene
            .airborne
            .iter()
            .map(|airborne| airborne.object)
            .collect::<std::collections::BTreeSet<_>>()
        {
            let mut bands = Vec::new();
            for airborne in scene.airborne.iter().filter(|a| a.object == object) {
                bands.push(Band {
                    start_s: self.time(airborne.start),
                    end_s: self.time(airborne.end),
                    kind: BandKind::Airborne,
                    title: format!(
                        "{} in the air {} s to {} s",
                        self.entity(object),
                        num(self.time(airborne.start), 2),
                        num(self.time(airborne.end), 2)
                    ),
                });
                for &(start, end) in &airborne.unheld {
                    bands.push(Band {
                        start_s: self.time(start),
                        end_s: self.time(end),
                        kind: BandKind::Unheld,
                        title: format!(
                            "{} in the air {} s to {} s and no hand holds it",
                            self.entity(object),
                            num(self.time(start), 2),
                            num(self.time(end), 2)
                        ),
                    });
                }
            }
            rows.push(Row {
                name: format!("{} in the air", self.entity(object)),
                segments: Vec::new(),
                markers: Vec::new(),
                group_start: false,
                bands,
            });
        }
        if let Some(truth) = self.report.truth {
            rows.push(Row {
                name: "truth: mode".into(),
                segments: truth
                    .units
                    .iter()
                    .map(|unit| Segment {
                        start_s: unit.start,
                        end_s: unit.end,
                        mode: unit.mode,
                        label: unit.mode.as_str().replace('_', " "),
                        title: format!(
                            "truth: {} s to {} s, {}",
                            num(unit.start, 2),
                            num(unit.end, 2),
                            unit.mode.as_str()
                        ),
                    })
                    .collect(),
                markers: Vec::new(),
                group_start: true,
                bands: Vec::new(),
            });
            for side in Side::BOTH {
                let markers = truth
                    .events
                    .iter()
                    .filter(|event| event.hand == Some(side))
                    .filter_map(|event| {
                        let marker = match event.kind.as_str() {
                            "grasp" => Marker::Grasp,
                            "release" => Marker::Release,
                            "place" => Marker::Place,
                            _ => return None,
                        };
                        let on = event
                            .on
                            .as_ref()
                            .map_or(String::new(), |on| format!(" on {on}"));
                        Some((
                            event.time,
                            marker,
                            format!(
                                "truth: {} {}{on} at {} s",
                                marker.as_str(),
                                event.object,
                                num(event.time, 2)
                            ),
                        ))
                    })
                    .collect();
                rows.push(Row {
                    name: format!("truth: {} hand", side.as_str()),
                    segments: truth
                        .units
                        .iter()
                        .filter_map(|unit| {
                            let held = match side {
                                Side::Right => unit.right.as_ref(),
                                Side::Left => unit.left.as_ref(),
                            }?;
                            Some(Segment {
                                start_s: unit.start,
                                end_s: unit.end,
                                mode: unit.mode,
                                label: held.clone(),
                                title: format!(
                                    "truth: {} s to {} s, {}: {held}",
                                    num(unit.start, 2),
                                    num(unit.end, 2),
                                    unit.mode.as_str()
                                ),
                            })
                        })
                        .collect(),
                    markers,
                    group_start: false,
                    bands: Vec::new(),
                });
            }
        }
        let boundaries: Vec<f64> = coordination
            .units
            .iter()
            .skip(1)
            .map(|unit| self.time(unit.start))
            .collect();
        out.push_str("<p class=\"legend\">");
        for mode in Mode::ALL {
            out.push_str(&format!(
                "<span class=\"key {}\"></span>{} ",
                timeline::mode_class(mode),
                mode.as_str().replace('_', " ")
            ));
        }
        out.push_str(
            "· ▼ grasp ▲ release ◆ place (an object comes to rest on another) · thin lines: unit boundaries · <span class=\"key band-air\"></span>an object in the air <span class=\"key band-unheld\"></span>in the air and no hand holds it",
        );
        if self.report.truth.is_some() {
            out.push_str(" · the lower bars are the ground truth");
        }
        out.push_str("</p>\n");
        out.push_str(&timeline::svg(&rows, &boundaries, self.duration));
        out.push_str("\n<table class=\"units\"><thead><tr><th>#</th><th>from (s)</th><th>to (s)</th><th>mode</th><th>right hand</th><th>left hand</th><th>dominant</th><th>reference</th></tr></thead><tbody>\n");
        for (index, unit) in coordination.units.iter().enumerate() {
            let cell =
                |node: Option<Node>| node.map_or(String::new(), |node| xml(&self.name(node)));
            out.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td><span class=\"key {}\"></span>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                index + 1,
                num(self.time(unit.start), 2),
                num(self.time(unit.end), 2),
                timeline::mode_class(unit.mode),
                unit.mode.as_str(),
                cell(unit.right),
                cell(unit.left),
                cell(unit.dominant),
                cell(unit.reference)
            ));
        }
        out.push_str("</tbody></table>\n");
    }

    /// The objects a hand manipulates at some time (members of its unities too), in entity
    /// order.
    fn touched(&self, side: Side) -> Vec<EntityId> {
        let mut objects: Vec<EntityId> = self
            .report
            .scene
            .interactions
            .iter()
            .filter_map(|interaction| match interaction.kind {
                InteractionKind::HandObject { hand, object } if hand == side => {
                    Some(series::members(object, self.report.scene))
                }
                InteractionKind::HandObject { .. } | InteractionKind::ObjectObject { .. } => None,
            })
            .flatten()
            .collect();
        objects.sort();
        objects.dedup();
        objects
    }

    fn hand_object_shades(&self, side: Side) -> Vec<Shade> {
        self.report
            .scene
            .interactions
            .iter()
            .filter_map(|interaction| match interaction.kind {
                InteractionKind::HandObject { hand, object } if hand == side => {
                    let first = series::members(object, self.report.scene)
                        .first()
                        .copied()
                        .unwrap_or(EntityId(0));
                    Some(Shade {
                        start_s: self.time(interaction.start),
                        end_s: self.time(interaction.end),
                        colour: colour(first),
                        title: format!(
                            "{} hand manipulates {} from {} s to {} s{}",
                            side.as_str(),
                            self.name(object),
                            num(self.time(interaction.start), 2),
                            num(self.time(interaction.end), 2),
                            interaction.mi_bits.map_or(String::new(), |mi| format!(
                                ", peak MI {} bits",
                                num(mi, 2)
                            ))
                        ),
                    })
                }
                InteractionKind::HandObject { .. } | InteractionKind::ObjectObject { .. } => None,
            })
            .collect()
    }

    fn hand_charts(&self, out: &mut String, distance: bool) {
        let scene = self.report.scene;
        let params = self.report.analysis;
        for side in Side::BOTH {
            let touched = self.touched(side);
            let lines: Vec<Line> = scene
                .series
                .iter()
                .filter(|pair| pair.hand == side && touched.contains(&pair.object))
                .map(|pair| Line {
                    label: self.entity(pair.object),
                    colour: colour(pair.object),
                    values: if distance {
                        &pair.distance_m
                    } else {
                        &pair.mi_bits
                    },
                })
                .collect();
            let (y_label, threshold, y_range) = if distance {
                let d_ho = params.hand_object_distance_m;
                let high = lines
                    .iter()
                    .flat_map(|line| line.values.iter())
                    .filter(|v| v.is_finite())
                    .fold(0.0f64, |high, v| high.max(f64::from(*v)));
                (
                    "distance (m)",
                    Threshold {
                        value: d_ho,
                        label: format!("d_ho = {} m", num(d_ho, 2)),
                    },
                    Some((0.0, high.min(3.0 * d_ho).max(1.2 * d_ho))),
                )
            } else {
                (
                    "MI (bits)",
                    Threshold {
                        value: params.mi_threshold_bits,
                        label: format!("MI threshold {} bits", num(params.mi_threshold_bits, 2)),
                    },
                    None,
                )
            };
            out.push_str(&format!(
                "<h3>{} hand{}</h3>\n",
                side.as_str(),
                scene
                    .hand(side)
                    .map_or(" (not in the recording)".to_owned(), |id| format!(
                        " ({})",
                        xml(&self.entity(id))
                    ))
            ));
            let chart = Chart {
                height: 230.0,
                y_label,
                rate_hz: self.report.sampled.clock.rate_hz,
                duration_s: self.duration,
                lines,
                shades: self.hand_object_shades(side),
                thresholds: vec![threshold],
                y_range,
            };
            out.push_str(&chart.svg());
            out.push('\n');
        }
    }

    fn object_object(&self, out: &mut String) {
        let (sampled, scene, params) =
            (self.report.sampled, self.report.scene, self.report.analysis);
        let pairs = series::object_pairs(sampled, scene, params);
        // Pairs get colours of their own: two pairs may share an object.
        let pair_colour = |index: usize| PALETTE[(index + 3) % PALETTE.len()];
        let shade_colour = |object: Node, background: EntityId| {
            let first = series::members(object, scene).first().copied();
            pairs
                .iter()
                .position(|pair| Some(pair.object) == first && pair.background == background)
                .map_or("#999999", pair_colour)
        };
        let shades: Vec<Shade> = scene
            .interactions
            .iter()
            .filter_map(|interaction| match interaction.kind {
                InteractionKind::ObjectObject {
                    object, background, ..
                } => Some(Shade {
                    start_s: self.time(interaction.start),
                    end_s: self.time(interaction.end),
                    colour: shade_colour(object, background),
                    title: format!(
                        "{} rests on {} from {} s to {} s",
                        self.name(object),
                        self.entity(background),
                        num(self.time(interaction.start), 2),
                        num(self.time(interaction.end), 2)
                    ),
                }),
                InteractionKind::HandObject { .. } => None,
            })
            .collect();
        let label = |pair: &series::ObjectPair| {
            format!(
                "{} – {}",
                self.entity(pair.object),
                self.entity(pair.background)
            )
        };
        let d_oo = params.object_object_distance_m;
        let distance = Chart {
            height: 230.0,
            y_label: "distance (m)",
            rate_hz: sampled.clock.rate_hz,
            duration_s: self.duration,
            lines: pairs
                .iter()
                .enumerate()
                .map(|(index, pair)| Line {
                    label: label(pair),
                    colour: pair_colour(index),
                    values: &pair.distance_m,
                })
                .collect(),
            shades: shades.clone(),
            thresholds: vec![Threshold {
                value: d_oo,
                label: format!("d_oo = {} m", num(d_oo, 2)),
            }],
            y_range: Some((0.0, 2.5 * d_oo)),
        };
        let base = series::entropy_bits(params.rest_distance_std_m);
        let entropy = Chart {
            height: 230.0,
            y_label: "entropy (bits)",
            rate_hz: sampled.clock.rate_hz,
            duration_s: self.duration,
            lines: pairs
                .iter()
                .enumerate()
                .map(|(index, pair)| Line {
                    label: format!(
                        "{} (steady below {} mm)",
                        label(pair),
                        num(pair.steady_std_m * 1000.0, 1)
                    ),
                    colour: pair_colour(index),
                    values: &pair.entropy_bits,
                })
                .collect(),
            shades,
            thresholds: vec![Threshold {
                value: base,
                label: format!(
                    "σ = rest_distance_std_m = {} mm",
                    num(params.rest_distance_std_m * 1000.0, 1)
                ),
            }],
            y_range: None,
        };
        out.push_str(&format!(
            "<p class=\"note\">Each manipulated object against every object it comes within d_oo of, from the outlier-free positions the analysis reads. Entropy is that of the distance's scatter σ about its straight-line fit over the next rest_window_s = {} s, h = log2(σ·√(2πe)) bits; the rest test also requires the fit's drift to be small, the support to stay still and the object to be on or in it, not beside it. Shaded: the rests found.</p>\n<h3>Object–object distance</h3>\n{}\n<h3>Entropy of the distance</h3>\n{}\n",
            num(params.rest_window_s, 2),
            distance.svg(),
            entropy.svg()
        ));
    }

    fn scene_graphs(&self, out: &mut String) {
        let (sampled, scene) = (self.report.sampled, self.report.scene);
        out.push_str("<p class=\"note\">Each unit's graphs at its middle frame. Solid edge: the hand moves the object; dashed: it holds it still; dotted: the object rests on another. Edge labels give the peak mutual information of the interaction.</p>\n");
        if self.report.coordination.units.is_empty() {
            out.push_str("<p>The recording has no units.</p>\n");
        }
        for (index, unit) in self
            .report
            .coordination
            .units
            .iter()
            .enumerate()
            .take(MAX_UNIT_DIAGRAMS)
        {
            let frame = graphs::representative_frame(unit);
            out.push_str(&format!(
                "<div class=\"unit\"><h3><span class=\"key {}\"></span>unit {}: {} s to {} s, {} (frame {frame}, {} s)</h3>\n<div class=\"graphs\">",
                timeline::mode_class(unit.mode),
                index + 1,
                num(self.time(unit.start), 2),
                num(self.time(unit.end), 2),
                unit.mode.as_str(),
                num(self.time(frame), 2),
            ));
            let diagrams = graphs::unit_graphs(unit, scene, sampled);
            for (name, diagram) in ["G_R", "G_L", "G_B"].iter().zip(diagrams.iter()) {
                out.push_str(&format!(
                    "<figure>{}<figcaption>{name}</figcaption></figure>",
                    diagram::svg(diagram, &format!("g{index}-{name}"))
                ));
            }
            out.push_str("</div></div>\n");
        }
        let count = self.report.coordination.units.len();
        if count > MAX_UNIT_DIAGRAMS {
            out.push_str(&format!(
                "<p class=\"note\">The graphs of the other {} units are in <code>duet compile --emit dot</code>.</p>\n",
                count - MAX_UNIT_DIAGRAMS
            ));
        }
    }

    fn tree(&self, out: &mut String) {
        if let Some(note) = self.report.plan_note {
            out.push_str(&format!("<p class=\"warning\">{}</p>\n", xml(note)));
        }
        let Some(plan) = self.report.plan else {
            out.push_str("<p>No behaviour tree was made from this recording.</p>\n");
            return;
        };
        out.push_str("<p class=\"legend\"><span class=\"key arm_x\"></span>arm_x <span class=\"key arm_y\"></span>arm_y <span class=\"key ctl\"></span>control node <span class=\"key sub\"></span>subtree</p>\n");
        for (index, tree) in plan.trees.iter().enumerate() {
            out.push_str(&format!("<h3>{}</h3>\n", xml(&tree.id)));
            let size = graphs::tree_size(&tree.root);
            if size > graphs::MAX_TREE_NODES {
                out.push_str(&format!(
                    "<p class=\"note\">{size} nodes: too many to draw here; see <code>duet compile --emit dot</code>.</p>\n"
                ));
                continue;
            }
            out.push_str(&format!(
                "<div class=\"scroll\">{}</div>\n",
                diagram::svg(&graphs::tree_diagram(tree), &format!("t{index}"))
            ));
        }
    }

    fn dsl(&self, out: &mut String) {
        match self.report.dsl {
            Some(text) if !text.trim().is_empty() => {
                out.push_str(&format!("<pre class=\"dsl\">{}</pre>\n", text::xml_block(text)));
            }
            Some(_) | None => out.push_str(
                "<p>The plan's DSL text was not given to the report (see <code>duet compile --emit bt</code> for the plan itself).</p>\n",
            ),
        }
    }

    fn parameters(&self, out: &mut String) {
        let sampled = self.report.sampled;
        let conditioning = &sampled.report;
        out.push_str("<table class=\"params\"><thead><tr><th>pass</th><th>parameter</th><th>value</th><th></th></tr></thead><tbody>\n");
        let rows: [(&str, String, &str); 3] = [
            (
                "rate",
                num(sampled.clock.rate_hz, 3),
                conditioning.rate_origin.as_str(),
            ),
            ("max_gap_s", num(conditioning.max_gap_s, 3), ""),
            (
                "max_speed_m_per_s",
                num(conditioning.max_speed_m_per_s, 3),
                "",
            ),
        ];
        for (name, value, note) in rows {
            out.push_str(&format!(
                "<tr><td>conditioning</td><td>{name}</td><td>{value}</td><td>{}</td></tr>\n",
                xml(note)
            ));
        }
        for row in self.report.parameters {
            out.push_str(&format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                row.stage,
                xml(row.name),
                row.value
                    .map_or_else(|| "not set".to_owned(), |value| num(value, 4)),
                if row.value == row.default {
                    "default"
                } else {
                    "set by the manifest"
                }
            ));
        }
        out.push_str("</tbody></table>\n");
    }

    fn warnings(&self, out: &mut String) {
        let sampled = self.report.sampled;
        let all: Vec<&Diagnostic> = sampled
            .warnings
            .iter()
            .chain(self.report.warnings)
            .collect();
        if all.is_empty() {
            out.push_str("<p>No warnings from reading, conditioning or planning.</p>\n");
        } else {
            out.push_str(&format!(
                "<p>{} warning{}:</p>\n<ul class=\"warnings\">\n",
                all.len(),
                if all.len() == 1 { "" } else { "s" }
            ));
            for warning in all {
                out.push_str(&format!("<li>{}</li>\n", xml(&warning.message)));
            }
            out.push_str("</ul>\n");
        }
        out.push_str("<h3>Conditioning</h3>\n<table class=\"params\"><thead><tr><th>entity</th><th>coverage</th><th>dropped jumps</th><th>gaps left open</th><th>interpolated frames</th></tr></thead><tbody>\n");
        for (index, entity) in sampled.entities.iter().enumerate() {
            let report = sampled.report.entities.get(index);
            let coverage = sampled.tracks.get(index).map_or(0.0, |t| t.coverage());
            out.push_str(&format!(
                "<tr><td>{}</td><td>{} %</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                xml(&entity.name),
                num(coverage * 100.0, 1),
                report.map_or(0, |r| r.dropped_jumps),
                report.map_or(0, |r| r.gaps.len()),
                report.map_or(0, |r| r.interpolated_frames)
            ));
        }
        out.push_str("</tbody></table>\n");
    }
}

/// Section titles, parallel to [`SECTIONS`].
const TITLES: [&str; 9] = [
    "Segmentation",
    "Mutual information",
    "Hand–object distance",
    "Object–object rest",
    "Scene graphs",
    "Behaviour tree",
    "DSL",
    "Parameters",
    "Warnings",
];

/// The report as one self-contained, XHTML-compatible HTML page.
pub fn html(report: &Report) -> String {
    let sampled = report.sampled;
    let mut duration = sampled.clock.frames as f64 / sampled.clock.rate_hz;
    if let Some(truth) = report.truth {
        for unit in &truth.units {
            if unit.end.is_finite() && unit.end < 1e7 {
                duration = duration.max(unit.end);
            }
        }
    }
    if !(duration.is_finite() && duration > 0.0) {
        duration = 1.0;
    }
    let page = Page {
        report: *report,
        duration,
    };
    let mut out = String::with_capacity(256 * 1024);
    out.push_str("<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; style-src 'unsafe-inline'; img-src data:\"/>\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n");
    out.push_str(&format!(
        "<title>Duet report: {}</title>\n<style>\n{STYLE}</style>\n</head>\n<body>\n",
        xml(report.source)
    ));
    page.header(&mut out);
    for (id, title) in SECTIONS.iter().zip(TITLES) {
        out.push_str(&format!("<section id=\"{id}\">\n<h2>{title}</h2>\n"));
        match *id {
            "timeline" => page.timeline(&mut out),
            "mutual-information" => {
                out.push_str(&format!(
                    "<p class=\"note\">Mutual information between each hand's and each object's positions over a {} s window (additive model), for the objects the hand manipulates at some time. Shaded: the hand–object interactions found.</p>\n",
                    num(report.analysis.window_s, 2)
                ));
                page.hand_charts(&mut out, false);
            }
            "distance" => {
                out.push_str("<p class=\"note\">Distance between the centres of each hand and the objects it manipulates at some time; beyond d_ho no interaction is considered. Shaded: the hand–object interactions found.</p>\n");
                page.hand_charts(&mut out, true);
            }
            "object-object" => page.object_object(&mut out),
            "scene-graphs" => page.scene_graphs(&mut out),
            "behaviour-tree" => page.tree(&mut out),
            "dsl" => page.dsl(&mut out),
            "parameters" => page.parameters(&mut out),
            _ => page.warnings(&mut out),
        }
        out.push_str("</section>\n");
    }
    out.push_str("<footer>Made by <code>duet report</code>.</footer>\n</body>\n</html>\n");
    out
}
