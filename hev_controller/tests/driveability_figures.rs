//! The engine-speed lines of docs/driveability.md (`docs/figures/engine_speed_lines.svg`),
//! drawn from the data file by hand-written SVG: ω_ICE,target = f(v, style) for styles 0
//! (eco), 0.25, 0.5 (normal), 0.75, 1 (sporty), and beside them the sporty pedal gain over the
//! EM speed (Fig. 3.37). The test fails when the committed picture differs from what the data
//! give; regenerate with
//! `UPDATE_FIGURES=1 cargo test --release -p hev_controller --test driveability_figures`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::fmt::Write as _;
use std::path::PathBuf;

use hev_controller::engine_speed::EngineSpeed;
use hev_controller::pedal_response::PedalResponse;
use hev_data::VehicleData;

const W: f64 = 460.0;
const HGT: f64 = 300.0;
const ML: f64 = 70.0;
const MT: f64 = 50.0;
const GAP: f64 = 90.0;

fn polyline(svg: &mut String, pts: &[(f64, f64)], style: &str) {
    let d: Vec<String> = pts.iter().map(|(a, b)| format!("{a:.1},{b:.1}")).collect();
    let _ = writeln!(svg, r##"<polyline points="{}" style="{style}"/>"##, d.join(" "));
}

/// Frame, ticks and labels of one panel; `xs`/`ys` are (value, label) ticks mapped by `fx`/`fy`.
#[allow(clippy::too_many_arguments)]
fn axes(
    svg: &mut String,
    x0: f64,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    xs: &[f64],
    ys: &[f64],
    fx: &dyn Fn(f64) -> f64,
    fy: &dyn Fn(f64) -> f64,
) {
    let _ = writeln!(
        svg,
        r##"<text x="{:.1}" y="{:.1}" text-anchor="middle" font-size="14" font-weight="bold">{title}</text>"##,
        x0 + W / 2.0,
        MT - 20.0
    );
    let _ = writeln!(svg, r##"<rect x="{x0:.1}" y="{MT}" width="{W}" height="{HGT}" fill="none" stroke="black"/>"##);
    for &v in xs {
        let _ = writeln!(
            svg,
            r##"<line x1="{0:.1}" y1="{1:.1}" x2="{0:.1}" y2="{2:.1}" stroke="#dddddd"/><text x="{0:.1}" y="{3:.1}" text-anchor="middle">{v}</text>"##,
            fx(v),
            MT,
            MT + HGT,
            MT + HGT + 18.0
        );
    }
    for &p in ys {
        let _ = writeln!(
            svg,
            r##"<line x1="{0:.1}" y1="{1:.1}" x2="{2:.1}" y2="{1:.1}" stroke="#dddddd"/><text x="{3:.1}" y="{4:.1}" text-anchor="end">{p}</text>"##,
            x0,
            fy(p),
            x0 + W,
            x0 - 6.0,
            fy(p) + 4.0
        );
    }
    let _ = writeln!(
        svg,
        r##"<text x="{:.1}" y="{:.1}" text-anchor="middle">{xlabel}</text>"##,
        x0 + W / 2.0,
        MT + HGT + 40.0
    );
    let _ = writeln!(
        svg,
        r##"<text x="{0:.1}" y="{1:.1}" text-anchor="middle" transform="rotate(-90 {0:.1} {1:.1})">{ylabel}</text>"##,
        x0 - 50.0,
        MT + HGT / 2.0
    );
}

fn picture(lines: &EngineSpeed, pedal: &PedalResponse) -> String {
    let mut svg = String::new();
    let total_w = ML + 2.0 * W + GAP + 40.0;
    let total_h = MT + HGT + 110.0;
    let _ = writeln!(
        svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="{total_w}" height="{total_h}" viewBox="0 0 {total_w} {total_h}" font-family="sans-serif" font-size="12">"##
    );
    let _ = writeln!(svg, r##"<rect width="100%" height="100%" fill="white"/>"##);
    // Panel 1: engine speed over vehicle speed.
    let (v_max, rpm_max) = (50.0, 7000.0);
    let fx = |v: f64| ML + v / v_max * W;
    let fy = |r: f64| MT + (1.0 - r / rpm_max) * HGT;
    let xs: Vec<f64> = (0..=10).map(|i| i as f64 * 5.0).collect();
    let ys: Vec<f64> = (0..=7).map(|i| i as f64 * 1000.0).collect();
    axes(
        &mut svg,
        ML,
        "engine-speed lines (Fig. 3.22)",
        "vehicle speed [m/s]",
        "engine speed target [rpm]",
        &xs,
        &ys,
        &fx,
        &fy,
    );
    let colours = [
        (0.0, "#2e7d32", "eco (0)"),
        (0.25, "#9e9d24", "0.25"),
        (0.5, "#1565c0", "normal (0.5)"),
        (0.75, "#ef6c00", "0.75"),
        (1.0, "#c62828", "sporty (1)"),
    ];
    for (k, (style, colour, label)) in colours.iter().enumerate() {
        let pts: Vec<(f64, f64)> =
            (0..=500).map(|i| i as f64 * 0.1).map(|v| (fx(v), fy(lines.target_rpm(v, *style)))).collect();
        let dash = if k % 2 == 1 { ";stroke-dasharray:5,3" } else { "" };
        polyline(&mut svg, &pts, &format!("fill:none;stroke:{colour};stroke-width:2{dash}"));
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" fill="{colour}">{label}</text>"##,
            ML + W - 95.0,
            MT + HGT - 100.0 + k as f64 * 16.0
        );
    }
    // Panel 2: pedal gain over EM speed.
    let x0 = ML + W + GAP;
    let (w_max, g_lo, g_hi) = (12000.0, 0.9, 1.6);
    let gx = |r: f64| x0 + r / w_max * W;
    let gy = |g: f64| MT + (1.0 - (g - g_lo) / (g_hi - g_lo)) * HGT;
    let xs: Vec<f64> = (0..=6).map(|i| i as f64 * 2000.0).collect();
    let ys = [0.9, 1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6];
    axes(&mut svg, x0, "pedal response gain (Fig. 3.37)", "EM speed [rpm]", "accelerator gain", &xs, &ys, &gx, &gy);
    for (k, (style, colour, label)) in
        [(0.0, "#2e7d32", "eco"), (0.5, "#1565c0", "normal"), (1.0, "#c62828", "sporty")].iter().enumerate()
    {
        let pts: Vec<(f64, f64)> = (0..=600)
            .map(|i| i as f64 * 20.0)
            .map(|r| (gx(r), gy(pedal.gain(r * std::f64::consts::PI / 30.0, *style))))
            .collect();
        polyline(&mut svg, &pts, &format!("fill:none;stroke:{colour};stroke-width:2"));
        let _ = writeln!(
            svg,
            r##"<text x="{:.1}" y="{:.1}" fill="{colour}">{label}</text>"##,
            x0 + 20.0,
            MT + 20.0 + k as f64 * 16.0
        );
    }
    let _ = writeln!(
        svg,
        r##"<text x="{:.1}" y="{:.1}" font-size="11">drawn from [driveability] of data/hev_default.toml; the adapted pedal is min(1, gain x pedal): full load unchanged</text>"##,
        ML,
        MT + HGT + 70.0
    );
    svg.push_str("</svg>\n");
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
