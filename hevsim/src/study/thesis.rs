//! The thesis-vs-ours rows: every number the thesis states for a figure or table of its
//! result chapter, next to ours from the runs.

use super::*;

pub(super) type Getter<'a> = dyn Fn(&str) -> Result<&'a RunResult, String> + 'a;

pub(super) fn row(
    id: &str,
    quantity: &str,
    thesis: &str,
    thesis_value: &str,
    ours: Vec<(String, f64)>,
    unit: &str,
) -> ComparisonRow {
    ComparisonRow {
        id: id.to_owned(),
        quantity: quantity.to_owned(),
        thesis: thesis.to_owned(),
        thesis_value: thesis_value.to_owned(),
        ours: ours
            .iter()
            .map(|(k, v)| {
                let v = if v.is_finite() { fmt(*v) } else { "none".to_owned() };
                if k.is_empty() {
                    v
                } else {
                    format!("{k} {v}")
                }
            })
            .collect::<Vec<_>>()
            .join(" / "),
        ours_values: ours.iter().map(|x| x.1).filter(|v| v.is_finite()).collect(),
        unit: unit.to_owned(),
    }
}

/// A number with about three significant digits.
pub(super) fn fmt(v: f64) -> String {
    let a = v.abs();
    let decimals = if (v.fract() == 0.0 && a < 1e6) || a >= 100.0 {
        0
    } else if a >= 10.0 {
        1
    } else {
        3
    };
    format!("{v:.decimals$}")
}

pub(super) fn manoeuvre_rows(get: &Getter) -> Result<Vec<ComparisonRow>, String> {
    let t = |m: &str, l: &Layout| get(&format!("{m}-{}", l.key)).map(|r| &r.trace);
    let each = |m: &str, f: &dyn Fn(&Trace) -> f64| -> Result<Vec<(String, f64)>, String> {
        MANOEUVRE_LAYOUTS.iter().map(|l| Ok((l.key.to_owned(), f(t(m, l)?)))).collect()
    };
    let two = |m: &str, f: &dyn Fn(&Trace) -> f64| -> Result<Vec<(String, f64)>, String> {
        Ok(vec![("initial".to_owned(), f(t(m, &INITIAL)?)), ("sporty".to_owned(), f(t(m, &SPORTY)?))])
    };
    let mut rows = Vec::new();
    // Fig. 4.4: full load identical across styles.
    let reference = t("full-load", &INITIAL)?;
    let top = max_of(&reference.v);
    let mut diffs = Vec::new();
    for l in [ECO, NORMAL, SPORTY] {
        let tr = t("full-load", &l)?;
        let worst = reference.v.iter().zip(&tr.v).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        diffs.push((l.key.to_owned(), 100.0 * worst / top));
    }
    rows.push(row(
        "Fig. 4.4",
        "full load: largest velocity difference to the initial layout, % of top speed",
        "§4.2: \"the acceleration behavior [is] equal for all driving styles\"",
        "0 (identical)",
        diffs,
        "%",
    ));
    rows.push(row(
        "Fig. 4.4",
        "full load: 0–100 km/h time",
        "§4.2: not given (figure only)",
        "–",
        each("full-load", &|t| t.time_0_100().unwrap_or(f64::NAN))?,
        "s",
    ));
    rows.push(row(
        "Fig. 4.5",
        "full load: EM speed at 30 s",
        "§4.2: \"an almost linear increase in the angular speed\"",
        "–",
        two("full-load", &|t| t.value_at(&t.w_em, 30.0) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.6",
        "full load: largest EM power",
        "Table 4.1: \"Maximum EM Power 124 kW\"; §4.2: first plateau 5–10 s, then a second, lower one",
        "124",
        two("full-load", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    rows.push(row(
        "Fig. 4.6",
        "full load: mean EM power 5–10 s / 20–30 s (initial layout)",
        "§4.2: \"after reaching the first plateau between seconds 5 and 10, the power drops to a second plateau\"",
        "–",
        {
            let tr = t("full-load", &INITIAL)?;
            vec![
                ("5–10 s".to_owned(), tr.mean_between(&tr.p_em, 5.0, 10.0) / 1e3),
                ("20–30 s".to_owned(), tr.mean_between(&tr.p_em, 20.0, 30.0) / 1e3),
            ]
        },
        "kW",
    ));
    rows.push(row(
        "Fig. 4.7",
        "full load: velocity at which the ICE reaches its maximum speed (98 %)",
        "§4.2: \"the maximum ICE speed is reached at about 17 m/s\"",
        "17",
        two("full-load", &|t| t.speed_at_ice_max().unwrap_or(f64::NAN))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.8",
        "80 % load: ICE speed when passing 10 m/s",
        "§4.2: \"sporty drivers benefit from an engine speed of 4000 rpm at about 10 m/s\"",
        "sporty 4000",
        two("load-80", &|t| t.w_ice_at_speed(10.0).unwrap_or(f64::NAN) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.9",
        "80 % load: velocity at 10 s",
        "§4.2: \"not only the velocity but also the acceleration is improved compared with the basis layout\"",
        "sporty > initial",
        two("load-80", &|t| t.value_at(&t.v, 10.0))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.10",
        "80 % load: EM speed at 10 s",
        "§4.2: \"the EM angular speed … directly correlates with the vehicle velocity\"",
        "–",
        two("load-80", &|t| t.value_at(&t.w_em, 10.0) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.11",
        "80 % load: largest EM power",
        "§4.2: \"the initial layout only provided about 100 kW, sporty drivers benefit from approximately 120 kW\"",
        "initial 100 / sporty 120",
        two("load-80", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    let start = |l: &Layout| -> Result<(String, f64), String> {
        Ok((l.key.to_owned(), t("load-50", l)?.ice_start_speed().unwrap_or(f64::NAN)))
    };
    rows.push(row(
        "Fig. 4.12",
        "50 % load: velocity at the ICE start",
        "§4.2: \"for eco drivers the ICE is started at a speed of 13 m/s, sporty drivers have an ICE starting speed of about 7 m/s\"",
        "eco 13 / sporty 7",
        vec![start(&INITIAL)?, start(&ECO)?, start(&NORMAL)?, start(&SPORTY)?],
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.13",
        "50 % load: velocity at 20 s",
        "§4.2: \"normal and sporty drivers reach higher velocities than the initial layout\"",
        "normal, sporty > initial",
        each("load-50", &|t| t.value_at(&t.v, 20.0))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.14",
        "50 % load: EM speed at 20 s",
        "§4.2: \"the EM angular velocity … also needs to be greater for these driving styles\"",
        "normal, sporty > initial",
        each("load-50", &|t| t.value_at(&t.w_em, 20.0) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.15",
        "50 % load: largest EM power",
        "§4.2: \"the ICE has to be started up earlier when demanding more power from the EM\"",
        "–",
        each("load-50", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    rows.push(row(
        "Fig. 4.16",
        "pedal kick: ICE starts",
        "§4.2: \"sporty and normal drivers provoke an immediate start-up of the engine, the ICE remains switched off for eco drivers\"",
        "eco 0 / normal ≥ 1 / sporty ≥ 1",
        MANOEUVRE_LAYOUTS
            .iter()
            .map(|l| Ok((l.key.to_owned(), get(&format!("pedal-kick-{}", l.key))?.summary.ice_starts as f64)))
            .collect::<Result<_, String>>()?,
        "1",
    ));
    rows.push(row(
        "Fig. 4.17",
        "pedal kick: top velocity",
        "§4.2: \"the increased velocity for normal and sporty drivers\"",
        "normal, sporty > initial",
        each("pedal-kick", &|t| max_of(&t.v))?,
        "m/s",
    ));
    rows.push(row(
        "Fig. 4.18",
        "pedal kick: largest EM speed",
        "§4.2: \"sporty drivers cause the EM to rev up to about 3100 rpm whereas the initial layout produces … about 2200 rpm\"",
        "initial 2200 / sporty 3100",
        two("pedal-kick", &|t| max_of(&t.w_em) * RPM)?,
        "rpm",
    ));
    rows.push(row(
        "Fig. 4.19",
        "pedal kick: largest EM power",
        "§4.2: \"for sporty drivers the EM delivers about 80 kW, whereas the initial layout only produces close to 40 kW\"",
        "initial 40 / sporty 80",
        two("pedal-kick", &|t| max_of(&t.p_em) / 1e3)?,
        "kW",
    ));
    Ok(rows)
}

/// The thesis's numbers per cycle figure: (fuel [l], final SOC, statement).
pub(super) const THESIS_CYCLE: [(f64, &str, &str); 5] = [
    (5.8, "0.92", "§4.3: \"a total amount of 5.8 litres is used\"; \"the SOC to be 0.92 at the end of the cycle\"; \"frequent mode shifts occur\""),
    (4.4, "about 0.5", "§4.3: \"4.4 litres of fuel were consumed\"; SOC \"about 0.5 at 3646 s\"; ICE state \"almost identical\" to the initial layout's"),
    (4.0, "about 0.5", "§4.3: \"a total fuel consumption of 4 litres … a saving of 31 %\" against the initial layout"),
    (2.6, "0.3", "§4.3: \"reduced to 2.6 litres … a final SOC of 0.3\"; the PCS \"reduces the frequency of the mode shifts\""),
    (3.2, "0.3", "§4.3: \"normal drivers consume a total amount of 3.2 litres … eco drivers 2.6 litres\" (19 % less)"),
];
/// The thesis's cycle (Graz, §4.1): 46.3 km.
pub(super) const THESIS_CYCLE_KM: f64 = 46.3;

pub(super) fn cycle_rows(key: &str, label: &str, get: &Getter, quick: bool) -> Result<Vec<ComparisonRow>, String> {
    let mut rows = Vec::new();
    let note = if quick { " [--quick: shortened cycle]" } else { "" };
    let first = get(&format!("{key}-initial"))?;
    rows.push(row(
        &format!("§4.1 ({label})"),
        &format!("distance error of the dynamic model against the cycle, initial layout{note}"),
        "§4.1 / SPEC §8: 3.4 % at 1 ms (thesis)",
        "3.4",
        vec![(String::new(), 100.0 * first.summary.distance_error_rel)],
        "%",
    ));
    for (k, l) in CYCLE_LAYOUTS.iter().enumerate() {
        let s = &get(&format!("{key}-{}", l.key))?.summary;
        let (fuel, soc, quote) = THESIS_CYCLE[k];
        let id = format!("Fig. 4.{} ({label})", 20 + k);
        rows.push(row(
            &id,
            &format!("{}: fuel, and per 100 km (thesis: over its 46.3 km){note}", l.label),
            quote,
            &format!("{fuel} l / {:.1} l/100 km", 100.0 * fuel / THESIS_CYCLE_KM),
            vec![("".to_owned(), s.fuel_l), ("per 100 km".to_owned(), s.fuel_l_per_100km)],
            "l, l/100 km",
        ));
        rows.push(row(
            &id,
            &format!("{}: SOC-corrected fuel per 100 km{note}", l.label),
            "§4.3: \"the final SOC has to be weighted and converted to a fuel equivalent\" (no number)",
            "–",
            vec![(String::new(), s.fuel_l_per_100km_soc_corrected)],
            "l/100 km",
        ));
        rows.push(row(
            &id,
            &format!("{}: final SOC (from 0.9) and ICE starts{note}", l.label),
            quote,
            &format!("SOC {soc}"),
            vec![("SOC".to_owned(), s.soc_final), ("starts".to_owned(), s.ice_starts as f64)],
            "1",
        ));
    }
    let fuel = |k: &str| get(&format!("{key}-{k}")).map(|r| r.summary.fuel_l);
    rows.push(row(
        &format!("Fig. 4.22 ({label})"),
        &format!("fuel saving of driveability eco against the initial layout{note}"),
        "§4.3: \"a saving of 31 %\" (without considering the final SOC)",
        "31",
        vec![(String::new(), 100.0 * (1.0 - fuel("eco")? / fuel("initial")?))],
        "%",
    ));
    rows.push(row(
        &format!("Fig. 4.24 ({label})"),
        &format!("fuel saving of PCS eco against PCS normal{note}"),
        "§4.3: \"for eco drivers this is equal to a fuel saving potential of 19 %\"",
        "19",
        vec![(String::new(), 100.0 * (1.0 - fuel("pcs-eco")? / fuel("pcs-normal")?))],
        "%",
    ));
    Ok(rows)
}

pub(super) type ProposalFigure = (String, Figure, String);

pub(super) fn proposal(
    data: &hev_data::VehicleData,
    get: &Getter,
) -> Result<(Vec<ComparisonRow>, Vec<ProposalFigure>), String> {
    let line = data.engine.ecvt_line(data.strategy.ecvt_line_points.value as usize);
    let p_em = data.traction_machine.power_max.value;
    let p_bat_now = data.battery.power_discharge_max.value;
    let p_bat_new = PROPOSED_DISCHARGE_LIMIT_W;
    let (ice_now, ice_new) = (p_em - p_bat_now, p_em - p_bat_new);
    let (w_now, w_new) = (line.speed_at_power(ice_now), line.speed_at_power(ice_new));
    let mut rows = vec![
        row(
            "Table 4.1",
            "maximum EM power / battery discharge limitation, current / proposed (data file)",
            "Table 4.1: \"Maximum EM Power 124 kW; Battery current discharge limitation 80 kW; Proposed … 90 kW\"",
            "124 / 80 / 90",
            vec![
                ("EM".to_owned(), p_em / 1e3),
                ("current".to_owned(), p_bat_now / 1e3),
                ("proposed".to_owned(), p_bat_new / 1e3),
            ],
            "kW",
        ),
        row(
            "Table 4.1",
            "ICE power needed at full EM power, P_EM,max − P_bat,max, current / proposed",
            "§4.4 (4.3), (4.4): \"P_ICE,current = 124 − 80 = 44 kW\", \"P_ICE,proposed = 124 − 90 = 34 kW\"",
            "44 / 34",
            vec![("current".to_owned(), ice_now / 1e3), ("proposed".to_owned(), ice_new / 1e3)],
            "kW",
        ),
        row(
            "Table 4.1",
            "ICE speed on the eCVT line for that power, current / proposed",
            "§4.4: \"the ICE has to be operated at about 3800 rpm … only … at approximately 3000 rpm for the proposed layout\"",
            "3800 / 3000",
            vec![("current".to_owned(), w_now * RPM), ("proposed".to_owned(), w_new * RPM)],
            "rpm",
        ),
        row(
            "Table 4.1",
            "BSFC on the eCVT line at that point, current / proposed",
            "§4.4: \"3000 rpm correspond to a BSFC of 220 g/kWh (best operating point) whereas 3800 rpm deteriorate the BSFC\"",
            "> 220 / 220",
            vec![
                ("current".to_owned(), line.bsfc_at_power(ice_now)),
                ("proposed".to_owned(), line.bsfc_at_power(ice_new)),
            ],
            "g/kWh",
        ),
    ];
    let mut run_figs = Vec::new();
    for (m, what) in PROPOSAL_MANOEUVRES {
        let mut v_panel = Panel::new("velocity [m/s]");
        let mut ice_panel = Panel::new("ICE speed [rpm]");
        let mut bat_panel = Panel::new("battery power [kW]");
        for l in [INITIAL, NORMAL] {
            let now = get(&format!("{m}-{}", l.key))?;
            let new = get(&format!("{m}-90kW-{}", l.key))?;
            let pick = |f: &dyn Fn(&RunResult) -> f64| vec![("80 kW".to_owned(), f(now)), ("90 kW".to_owned(), f(new))];
            rows.push(row(
                "Table 4.1",
                &format!("{what}, {}: 0–100 km/h time, 80 / 90 kW battery", l.label),
                "§4.4: not given (the proposal is argued from the eCVT line)",
                "–",
                pick(&|r| r.trace.time_0_100().unwrap_or(f64::NAN)),
                "s",
            ));
            rows.push(row(
            "Table 4.1",
            &format!("{what}, {}: mean ICE speed while the ICE runs, 80 / 90 kW battery", l.label),
            "§4.4: a more capable battery \"would lead to less frequent ICE starts … and help operating the ICE at lower rpm\"",
            "lower with 90 kW",
            pick(&|r| {
                let (s, n) =
                    r.trace.w_ice.iter().zip(&r.trace.ice_on).filter(|(_, on)| **on > 0.5).fold((0.0, 0), |(s, n), (w, _)| (s + w, n + 1));
                if n == 0 {
                    0.0
                } else {
                    s / n as f64 * RPM
                }
            }),
            "rpm",
        ));
            rows.push(row(
                "Table 4.1",
                &format!("{what}, {}: velocity at the ICE start, 80 / 90 kW battery", l.label),
                "§4.4: \"less frequent ICE starts\" (later start)",
                "later with 90 kW",
                pick(&|r| r.trace.ice_start_speed().unwrap_or(f64::NAN)),
                "m/s",
            ));
            rows.push(row(
                "Table 4.1",
                &format!("{what}, {}: largest battery discharge power, 80 / 90 kW battery", l.label),
                "Table 4.1: the limit (the run shows whether the controller and plant use it)",
                "80 / 90",
                pick(&|r| r.summary.p_bat_max_w / 1e3),
                "kW",
            ));
            let colour = l.color();
            for (r, tag, dashed) in [(now, "80 kW", false), (new, "90 kW", true)] {
                let t = &r.trace;
                let mk = |pts| {
                    let s = Series::line(format!("{} {tag}", l.key), colour, pts);
                    if dashed {
                        s.dashed()
                    } else {
                        s
                    }
                };
                v_panel.series.push(mk(t.series(&t.time, &t.v, 1.0)));
                ice_panel.series.push(mk(t.series(&t.time, &t.w_ice, RPM)));
                bat_panel.series.push(mk(t.series(&t.time, &t.p_bat, 1e-3)));
            }
        }
        run_figs.push((
            format!("table4_1_{m}.svg"),
            Figure::new(format!("Table 4.1: {what} with 80 kW and 90 kW battery discharge limit"), "time [s]")
                .with(v_panel)
                .with(ice_panel)
                .with(bat_panel),
            format!("{what} manoeuvre with the default (80 kW) and the proposed (90 kW) battery discharge limit"),
        ));
    }
    let ecvt: Vec<(f64, f64)> = line.power.iter().zip(&line.speed).map(|(p, w)| (p / 1e3, w * RPM)).collect();
    let fig_line =
        Figure::new("Table 4.1: eCVT target line and the ICE power needed at full EM power", "ICE power [kW]").with(
            Panel::new("ICE speed [rpm]")
                .with(Series::line("eCVT line (data)", "#000000", ecvt))
                .with(Series::line("80 kW battery", "#d62728", vec![(ice_now / 1e3, w_now * RPM)]).with_markers())
                .with(Series::line("90 kW battery", "#2ca02c", vec![(ice_new / 1e3, w_new * RPM)]).with_markers()),
        );
    let mut figs = vec![(
        "table4_1_ecvt_line.svg".to_owned(),
        fig_line,
        "eCVT target line from the data file's BSFC map, with the ICE power needed at full EM power for \
                 80 and 90 kW battery discharge limit (thesis (4.3), (4.4))"
            .to_owned(),
    )];
    figs.extend(run_figs);
    Ok((rows, figs))
}
