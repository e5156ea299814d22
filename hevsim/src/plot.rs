//! A small dependency-free SVG line-plot writer for the study report: one or more panels
//! stacked over a shared x axis, each with its own y axis, "nice" ticks (1, 2, 5 × 10ⁿ),
//! axis labels, a legend and any number of series (polylines, optionally dashed, or
//! markers). The output is plain SVG 1.1 that every browser and Markdown viewer shows.

use std::fmt::Write as _;

/// One curve of a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    /// (x, y) points; non-finite points are skipped (they break the line).
    pub points: Vec<(f64, f64)>,
    /// An SVG colour, e.g. `#1f77b4`.
    pub color: String,
    pub dashed: bool,
    /// Draw circles at the points instead of a line.
    pub markers: bool,
}

impl Series {
    /// A solid line.
    pub fn line(label: impl Into<String>, color: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series { label: label.into(), points, color: color.into(), dashed: false, markers: false }
    }

    /// The same series dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    /// The same series as markers.
    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }
}

/// One y axis with its curves.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Panel {
    pub y_label: String,
    pub series: Vec<Series>,
    /// Fixed y range; `None`: from the data, widened to nice ticks.
    pub y_range: Option<(f64, f64)>,
}

impl Panel {
    pub fn new(y_label: impl Into<String>) -> Self {
        Panel { y_label: y_label.into(), series: Vec::new(), y_range: None }
    }

    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    pub fn range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }
}

/// A figure: a title, panels stacked top to bottom, one x axis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Figure {
    pub title: String,
    pub x_label: String,
    pub panels: Vec<Panel>,
    /// Fixed x range; `None`: from the data.
    pub x_range: Option<(f64, f64)>,
}

const WIDTH: f64 = 760.0;
const PANEL_HEIGHT: f64 = 220.0;
const LEFT: f64 = 78.0;
const RIGHT: f64 = 170.0;
const TOP: f64 = 40.0;
const GAP: f64 = 26.0;
const BOTTOM: f64 = 50.0;

/// Escapes text for SVG/XML.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            _ => out.push(c),
        }
    }
    out
}

/// Tick step of about `target` intervals over `span`: 1, 2 or 5 × 10ⁿ.
fn nice_step(span: f64, target: f64) -> f64 {
    if !(span.is_finite() && span > 0.0) {
        return 1.0;
    }
    let raw = span / target;
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// The data range widened to whole ticks, and the tick step.
fn nice_range(lo: f64, hi: f64, target: f64) -> (f64, f64, f64) {
    let (mut lo, mut hi) = if lo.is_finite() && hi.is_finite() { (lo, hi) } else { (0.0, 1.0) };
    if hi - lo <= 1e-12 * (lo.abs() + hi.abs()).max(1e-12) {
        let pad = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        lo -= pad;
        hi += pad;
    }
    let step = nice_step(hi - lo, target);
    ((lo / step).floor() * step, (hi / step).ceil() * step, step)
}

/// A tick label without floating-point noise.
fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

fn data_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
}

impl Figure {
    pub fn new(title: impl Into<String>, x_label: impl Into<String>) -> Self {
        Figure { title: title.into(), x_label: x_label.into(), panels: Vec::new(), x_range: None }
    }

    pub fn with(mut self, p: Panel) -> Self {
        self.panels.push(p);
        self
    }

    /// The figure as an SVG document.
    pub fn to_svg(&self) -> String {
        let n = self.panels.len().max(1) as f64;
        let height = TOP + n * PANEL_HEIGHT + (n - 1.0) * GAP + BOTTOM;
        let plot_w = WIDTH - LEFT - RIGHT;
        let (x_lo, x_hi, x_step) = match self.x_range {
            Some((a, b)) => (a, b, nice_step(b - a, 8.0)),
            None => {
                let (a, b) = data_range(
                    self.panels.iter().flat_map(|p| p.series.iter()).flat_map(|s| s.points.iter()).map(|p| p.0),
                );
                nice_range(a, b, 8.0)
            }
        };
        let sx = |x: f64| LEFT + (x - x_lo) / (x_hi - x_lo) * plot_w;
        let mut svg = String::new();
        let _ = writeln!(
            svg,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{WIDTH}" height="{height}" viewBox="0 0 {WIDTH} {height}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
        let _ = writeln!(
            svg,
            r#"<text x="{}" y="22" text-anchor="middle" font-size="14" font-weight="bold">{}</text>"#,
            LEFT + plot_w / 2.0,
            escape(&self.title)
        );
        for (i, panel) in self.panels.iter().enumerate() {
            let top = TOP + i as f64 * (PANEL_HEIGHT + GAP);
            let bottom = top + PANEL_HEIGHT;
            let (y_lo, y_hi, y_step) = match panel.y_range {
                Some((a, b)) => (a, b, nice_step(b - a, 5.0)),
                None => {
                    let (a, b) = data_range(
                        panel
                            .series
                            .iter()
                            .flat_map(|s| s.points.iter())
                            .filter(|p| p.0 >= x_lo && p.0 <= x_hi)
                            .map(|p| p.1),
                    );
                    nice_range(a, b, 5.0)
                }
            };
            let sy = |y: f64| bottom - (y - y_lo) / (y_hi - y_lo) * PANEL_HEIGHT;
            // Grid and ticks.
            // Ticks at the multiples of the step inside the range.
            let mut y = (y_lo / y_step - 1e-9).ceil() * y_step;
            let mut guard = 0;
            while y <= y_hi + 1e-9 * y_step && guard < 100 {
                let py = sy(y);
                let _ = writeln!(
                    svg,
                    r##"<line x1="{LEFT}" y1="{py:.2}" x2="{:.2}" y2="{py:.2}" stroke="#dddddd"/><text x="{:.2}" y="{:.2}" text-anchor="end">{}</text>"##,
                    LEFT + plot_w,
                    LEFT - 6.0,
                    py + 4.0,
                    tick_label(y, y_step)
                );
                y += y_step;
                guard += 1;
            }
            let mut x = (x_lo / x_step - 1e-9).ceil() * x_step;
            guard = 0;
            while x <= x_hi + 1e-9 * x_step && guard < 100 {
                let px = sx(x);
                let _ = writeln!(
                    svg,
                    r##"<line x1="{px:.2}" y1="{top:.2}" x2="{px:.2}" y2="{bottom:.2}" stroke="#dddddd"/>"##
                );
                if i + 1 == self.panels.len() {
                    let _ = writeln!(
                        svg,
                        r#"<text x="{px:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
                        bottom + 16.0,
                        tick_label(x, x_step)
                    );
                }
                x += x_step;
                guard += 1;
            }
            let _ = writeln!(
                svg,
                r#"<rect x="{LEFT}" y="{top:.2}" width="{plot_w:.2}" height="{PANEL_HEIGHT}" fill="none" stroke="black"/>"#
            );
            let _ = writeln!(
                svg,
                r#"<text transform="translate({:.2},{:.2}) rotate(-90)" text-anchor="middle">{}</text>"#,
                LEFT - 52.0,
                top + PANEL_HEIGHT / 2.0,
                escape(&panel.y_label)
            );
            // Curves, clipped to the panel.
            let _ = writeln!(
                svg,
                r#"<clipPath id="clip{i}"><rect x="{LEFT}" y="{top:.2}" width="{plot_w:.2}" height="{PANEL_HEIGHT}"/></clipPath>"#
            );
            let _ = writeln!(svg, r#"<g clip-path="url(#clip{i})">"#);
            for s in &panel.series {
                let color = escape(&s.color);
                if s.markers {
                    for &(x, y) in s.points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
                        let _ = writeln!(
                            svg,
                            r#"<circle cx="{:.2}" cy="{:.2}" r="4" fill="{color}" stroke="black"/>"#,
                            sx(x),
                            sy(y)
                        );
                    }
                    continue;
                }
                let dash = if s.dashed { r#" stroke-dasharray="6,4""# } else { "" };
                // One polyline per run of finite points.
                let mut run: Vec<String> = Vec::new();
                let flush = |run: &mut Vec<String>, svg: &mut String| {
                    if run.len() >= 2 {
                        let _ = writeln!(
                            svg,
                            r#"<polyline fill="none" stroke="{color}" stroke-width="1.6"{dash} points="{}"/>"#,
                            run.join(" ")
                        );
                    }
                    run.clear();
                };
                for &(x, y) in &s.points {
                    if x.is_finite() && y.is_finite() {
                        run.push(format!("{:.2},{:.2}", sx(x), sy(y)));
                    } else {
                        flush(&mut run, &mut svg);
                    }
                }
                flush(&mut run, &mut svg);
            }
            let _ = writeln!(svg, "</g>");
            // Legend right of the panel.
            for (k, s) in panel.series.iter().enumerate() {
                let ly = top + 14.0 + 18.0 * k as f64;
                let lx = LEFT + plot_w + 12.0;
                let color = escape(&s.color);
                if s.markers {
                    let _ = writeln!(
                        svg,
                        r#"<circle cx="{:.2}" cy="{:.2}" r="4" fill="{color}" stroke="black"/>"#,
                        lx + 11.0,
                        ly - 4.0
                    );
                } else {
                    let dash = if s.dashed { r#" stroke-dasharray="6,4""# } else { "" };
                    let _ = writeln!(
                        svg,
                        r#"<line x1="{lx:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}" stroke="{color}" stroke-width="2"{dash}/>"#,
                        ly - 4.0,
                        lx + 22.0,
                        ly - 4.0
                    );
                }
                let _ = writeln!(svg, r#"<text x="{:.2}" y="{ly:.2}">{}</text>"#, lx + 28.0, escape(&s.label));
            }
        }
        let last_bottom = TOP + n * PANEL_HEIGHT + (n - 1.0) * GAP;
        let _ = writeln!(
            svg,
            r#"<text x="{:.2}" y="{:.2}" text-anchor="middle">{}</text>"#,
            LEFT + plot_w / 2.0,
            last_bottom + 38.0,
            escape(&self.x_label)
        );
        svg.push_str("</svg>\n");
        svg
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_cover_the_data() {
        assert_eq!(nice_step(10.0, 5.0), 2.0);
        assert_eq!(nice_step(0.7, 5.0), 0.2);
        let (lo, hi, step) = nice_range(0.13, 9.7, 5.0);
        assert!(lo <= 0.13 && hi >= 9.7 && step == 2.0, "{lo} {hi} {step}");
        let (lo, hi, _) = nice_range(3.0, 3.0, 5.0);
        assert!(lo < 3.0 && hi > 3.0);
        assert_eq!(tick_label(0.30000000000000004, 0.1), "0.3");
    }

    #[test]
    fn a_figure_is_svg_with_one_polyline_per_finite_run_and_escaped_text() {
        let s = Series::line("a<b", "#000", vec![(0.0, 0.0), (1.0, 1.0), (2.0, f64::NAN), (3.0, 2.0), (4.0, 1.0)]);
        let fig = Figure::new("T & t", "x [s]").with(Panel::new("y").with(s)).with(Panel::new("z").range(0.0, 1.0));
        let svg = fig.to_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.contains("a&lt;b") && svg.contains("T &amp; t"));
        assert!(!svg.contains("NaN"));
    }
}
