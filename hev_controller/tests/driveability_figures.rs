//! The engine-speed lines of docs/driveability.md (`docs/figures/engine_speed_lines.svg`),
//! drawn from the data file with plotters' SVG backend: ω_ICE,target = f(v, style) for styles 0
//! (eco), 0.25, 0.5 (normal), 0.75, 1 (sporty), and beside them the sporty pedal gain over the
//! EM speed (Fig. 3.37). The test fails when the committed picture differs from what the data
//! give; regenerate with
//! `UPDATE_FIGURES=1 cargo test --release -p hev_controller --test driveability_figures`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use hev_controller::engine_speed::EngineSpeed;
use hev_controller::pedal_response::PedalResponse;
use hev_data::VehicleData;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

const PANEL_W: u32 = 560; // one panel with its labels
const PANEL_H: u32 = 400;
const NOTE_H: u32 = 40;
const FONT: &str = "sans-serif";

fn rgb(hex: u32) -> RGBColor {
    RGBColor((hex >> 16) as u8, (hex >> 8) as u8, hex as u8)
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A panel's chart: title, axis labels, `x_ticks`/`y_ticks` tick labels (with `y_decimals`),
/// grid and frame over `x` × `y`.
#[allow(clippy::too_many_arguments)]
fn chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    x: (f64, f64, usize),
    y: (f64, f64, usize),
    y_decimals: usize,
) -> Chart<'a, 'b> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 14).into_font().style(FontStyle::Bold))
        .margin(10)
        .margin_right(24)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .unwrap();
    chart
        .configure_mesh()
        .light_line_style(TRANSPARENT)
        .bold_line_style(rgb(0xdddddd))
        .x_labels(x.2)
        .y_labels(y.2)
        .x_label_formatter(&|v| format!("{v:.0}"))
        .y_label_formatter(&|v| format!("{v:.y_decimals$}"))
        .label_style((FONT, 12))
        .x_desc(x_desc)
        .y_desc(y_desc)
        .draw()
        .unwrap();
    chart.plotting_area().draw(&Rectangle::new([(x.0, y.0), (x.1, y.1)], BLACK.stroke_width(1))).unwrap();
    chart
}

fn picture(lines: &EngineSpeed, pedal: &PedalResponse) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (2 * PANEL_W, PANEL_H + NOTE_H)).into_drawing_area();
        root.fill(&WHITE).unwrap();
        let (panels, note) = root.split_vertically(PANEL_H);
        let (left, right) = panels.split_horizontally(PANEL_W);
        // Panel 1: engine speed over vehicle speed, one line per style (odd ones dashed).
        let mut c = chart(
            &left,
            "engine-speed lines (Fig. 3.22)",
            "vehicle speed [m/s]",
            "engine speed target [rpm]",
            (0.0, 50.0, 11),
            (0.0, 7000.0, 8),
            0,
        );
        let styles = [
            (0.0, 0x2e7d32, "eco (0)"),
            (0.25, 0x9e9d24, "0.25"),
            (0.5, 0x1565c0, "normal (0.5)"),
            (0.75, 0xef6c00, "0.75"),
            (1.0, 0xc62828, "sporty (1)"),
        ];
        for (k, (style, colour, label)) in styles.iter().enumerate() {
            let pts: Vec<(f64, f64)> =
                (0..=500).map(|i| i as f64 * 0.1).map(|v| (v, lines.target_rpm(v, *style))).collect();
            let line = rgb(*colour).stroke_width(2);
            if k % 2 == 1 {
                c.draw_series(DashedLineSeries::new(pts, 5, 3, line)).unwrap();
            } else {
                c.draw_series(LineSeries::new(pts, line)).unwrap();
            }
            let text = (FONT, 12).into_font().color(&rgb(*colour));
            c.draw_series(std::iter::once(Text::new(*label, (40.5, 2700.0 - 370.0 * k as f64), text))).unwrap();
        }
        // Panel 2: pedal gain over EM speed.
        let mut c = chart(
            &right,
            "pedal response gain (Fig. 3.37)",
            "EM speed [rpm]",
            "accelerator gain",
            (0.0, 12000.0, 7),
            (0.9, 1.6, 8),
            1,
        );
        for (k, (style, colour, label)) in
            [(0.0, 0x2e7d32, "eco"), (0.5, 0x1565c0, "normal"), (1.0, 0xc62828, "sporty")].iter().enumerate()
        {
            let pts: Vec<(f64, f64)> = (0..=600)
                .map(|i| i as f64 * 20.0)
                .map(|r| (r, pedal.gain(r * std::f64::consts::PI / 30.0, *style)))
                .collect();
            c.draw_series(LineSeries::new(pts, rgb(*colour).stroke_width(2))).unwrap();
            let text = (FONT, 12).into_font().color(&rgb(*colour));
            c.draw_series(std::iter::once(Text::new(*label, (9000.0, 1.45 - 0.03 * k as f64), text))).unwrap();
        }
        note.draw_text(
            "drawn from [driveability] of data/hev_default.toml; the adapted pedal is min(1, gain x pedal): full load unchanged",
            &(FONT, 11).into_font().color(&BLACK),
            (70, 10),
        )
        .unwrap();
        root.present().unwrap();
    }
    svg.push('\n');
    svg
}

#[test]
fn engine_speed_picture_is_up_to_date() {
    let data = VehicleData::default_data().unwrap();
    let svg = picture(&EngineSpeed::from_data(&data), &PedalResponse::from_data(&data));
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/figures/engine_speed_lines.svg");
    if std::env::var_os("UPDATE_FIGURES").is_some() {
        std::fs::write(&path, &svg).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == svg,
        "{} differs from the data; regenerate with UPDATE_FIGURES=1 cargo test --release -p hev_controller --test driveability_figures",
        path.display()
    );
}
