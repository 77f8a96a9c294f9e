//! Time-series charts as hand-rolled SVG: lines over time, dashed threshold lines, shaded
//! intervals, axes with round ticks, a legend.
//!
//! Hand-rolled rather than drawn with `plotters`: every chart here needs shaded intervals,
//! threshold lines, broken lines at unobserved frames, untrusted legend text and page-unique
//! markup, which is a few dozen lines of SVG; plotters would add a dependency tree and a layer
//! to work around for each of them. Long series are thinned to the minimum and maximum of
//! each pixel column, so peaks survive and a 10-minute recording stays a small file.

use crate::text::{num, truncate, xml};

/// Drawing width of every chart (SVG units; the page scales it to its column).
pub const WIDTH: f64 = 1100.0;
const LEFT: f64 = 64.0;
const RIGHT: f64 = 210.0;
const TOP: f64 = 14.0;
const BOTTOM: f64 = 32.0;
/// Points per line at most (two per pixel column).
const MAX_POINTS: usize = 2 * (WIDTH - LEFT - RIGHT) as usize;

/// A line of a chart.
#[derive(Debug, Clone)]
pub struct Line<'a> {
    /// Legend text (untrusted).
    pub label: String,
    /// Colour (a fixed `#rrggbb` of this crate's palette).
    pub colour: &'static str,
    /// One value per frame; NaN breaks the line.
    pub values: &'a [f32],
}

/// A shaded interval of a chart.
#[derive(Debug, Clone)]
pub struct Shade {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// Colour.
    pub colour: &'static str,
    /// Tooltip (untrusted).
    pub title: String,
}

/// A dashed horizontal line.
#[derive(Debug, Clone)]
pub struct Threshold {
    /// Value.
    pub value: f64,
    /// Label (untrusted).
    pub label: String,
}

/// A chart over time.
#[derive(Debug, Clone)]
pub struct Chart<'a> {
    /// Height in SVG units.
    pub height: f64,
    /// The y axis's label.
    pub y_label: &'a str,
    /// Frames per second of the values.
    pub rate_hz: f64,
    /// Duration shown (s).
    pub duration_s: f64,
    /// Lines.
    pub lines: Vec<Line<'a>>,
    /// Shaded intervals, drawn under the lines.
    pub shades: Vec<Shade>,
    /// Threshold lines.
    pub thresholds: Vec<Threshold>,
    /// Fixed y range, or from the data (and thresholds) when `None`.
    pub y_range: Option<(f64, f64)>,
}

/// A "nice" step near `span / 6`: 1, 2 or 5 times a power of ten.
pub fn tick_step(span: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / 6.0;
    let power = 10f64.powf(raw.log10().floor());
    let fraction = raw / power;
    let nice = if fraction < 1.5 {
        1.0
    } else if fraction < 3.5 {
        2.0
    } else if fraction < 7.5 {
        5.0
    } else {
        10.0
    };
    nice * power
}

/// Decimals that show a step of this size.
fn decimals(step: f64) -> usize {
    if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    }
}

/// The time axis, shared with the timeline: ticks (s) for `duration_s` seconds.
pub fn time_ticks(duration_s: f64) -> Vec<f64> {
    let step = tick_step(duration_s);
    let count = (duration_s / step).floor().clamp(0.0, 1000.0) as usize;
    (0..=count).map(|i| i as f64 * step).collect()
}

impl Chart<'_> {
    /// The chart as an `<svg>` element.
    pub fn svg(&self) -> String {
        let duration = if self.duration_s.is_finite() && self.duration_s > 0.0 {
            self.duration_s
        } else {
            1.0
        };
        let rate = if self.rate_hz.is_finite() && self.rate_hz > 0.0 {
            self.rate_hz
        } else {
            1.0
        };
        let (mut low, mut high) = self.y_range.unwrap_or_else(|| {
            let mut low = f64::INFINITY;
            let mut high = f64::NEG_INFINITY;
            for value in self.lines.iter().flat_map(|line| line.values.iter()) {
                if value.is_finite() {
                    low = low.min(f64::from(*value));
                    high = high.max(f64::from(*value));
                }
            }
            for threshold in &self.thresholds {
                low = low.min(threshold.value);
                high = high.max(threshold.value);
            }
            (low.min(0.0), high)
        });
        if !(low.is_finite() && high.is_finite()) {
            (low, high) = (0.0, 1.0);
        }
        if high - low < 1e-9 {
            high = low + 1.0;
        }
        let plot_w = WIDTH - LEFT - RIGHT;
        let plot_h = (self.height - TOP - BOTTOM).max(10.0);
        let x = |t: f64| LEFT + (t / duration).clamp(0.0, 1.0) * plot_w;
        let y = |v: f64| TOP + (1.0 - ((v - low) / (high - low)).clamp(0.0, 1.0)) * plot_h;
        let mut out = format!(
            "<svg class=\"chart\" viewBox=\"0 0 {} {}\" xmlns=\"http://www.w3.org/2000/svg\" role=\"img\">\n",
            num(WIDTH, 0),
            num(self.height, 0)
        );
        for shade in &self.shades {
            let (x0, x1) = (x(shade.start_s), x(shade.end_s));
            out.push_str(&format!(
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" class=\"shade\"><title>{}</title></rect>\n",
                num(x0, 1),
                num(TOP, 1),
                num((x1 - x0).max(0.5), 1),
                num(plot_h, 1),
                shade.colour,
                xml(&shade.title)
            ));
        }
        // Axes and grid.
        let step = tick_step(high - low);
        let digits = decimals(step);
        let mut tick = (low / step).ceil() * step;
        let mut guard = 0;
        while tick <= high + step * 1e-6 && guard < 50 {
            out.push_str(&format!(
                "<line x1=\"{l}\" x2=\"{r}\" y1=\"{y}\" y2=\"{y}\" class=\"grid\"/><text x=\"{tx}\" y=\"{y}\" class=\"yt\">{label}</text>\n",
                l = num(LEFT, 1),
                r = num(LEFT + plot_w, 1),
                y = num(y(tick), 1),
                tx = num(LEFT - 6.0, 1),
                label = num(tick, digits)
            ));
            tick += step;
            guard += 1;
        }
        let time_step = tick_step(duration);
        for t in time_ticks(duration) {
            out.push_str(&format!(
                "<line x1=\"{x}\" x2=\"{x}\" y1=\"{top}\" y2=\"{bottom}\" class=\"grid\"/><text x=\"{x}\" y=\"{ty}\" class=\"xt\">{label}</text>\n",
                x = num(x(t), 1),
                top = num(TOP, 1),
                bottom = num(TOP + plot_h, 1),
                ty = num(TOP + plot_h + 14.0, 1),
                label = num(t, decimals(time_step))
            ));
        }
        out.push_str(&format!(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" class=\"frame\"/>\n<text x=\"{}\" y=\"{}\" class=\"xl\">time (s)</text>\n<text x=\"12\" y=\"{}\" class=\"yl\" transform=\"rotate(-90 12 {})\">{}</text>\n",
            num(LEFT, 1),
            num(TOP, 1),
            num(plot_w, 1),
            num(plot_h, 1),
            num(LEFT + plot_w / 2.0, 1),
            num(self.height - 4.0, 1),
            num(TOP + plot_h / 2.0, 1),
            num(TOP + plot_h / 2.0, 1),
            xml(self.y_label)
        ));
        for threshold in &self.thresholds {
            let ty = y(threshold.value);
            out.push_str(&format!(
                "<line x1=\"{}\" x2=\"{}\" y1=\"{ty}\" y2=\"{ty}\" class=\"threshold\"/><text x=\"{}\" y=\"{}\" class=\"tl\">{}</text>\n",
                num(LEFT, 1),
                num(LEFT + plot_w, 1),
                num(LEFT + 4.0, 1),
                num(y(threshold.value) - 3.0, 1),
                xml(&threshold.label),
                ty = num(ty, 1)
            ));
        }
        for line in &self.lines {
            let d = path(line.values, rate, &x, &y);
            if !d.is_empty() {
                out.push_str(&format!(
                    "<path d=\"{d}\" stroke=\"{}\" class=\"series\"><title>{}</title></path>\n",
                    line.colour,
                    xml(&line.label)
                ));
            }
        }
        // Legend.
        for (index, line) in self.lines.iter().enumerate().take(14) {
            let ly = TOP + 8.0 + index as f64 * 16.0;
            out.push_str(&format!(
                "<line x1=\"{x0}\" x2=\"{x1}\" y1=\"{ly}\" y2=\"{ly}\" stroke=\"{c}\" class=\"key\"/><text x=\"{tx}\" y=\"{ty}\" class=\"lt\">{label}</text>\n",
                x0 = num(WIDTH - RIGHT + 10.0, 1),
                x1 = num(WIDTH - RIGHT + 28.0, 1),
                ly = num(ly, 1),
                c = line.colour,
                tx = num(WIDTH - RIGHT + 32.0, 1),
                ty = num(ly + 4.0, 1),
                label = xml(&truncate(&line.label, 26))
            ));
        }
        if self.lines.len() > 14 {
            out.push_str(&format!(
                "<text x=\"{}\" y=\"{}\" class=\"lt\">… and {} more</text>\n",
                num(WIDTH - RIGHT + 10.0, 1),
                num(TOP + 8.0 + 14.0 * 16.0 + 4.0, 1),
                self.lines.len() - 14
            ));
        }
        if self.lines.is_empty() {
            out.push_str(&format!(
                "<text x=\"{}\" y=\"{}\" class=\"none\">nothing to show</text>\n",
                num(LEFT + plot_w / 2.0, 1),
                num(TOP + plot_h / 2.0, 1)
            ));
        }
        out.push_str("</svg>");
        out
    }
}

/// An SVG path through the finite values, broken at NaN, thinned to the min and max of each
/// pixel column.
fn path(values: &[f32], rate: f64, x: &dyn Fn(f64) -> f64, y: &dyn Fn(f64) -> f64) -> String {
    let bucket = values.len().div_ceil(MAX_POINTS / 2).max(1);
    let mut d = String::new();
    let mut pen_down = false;
    for (index, chunk) in values.chunks(bucket).enumerate() {
        let base = index * bucket;
        let finite: Vec<(usize, f32)> = chunk
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(i, v)| (base + i, *v))
            .collect();
        if finite.is_empty() {
            pen_down = false;
            continue;
        }
        let points: Vec<(usize, f32)> = if bucket == 1 {
            finite
        } else {
            let min = finite
                .iter()
                .copied()
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            let max = finite
                .iter()
                .copied()
                .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)));
            let mut pair: Vec<(usize, f32)> = min.into_iter().chain(max).collect();
            pair.sort_by_key(|point| point.0);
            pair.dedup_by_key(|point| point.0);
            pair
        };
        for (frame, value) in points {
            let command = if pen_down { 'L' } else { 'M' };
            d.push_str(&format!(
                "{command}{} {} ",
                num(x(frame as f64 / rate), 1),
                num(y(f64::from(value)), 1)
            ));
            pen_down = true;
        }
        if bucket == 1 && chunk.iter().any(|v| !v.is_finite()) {
            pen_down = false;
        }
    }
    d.trim_end().to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round() {
        assert_eq!(tick_step(10.0), 2.0);
        assert_eq!(tick_step(0.3), 0.05);
        assert_eq!(time_ticks(5.0), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(tick_step(f64::NAN), 1.0);
    }

    #[test]
    fn lines_break_at_nan_and_long_ones_are_thinned() {
        let values = [1.0, 2.0, f32::NAN, 3.0];
        let d = path(&values, 1.0, &|t| t, &|v| v);
        assert_eq!(d, "M0.0 1.0 L1.0 2.0 M3.0 3.0");
        let long: Vec<f32> = (0..100_000).map(|k| (k % 7) as f32).collect();
        let d = path(&long, 100.0, &|t| t, &|v| v);
        assert!(d.matches(' ').count() < 2 * MAX_POINTS + 10, "{}", d.len());
    }
}
