//! The segmentation timeline (the paper's segmentation bars): rows of segments coloured by
//! coordination mode, with unit boundaries and grasp, release and place markers, as SVG.

use duet_ir::Mode;

use crate::plot::{WIDTH, tick_step, time_ticks};
use crate::text::{num, truncate, xml};

const LEFT: f64 = 150.0;
const RIGHT: f64 = 20.0;
const ROW: f64 = 26.0;
const GAP: f64 = 8.0;

/// The CSS class of a mode's colour.
pub fn mode_class(mode: Mode) -> &'static str {
    match mode {
        Mode::Idle => "m-idle",
        Mode::OneArm => "m-one_arm",
        Mode::Uncoordinated => "m-uncoordinated",
        Mode::Synchronous => "m-synchronous",
        Mode::Sequential => "m-sequential",
    }
}

/// A marked instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Marker {
    /// A hand closes on an object (▼).
    Grasp,
    /// A hand lets go (▲).
    Release,
    /// An object comes to rest on another (◆).
    Place,
}

impl Marker {
    fn class(self) -> &'static str {
        match self {
            Marker::Grasp => "mk-grasp",
            Marker::Release => "mk-release",
            Marker::Place => "mk-place",
        }
    }

    /// The word used in tooltips and the legend.
    pub fn as_str(self) -> &'static str {
        match self {
            Marker::Grasp => "grasp",
            Marker::Release => "release",
            Marker::Place => "place",
        }
    }
}

/// A coloured stretch of a row.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// Its mode (the colour).
    pub mode: Mode,
    /// Text inside the bar when it fits (untrusted).
    pub label: String,
    /// Tooltip (untrusted).
    pub title: String,
}

/// One bar.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Row {
    /// The row's name, left of the bar.
    pub name: String,
    /// Segments.
    pub segments: Vec<Segment>,
    /// Marked instants (s) with their tooltips.
    pub markers: Vec<(f64, Marker, String)>,
    /// Extra space above this row (starts a group, e.g. the truth).
    pub group_start: bool,
    /// Shaded stretches (an object in the air, and the parts no hand holds), drawn under the
    /// segments.
    pub bands: Vec<Band>,
}

/// A shaded stretch of a row.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// What it shows.
    pub kind: BandKind,
    /// Tooltip (untrusted).
    pub title: String,
}

/// What a band shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BandKind {
    /// The object is off every support.
    Airborne,
    /// The object is in the air and no hand holds it (the analysis lost a hold).
    Unheld,
}

impl BandKind {
    fn class(self) -> &'static str {
        match self {
            BandKind::Airborne => "band-air",
            BandKind::Unheld => "band-unheld",
        }
    }
}

/// The rows as one SVG, with the detected units' boundaries drawn across every row.
pub fn svg(rows: &[Row], boundaries_s: &[f64], duration_s: f64) -> String {
    let duration = if duration_s.is_finite() && duration_s > 0.0 {
        duration_s
    } else {
        1.0
    };
    let plot_w = WIDTH - LEFT - RIGHT;
    let x = |t: f64| LEFT + (t / duration).clamp(0.0, 1.0) * plot_w;
    let mut tops = Vec::with_capacity(rows.len());
    let mut y = 8.0;
    for row in rows {
        if row.group_start {
            y += 2.0 * GAP;
        }
        tops.push(y);
        y += ROW + GAP;
    }
    let axis_y = y;
    let height = axis_y + 30.0;
    let mut out = format!(
        "<svg class=\"chart\" viewBox=\"0 0 {} {}\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">\n",
        num(WIDTH, 0),
        num(height, 0)
    );
    for (row, &top) in rows.iter().zip(&tops) {
        out.push_str(&format!(
            "<text x=\"{}\" y=\"{}\" class=\"rn\">{}</text>\n<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" class=\"lane\"/>\n",
            num(LEFT - 8.0, 1),
            num(top + ROW / 2.0 + 4.0, 1),
            xml(&truncate(&row.name, 22)),
            num(LEFT, 1),
            num(top, 1),
            num(plot_w, 1),
            num(ROW, 1)
        ));
        for band in &row.bands {
            let (x0, x1) = (x(band.start_s), x(band.end_s));
            out.push_str(&format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" class=\"{}\"><title>{}</title></rect>\n",
                num(x0, 1),
                num(top, 1),
                num((x1 - x0).max(0.5), 1),
                num(ROW, 1),
                band.kind.class(),
                xml(&band.title)
            ));
        }
        for segment in &row.segments {
            let (x0, x1) = (x(segment.start_s), x(segment.end_s));
            let width = (x1 - x0).max(0.5);
            out.push_str(&format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" class=\"seg {}\"><title>{}</title></rect>\n",
                num(x0, 1),
                num(top, 1),
                num(width, 1),
                num(ROW, 1),
                mode_class(segment.mode),
                xml(&segment.title)
            ));
            // About 6.5 units per character at the label's size.
            let fits = ((width - 6.0) / 6.5).floor().max(0.0) as usize;
            if fits >= 3 && !segment.label.is_empty() {
                out.push_str(&format!(
                    "<text x=\"{}\" y=\"{}\" class=\"sl\">{}</text>\n",
                    num(x0 + 4.0, 1),
                    num(top + ROW / 2.0 + 4.0, 1),
                    xml(&truncate(&segment.label, fits))
                ));
            }
        }
    }
    let (first, last) = (
        tops.first().copied().unwrap_or(8.0),
        tops.last().copied().unwrap_or(8.0) + ROW,
    );
    for &boundary in boundaries_s {
        out.push_str(&format!(
            "<line x1=\"{x}\" x2=\"{x}\" y1=\"{}\" y2=\"{}\" class=\"boundary\"/>\n",
            num(first - 3.0, 1),
            num(last + 3.0, 1),
            x = num(x(boundary), 1)
        ));
    }
    for (row, &top) in rows.iter().zip(&tops) {
        for (time, marker, title) in &row.markers {
            let (cx, cy) = (x(*time), top + ROW / 2.0);
            let points = match marker {
                Marker::Grasp => format!(
                    "{},{} {},{} {},{}",
                    num(cx - 5.0, 1),
                    num(top + 2.0, 1),
                    num(cx + 5.0, 1),
                    num(top + 2.0, 1),
                    num(cx, 1),
                    num(cy + 2.0, 1)
                ),
                Marker::Release => format!(
                    "{},{} {},{} {},{}",
                    num(cx - 5.0, 1),
                    num(top + ROW - 2.0, 1),
                    num(cx + 5.0, 1),
                    num(top + ROW - 2.0, 1),
                    num(cx, 1),
                    num(cy - 2.0, 1)
                ),
                Marker::Place => format!(
                    "{},{} {},{} {},{} {},{}",
                    num(cx, 1),
                    num(cy - 6.0, 1),
                    num(cx + 5.0, 1),
                    num(cy, 1),
                    num(cx, 1),
                    num(cy + 6.0, 1),
                    num(cx - 5.0, 1),
                    num(cy, 1)
                ),
            };
            out.push_str(&format!(
                "<polygon points=\"{points}\" class=\"mk {}\"><title>{}</title></polygon>\n",
                marker.class(),
                xml(title)
            ));
        }
    }
    let step = tick_step(duration);
    let digits = if step >= 1.0 { 0 } else { 1 };
    for t in time_ticks(duration) {
        out.push_str(&format!(
            "<line x1=\"{x}\" x2=\"{x}\" y1=\"{}\" y2=\"{}\" class=\"grid\"/><text x=\"{x}\" y=\"{}\" class=\"xt\">{}</text>\n",
            num(axis_y - 4.0, 1),
            num(axis_y + 2.0, 1),
            num(axis_y + 14.0, 1),
            num(t, digits),
            x = num(x(t), 1)
        ));
    }
    out.push_str(&format!(
        "<text x=\"{}\" y=\"{}\" class=\"xl\">time (s)</text>\n</svg>",
        num(LEFT + plot_w / 2.0, 1),
        num(height - 3.0, 1)
    ));
    out
}
