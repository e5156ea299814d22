//! Closed-loop results of the driveability controller (strategy 1, thesis §3.3) on the
//! official cycles, against the initial layout (strategy 0): `hev_plant::Plant` with its
//! driver following the cycle, coupled with the strategy at a 1 ms step in a Jacobi exchange
//! (as `closed_loop.rs`). Run on release builds:
//! `cargo test --release -p hev_controller --test driveability -- --nocapture`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::{closed_loop_step, controller_inputs, cycle, plant_inputs, H, RPM};

use hev_controller::{IceState, Inputs, Mode, Outputs, Strategy};
use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_plant::{DriverMode, Plant, PlantInputs, PlantState};

/// Which controller: strategy 0, or strategy 1 with a fixed style or the classifier.
#[derive(Clone, Copy, Debug)]
enum Layout {
    Initial,
    Fixed(f64),
    Classified,
}

#[derive(Debug, Default, Clone)]
struct Run {
    name: String,
    fuel_kg: f64,
    /// SOC-corrected fuel [l/100 km].
    fuel_corrected_l_100km: f64,
    fuel_l_100km: f64,
    soc0: f64,
    soc_end: f64,
    distance_km: f64,
    /// RMS of ω_ICE − f(v, style) in series mode outside start transients [rpm].
    rms_rpm: f64,
    rms_samples: usize,
    /// Pearson correlation of ω_ICE with v while the ICE runs fuelled in series.
    correlation: f64,
    /// Mean style after the first 60 s.
    style_mean: f64,
    p_bat_max: f64,
    p_bat_min: f64,
    i_bat_max: f64,
    i_bat_min: f64,
    soc_min: f64,
    soc_max: f64,
    speed_error_max_kmh: f64,
    ice_starts: u32,
    series_s: f64,
    /// Time the ICE burns fuel [s].
    ice_on_s: f64,
}

fn simulate(c: &Cycle, layout: Layout, soc0: f64) -> Run {
    let data = VehicleData::default_data().unwrap();
    let plant = Plant::from_data(&data, DriverMode::FollowCycle, 1e-3, 25.0);
    let strategy = match layout {
        Layout::Initial => Strategy::from_data(&data),
        Layout::Fixed(s) => Strategy::from_data(&data).with_driveability(true).with_style(Some(s)),
        Layout::Classified => Strategy::from_data(&data).with_driveability(true),
    };
    let v0 = c.sample(0.0).speed;
    let mut ps: PlantState = plant.initial_state(soc0, v0, v0);
    let mut hs = strategy.initial_state(soc0);
    let mut out = Outputs::default();
    let n = (c.duration() / H).round() as usize;
    let mut r = Run { soc0, soc_min: soc0, soc_max: soc0, ..Run::default() };
    let (mut se2, mut ns) = (0.0, 0usize);
    // Correlation sums (every 100 ms).
    let (mut sx, mut sy, mut sxx, mut syy, mut sxy, mut nc) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let (mut style_sum, mut style_n) = (0.0, 0.0);
    let mut on_since = f64::NEG_INFINITY;
    let mut clutch_since = f64::NEG_INFINITY;
    let mut prev_state = IceState::Off;
    for k in 0..n {
        let t = k as f64 * H;
        closed_loop_step(&plant, &mut ps, &strategy, &mut hs, &mut out, c, t);
        let t1 = t + H;
        if out.ice_state == IceState::On && prev_state != IceState::On && prev_state != IceState::Hysteresis {
            on_since = t1;
        }
        if out.ice_state == IceState::Starting && prev_state != IceState::Starting {
            r.ice_starts += 1;
        }
        prev_state = out.ice_state;
        if ps.last.fuel_rate > 0.0 {
            r.ice_on_s += H;
        }
        r.p_bat_max = r.p_bat_max.max(ps.last.p_bat);
        r.p_bat_min = r.p_bat_min.min(ps.last.p_bat);
        r.i_bat_max = r.i_bat_max.max(ps.last.i_bat);
        r.i_bat_min = r.i_bat_min.min(ps.last.i_bat);
        r.soc_min = r.soc_min.min(ps.battery.soc);
        r.soc_max = r.soc_max.max(ps.battery.soc);
        r.speed_error_max_kmh = r.speed_error_max_kmh.max((ps.v - c.sample(t1).speed).abs() * 3.6);
        if t1 >= 60.0 {
            style_sum += out.style;
            style_n += 1.0;
        }
        let series = out.mode == Mode::Series
            && hs.clutch == hev_controller::strategy::ClutchPhase::Open
            && matches!(out.ice_state, IceState::On | IceState::Hysteresis);
        if series {
            r.series_s += H;
        }
        if hs.clutch != hev_controller::strategy::ClutchPhase::Open {
            clutch_since = t1;
        }
        // Engine-speed tracking: series mode, 3 s after the start routine and after the
        // clutch opened (leaving parallel, the speed comes from the clutch speed).
        if series && t1 - on_since > 3.0 && t1 - clutch_since > 3.0 {
            let e = &data.engine;
            let target = strategy.engine_speed.target(ps.v, out.style).clamp(e.speed_idle.value, e.speed_max.value);
            let err = (ps.omega_ice - target) / RPM;
            se2 += err * err;
            ns += 1;
        }
        if series && k % 100 == 0 {
            let (xv, yw) = (ps.v, ps.omega_ice);
            sx += xv;
            sy += yw;
            sxx += xv * xv;
            syy += yw * yw;
            sxy += xv * yw;
            nc += 1.0;
        }
    }
    r.fuel_kg = ps.fuel_mass;
    r.soc_end = ps.battery.soc;
    r.distance_km = ps.distance / 1000.0;
    let e_bat = data.battery_energy_nominal();
    let hu = data.fuel.lower_heating_value.value;
    let rho = data.fuel.density.value;
    let corrected = r.fuel_kg + (r.soc0 - r.soc_end) * e_bat / (0.35 * hu);
    r.fuel_corrected_l_100km = corrected / rho * 1000.0 / r.distance_km * 100.0;
    r.fuel_l_100km = r.fuel_kg / rho * 1000.0 / r.distance_km * 100.0;
    r.rms_rpm = if ns > 0 { (se2 / ns as f64).sqrt() } else { 0.0 };
    r.rms_samples = ns;
    let cov = sxy / nc - sx / nc * sy / nc;
    let var = (sxx / nc - (sx / nc).powi(2)) * (syy / nc - (sy / nc).powi(2));
    r.correlation = if nc > 1.0 && var > 0.0 { cov / var.sqrt() } else { 0.0 };
    r.style_mean = if style_n > 0.0 { style_sum / style_n } else { 0.5 };
    r
}

fn print(runs: &[Run]) {
    println!(
        "| run | fuel l/100km | SOC-corrected l/100km | SOC start→end | engine-speed RMS rpm (s in series) | corr(ω_ICE, v) | mean style | P_bat max/min kW | I_bat max/min A | speed error max km/h | ICE starts | ICE on s |"
    );
    for r in runs {
        println!(
            "| {} | {:.2} | {:.3} | {:.3}→{:.3} | {:.0} ({:.0}; {} samples) | {:.2} | {:.2} | {:.1} / {:.1} | {:.0} / {:.0} | {:.2} | {} | {:.0} |",
            r.name,
            r.fuel_l_100km,
            r.fuel_corrected_l_100km,
            r.soc0,
            r.soc_end,
            r.rms_rpm,
            r.series_s,
            r.rms_samples,
            r.correlation,
            r.style_mean,
            r.p_bat_max / 1e3,
            r.p_bat_min / 1e3,
            r.i_bat_max,
            r.i_bat_min,
            r.speed_error_max_kmh,
            r.ice_starts,
            r.ice_on_s
        );
    }
}

fn run_all(jobs: Vec<(String, Cycle, Layout)>, soc0: f64) -> Vec<Run> {
    std::thread::scope(|s| {
        let handles: Vec<_> = jobs
            .iter()
            .map(|(name, c, l)| {
                s.spawn(move || {
                    let mut r = simulate(c, *l, soc0);
                    r.name = name.clone();
                    r
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

fn check_limits(r: &Run) {
    assert!(r.p_bat_max <= 80e3 * 1.01 && r.p_bat_min >= -50e3 * 1.01, "{}: P_bat {r:?}", r.name);
    assert!(r.i_bat_max <= 300.0 * 1.01 && r.i_bat_min >= -148.0 * 1.01, "{}: I_bat {r:?}", r.name);
    assert!(r.soc_min >= 0.3 && r.soc_max <= 0.95, "{}: SOC {r:?}", r.name);
}

#[test]
fn fuel_engine_speed_and_correlation_on_wltc_from_soc_0_9() {
    // Issue #12, thesis §4.3 (SOC_0 = 0.9): the initial layout (free eCVT engine) against the
    // driveability controller (ICE torque from the eCVT line for the requested power, EG as a
    // one-sided speed cap at f(v, style)). Measured (docs/driveability.md): SOC-corrected
    // eco 4.47 < normal 4.49 < sporty 4.60 < initial 5.36 l/100 km; corr(ω_ICE, v) eco 0.81,
    // normal 0.68, initial 0.39. (UDDS from 0.9 runs all-electric in every layout.)
    let wltc = cycle("wltc_3b.csv");
    let jobs = [
        ("WLTC strategy 0", Layout::Initial),
        ("WLTC eco", Layout::Fixed(0.0)),
        ("WLTC normal", Layout::Fixed(0.5)),
        ("WLTC sporty", Layout::Fixed(1.0)),
    ];
    let runs = run_all(jobs.iter().map(|(n, l)| (n.to_string(), wltc.clone(), *l)).collect(), 0.9);
    print(&runs);
    for r in &runs {
        check_limits(r);
        assert!(r.speed_error_max_kmh < 10.0, "{}: {}", r.name, r.speed_error_max_kmh);
    }
    let (s0, eco, normal, sporty) = (&runs[0], &runs[1], &runs[2], &runs[3]);
    // Measured < 1 rpm over 17 468 (eco) and 16 440 (normal) samples.
    for r in [eco, normal] {
        assert!(r.rms_rpm <= 150.0 && r.rms_samples > 10_000, "{}: RMS {} rpm", r.name, r.rms_rpm);
    }
    for r in [eco, normal] {
        assert!(r.correlation > s0.correlation, "{}: {} vs {}", r.name, r.correlation, s0.correlation);
    }
    assert!(eco.correlation >= 0.8, "{}", eco.correlation);
    let f = |r: &Run| r.fuel_corrected_l_100km;
    assert!(f(eco) < f(normal) && f(normal) < f(s0), "{} {} {}", f(eco), f(normal), f(s0));
    assert!(f(eco) < 0.95 * f(s0), "eco {} not 5 % below the initial layout {}", f(eco), f(s0));
    assert!(f(sporty) > f(normal), "{}: {} vs {}", sporty.name, f(sporty), f(normal));
    // The styles use the battery, the initial layout charges it (thesis: 0.5 vs 0.92).
    assert!(
        s0.soc_end > eco.soc_end + 0.05 && s0.soc_end > normal.soc_end + 0.05,
        "{} {} {}",
        s0.soc_end,
        eco.soc_end,
        normal.soc_end
    );
}

#[test]
fn classifier_orders_us06_wltc_and_a_gentle_cycle() {
    let wltc = cycle("wltc_3b.csv");
    let gentle = wltc.scaled(0.6, "WLTC x 0.6").unwrap();
    let us06 = cycle("us06.csv");
    // WLTC driven against 25 % lower speed limits: above its limits more often.
    let strict = Cycle::new(
        "WLTC, limits x 0.75",
        wltc.time().to_vec(),
        wltc.speed().to_vec(),
        wltc.grade().to_vec(),
        wltc.speed_limit().iter().map(|v| v * 0.75).collect(),
    )
    .unwrap();
    let jobs = vec![
        ("US06 classified".to_string(), us06, Layout::Classified),
        ("WLTC classified".to_string(), wltc, Layout::Classified),
        ("WLTC x 0.6 classified".to_string(), gentle, Layout::Classified),
        ("WLTC limits x 0.75 classified".to_string(), strict, Layout::Classified),
    ];
    let runs = run_all(jobs, 0.6);
    print(&runs);
    for r in &runs {
        check_limits(r);
    }
    let (us06, wltc, gentle, strict) = (&runs[0], &runs[1], &runs[2], &runs[3]);
    assert!(us06.style_mean > wltc.style_mean + 0.05, "{} vs {}", us06.style_mean, wltc.style_mean);
    assert!(wltc.style_mean > gentle.style_mean + 0.05, "{} vs {}", wltc.style_mean, gentle.style_mean);
    assert!(strict.style_mean > wltc.style_mean + 0.05, "{} vs {}", strict.style_mean, wltc.style_mean);
}

/// Open-loop pedal manoeuvre from standstill: speed every 0.1 s, the vehicle speed at the
/// first ICE start (None: no start) and the largest EM electrical power.
fn manoeuvre(layout: Layout, pedal: impl Fn(f64) -> f64, duration: f64) -> (Vec<f64>, Option<f64>, f64) {
    let data = VehicleData::default_data().unwrap();
    let plant = Plant::from_data(&data, DriverMode::OpenLoop, 1e-3, 25.0);
    let strategy = match layout {
        Layout::Initial => Strategy::from_data(&data),
        Layout::Fixed(s) => Strategy::from_data(&data).with_driveability(true).with_style(Some(s)),
        Layout::Classified => Strategy::from_data(&data).with_driveability(true),
    };
    let mut ps = plant.initial_state(0.6, 0.0, 0.0);
    let mut hs = strategy.initial_state(0.6);
    let mut out = Outputs::default();
    let (mut trace, mut start, mut p_em_max) = (Vec::new(), None, 0.0_f64);
    let n = (duration / H).round() as usize;
    for k in 0..n {
        let t = k as f64 * H;
        let p = pedal(t);
        let hin = Inputs { pedal_acc: p, pedal_brake: 0.0, ..controller_inputs(&plant, &ps, 27.8) };
        let pin = PlantInputs { pedal_acc_in: p, ..plant_inputs(&out, 0.0, 0.0) };
        plant.communication_step(&mut ps, &pin, H);
        out = strategy.step(&mut hs, &hin, H);
        if start.is_none() && out.ice_state == IceState::Starting {
            start = Some(ps.v);
        }
        let w_em = plant.outputs(&ps, false).w_em;
        p_em_max = p_em_max.max(out.em_torque_dem * w_em);
        if k % 100 == 0 {
            trace.push(ps.v);
        }
    }
    (trace, start, p_em_max)
}

/// The short pedal kick of data/manoeuvres.toml (thesis Fig. 4.17): 0.55 from 2 s, 0.44 from
/// 5 s, released at 6 s; linear between the points.
fn pedal_kick(t: f64) -> f64 {
    const P: [(f64, f64); 8] =
        [(0.0, 0.0), (1.5, 0.0), (2.0, 0.55), (4.5, 0.55), (5.0, 0.44), (5.8, 0.44), (6.0, 0.0), (15.0, 0.0)];
    let i = P.partition_point(|q| q.0 <= t).clamp(1, P.len() - 1);
    let (a, b) = (P[i - 1], P[i]);
    (a.1 + (t - a.0) / (b.0 - a.0) * (b.1 - a.1)).clamp(0.0, 1.0)
}

#[test]
fn manoeuvres_full_load_identical_ice_start_and_pedal_kick_per_style() {
    let layouts = [
        ("strategy 0", Layout::Initial),
        ("eco", Layout::Fixed(0.0)),
        ("normal", Layout::Fixed(0.5)),
        ("sporty", Layout::Fixed(1.0)),
    ];
    let results: Vec<_> = std::thread::scope(|s| {
        let hs: Vec<_> = layouts
            .iter()
            .map(|&(name, l)| {
                s.spawn(move || {
                    let full = manoeuvre(l, |_| 1.0, 15.0);
                    let half = manoeuvre(l, |_| 0.5, 20.0);
                    let kick = manoeuvre(l, pedal_kick, 15.0);
                    (name, full, half, kick)
                })
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    println!("| layout | full load v(15 s) km/h | max rel. diff to eco (t ≥ 1 s) | 50 % load: v at ICE start km/h | kick: ICE start v km/h | kick: max P_EM mech kW |");
    let eco = &results[1].1 .0;
    for (name, full, half, kick) in &results {
        let diff = full.0.iter().zip(eco.iter()).skip(10).map(|(a, b)| (a - b).abs() / b.max(1.0)).fold(0.0, f64::max);
        println!(
            "| {name} | {:.2} | {:.4} | {} | {} | {:.1} |",
            full.0.last().unwrap() * 3.6,
            diff,
            half.1.map_or("–".to_string(), |v| format!("{:.1}", v * 3.6)),
            kick.1.map_or("–".to_string(), |v| format!("{:.1}", v * 3.6)),
            kick.2 / 1e3
        );
        if *name != "strategy 0" {
            assert!(diff <= 0.005, "{name}: full-load traces differ by {diff}");
        }
    }
    // 50 % load: the ICE starts at a higher speed for eco than for sporty; pedal kick: eco
    // keeps the ICE off, sporty starts it and reaches clearly more EM power than strategy 0.
    let (s0, eco, sporty) = (&results[0], &results[1], &results[3]);
    assert!(eco.2 .1.unwrap() > sporty.2 .1.unwrap() + 2.0);
    assert!(eco.3 .1.is_none() && sporty.3 .1.is_some());
    // Measured 43.5 vs 29.9 kW (1.45x); at least 1.3x.
    assert!(sporty.3 .2 > 1.3 * s0.3 .2, "{} vs {}", sporty.3 .2, s0.3 .2);
}

/// The survey behind the thesis-fidelity table of docs/driveability.md (issue #12): every
/// layout on the public cycles, 2 × WLTC and an unseen composite trip (UDDS + HWFET + US06),
/// from SOC 0.9. Ignored (≈ 2 min); `cargo test --release -p hev_controller --test
/// driveability survey -- --ignored --nocapture`.
#[test]
#[ignore]
fn survey_at_soc_0_9() {
    let wltc = cycle("wltc_3b.csv");
    let (udds, hwfet, us06) = (cycle("udds.csv"), cycle("hwfet.csv"), cycle("us06.csv"));
    let cycles = [
        ("WLTC", wltc.clone()),
        ("UDDS", udds.clone()),
        ("HWFET", hwfet.clone()),
        ("US06", us06.clone()),
        ("NEDC", cycle("nedc.csv")),
        ("2xWLTC", Cycle::concatenate(&[&wltc, &wltc]).unwrap()),
        ("UDDS+HWFET+US06", Cycle::concatenate(&[&udds, &hwfet, &us06]).unwrap()),
    ];
    let only = std::env::var("CYCLES").unwrap_or_default();
    let layouts = [("initial", Layout::Initial), ("eco", Layout::Fixed(0.0)), ("normal", Layout::Fixed(0.5))];
    let jobs: Vec<(String, Cycle, Layout)> = cycles
        .iter()
        .filter(|(n, _)| only.is_empty() || only.split(',').any(|o| o == *n))
        .flat_map(|(n, c)| layouts.iter().map(move |(ln, l)| (format!("{n} {ln}"), c.clone(), *l)))
        .collect();
    let runs = run_all(jobs, 0.9);
    print(&runs);
}
