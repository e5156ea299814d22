//! Closed-loop results of the driveability controller (strategy 1, thesis §3.3) on the
//! official cycles, against the initial layout (strategy 0): `hev_plant::Plant` with its
//! driver following the cycle, coupled with the strategy at a 1 ms step in a Jacobi exchange
//! (as `closed_loop.rs`). Run on release builds:
//! `cargo test --release -p hev_controller --test driveability -- --nocapture`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::survey::{print, run_all, Controller, Run};
use common::{controller_inputs, cycle, plant_inputs, H};

use hev_controller::{IceState, Inputs, Outputs, Strategy};
use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_plant::{DriverMode, Plant, PlantInputs};

#[test]
fn fuel_engine_speed_and_correlation_on_wltc_from_soc_0_9() {
    // Issue #12, thesis §4.3 (SOC_0 = 0.9): the initial layout (free eCVT engine, its own
    // high-SOC map: series from 20 kW) against the driveability controller (ICE torque from
    // the eCVT line for the requested power, EG as a one-sided speed cap at f(v, style)).
    // Measured (docs/driveability.md): SOC-corrected eco 4.47 < normal 4.49 < sporty 4.60 <
    // initial 5.02 l/100 km; corr(ω_ICE, v) eco 0.81, normal 0.68, initial −0.30. (UDDS from
    // 0.9 runs all-electric for the driveability controller.)
    let wltc = cycle("wltc_3b.csv");
    let jobs = [
        ("WLTC strategy 0", Controller::Initial),
        ("WLTC eco", Controller::Fixed(0.0)),
        ("WLTC normal", Controller::Fixed(0.5)),
        ("WLTC sporty", Controller::Fixed(1.0)),
    ];
    let runs = run_all(jobs.iter().map(|(n, l)| (n.to_string(), wltc.clone(), *l)).collect(), 0.9);
    print(&runs);
    for r in &runs {
        r.battery.assert_within_table_3_1(&r.name);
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
        ("US06 classified".to_string(), us06, Controller::Classified),
        ("WLTC classified".to_string(), wltc, Controller::Classified),
        ("WLTC x 0.6 classified".to_string(), gentle, Controller::Classified),
        ("WLTC limits x 0.75 classified".to_string(), strict, Controller::Classified),
    ];
    let runs = run_all(jobs, 0.6);
    print(&runs);
    for r in &runs {
        r.battery.assert_within_table_3_1(&r.name);
    }
    let (us06, wltc, gentle, strict) = (&runs[0], &runs[1], &runs[2], &runs[3]);
    assert!(us06.style_mean > wltc.style_mean + 0.05, "{} vs {}", us06.style_mean, wltc.style_mean);
    assert!(wltc.style_mean > gentle.style_mean + 0.05, "{} vs {}", wltc.style_mean, gentle.style_mean);
    assert!(strict.style_mean > wltc.style_mean + 0.05, "{} vs {}", strict.style_mean, wltc.style_mean);
}

/// Open-loop pedal manoeuvre from standstill: speed every 0.1 s, the vehicle speed at the
/// first ICE start (None: no start) and the largest EM electrical power.
fn manoeuvre(layout: Controller, pedal: impl Fn(f64) -> f64, duration: f64) -> (Vec<f64>, Option<f64>, f64) {
    let data = VehicleData::default_data().unwrap();
    let plant = Plant::from_data(&data, DriverMode::OpenLoop, 1e-3, 25.0);
    let strategy = match layout {
        Controller::Initial => Strategy::from_data(&data),
        Controller::Fixed(s) => Strategy::from_data(&data).with_driveability(true).with_style(Some(s)),
        Controller::Classified => Strategy::from_data(&data).with_driveability(true),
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
        ("strategy 0", Controller::Initial),
        ("eco", Controller::Fixed(0.0)),
        ("normal", Controller::Fixed(0.5)),
        ("sporty", Controller::Fixed(1.0)),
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
