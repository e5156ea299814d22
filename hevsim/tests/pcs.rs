//! The predictive charging strategy (strategy 2, issue #7) in closed loop through the master:
//! the HCU FMU reads the cycle, solves the DP at initialisation and follows its policy.
//! Release builds only in practice (2 × WLTC is 3.6 million steps per run).
//!
//! Measured figures (printed by each test) are in docs/pcs.md.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::OnceLock;

use hevsim::cosim::{CoSimulation, Config, Setting, Stimulus, Totals};
use hevsim::cycle::CycleStimulus;

const SOC_INIT: f64 = 0.9;
const SOC_FINAL: f64 = 0.3;
const ECO: f64 = 0.0;
const NORMAL: f64 = 0.5;
/// SOC grid of the PCS runs.
const PCS_GRID: i32 = 256;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn cycle_path(name: &str) -> PathBuf {
    root().join("cycles").join(format!("{name}.csv"))
}

/// The settings of a run of `strategy` with the fixed `style` from [`SOC_INIT`].
fn layout_from_soc_init(strategy: i32, style: f64) -> Vec<Setting> {
    let mut settings = vec![Setting { name: "hcu.strategy".into(), value: strategy.to_string() }];
    settings.extend(hevsim::layout::fixed_style(style));
    settings.push(Setting { name: "soc_init".into(), value: SOC_INIT.to_string() });
    settings
}

/// A closed-loop run and its per-second ICE state (on when the ICE was on for at least half
/// of the second, sampled every 0.1 s).
struct Run {
    totals: Totals,
    ice_on_per_second: Vec<bool>,
    /// Largest |SOC − planned SOC| over the run.
    plan_deviation: f64,
}

fn run(cycle: &str, strategy: i32, style: f64, extra: &[Setting]) -> Run {
    let fmu = root().join("target").join("fmu");
    assert!(fmu.join("hev_vehicle.fmu").is_file(), "run scripts/build-fmus first");
    let path = cycle_path(cycle);
    let mut settings = layout_from_soc_init(strategy, style);
    if strategy == 2 {
        settings.push(Setting { name: "hcu.pcs_cycle_file".into(), value: path.display().to_string() });
        // 256 SOC points: at the default 64 the plan stays about one cell (0.01 SOC) above
        // SOC_min while the ICE is off and ends near 0.331 (docs/pcs.md).
        settings.push(Setting { name: "hcu.pcs_soc_grid".into(), value: PCS_GRID.to_string() });
    }
    settings.extend(extra.iter().cloned());
    // data.SECTION.KEY overrides: one changed copy of the data file for both FMUs, as in
    // `hevsim run --set data.…`.
    let settings = if settings.iter().any(|s| s.name.starts_with("data.")) {
        static COPIES: AtomicUsize = AtomicUsize::new(0);
        let n = COPIES.fetch_add(1, Ordering::Relaxed);
        let file = std::env::temp_dir().join(format!("hevsim-pcs-test-{}-{n}.toml", std::process::id()));
        hevsim::case::resolve_data(settings, &file).unwrap().0
    } else {
        settings
    };
    let config = Config::new(&fmu, settings);
    let mut stimulus = CycleStimulus::from_file(&path).unwrap();
    let stop = stimulus.duration();
    let mut sim = CoSimulation::new(config, stop, stimulus.at(0.0)).unwrap();
    let names = sim.output_names();
    let col = |n: &str| 1 + names.iter().position(|x| x == n).unwrap();
    let (ice, soc, plan) = (col("ice_on"), col("soc"), col("pcs_soc_plan"));
    let mut csv = Vec::new();
    let totals = sim.run(&mut stimulus, stop, &mut csv, &mut |_| {}).unwrap();
    let rows: Vec<(f64, bool, f64, f64)> = String::from_utf8(csv)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[ice] == "1", f[soc].parse().unwrap(), f[plan].parse().unwrap())
        })
        .collect();
    let seconds = (stop + 1e-9).floor() as usize;
    let mut on_samples = vec![(0u32, 0u32); seconds];
    for &(t, on, _, _) in &rows {
        let k = (t + 1e-9).floor() as usize;
        if let Some(s) = on_samples.get_mut(k) {
            s.0 += u32::from(on);
            s.1 += 1;
        }
    }
    let ice_on_per_second = on_samples.iter().map(|&(on, n)| 2 * on >= n.max(1)).collect();
    let plan_deviation = if strategy == 2 { rows.iter().map(|r| (r.2 - r.3).abs()).fold(0.0, f64::max) } else { 0.0 };
    let density = hev_data::VehicleData::default_data().unwrap().fuel.density.value / 1000.0; // kg/l
    println!(
        "{cycle}, strategy {strategy}, style {style}{}: fuel {:.4} kg ({:.3} l/100 km), SOC {:.4} -> {:.4}, \
         ICE starts {}, on {:.0} s, largest |SOC - plan| {plan_deviation:.4}",
        if extra.is_empty() { "" } else { " (modified data)" },
        totals.fuel_mass,
        totals.fuel_mass / density / (totals.distance / 1e5),
        totals.soc_initial,
        totals.soc_final,
        totals.ice_starts,
        totals.ice_on_time
    );
    Run { totals, ice_on_per_second, plan_deviation }
}

/// The long-trip runs the tests below compare, each run once: strategy 2 eco and normal,
/// strategy 1 eco, strategy 0, and the CD-CS reference (strategy 1 with
/// `[strategy].charge_depleting` = 1) eco and normal.
fn long_trip(strategy: i32, style: f64) -> &'static Run {
    static RUNS: [OnceLock<Run>; 4] = [OnceLock::new(), OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let i = match (strategy, style == ECO) {
        (2, true) => 0,
        (2, false) => 1,
        (1, true) => 2,
        (0, _) => 3,
        _ => panic!("strategy {strategy}, style {style} is not one of the cached runs"),
    };
    RUNS[i].get_or_init(|| run("wltc_3b_twice", strategy, style, &[]))
}

/// SOC target of the CD-CS reference: just above the SOC guard, which moves down to SOC_min
/// (0.30) for it as for the PCS. It cannot foresee the closing deceleration from 131 km/h,
/// which recuperates ≈ 0.02 SOC after the last charge-sustaining second, so it ends near
/// the PCS's 0.323 (measured 0.325 eco, 0.326 normal).
const CD_CS_SOC_TARGET: f64 = 0.305;

/// The charge-depleting / charge-sustaining reference on the long trip (docs/pcs.md).
fn cd_cs(style: f64) -> &'static Run {
    static RUNS: [OnceLock<Run>; 2] = [OnceLock::new(), OnceLock::new()];
    RUNS[usize::from(style != ECO)].get_or_init(|| {
        let settings = [
            Setting { name: "data.strategy.charge_depleting".into(), value: "1".into() },
            Setting { name: "hcu.soc_target".into(), value: CD_CS_SOC_TARGET.to_string() },
        ];
        run("wltc_3b_twice", 1, style, &settings)
    })
}

#[test]
fn long_trip_ends_at_the_target_soc_with_less_fuel_than_strategy_1() {
    let pcs = long_trip(2, ECO);
    let s1 = long_trip(1, ECO);
    // The plan cannot end below SOC_min + the closing deceleration from 131 km/h (≈ 0.021
    // SOC recuperated after the SOC may last touch SOC_min), so the window is the data's
    // final_soc_tolerance 0.025 (docs/pcs.md), not 0.02.
    let end = pcs.totals.soc_final;
    assert!((end - SOC_FINAL).abs() <= 0.025, "final SOC {end}");
    // The policy at the measured SOC keeps the vehicle near the plan (measured eco 0.0051
    // with the default 2 g start cost, normal 0.0193, eco 0.0187 without the cost: the
    // vehicle runs above the plan in the second WLTC's extra-high phase, where the policy then
    // runs the ICE less); the deviation does not carry into the final SOC, asserted above.
    assert!(pcs.plan_deviation < 0.04, "SOC left the plan by {}", pcs.plan_deviation);
    // Same fixed style, same start: fuel clearly below the driveability controller alone.
    assert!(pcs.totals.fuel_mass < 0.9 * s1.totals.fuel_mass, "{} vs {}", pcs.totals.fuel_mass, s1.totals.fuel_mass);
}

#[test]
fn with_the_pcs_eco_uses_less_fuel_than_normal() {
    let (eco, normal) = (long_trip(2, ECO), long_trip(2, NORMAL));
    // Both start at 0.9 and end at the same SOC (within 0.002), so the fuel compares directly.
    // Measured with the default 2 g start cost: 0.6405 vs 0.6413 kg (eco 0.1 % below normal;
    // 0.3 % before the plan kept to the HCU's scheduled-stop threshold, 1.2 % before the
    // plant and synchronisation fixes of 2026-12-25; the 5 % and the
    // thesis's 19 % do not hold, docs/pcs.md says why).
    assert!((eco.totals.soc_final - normal.totals.soc_final).abs() < 0.002);
    println!("PCS eco vs normal: {:+.2} %", 100.0 * (eco.totals.fuel_mass / normal.totals.fuel_mass - 1.0));
    assert!(eco.totals.fuel_mass < normal.totals.fuel_mass, "{} vs {}", eco.totals.fuel_mass, normal.totals.fuel_mass);
}

#[test]
fn the_pcs_uses_at_least_3_percent_less_fuel_than_the_cd_cs_reference_ending_at_the_same_soc() {
    for style in [ECO, NORMAL] {
        let (pcs, reference) = (long_trip(2, style), cd_cs(style));
        let (a, b) = (pcs.totals.soc_final, reference.totals.soc_final);
        assert!((a - b).abs() <= 0.01, "style {style}: final SOC {a} vs the reference's {b}");
        let saving = 1.0 - pcs.totals.fuel_mass / reference.totals.fuel_mass;
        println!(
            "style {style}: PCS {:.4} kg vs CD-CS {:.4} kg ({:.1} % less)",
            pcs.totals.fuel_mass,
            reference.totals.fuel_mass,
            100.0 * saving
        );
        assert!(saving >= 0.03, "style {style}: {saving}");
    }
}

#[test]
fn the_quasistatic_model_matches_the_co_simulation_with_the_same_schedule() {
    // The dynamic run's ICE state per second replayed through the quasistatic model.
    let pcs = long_trip(2, ECO);
    let data = hev_data::VehicleData::default_data().unwrap();
    let cycle = hev_cycle::Cycle::from_csv_file(cycle_path("wltc_3b_twice")).unwrap();
    let mut model = hev_pcs::QuasistaticModel::from_data(&data);
    let profile = model.profile(&cycle, 1.0, ECO, &hev_pcs::StyleLine::from_data(&data)).unwrap();
    let schedule = &pcs.ice_on_per_second[..profile.len()];
    // The replay compares energy, not feasibility: the run ends 0.025 above SOC_min, and
    // within the model's error the replayed trajectory may dip below it before the closing
    // deceleration's recuperation (it did, by 0.0006, once synchronisation kept charging,
    // 2026-12-25), so the model's floor is lowered for the comparison.
    model.soc_min = 0.25;
    let q = model.simulate(&profile, schedule, SOC_INIT).unwrap();
    let lowest = q.soc.iter().copied().fold(f64::INFINITY, f64::min);
    let fuel_error = (q.fuel - pcs.totals.fuel_mass) / pcs.totals.fuel_mass;
    let soc_error = (q.final_soc - pcs.totals.soc_final) / pcs.totals.soc_final;
    let dsoc_error = (q.final_soc - pcs.totals.soc_final) / (SOC_INIT - pcs.totals.soc_final);
    println!(
        "quasistatic vs co-simulation, same schedule ({} s on): fuel {:.4} vs {:.4} kg ({:+.2} %), final SOC {:.4} vs \
         {:.4} ({:+.2} %; {:+.2} % of the SOC swing); the model's lowest SOC {lowest:.4}",
        schedule.iter().filter(|&&x| x).count(),
        q.fuel,
        pcs.totals.fuel_mass,
        100.0 * fuel_error,
        q.final_soc,
        pcs.totals.soc_final,
        100.0 * soc_error,
        100.0 * dsoc_error
    );
    assert!(fuel_error.abs() <= 0.05, "fuel {fuel_error}");
    assert!(soc_error.abs() <= 0.05, "final SOC {soc_error}");
}

#[test]
fn with_the_default_start_cost_the_ice_starts_less_often_than_in_strategy_0() {
    // The default [pcs].start_penalty (2 g per start) against the same data without it,
    // and against strategy 0 on the same trip.
    let data = hev_data::VehicleData::default_data().unwrap();
    assert_eq!(data.pcs.start_penalty.value, 0.002, "the default start cost is 2 g");
    let plain = run("wltc_3b_twice", 2, ECO, &[Setting { name: "data.pcs.start_penalty".into(), value: "0".into() }]);
    let penalised = long_trip(2, ECO);
    let initial = long_trip(0, ECO);
    let starts = (penalised.totals.ice_starts, plain.totals.ice_starts, initial.totals.ice_starts);
    // Measured 10 vs 15 vs 52 (strategy 0: 12 before it had its own high-SOC map; 11 vs 22
    // while the fuel's start transient was the generator's 1 s: a start then cost the model
    // less fuel, so it started more often without the cost). At least a fifth fewer with
    // the cost.
    assert!(10 * starts.0 <= 8 * starts.1, "penalised vs plain: {starts:?}");
    assert!(starts.0 < starts.2, "penalised vs strategy 0: {starts:?}");
    // ... for no more fuel (within 1 %), the same final SOC.
    assert!(penalised.totals.fuel_mass < 1.01 * plain.totals.fuel_mass);
    assert!((penalised.totals.soc_final - plain.totals.soc_final).abs() < 0.005);
}

#[test]
fn one_wltc_from_a_full_battery_stays_electric() {
    // From 0.9, one WLTC cannot use the battery down to 0.3 (all-electric ends at 0.395 in
    // the quasistatic model): the plan keeps the ICE off; only TC1 may start it.
    let r = run("wltc_3b", 2, ECO, &[]);
    assert!(r.totals.ice_on_time < 0.02 * r.totals.duration, "ICE on {} s", r.totals.ice_on_time);
    assert!((0.37..0.45).contains(&r.totals.soc_final), "final SOC {}", r.totals.soc_final);
}

#[test]
fn strategy_2_without_a_cycle_fails_at_initialisation_with_the_reason() {
    let fmu = root().join("target").join("fmu");
    let settings = vec![
        Setting { name: "hcu.strategy".into(), value: "2".into() },
        Setting { name: "hcu.pcs_cycle_file".into(), value: "/nonexistent/cycle.csv".into() },
    ];
    let config = Config { output_interval: 1.0, ..Config::new(&fmu, settings) };
    let mut stimulus = CycleStimulus::from_file(&cycle_path("wltc_3b")).unwrap();
    let e = CoSimulation::new(config, 10.0, stimulus.at(0.0)).err().expect("initialisation fails");
    assert!(e.contains("pcs_cycle_file") && e.contains("/nonexistent/cycle.csv"), "{e}");
}

/// The start transients of `[pcs]` as the plant shows them. Per ICE start (the HCU's
/// `ice_on` rising) that stays on and in series (clutch open) for `REFERENCE.1` s: how many
/// seconds of the fuel flow and of the generator power the first `WINDOW` s lack against
/// their mean over `REFERENCE` (the operating point after the start), from 10 ms rows.
/// Returns per start (fuel deficit, power deficit) [s].
fn start_deficits(cycle: &str, style: f64) -> Vec<(f64, f64)> {
    const WINDOW: f64 = 2.0;
    const REFERENCE: (f64, f64) = (2.0, 4.0);
    const ROW: f64 = 0.01;
    let fmu = root().join("target").join("fmu");
    let mut config = Config::new(&fmu, layout_from_soc_init(1, style));
    config.output_interval = ROW;
    let path = cycle_path(cycle);
    let mut stimulus = CycleStimulus::from_file(&path).unwrap();
    let stop = stimulus.duration();
    let mut sim = CoSimulation::new(config, stop, stimulus.at(0.0)).unwrap();
    let mut traces = hevsim::observe::TraceCollector::new(&["ice_on", "fuel_rate", "t_eg", "w_eg", "clutch_locked"]);
    sim.observe(&mut stimulus, stop, &mut traces, &mut |_| {}).unwrap();
    let c = traces.into_columns();
    let (on, fuel, clutch) = (&c[0], &c[1], &c[4]);
    let p_eg: Vec<f64> = c[2].iter().zip(&c[3]).map(|(t, w)| -t * w).collect();
    let rows = |s: f64| (s / ROW).round() as usize;
    let (n, r0, r1) = (rows(WINDOW), rows(REFERENCE.0), rows(REFERENCE.1));
    let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
    let mut out = Vec::new();
    for k in 1..on.len().saturating_sub(r1) {
        let starts = on[k] > 0.5 && on[k - 1] < 0.5;
        if !starts || on[k..k + r1].iter().any(|&x| x < 0.5) || clutch[k..k + r1].iter().any(|&x| x > 0.5) {
            continue;
        }
        let deficit = |x: &[f64]| {
            let reference = mean(&x[k + r0..k + r1]);
            (reference > 0.0).then(|| WINDOW - x[k..k + n].iter().sum::<f64>() * ROW / reference)
        };
        if let (Some(f), Some(p)) = (deficit(fuel), deficit(&p_eg)) {
            out.push((f, p));
        }
    }
    out
}

/// `[pcs].start_time` (generator power) and `start_fuel_time` are what the plant does
/// after a start command, within 0.1 s, over the series starts of strategy 1 eco and normal
/// on US06 and 2 × WLTC from SOC 0.9; and the fuel's transient is the shorter (the engine
/// burns fuel while it speeds the shaft up, before the generator takes the power), which is
/// why the model keeps two.
#[test]
fn the_start_transients_are_the_plants() {
    let mut all = Vec::new();
    for cycle in ["us06", "wltc_3b_twice"] {
        for style in [ECO, NORMAL] {
            let d = start_deficits(cycle, style);
            println!("{cycle}, style {style}: {} series starts, deficits (fuel s, power s) {d:.3?}", d.len());
            all.extend(d);
        }
    }
    assert!(all.len() >= 12, "{} series starts", all.len());
    let n = all.len() as f64;
    let fuel = all.iter().map(|d| d.0).sum::<f64>() / n;
    let power = all.iter().map(|d| d.1).sum::<f64>() / n;
    let data = hev_data::VehicleData::default_data().unwrap().pcs;
    println!(
        "{} starts: fuel {fuel:.3} s (data {}), generator power {power:.3} s (data {})",
        all.len(),
        data.fuel_start_time(),
        data.start_time.value
    );
    assert!((fuel - data.fuel_start_time()).abs() <= 0.1, "fuel: measured {fuel:.3} s");
    assert!((power - data.start_time.value).abs() <= 0.1, "power: measured {power:.3} s");
    assert!(power - fuel >= 0.1, "the generator power lags the fuel: {power:.3} vs {fuel:.3} s");
}
