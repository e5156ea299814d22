//! Closed-loop runs of plant and controller FMUs through the master (issue #5, item 6):
//! strategy 0 on WLTC, UDDS, HWFET, US06 and NEDC from SOC 0.9, a low-SOC and a full-battery
//! start. Release builds only in practice (each cycle is 0.6–1.8 million steps).

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use hevsim::cosim::{CoSimulation, Config, Setting, Stimulus, Totals};
use hevsim::cycle::CycleStimulus;

/// Thesis Table 3.1.
const P_CHARGE_MAX: f64 = -50e3;
const P_DISCHARGE_MAX: f64 = 80e3;
const I_CHARGE_MAX: f64 = -148.0;
const I_DISCHARGE_MAX: f64 = 300.0;
const SOC_MIN: f64 = 0.3;
const SOC_MAX: f64 = 0.95;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn run(cycle: &str, soc_init: f64) -> Totals {
    run_with(cycle, soc_init, &[])
}

fn run_with(cycle: &str, soc_init: f64, extra: &[Setting]) -> Totals {
    let settings = vec![
        Setting { name: "hcu.strategy".into(), value: "0".into() },
        Setting { name: "soc_init".into(), value: soc_init.to_string() },
    ]
    .into_iter()
    .chain(extra.iter().cloned())
    .collect();
    let stimulus = CycleStimulus::from_file(&root().join("cycles").join(format!("{cycle}.csv"))).unwrap();
    let t = co_simulate(stimulus, hev_data::DEFAULT_STEP, settings);
    println!(
        "{cycle} from SOC {soc_init}: distance error {:+.3} %, speed error rms {:.3} max {:.3} m/s, fuel {:.3} kg, SOC {:.3} -> {:.3} [{:.3}, {:.3}], P {:.1}..{:.1} kW, I {:.0}..{:.0} A, ICE starts {} (quick {}), on {:.0} s",
        100.0 * (t.distance - t.distance_cycle) / t.distance_cycle,
        (t.speed_error_sq_integral / t.duration).sqrt(),
        t.speed_error_max,
        t.fuel_mass,
        t.soc_initial,
        t.soc_final,
        t.soc_min,
        t.soc_max,
        t.p_bat_min / 1e3,
        t.p_bat_max / 1e3,
        t.i_bat_min,
        t.i_bat_max,
        t.ice_starts,
        t.ice_quick_restarts,
        t.ice_on_time
    );
    t
}

/// The checks of issue #5 item 6 on one run of strategy 1 or 2 (or the load-following
/// initial layout), whose mode map restarts the ICE only after 2 s off.
fn check(cycle: &str, t: &Totals) {
    check_limits(cycle, t);
    // No start within 2 s of a stop unless a transition condition forces it: TC1 (3.64)
    // starts the ICE when the EM power exceeds P_lim,dchg − 30 kW; the battery then supplies
    // at least that less the margin of TC5 (10 kW).
    assert!(
        t.ice_quick_restarts == 0 || t.quick_restart_p_bat_min >= P_DISCHARGE_MAX - 40e3,
        "{cycle}: {} ICE restart(s) within 2 s of a stop, one at only {} W",
        t.ice_quick_restarts,
        t.quick_restart_p_bat_min
    );
}

/// The checks of issue #5 item 6 without the 2 s restart rule: the default initial layout
/// (strategy 0) may change the ICE state every second (thesis §4.3, issue #12).
fn check_limits(cycle: &str, t: &Totals) {
    check_limits_above(cycle, t, SOC_MIN);
}

/// [`check_limits`] with the SOC floor `soc_floor` instead of SOC_min.
fn check_limits_above(cycle: &str, t: &Totals, soc_floor: f64) {
    let distance_error = (t.distance - t.distance_cycle).abs() / t.distance_cycle;
    assert!(distance_error <= 0.01, "{cycle}: distance error {distance_error}");
    // ±2 km/h everywhere: the default vehicle is never at a physical limit on these cycles.
    assert!(t.speed_error_max <= 2.0 / 3.6, "{cycle}: speed error {} m/s", t.speed_error_max);
    // Battery limits with at most 1 % overshoot.
    assert!(t.p_bat_max <= 1.01 * P_DISCHARGE_MAX, "{cycle}: P {}", t.p_bat_max);
    assert!(t.p_bat_min >= 1.01 * P_CHARGE_MAX, "{cycle}: P {}", t.p_bat_min);
    assert!(t.i_bat_max <= 1.01 * I_DISCHARGE_MAX, "{cycle}: I {}", t.i_bat_max);
    assert!(t.i_bat_min >= 1.01 * I_CHARGE_MAX, "{cycle}: I {}", t.i_bat_min);
    assert!(t.soc_min >= soc_floor && t.soc_max <= SOC_MAX, "{cycle}: SOC [{}, {}]", t.soc_min, t.soc_max);
}

#[test]
fn strategy_0_on_the_five_cycles_from_soc_0_9() {
    for cycle in ["wltc_3b", "udds", "hwfet", "us06", "nedc"] {
        let t = run(cycle, 0.9);
        check_limits(cycle, &t);
    }
}

#[test]
fn low_soc_start_keeps_the_battery_above_soc_min_with_the_ice_on() {
    let t = run("wltc_3b", 0.31);
    check_limits("wltc_3b", &t);
    assert!(t.ice_on_time > 0.2 * t.duration, "ICE on {} of {} s", t.ice_on_time, t.duration);
    assert!(t.soc_final > 0.31, "charged back: {}", t.soc_final);
}

/// From SOC_min exactly the discharge window is closed; the start must still crank (the
/// start reserve, controller `Strategy::step`) and the vehicle follow the cycle. The crank and
/// the auxiliaries before the ICE fires take the SOC below SOC_min by at most 1e-4
/// (≈ 2.4 kJ of the 24 MJ battery).
#[test]
fn a_start_from_soc_min_cranks_and_follows_the_cycle() {
    let t = run("wltc_3b", SOC_MIN);
    check_limits_above("wltc_3b", &t, SOC_MIN - 1e-4);
    assert!(
        t.fuel_mass > 0.0 && t.ice_on_time > 0.2 * t.duration,
        "ICE on {} s, fuel {} kg",
        t.ice_on_time,
        t.fuel_mass
    );
    assert!(t.soc_final > SOC_MIN, "charged back: {}", t.soc_final);
}

#[test]
fn full_battery_start_does_not_overcharge() {
    let t = run("udds", 0.95);
    check_limits("udds", &t);
    assert!(t.soc_max <= SOC_MAX);
}

/// SPEC §4: halving the plant's internal step must change the WLTC fuel by less than 0.5 %.
#[test]
fn halving_the_internal_step_changes_the_wltc_fuel_by_less_than_half_a_percent() {
    let coarse = run("wltc_3b", 0.9);
    let fine = run_with("wltc_3b", 0.9, &[Setting { name: "plant.h_internal".into(), value: "0.0005".into() }]);
    let fuel = (fine.fuel_mass - coarse.fuel_mass).abs() / coarse.fuel_mass;
    let soc = (fine.soc_final - coarse.soc_final).abs();
    println!("h_internal 1 ms -> 0.5 ms: fuel {fuel:.2e} relative, final SOC {soc:.2e}");
    assert!(fuel < 0.005, "{fuel}");
    assert!(soc < 1e-3, "{soc}");
}

/// A run of `cycle` at communication step `step` with the plant's internal step `step` too.
fn run_at_step(cycle: &str, step: f64, extra: &[Setting]) -> Totals {
    let settings = [Setting { name: "plant.h_internal".into(), value: step.to_string() }]
        .into_iter()
        .chain(extra.iter().cloned())
        .collect();
    let stimulus = CycleStimulus::from_file(&root().join("cycles").join(format!("{cycle}.csv"))).unwrap();
    co_simulate(stimulus, step, settings)
}

/// `stimulus` to its end through both FMUs at communication step `step` with `settings`.
fn co_simulate(mut stimulus: CycleStimulus, step: f64, settings: Vec<Setting>) -> Totals {
    let fmu = root().join("target").join("fmu");
    assert!(fmu.join("hev_vehicle.fmu").is_file(), "run scripts/build-fmus first");
    let config = Config { step, output_interval: 10.0, ..Config::new(&fmu, settings) };
    let stop = stimulus.duration();
    let mut sim = CoSimulation::new(config, stop, stimulus.at(0.0)).unwrap();
    sim.run(&mut stimulus, stop, &mut Vec::new(), &mut |_| {}).unwrap()
}

#[test]
fn a_10_ms_step_keeps_the_soc_corrected_fuel_within_one_percent() {
    // docs/master.md "Coarser steps for studies": both FMUs at 10 ms (the plant integrating
    // at 10 ms too) run 5-10 times faster. The rule-based ICE decisions then fall on
    // other instants (US06 sporty: 33 starts instead of 28, uncorrected fuel -6 %), but the
    // SOC-corrected fuel stays within 1 % (measured 0.01-0.2 %) and the vehicle follows the
    // cycle: what a fuel study needs (not a comfort study: the seat filters need > 200 Hz).
    let strategy0 = [Setting { name: "hcu.strategy".into(), value: "0".into() }];
    let cases: [(&str, &[Setting], Vec<Setting>); 3] =
        [("wltc_3b", &[], style("0")), ("us06", &[], style("1")), ("udds", &strategy0, Vec::new())];
    for (cycle, base, styled) in cases {
        let extra: Vec<Setting> = base.iter().cloned().chain(styled).collect();
        let (fine, coarse) = (run_at_step(cycle, 1e-3, &extra), run_at_step(cycle, 1e-2, &extra));
        let (f, c) = (corrected(cycle, &fine), corrected(cycle, &coarse));
        let followed = summary_of(cycle, 1e-2, &coarse).cycle_followed;
        let rms = (coarse.speed_error_sq_integral / coarse.duration).sqrt();
        println!(
            "{cycle}: SOC-corrected {f:.4} (1 ms) vs {c:.4} l/100 km (10 ms), {:+.2} %; uncorrected {:+.2} %; SOC {:.4} vs {:.4}; starts {} vs {}; speed error rms {rms:.3} m/s",
            100.0 * (c - f) / f,
            100.0 * (coarse.fuel_mass - fine.fuel_mass) / fine.fuel_mass,
            fine.soc_final,
            coarse.soc_final,
            fine.ice_starts,
            coarse.ice_starts
        );
        assert!(((c - f) / f).abs() < 0.01, "{cycle}: {f} vs {c}");
        assert!(followed == Some(true) && rms < 0.1, "{cycle}: followed {followed:?}, speed error rms {rms} m/s");
        assert!(coarse.seat_z.is_none() && fine.seat_z.is_some(), "{cycle}: seat metrics need fs > 200 Hz");
    }
}

/// The summary of a run at communication step `step` (`hevsim::summary`).
fn summary_of(cycle: &str, step: f64, t: &Totals) -> hevsim::summary::Summary {
    let data = hev_data::VehicleData::default_data().unwrap();
    let fuel = hevsim::summary::FuelData {
        battery_energy: data.battery_energy_nominal(),
        lower_heating_value: data.fuel.lower_heating_value.value,
        density: data.fuel.density.value,
    };
    hevsim::summary::Summary::new(cycle, 0, "", step, t, fuel, 0.0)
}

/// SOC-corrected fuel [l/100 km] of a run (the summary's rule).
fn corrected(cycle: &str, t: &Totals) -> f64 {
    summary_of(cycle, 1e-3, t).fuel_l_per_100km_soc_corrected
}

/// One run of `cycle` (any `hev_cycle::Cycle`, e.g. a concatenation) with `extra` settings.
fn run_cycle(cycle: &hev_cycle::Cycle, soc_init: f64, extra: &[Setting]) -> Totals {
    let settings = vec![Setting { name: "soc_init".into(), value: soc_init.to_string() }]
        .into_iter()
        .chain(extra.iter().cloned())
        .collect();
    co_simulate(CycleStimulus::new(cycle.clone()), hev_data::DEFAULT_STEP, settings)
}

/// Fuel [l/100 km] without the SOC correction.
fn uncorrected(t: &Totals) -> f64 {
    let data = hev_data::VehicleData::default_data().unwrap();
    t.fuel_mass / data.fuel.density.value * 1000.0 / (t.distance / 1000.0) * 100.0
}

fn style(s: &str) -> Vec<Setting> {
    vec![
        Setting { name: "hcu.strategy".into(), value: "1".into() },
        Setting { name: "hcu.style_mode".into(), value: "1".into() },
        Setting { name: "hcu.style_fixed".into(), value: s.into() },
    ]
}

#[test]
fn thesis_fuel_relations_through_the_fmus_from_soc_0_9() {
    // Issue #12 / thesis §4.3 (SOC_0 = 0.9, fixed styles): the initial layout (free eCVT
    // engine charging up to the battery's window) against the driveability controller eco
    // and normal (ICE torque from the eCVT line for the requested power, speed capped at
    // f(v, style)), on the five public cycles, 2 x WLTC and an unseen composite trip
    // (UDDS + HWFET + US06: urban, road, motorway). Measured values in docs/driveability.md.
    let load = |n: &str| hev_cycle::Cycle::from_csv_file(root().join("cycles").join(format!("{n}.csv"))).unwrap();
    let wltc = load("wltc_3b");
    let (udds, hwfet, us06) = (load("udds"), load("hwfet"), load("us06"));
    let cycles = vec![
        ("wltc_3b", wltc.clone()),
        ("udds", udds.clone()),
        ("hwfet", hwfet.clone()),
        ("us06", us06.clone()),
        ("nedc", load("nedc")),
        ("2 x wltc_3b", hev_cycle::Cycle::concatenate(&[&wltc, &wltc]).unwrap()),
        ("udds+hwfet+us06", hev_cycle::Cycle::concatenate(&[&udds, &hwfet, &us06]).unwrap()),
    ];
    let initial = vec![Setting { name: "hcu.strategy".into(), value: "0".into() }];
    for (name, c) in &cycles {
        let runs: Vec<Totals> = std::thread::scope(|sc| {
            let hs: Vec<_> = [initial.clone(), style("0"), style("0.5")]
                .into_iter()
                .map(|extra| sc.spawn(move || run_cycle(c, 0.9, &extra)))
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let f: Vec<f64> = runs.iter().map(|t| corrected(name, t)).collect();
        let u: Vec<f64> = runs.iter().map(uncorrected).collect();
        for (i, (n, t)) in ["initial", "eco", "normal"].iter().zip(&runs).enumerate() {
            if i == 0 {
                check_limits(name, t);
            } else {
                check(name, t);
            }
            println!(
                "{name} {n}: {:.3} l/100 km, SOC-corrected {:.3}, SOC 0.9 -> {:.3}, ICE starts {}, on {:.0} s",
                uncorrected(t),
                corrected(name, t),
                t.soc_final,
                t.ice_starts,
                t.ice_on_time
            );
        }
        assert!(f[1] < f[0] && f[2] < f[0], "{name}: eco {} normal {} initial {}", f[1], f[2], f[0]);
        assert!(u[1] < u[0] && u[2] < u[0], "{name} uncorrected: {u:?}");
        if runs[1].fuel_mass == 0.0 && runs[2].fuel_mass == 0.0 {
            // UDDS from SOC 0.9: eco and normal drive it electrically (the driveability
            // controller's high-SOC map starts the ICE by TC1 only, which UDDS never
            // reaches); the styles differ only in how the ICE runs, so they are equal.
            assert!((f[1] - f[2]).abs() < 0.01 * f[1], "{name}: {f:?}");
            continue;
        }
        assert!(f[1] < f[2], "{name}: eco {} normal {}", f[1], f[2]);
        assert!(u[1] < u[2], "{name} uncorrected: {u:?}");
        if name.contains("wltc") {
            assert!(f[1] < 0.95 * f[0], "{name}: eco {} not 5 % below the initial layout {}", f[1], f[0]);
        }
        if name.starts_with("2 x") {
            assert!(u[1] < 0.85 * u[0], "{name}: eco {} not 15 % below the initial layout {} uncorrected", u[1], u[0]);
            assert!(runs[1].soc_final < 0.75 && runs[2].soc_final < 0.75, "{name}: styles end above 0.75");
            assert!(runs[0].soc_final > runs[1].soc_final + 0.1, "{name}: the initial layout ends higher");
            // Thesis §4.3: the initial layout ends at 0.92 from 0.9 (issue #12: ≥ 0.85).
            assert!(runs[0].soc_final >= 0.85, "{name}: the initial layout ends at {}", runs[0].soc_final);
        }
    }
}

#[test]
fn a_steady_motorway_cruise_after_a_hard_acceleration_runs_the_ice_on_the_clutch() {
    // A trip a user brings (not in cycles/): 0 -> 95 km/h in 27 s, 300 s at 95 km/h, stop.
    // The initial layout's free engine runs fast in the acceleration (≈ 650 rad/s); at
    // 95 km/h the mode map asks for parallel, and the ICE has to come down to the clutch
    // speed (≈ 250 rad/s) with the EG held back by an almost full battery. It used to keep
    // the line's torque at the clutch speed (full pedal at its own speed), so that it stayed
    // at the speed limiter, in series, for the whole cruise: 20.6 l/100 km. It now gives way
    // as it does in series mode, synchronises and locks the clutch.
    let v = 95.0 / 3.6;
    let time = vec![0.0, 27.0, 327.0, 345.0, 350.0];
    let speed = vec![0.0, v, v, 0.0, 0.0];
    let n = time.len();
    let cycle = hev_cycle::Cycle::new("cruise_95", time, speed, vec![0.0; n], vec![v + 1.4; n]).unwrap();
    let fmu = root().join("target").join("fmu");
    let config = Config { output_interval: 0.1, ..Config::new(&fmu, Vec::new()) };
    let mut stimulus = CycleStimulus::new(cycle);
    let stop = stimulus.duration();
    let mut sim = CoSimulation::new(config, stop, stimulus.at(0.0)).unwrap();
    let mut csv = Vec::new();
    let totals = sim.run(&mut stimulus, stop, &mut csv, &mut |_| {}).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (c_t, c_w, c_locked) = (col("time"), col("w_ice"), col("clutch_locked"));
    let (mut fast, mut locked, mut cruise) = (0.0, 0.0, 0.0);
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        let t: f64 = f[c_t].parse().unwrap();
        if (40.0..327.0).contains(&t) {
            cruise += 0.1;
            if f[c_w].parse::<f64>().unwrap() > 450.0 {
                fast += 0.1;
            }
            if f[c_locked] == "1" || f[c_locked] == "true" {
                locked += 0.1;
            }
        }
    }
    let fuel = summary_of("cruise_95", 1e-3, &totals).fuel_l_per_100km;
    println!(
        "cruise 95 km/h: ICE above 450 rad/s {fast:.1} s, clutch locked {locked:.1} s of {cruise:.1} s; {fuel:.2} l/100 km, SOC {:.4}",
        totals.soc_final
    );
    assert!(fast < 5.0, "the ICE stays fast in the cruise for {fast} s");
    assert!(locked > 0.9 * cruise, "parallel for {locked} s of {cruise} s");
    assert!(fuel < 8.0, "{fuel} l/100 km");
}
