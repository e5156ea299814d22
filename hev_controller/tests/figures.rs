//! The pedal-map picture of docs/strategy.md (`docs/figures/pedal_map.svg`), drawn from the
//! data file with plotters' SVG backend. The test fails when the committed picture differs from
//! what the data give; regenerate with
//! `UPDATE_FIGURES=1 cargo test --release -p hev_controller --test figures`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use hev_controller::pedal_map::PedalMap;
use hev_data::VehicleData;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const PANEL_W: u32 = 560; // one panel with its labels
const PANEL_H: u32 = 390;
const LEGEND_H: u32 = 70;
const V_MAX_KMH: f64 = 160.0;
const FONT: &str = "sans-serif";

fn rgb(hex: u32) -> RGBColor {
    RGBColor((hex >> 16) as u8, (hex >> 8) as u8, hex as u8)
}

/// One panel titled `title`: the operating-mode regions of the high- (`low == false`) or the
/// low-SOC map over vehicle speed [km/h] and accelerator pedal [1].
fn panel(area: &DrawingArea<SVGBackend<'_>, Shift>, map: &PedalMap, low: bool, title: &str) {
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 14).into_font().style(FontStyle::Bold))
        .margin(10)
        .margin_right(24)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..V_MAX_KMH, 0.0..1.0)
        .unwrap();
    let speeds: Vec<f64> = (0..=320).map(|i| i as f64 * 0.5).collect();
    // Regions: series above the rising border (yellow), electric below the falling one
    // (dark blue), the hysteresis band between (grey).
    let rise: Vec<(f64, f64)> = speeds.iter().map(|&v| (v, map.series_borders(v / 3.6, low).0)).collect();
    let fall: Vec<(f64, f64)> = speeds.iter().map(|&v| (v, map.series_borders(v / 3.6, low).1)).collect();
    let mut series = rise.clone();
    series.extend([(V_MAX_KMH, 1.0), (0.0, 1.0)]);
    let mut electric = fall.clone();
    electric.extend([(V_MAX_KMH, 0.0), (0.0, 0.0)]);
    let mut band = rise.clone();
    band.extend(fall.iter().rev());
    for (pts, fill) in [(series, 0xf5d742), (electric, 0x1f4e9c), (band, 0xc8c8c8)] {
        chart.draw_series(std::iter::once(Polygon::new(pts, rgb(fill).mix(0.85).filled()))).unwrap();
    }
    chart.draw_series(LineSeries::new(rise, rgb(0xa05a00).stroke_width(2))).unwrap();
    chart.draw_series(DashedLineSeries::new(fall, 6, 3, BLACK.stroke_width(2))).unwrap();
    // Parallel windows (brown): entry (filled) and exit (dashed outline).
    let ((v0, v1), (p0, p1)) = (map.parallel_speed_enter, map.parallel_pedal_enter);
    chart
        .draw_series(std::iter::once(Rectangle::new([(v0 * 3.6, p0), (v1 * 3.6, p1)], rgb(0x8b5a2b).mix(0.8).filled())))
        .unwrap();
    chart
        .draw_series(std::iter::once(Rectangle::new([(v0 * 3.6, p0), (v1 * 3.6, p1)], rgb(0x4a2c10).stroke_width(1))))
        .unwrap();
    let ((v0, v1), (p0, p1)) = (map.parallel_speed_exit, map.parallel_pedal_exit);
    let outline = vec![(v0 * 3.6, p0), (v1 * 3.6, p0), (v1 * 3.6, p1), (v0 * 3.6, p1), (v0 * 3.6, p0)];
    chart.draw_series(DashedLineSeries::new(outline, 4, 3, rgb(0x4a2c10).stroke_width(1))).unwrap();
    // Labels.
    for (v, p, text, colour) in
        [(25.0, 0.85, "series", BLACK), (20.0, 0.05, "electric", WHITE), (117.0, 0.19, "parallel", WHITE)]
    {
        let style = (FONT, 12).into_font().style(FontStyle::Bold).color(&colour);
        chart.draw_series(std::iter::once(Text::new(text, (v, p), style))).unwrap();
    }
    chart
        .configure_mesh()
        .disable_mesh()
        .x_labels(9)
        .y_labels(6)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|p| format!("{p:.1}"))
        .label_style((FONT, 12))
        .x_desc("vehicle speed [km/h]")
        .y_desc("accelerator pedal [1]")
        .draw()
        .unwrap();
    chart.plotting_area().draw(&Rectangle::new([(0.0, 0.0), (V_MAX_KMH, 1.0)], BLACK.stroke_width(1))).unwrap();
}

/// The three maps side by side: high SOC for the initial layout and for the driveability
/// controller, low SOC (both layouts).
fn picture(map: &PedalMap) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (3 * PANEL_W, PANEL_H + LEGEND_H)).into_drawing_area();
        root.fill(&WHITE).unwrap();
        let (panels, legend) = root.split_vertically(PANEL_H);
        let (left, rest) = panels.split_horizontally(PANEL_W);
        let (middle, right) = rest.split_horizontally(PANEL_W);
        let initial = map.clone().for_initial_layout(true);
        let driveability = map.clone().for_initial_layout(false);
        panel(&left, &initial, false, "high SOC, initial layout (Fig. 3.16 variant)");
        panel(&middle, &driveability, false, "high SOC, driveability controller");
        panel(&right, map, true, "low SOC, both (Fig. 3.17 variant)");
        // Legend: a swatch and a text per item, three a row.
        let items = [
            (0xa05a00, "line", "electric → series (rising pedal)"),
            (0x000000, "dash", "series → electric (falling pedal)"),
            (0xc8c8c8, "fill", "hysteresis band: mode holds"),
            (0x8b5a2b, "fill", "parallel entry window (|a| ≤ 0.3 m/s²)"),
            (0x4a2c10, "dash", "parallel exit window"),
        ];
        let text = (FONT, 12).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
        for (i, (colour, kind, label)) in items.iter().enumerate() {
            let (x, y) = (60 + (i % 3) as i32 * 330, 20 + (i / 3) as i32 * 20);
            let c = rgb(*colour);
            match *kind {
                "fill" => legend.draw(&Rectangle::new([(x, y - 5), (x + 28, y + 5)], c.filled())).unwrap(),
                "dash" => {
                    for k in 0..4 {
                        legend
                            .draw(&PathElement::new(vec![(x + 8 * k, y), (x + 8 * k + 5, y)], c.stroke_width(2)))
                            .unwrap();
                    }
                }
                _ => legend.draw(&PathElement::new(vec![(x, y), (x + 28, y)], c.stroke_width(2))).unwrap(),
            }
            legend.draw_text(label, &text, (x + 36, y)).unwrap();
        }
        root.present().unwrap();
    }
    svg.push('\n');
    svg
}

#[test]
fn pedal_map_picture_is_up_to_date() {
    let data = VehicleData::default_data().unwrap();
    let svg = picture(&PedalMap::from_data(&data));
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/figures/pedal_map.svg");
    if std::env::var_os("UPDATE_FIGURES").is_some() {
        std::fs::write(&path, &svg).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == svg,
        "{} differs from the data; regenerate with UPDATE_FIGURES=1 cargo test --release -p hev_controller --test figures",
        path.display()
    );
}
