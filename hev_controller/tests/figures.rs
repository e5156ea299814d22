//! The pedal-map picture of docs/strategy.md (`docs/figures/pedal_map.svg`), drawn from the
//! data file by hand-written SVG. The test fails when the committed picture differs from
//! what the data give; regenerate with
//! `UPDATE_FIGURES=1 cargo test --release -p hev_controller --test figures`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::fmt::Write as _;
use std::path::PathBuf;

use hev_controller::pedal_map::PedalMap;
use hev_data::VehicleData;

const W: f64 = 460.0; // panel width
const HGT: f64 = 300.0; // panel height
const ML: f64 = 60.0; // left margin
const MT: f64 = 50.0; // top margin
const GAP: f64 = 80.0;
const V_MAX_KMH: f64 = 160.0;

fn x(panel: usize, v_kmh: f64) -> f64 {
    ML + panel as f64 * (W + GAP) + v_kmh / V_MAX_KMH * W
}

fn y(p: f64) -> f64 {
    MT + (1.0 - p) * HGT
}

fn polyline(svg: &mut String, pts: &[(f64, f64)], style: &str) {
    let d: Vec<String> = pts.iter().map(|(a, b)| format!("{a:.1},{b:.1}")).collect();
    let _ = writeln!(svg, r##"<polyline points="{}" style="{style}"/>"##, d.join(" "));
}

fn picture(map: &PedalMap) -> String {
    let mut svg = String::new();
    let total_w = ML + 2.0 * W + GAP + 40.0;
    let total_h = MT + HGT + 110.0;
    let _ = writeln!(
        svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{total_w}" height="{total_h}" viewBox="0 0 {total_w} {total_h}" font-family="sans-serif" font-size="12">"##
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="white"/>"##);
    let speeds: Vec<f64> = (0..=320).map(|i| i as f64 * 0.5).collect();
    for (panel, low) in [(0usize, false), (1usize, true)] {
        let title = if low { "low SOC (Fig. 3.17 variant)" } else { "high SOC (Fig. 3.16 variant)" };
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="14" font-weight="bold">{title}</text>"##,
            x(panel, V_MAX_KMH / 2.0),
            MT - 20.0
        );
        // Regions: series above the rising border (yellow), electric below the falling one
        // (dark blue), the hysteresis band between (hatched grey).
        let rise: Vec<(f64, f64)> =
            speeds.iter().map(|&v| (x(panel, v), y(map.series_borders(v / 3.6, low).0))).collect();
        let fall: Vec<(f64, f64)> =
            speeds.iter().map(|&v| (x(panel, v), y(map.series_borders(v / 3.6, low).1))).collect();
        let mut series = rise.clone();
        series.push((x(panel, V_MAX_KMH), y(1.0)));
        series.push((x(panel, 0.0), y(1.0)));
        let mut electric = fall.clone();
        electric.push((x(panel, V_MAX_KMH), y(0.0)));
        electric.push((x(panel, 0.0), y(0.0)));
        let mut band = rise.clone();
        band.extend(fall.iter().rev());
        for (pts, fill) in [(&series, "#f5d742"), (&electric, "#1f4e9c"), (&band, "#c8c8c8")] {
            let d: Vec<String> = pts.iter().map(|(a, b)| format!("{a:.1},{b:.1}")).collect();
            let _ = writeln!(svg, r##"<polygon points="{}" fill="{fill}" fill-opacity="0.85"/>"##, d.join(" "));
        }
        polyline(&mut svg, &rise, "fill:none;stroke:#a05a00;stroke-width:2");
        polyline(&mut svg, &fall, "fill:none;stroke:#000000;stroke-width:2;stroke-dasharray:6,3");
        // Parallel windows (brown): entry (solid) and exit (dashed).
        let (v0, v1) = map.parallel_speed_enter;
        let (p0, p1) = map.parallel_pedal_enter;
        let _ = writeln!(
            svg,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#8b5a2b" fill-opacity="0.8" stroke="#4a2c10" stroke-width="1.5"/>"##,
            x(panel, v0 * 3.6),
            y(p1),
            x(panel, v1 * 3.6) - x(panel, v0 * 3.6),
            y(p0) - y(p1)
        );
        let (v0, v1) = map.parallel_speed_exit;
        let (p0, p1) = map.parallel_pedal_exit;
        let _ = writeln!(
            svg,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#4a2c10" stroke-width="1.5" stroke-dasharray="4,3"/>"##,
            x(panel, v0 * 3.6),
            y(p1),
            x(panel, v1 * 3.6) - x(panel, v0 * 3.6),
            y(p0) - y(p1)
        );
        // Labels.
        for (v, p, text, colour) in [
            (25.0, 0.85, "series", "#000000"),
            (20.0, 0.05, "electric", "#ffffff"),
            (117.0, 0.19, "parallel", "#ffffff"),
        ] {
            let _ = writeln!(
                svg,
                r##"<text x="{:.1}" y="{:.1}" fill="{colour}" font-weight="bold">{text}</text>"##,
                x(panel, v),
                y(p)
            );
        }
        // Axes, ticks and grid.
        let _ = writeln!(
            svg,
            r##"<rect x="{:.1}" y="{MT}" width="{W}" height="{HGT}" fill="none" stroke="black"/>"##,
            x(panel, 0.0)
        );
        for i in 0..=8 {
            let v = i as f64 * 20.0;
            let _ = writeln!(
                svg,
                r##"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="black"/><text x="{0:.1}" y="{3:.1}" text-anchor="middle">{v:.0}</text>"##,
                x(panel, v),
                y(0.0),
                y(0.0) + 5.0,
                y(0.0) + 18.0
            );
        }
        for i in 0..=5 {
            let p = i as f64 * 0.2;
            let _ = writeln!(
                svg,
                r##"<line x1="{0:.1}" y1="{1:.1}" x2="{2:.1}" y2="{1:.1}" stroke="black"/><text x="{3:.1}" y="{4:.1}" text-anchor="end">{p:.1}</text>"##,
                x(panel, 0.0) - 5.0,
                y(p),
                x(panel, 0.0),
                x(panel, 0.0) - 8.0,
                y(p) + 4.0
            );
        }
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" text-anchor="middle">vehicle speed [km/h]</text>"##,
            x(panel, V_MAX_KMH / 2.0),
            y(0.0) + 36.0
        );
        let (lx, ly) = (x(panel, 0.0) - 42.0, y(0.5));
        let _ = writeln!(
            svg,
            r##"<text x="{lx:.1}" y="{ly:.1}" text-anchor="middle" transform="rotate(-90 {lx:.1} {ly:.1})">accelerator pedal [1]</text>"##
        );
    }
    // Legend.
    let ly = MT + HGT + 62.0;
    let items = [
        ("#a05a00", "", "electric → series (rising pedal)"),
        ("#000000", "6,3", "series → electric (falling pedal)"),
        ("#c8c8c8", "fill", "hysteresis band: mode holds"),
        ("#8b5a2b", "fill", "parallel entry window (|a| ≤ 0.3 m/s²)"),
        ("#4a2c10", "4,3", "parallel exit window"),
    ];
    for (i, (colour, dash, text)) in items.iter().enumerate() {
        let lx = ML + (i % 3) as f64 * 330.0;
        let yy = ly + (i / 3) as f64 * 20.0;
        if *dash == "fill" {
            let _ =
                writeln!(svg, r##"<rect x="{lx:.1}" y="{:.1}" width="28" height="10" fill="{colour}"/>"##, yy - 9.0);
        } else {
            let _ = writeln!(
                svg,
                r##"<line x1="{lx:.1}" y1="{0:.1}" x2="{1:.1}" y2="{0:.1}" stroke="{colour}" stroke-width="2" stroke-dasharray="{dash}"/>"##,
                yy - 4.0,
                lx + 28.0
            );
        }
        let _ = writeln!(svg, r##"<text x="{:.1}" y="{yy:.1}">{text}</text>"##, lx + 36.0);
    }
    svg.push_str("</svg>\n");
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
