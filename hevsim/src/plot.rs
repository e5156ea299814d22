//! The study report's SVG line plots, drawn with the `plotters` crate's SVG backend: one or
//! more panels stacked over a shared x axis, each with its own y axis, "nice" ticks
//! (1, 2, 5 × 10ⁿ), axis labels, a legend right of the panel and any number of series
//! (lines, optionally dashed, or markers). The output is plain SVG 1.1 that every browser and
//! Markdown viewer shows.
//!
//! Text needs no font: without plotters' `ttf`/`ab_glyph` features the SVG backend writes
//! `<text>` elements with `font-family="sans-serif"` and the viewer picks the font; plotters
//! only estimates the text size for its layout. Every `<polyline>` of a figure is a data
//! curve (one per run of finite points of a series): the frame is a `<rect>`, the grid and the
//! dashes of a dashed series are `<line>`s, the legend's swatches are `<rect>`s and
//! `<circle>`s. A dashed series is its data as a faint polyline under `<line>` dashes (the
//! SVG backend has no `stroke-dasharray`).

use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// One curve of a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    pub label: String,
    /// (x, y) points; non-finite points are skipped (they break the line).
    pub points: Vec<(f64, f64)>,
    /// An SVG colour, `#rrggbb`, e.g. `#1f77b4` (anything else draws black).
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
    /// A panel without curves whose y axis is labelled `y_label`.
    pub fn new(y_label: impl Into<String>) -> Self {
        Panel { y_label: y_label.into(), series: Vec::new(), y_range: None }
    }

    /// The panel with one more curve.
    pub fn with(mut self, s: Series) -> Self {
        self.series.push(s);
        self
    }

    /// The panel with a fixed y range.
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

const WIDTH: u32 = 760;
const PANEL_HEIGHT: u32 = 220;
/// Room for the y tick labels and the y axis label (its margin and label area).
const LEFT: u32 = 64;
const LEFT_MARGIN: u32 = 8;
/// Room for the legend.
const RIGHT: u32 = 170;
const TOP: u32 = 40;
const GAP: u32 = 26;
/// Room for the x tick labels and the x axis label under the last panel.
const BOTTOM: u32 = 44;
const FONT: &str = "sans-serif";
const FONT_SIZE: u32 = 12;
/// Dash and gap length of a dashed series [px].
const DASH: (f64, f64) = (6.0, 4.0);
const GRID: RGBColor = RGBColor(0xdd, 0xdd, 0xdd);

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

/// A fixed range as given, or a unit range where it is empty or not finite (plotters needs
/// `lo < hi`), and its tick step.
fn fixed_range(lo: f64, hi: f64, target: f64) -> (f64, f64, f64) {
    if lo.is_finite() && hi.is_finite() && hi > lo {
        (lo, hi, nice_step(hi - lo, target))
    } else {
        nice_range(lo, hi, target)
    }
}

/// A tick label without floating-point noise.
fn tick_label(v: f64, step: f64) -> String {
    let decimals = if step >= 1.0 { 0 } else { (-step.log10().floor()) as usize };
    let v = if v.abs() < step * 1e-9 { 0.0 } else { v };
    format!("{v:.decimals$}")
}

/// The number of ticks (multiples of `step`) inside `lo..=hi`.
fn tick_count(lo: f64, hi: f64, step: f64) -> usize {
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    ((last - first).max(0.0) as usize + 1).min(100)
}

fn data_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)))
}

/// `#rrggbb` as a colour; black for anything else.
fn color(s: &str) -> RGBColor {
    let hex = s.strip_prefix('#').filter(|h| h.len() == 6 && h.is_ascii());
    let channel = |i: usize| hex.and_then(|h| u8::from_str_radix(&h[i..i + 2], 16).ok());
    match (channel(0), channel(2), channel(4)) {
        (Some(r), Some(g), Some(b)) => RGBColor(r, g, b),
        _ => BLACK,
    }
}

/// The runs of a series' points that are finite and inside the axes' ranges, each with at
/// least two points: one polyline each (points outside the frame break the line, like the
/// non-finite ones, instead of being drawn over the margins).
fn runs(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let inside =
        |&(px, py): &(f64, f64)| px.is_finite() && py.is_finite() && px >= x.0 && px <= x.1 && py >= y.0 && py <= y.1;
    let mut out = Vec::new();
    let mut run = Vec::new();
    for p in points {
        if inside(p) {
            run.push(*p);
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    out.push(run);
    out.retain(|r| r.len() >= 2);
    out
}

/// A dashed line through points as plotters `<line>` elements, `DASH` long with `DASH`
/// gaps measured along the line in pixels.
struct Dashes {
    points: Vec<(f64, f64)>,
    style: ShapeStyle,
}

impl<'a> PointCollection<'a, (f64, f64)> for &'a Dashes {
    type Point = &'a (f64, f64);
    type IntoIter = &'a [(f64, f64)];
    fn point_iter(self) -> Self::IntoIter {
        &self.points
    }
}

impl<DB: DrawingBackend> Drawable<DB> for Dashes {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        points: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let pixel = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
        let mut points = points.map(|(x, y)| (f64::from(x), f64::from(y)));
        let Some(mut from) = points.next() else { return Ok(()) };
        // Position inside the current dash or gap, and whether it is a dash.
        let (mut done, mut solid) = (0.0, true);
        for to in points {
            let mut at = from;
            loop {
                let (dx, dy) = (to.0 - at.0, to.1 - at.1);
                let d = dx.hypot(dy);
                let length = if solid { DASH.0 } else { DASH.1 };
                let left = length - done;
                if d <= left {
                    if solid && d > 0.0 {
                        backend.draw_line(pixel(at), pixel(to), &self.style)?;
                    }
                    done += d;
                    break;
                }
                let next = (at.0 + dx * left / d, at.1 + dy * left / d);
                if solid {
                    backend.draw_line(pixel(at), pixel(next), &self.style)?;
                }
                at = next;
                done = 0.0;
                solid = !solid;
            }
            from = to;
        }
        Ok(())
    }
}

/// A series' legend swatch at a point (the left end of a 22 px line, its middle): a bar,
/// three dashes or a marker, drawn as `<rect>`s and `<circle>`s (not polylines).
#[derive(Clone, Copy)]
struct Swatch {
    color: RGBColor,
    markers: bool,
    dashed: bool,
}

/// A [`Swatch`] placed at a pixel.
struct PlacedSwatch(Swatch, BackendCoord);

impl Swatch {
    fn at(self, at: BackendCoord) -> PlacedSwatch {
        PlacedSwatch(self, at)
    }
}

impl<'a> PointCollection<'a, BackendCoord> for &'a PlacedSwatch {
    type Point = &'a BackendCoord;
    type IntoIter = std::iter::Once<&'a BackendCoord>;
    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.1)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for PlacedSwatch {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut points: I,
        backend: &mut DB,
        _: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = points.next() else { return Ok(()) };
        let s = self.0;
        let fill = s.color.filled();
        if s.markers {
            backend.draw_circle((x + 11, y), 4, &fill, true)?;
            return backend.draw_circle((x + 11, y), 4, &BLACK.stroke_width(1), false);
        }
        let bars: &[(i32, i32)] = if s.dashed { &[(0, 6), (10, 16), (20, 22)] } else { &[(0, 22)] };
        for &(a, b) in bars {
            backend.draw_rect((x + a, y - 1), (x + b, y + 1), &fill, true)?;
        }
        Ok(())
    }
}

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
type DrawResult<'a> = Result<(), DrawingAreaErrorKind<<SVGBackend<'a> as DrawingBackend>::ErrorType>>;

impl Figure {
    /// A figure without panels titled `title` whose x axis is labelled `x_label`.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>) -> Self {
        Figure { title: title.into(), x_label: x_label.into(), panels: Vec::new(), x_range: None }
    }

    /// The figure with one more panel at the bottom.
    pub fn with(mut self, p: Panel) -> Self {
        self.panels.push(p);
        self
    }

    /// The figure's size in pixels.
    fn size(&self) -> (u32, u32) {
        let n = self.panels.len().max(1) as u32;
        (WIDTH, TOP + n * PANEL_HEIGHT + (n - 1) * GAP + BOTTOM)
    }

    /// The figure as an SVG document, drawn by plotters' SVG backend. Should plotters report
    /// an error, the document says so in its text instead of showing the figure.
    pub fn to_svg(&self) -> String {
        let mut svg = String::new();
        let result = {
            let root = SVGBackend::with_string(&mut svg, self.size()).into_drawing_area();
            self.draw(&root).and_then(|()| root.present())
        };
        match result {
            Ok(()) => svg,
            Err(e) => {
                let (w, h) = self.size();
                format!(
                    "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\"><text x=\"10\" y=\"20\">{}: the figure could not be drawn: {}</text></svg>\n",
                    escape(&self.title),
                    escape(&e.to_string())
                )
            }
        }
    }

    /// Draws the title, the panels and the x axis label onto `root`.
    fn draw<'a>(&self, root: &Area<'a>) -> DrawResult<'a> {
        root.fill(&WHITE)?;
        let (x_lo, x_hi, x_step) = match self.x_range {
            Some((a, b)) => fixed_range(a, b, 8.0),
            None => {
                let (a, b) = data_range(
                    self.panels.iter().flat_map(|p| p.series.iter()).flat_map(|s| s.points.iter()).map(|p| p.0),
                );
                nice_range(a, b, 8.0)
            }
        };
        // The title centred over the plotting width.
        let plot_w = WIDTH - LEFT - RIGHT;
        let title_style =
            (FONT, 14).into_font().style(FontStyle::Bold).color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center));
        root.draw_text(&self.title, &title_style, ((LEFT + plot_w / 2) as i32, 20))?;
        let (_, mut rest) = root.split_vertically(TOP);
        let n = self.panels.len();
        for (i, panel) in self.panels.iter().enumerate() {
            let last = i + 1 == n;
            let (area, below) = rest.split_vertically(PANEL_HEIGHT + if last { BOTTOM } else { GAP });
            rest = below;
            self.draw_panel(&area, panel, (x_lo, x_hi, x_step), last)?;
        }
        Ok(())
    }

    /// One panel: grid, tick labels, axis labels, frame, curves and legend; the x tick labels
    /// and the x axis label only under the `last` panel.
    fn draw_panel<'a>(&self, area: &Area<'a>, panel: &Panel, x: (f64, f64, f64), last: bool) -> DrawResult<'a> {
        let (x_lo, x_hi, x_step) = x;
        let (y_lo, y_hi, y_step) = match panel.y_range {
            Some((a, b)) => fixed_range(a, b, 5.0),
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
        let (area, legend) = area.split_horizontally(WIDTH - RIGHT);
        let mut builder = ChartBuilder::on(&area);
        builder.margin_left(LEFT_MARGIN).y_label_area_size(LEFT - LEFT_MARGIN);
        if last {
            builder.x_label_area_size(BOTTOM);
        } else {
            builder.margin_bottom(GAP);
        }
        let mut chart = builder.build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
        let x_fmt = |v: &f64| tick_label(*v, x_step);
        let y_fmt = |v: &f64| tick_label(*v, y_step);
        // The axis lines and tick marks would be polylines: the frame below replaces them.
        chart
            .configure_mesh()
            .bold_line_style(GRID)
            .light_line_style(TRANSPARENT)
            .axis_style(TRANSPARENT)
            .set_all_tick_mark_size(0)
            .x_labels(tick_count(x_lo, x_hi, x_step))
            .y_labels(tick_count(y_lo, y_hi, y_step))
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((FONT, FONT_SIZE))
            .axis_desc_style((FONT, FONT_SIZE))
            .x_desc(if last { self.x_label.as_str() } else { "" })
            .y_desc(panel.y_label.as_str())
            .draw()?;
        chart.plotting_area().draw(&Rectangle::new([(x_lo, y_lo), (x_hi, y_hi)], BLACK.stroke_width(1)))?;
        for s in &panel.series {
            let c = color(&s.color);
            if s.markers {
                let inside = |p: &&(f64, f64)| {
                    p.0.is_finite() && p.1.is_finite() && p.0 >= x_lo && p.0 <= x_hi && p.1 >= y_lo && p.1 <= y_hi
                };
                let dots = s
                    .points
                    .iter()
                    .filter(inside)
                    .flat_map(|&p| [Circle::new(p, 4, c.filled()), Circle::new(p, 4, BLACK.stroke_width(1))]);
                chart.draw_series(dots)?;
            } else if s.dashed {
                let lines = runs(&s.points, (x_lo, x_hi), (y_lo, y_hi));
                chart.draw_series(lines.iter().map(|r| PathElement::new(r.clone(), c.mix(0.35).stroke_width(1))))?;
                chart.draw_series(lines.into_iter().map(|r| Dashes { points: r, style: c.stroke_width(2) }))?;
            } else {
                let lines = runs(&s.points, (x_lo, x_hi), (y_lo, y_hi));
                chart.draw_series(lines.into_iter().map(|r| PathElement::new(r, c.stroke_width(2))))?;
            }
        }
        // The legend right of the panel: a swatch and the label per series, 18 px apart.
        let label_style = (FONT, FONT_SIZE).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
        for (k, s) in panel.series.iter().enumerate() {
            let y = 10 + 18 * k as i32;
            legend.draw(&Swatch { color: color(&s.color), markers: s.markers, dashed: s.dashed }.at((12, y)))?;
            legend.draw_text(&s.label, &label_style, (40, y))?;
        }
        Ok(())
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
        assert_eq!(tick_count(0.0, 10.0, 2.0), 6);
        assert_eq!(tick_count(-0.1, 1.1, 0.2), 6);
        let (lo, hi, _) = fixed_range(1.0, 1.0, 5.0);
        assert!(lo < 1.0 && hi > 1.0);
    }

    #[test]
    fn colours_are_hex_or_black() {
        assert_eq!(color("#1f77b4"), RGBColor(0x1f, 0x77, 0xb4));
        assert_eq!(color("red"), BLACK);
        assert_eq!(color("#12345"), BLACK);
        assert_eq!(color("#ééé"), BLACK);
    }

    #[test]
    fn runs_break_at_non_finite_and_outside_points_and_drop_single_points() {
        let pts = [(0.0, 0.0), (1.0, 1.0), (2.0, f64::NAN), (3.0, 2.0), (4.0, 5.0), (5.0, 1.0), (6.0, 1.0)];
        let r = runs(&pts, (0.0, 10.0), (0.0, 3.0));
        assert_eq!(r, vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(5.0, 1.0), (6.0, 1.0)]]);
    }

    /// Attribute `name` of every element `tag` (e.g. the points of every polyline).
    fn attrs<'a>(svg: &'a str, tag: &str, name: &str) -> Vec<&'a str> {
        let key = format!("{name}=\"");
        svg.split(&format!("<{tag} "))
            .skip(1)
            .filter_map(|e| e.split('>').next())
            .filter_map(|e| e.split(&key).nth(1))
            .filter_map(|v| v.split('"').next())
            .collect()
    }

    fn sample() -> Figure {
        let s = Series::line("a<b", "#1f77b4", vec![(0.0, 0.0), (1.0, 1.0), (2.0, f64::NAN), (3.0, 2.0), (4.0, 1.0)]);
        Figure::new("T & t", "x [s]")
            .with(Panel::new("y").with(s.clone()).with(Series::line("dashed", "#d62728", s.points.clone()).dashed()))
            .with(Panel::new("z").range(0.0, 1.0).with(Series::line("m", "#2ca02c", vec![(1.0, 0.5)]).with_markers()))
    }

    #[test]
    fn a_figure_is_svg_with_one_polyline_per_finite_run_and_escaped_text() {
        let svg = sample().to_svg();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"), "{svg}");
        // Two runs of the solid series, two faint runs under the dashed one.
        assert_eq!(svg.matches("<polyline").count(), 4, "{svg}");
        assert!(svg.contains("a&lt;b") && svg.contains("T &amp; t"));
        assert!(!svg.contains("NaN"));
        // The labels are there: title, axis labels, legend, tick labels of both axes.
        for text in ["x [s]", ">\ny\n<", ">\nz\n<", "dashed", ">\n0.5\n<", ">\n4.0\n<"] {
            assert!(svg.contains(text), "{text:?} missing");
        }
        // The marker: a filled and an outlined circle at the point and in the legend.
        assert_eq!(svg.matches("<circle").count(), 4, "{svg}");
    }

    #[test]
    fn polylines_are_the_data_in_pixels() {
        let svg = sample().to_svg();
        let lines = attrs(&svg, "polyline", "points");
        let pts: Vec<Vec<(i32, i32)>> = lines
            .iter()
            .map(|l| {
                l.split_whitespace()
                    .filter_map(|p| p.split_once(','))
                    .filter_map(|(x, y)| Some((x.parse().ok()?, y.parse().ok()?)))
                    .collect()
            })
            .collect();
        // The solid series: x from 0 to 4 (0, 1 then 3, 4), y rising, then falling by half.
        let (a, b) = (&pts[0], &pts[1]);
        assert_eq!((a.len(), b.len()), (2, 2));
        let dx = a[1].0 - a[0].0;
        assert!(dx > 50, "{a:?}");
        assert!((b[0].0 - a[0].0 - 3 * dx).abs() <= 2, "x is linear in the data: {a:?} {b:?}");
        assert!(a[1].1 < a[0].1, "y up is smaller pixels: {a:?}");
        let dy = a[0].1 - a[1].1;
        assert!((b[1].1 - a[1].1).abs() <= 1, "y = 1 at x = 1 and x = 4: {a:?} {b:?}");
        assert!((a[0].1 - b[0].1 - 2 * dy).abs() <= 1, "y = 2 at x = 3: {a:?} {b:?}");
        // The faint runs under the dashed series are the same points.
        assert_eq!(lines[2], lines[0]);
        assert_eq!(lines[3], lines[1]);
        // The dashes are lines in the series' colour.
        assert!(attrs(&svg, "line", "stroke").iter().filter(|c| **c == "#D62728").count() > 5, "{svg}");
    }

    #[test]
    fn the_same_figure_twice_is_the_same_svg() {
        let svg = sample().to_svg();
        if let Some(path) = std::env::var_os("HEVSIM_PLOT_SAMPLE") {
            let _ = std::fs::write(path, &svg);
        }
        assert_eq!(svg, sample().to_svg());
    }
}
