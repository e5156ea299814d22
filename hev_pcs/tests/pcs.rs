//! PCS tests: DP against exhaustive enumeration, grid convergence, final SOC, feasibility,
//! determinism, forward-pass consistency.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions
use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_pcs::{solve, CycleProfile, DpOptions, EcvtOptimal, PcsError, PlanOptions, QuasistaticModel};

fn data() -> VehicleData {
    VehicleData::default_data().unwrap()
}

fn wltc() -> Cycle {
    Cycle::from_csv_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../cycles/wltc_3b.csv")).unwrap()
}

fn profile(d: &VehicleData, c: &Cycle) -> (QuasistaticModel, CycleProfile) {
    let m = QuasistaticModel::from_data(d);
    let p = m.profile(c, 1.0, 0.5, &EcvtOptimal::from_data(d)).unwrap();
    (m, p)
}

#[test]
fn dp_matches_exhaustive_enumeration_on_12_steps() {
    // SOC only (no start transient: one DP layer), with a 0.5 s start transient of fuel and
    // power (the ICE state as the second layer; the enumeration books the transient in every
    // start step), and with transients of fuel and power that differ (here the power's is
    // the shorter: with the fuel's shorter, as in the data file, this test's terminal weight
    // makes running throughout optimal, a schedule that would not test the starts).
    for (start_time, start_fuel_time) in [(0.0, 0.0), (0.5, 0.5), (0.2, 0.5)] {
        exhaustive_case(start_time, start_fuel_time);
    }
}

fn exhaustive_case(start_time: f64, start_fuel_time: f64) {
    let mut d = data();
    d.pcs.start_time.value = start_time;
    d.pcs.start_fuel_time = Some(hev_data::Quantity { value: start_fuel_time, ..d.pcs.start_time.clone() });
    let (m, full) = profile(&d, &wltc());
    // 12 s of the high phase while driving (t = 1300..1312 s).
    let prof = CycleProfile { dt: full.dt, style: full.style, steps: full.steps[1300..1312].to_vec() };
    assert!(prof.steps.iter().all(|s| s.v > 1.0));
    let soc0 = 0.5;
    let off_end = m.simulate(&prof, &[false; 12], soc0).unwrap().final_soc;
    // Fuel per unit of SOC each step's ICE-on adds: the terminal weight is set to the median, so
    // about half of the steps are worth running the ICE; the target lies beyond reach (the
    // terminal cost is linear over the reachable range, no kink inside a grid cell).
    let mut ratio: Vec<f64> = (0..12)
        .map(|k| {
            let mut sched = [false; 12];
            let off = m.simulate(&prof, &sched, soc0).unwrap().final_soc;
            sched[k] = true;
            let on = m.simulate(&prof, &sched, soc0).unwrap();
            on.fuel / (on.final_soc - off)
        })
        .collect();
    ratio.sort_by(f64::total_cmp);
    let mut o = DpOptions::from_data(&d, soc0);
    o.grid = 4096;
    o.soc_final = off_end + 0.05;
    o.final_tolerance = 0.1;
    o.final_penalty = 0.5 * (ratio[5] + ratio[6]);
    // The enumeration's cost has no start cost (the data file's default is 2 g).
    o.start_penalty = 0.0;
    let cost = |fuel: f64, end: f64| fuel + o.final_penalty * (end - o.soc_final).abs();
    let mut best = (f64::INFINITY, 0u32);
    for bits in 0..(1u32 << 12) {
        let sched: Vec<bool> = (0..12).map(|k| bits >> k & 1 == 1).collect();
        if let Ok(t) = m.simulate(&prof, &sched, soc0) {
            let c = cost(t.fuel, t.final_soc);
            if c < best.0 {
                best = (c, bits);
            }
        }
    }
    let plan = solve(&m, &prof, &o).unwrap();
    let dp_bits = plan.schedule.iter().enumerate().fold(0u32, |a, (k, &on)| a | (u32::from(on) << k));
    let dp_cost = cost(plan.fuel, plan.final_soc);
    println!(
        "start time {start_time} s (fuel {start_fuel_time} s): exhaustive {:.9} ({:012b}), DP {:.9} ({:012b})",
        best.0, best.1, dp_cost, dp_bits
    );
    assert!(best.1 != 0 && best.1 != 0xfff, "a non-trivial optimum");
    assert_eq!(dp_bits, best.1, "same schedule");
    assert!((dp_cost - best.0).abs() <= 1e-9, "same cost");
}

#[test]
fn grid_convergence_is_monotone_and_ends_at_the_target() {
    // 2 × WLTC (3600 s) from 0.9 to 0.3: the ICE must run (one WLTC alone can be driven
    // electrically from 0.9, ending at 0.395). The objective (fuel + terminal cost) falls
    // monotonically with the grid. At 64 points (a cell is 0.0103 SOC) the plan stays about a
    // cell above SOC_min while the ICE is off — a start delivers nothing for its first second
    // ([pcs].start_time), so a state near SOC_min with the ICE off interpolates towards the
    // infeasible nodes below — and ends near 0.331; from 256 points it ends within the window.
    let d = data();
    let w = wltc();
    let c = Cycle::concatenate(&[&w, &w]).unwrap();
    let (m, prof) = profile(&d, &c);
    let (mut costs, mut fuels) = (Vec::new(), Vec::new());
    for g in [64, 256, 1024, 4096] {
        let mut o = DpOptions::from_data(&d, 0.9);
        o.grid = g;
        o.accept_higher_final_soc = true;
        let p = solve(&m, &prof, &o).unwrap();
        let cost = p.fuel + o.final_penalty * (p.final_soc - o.soc_final).abs();
        println!(
            "grid {g}: fuel {:.5} kg, final SOC {:.4}, objective {cost:.5} kg, switches {}, {:?}",
            p.fuel, p.final_soc, p.switches, p.solve_time
        );
        let window = if g == 64 { 0.04 } else { d.pcs.final_soc_tolerance.value };
        assert!((p.final_soc - 0.3).abs() <= window, "grid {g}: final SOC {}", p.final_soc);
        assert!(p.soc.iter().all(|&x| (0.3..=0.95).contains(&x)));
        costs.push(cost);
        fuels.push(p.fuel);
    }
    for w in costs.windows(2) {
        assert!(w[1] <= w[0] + 1e-9, "monotone: {costs:?}");
    }
    assert!(fuels[1] / fuels[3] - 1.0 < 0.03, "256 points within 3 % of 4096: {fuels:?}");
}

#[test]
fn forward_pass_reproduces_the_plan() {
    let d = data();
    let (m, prof) = profile(&d, &wltc());
    let mut o = DpOptions::from_data(&d, 0.5);
    o.soc_final = 0.5;
    let p = solve(&m, &prof, &o).unwrap();
    let t = m.simulate(&prof, &p.schedule, 0.5).unwrap();
    assert_eq!(t.soc, p.soc);
    assert!((t.fuel - p.fuel).abs() <= 1e-12);
    assert!((p.final_soc - 0.5).abs() <= o.final_tolerance);
}

#[test]
fn unreachable_targets_are_clear_errors() {
    let d = data();
    let c = wltc();
    // WLTC from 0.9: electric driving ends at ~0.395, so 0.3 cannot be reached.
    let e = hev_pcs::plan_cycle(&d, &c, &PlanOptions::new(0.9), None).unwrap_err();
    assert!(matches!(e, PcsError::Infeasible(_)), "{e}");
    assert!(e.to_string().contains("even with the ICE never on the SOC ends at 0.39"), "{e}");
    // ... unless a higher final SOC is accepted: then the plan is electric wherever TC1 does
    // not start the ICE anyway (EM power above P_dchg - 30 kW, in the Extra High phase), and
    // where the HCU would not stop it again after such a start (EM power at or above
    // P_dchg - 40 kW, `StepPoint::stop_refused`).
    let (m, prof) = profile(&d, &c);
    let mut o = DpOptions::from_data(&d, 0.9);
    o.accept_higher_final_soc = true;
    let p = solve(&m, &prof, &o).unwrap();
    let required: Vec<bool> = prof.steps.iter().map(|s| s.ice_required).collect();
    assert!(required.iter().any(|&r| r) && required.iter().filter(|&&r| r).count() < 30);
    let mut expected = Vec::with_capacity(prof.len());
    for s in &prof.steps {
        let running = expected.last().copied().unwrap_or(false);
        expected.push(s.ice_required || (running && s.stop_refused));
    }
    assert!(expected.iter().filter(|&&on| on).count() > required.iter().filter(|&&r| r).count());
    assert_eq!(p.schedule, expected);
    // Charging from 0.35 to 0.95 in 300 s is impossible.
    let short = prof.truncated(300);
    let mut o = DpOptions::from_data(&d, 0.35);
    o.soc_final = 0.95;
    let e = solve(&m, &short, &o).unwrap_err();
    assert!(e.to_string().contains("cannot charge enough"), "{e}");
    // Bad arguments.
    let mut o = DpOptions::from_data(&d, 0.2);
    assert!(matches!(solve(&m, &short, &o), Err(PcsError::InvalidArgument(_))));
    o.soc_init = 0.5;
    o.grid = 1;
    assert!(matches!(solve(&m, &short, &o), Err(PcsError::InvalidArgument(_))));
}

#[test]
fn a_cycle_the_car_cannot_follow_is_an_error() {
    let d = data();
    // 0 -> 30 m/s in 2 s: far beyond the EM's full load.
    let c = Cycle::new("brutal", vec![0.0, 2.0, 10.0], vec![0.0, 30.0, 30.0], vec![0.0; 3], vec![40.0; 3]).unwrap();
    let m = QuasistaticModel::from_data(&d);
    let e = m.profile(&c, 1.0, 0.5, &EcvtOptimal::from_data(&d)).unwrap_err();
    assert!(matches!(e, PcsError::CycleInfeasible { .. }), "{e}");
    assert!(e.to_string().contains("full load"), "{e}");
}

#[test]
fn deterministic_and_start_penalty_reduces_switches() {
    let d = data();
    let (m, prof) = profile(&d, &wltc());
    let mut o = DpOptions::from_data(&d, 0.5);
    o.soc_final = 0.5;
    o.start_penalty = 0.0;
    let a = solve(&m, &prof, &o).unwrap();
    let b = solve(&m, &prof, &o).unwrap();
    assert_eq!(a.schedule, b.schedule);
    assert_eq!(
        a.soc.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.soc.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a.fuel.to_bits(), b.fuel.to_bits());
    o.start_penalty = 0.002;
    let c = solve(&m, &prof, &o).unwrap();
    println!(
        "switches {} -> {} with a 2 g start penalty, fuel {:.4} -> {:.4} kg",
        a.switches, c.switches, a.fuel, c.fuel
    );
    assert!(c.switches * 4 < a.switches, "{} vs {}", c.switches, a.switches);
}

#[test]
fn plan_csv_and_summary() {
    let d = data();
    let (m, prof) = profile(&d, &wltc());
    let mut o = DpOptions::from_data(&d, 0.5);
    o.soc_final = 0.5;
    let p = solve(&m, &prof.truncated(1800), &o).unwrap();
    let csv = p.schedule_csv();
    assert!(csv.starts_with("time,pcs_ice_on,pcs_soc_plan\n0,"));
    assert_eq!(csv.lines().count(), 1 + 1801);
    assert!(p.summary_json(d.fuel.density.value).contains("\"fuel_kg\""));
}

#[test]
fn an_oversized_grid_is_an_error_not_an_abort() {
    // 3646 steps × 65536 points × 2 layers would be 1.9 GB of cost-to-go: refused with a
    // message before anything is allocated; just inside the limit it is accepted.
    let e = hev_pcs::DpSolver::new(3646, 65536, 2).unwrap_err();
    assert!(matches!(e, PcsError::InvalidArgument(_)) && e.to_string().contains("1 GiB"), "{e}");
    assert!(hev_pcs::DpSolver::new(3646, 4096, 2).is_ok());
}

/// Issue #12: `[pcs].parallel_mode = 0` is the thesis's series-only model (§3.4.4.2): no step
/// is parallel, and a running ICE then turns on the engine-speed line in every step; with the
/// default (1) WLTC's extra-high phase has parallel steps.
#[test]
fn series_only_option_marks_no_parallel_step() {
    let mut d = data();
    let (_, with) = profile(&d, &wltc());
    let n_with = with.steps.iter().filter(|s| s.parallel).count();
    assert!(n_with > 60, "parallel steps with the extension: {n_with}");
    d.pcs.parallel_mode.value = 0.0;
    let (m, without) = profile(&d, &wltc());
    assert!(!m.parallel_mode);
    assert_eq!(without.steps.iter().filter(|s| s.parallel).count(), 0);
    // The same demand either way; only the ICE-on fields differ in the former parallel steps.
    for (a, b) in with.steps.iter().zip(&without.steps) {
        assert_eq!((a.v, a.t_em), (b.v, b.t_em));
    }
}

#[test]
fn a_plan_stops_a_running_ice_only_where_the_hcu_executes_the_stop() {
    // The HCU executes the schedule's "off" for a running ICE only below TC3's threshold less
    // the TC3/TC5 band (hev_controller::ccu::scheduled_stop: EM electrical power below
    // P_dchg - 30 kW - 10 kW = 40 kW); above it the ICE keeps running, fuelled, until the
    // demand falls. A plan that stops there is not followed: on 2 x WLTC from 0.9 (256
    // points) the normal plan stopped the ICE at 1568 s and 3368 s at 49.5 kW, mid-way
    // through an acceleration, and through the FMUs the ICE ran on for 6 s each time
    // against the plan (67 g of fuel against the plan instead of 17 g).
    let d = data();
    let c = Cycle::from_csv_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../cycles/wltc_3b_twice.csv")).unwrap();
    let threshold = d.battery.power_discharge_max.value - hev_controller::ccu::SCHEDULED_STOP_POWER_MARGIN;
    let m = QuasistaticModel::from_data(&d);
    let line = hev_pcs::StyleLine::from_data(&d);
    for style in [0.0, 0.5, 1.0] {
        let options = PlanOptions { grid: Some(256), style, ..PlanOptions::new(0.9) };
        let p = hev_pcs::plan_cycle(&d, &c, &options, None).unwrap();
        let prof = m.profile(&c, 1.0, style, &line).unwrap();
        let stops: Vec<(f64, f64)> = (1..p.schedule.len())
            .filter(|&k| p.schedule[k - 1] && !p.schedule[k])
            .map(|k| (prof.steps[k].t, prof.steps[k].p_em))
            .collect();
        assert!(!stops.is_empty(), "style {style}: the plan stops the ICE somewhere");
        for &(t, p_em) in &stops {
            assert!(
                p_em < threshold,
                "style {style}: the plan stops the running ICE at {t} s with the EM at {:.1} kW, where the HCU \
                 keeps it running (scheduled stop only below {:.1} kW)",
                p_em / 1e3,
                threshold / 1e3
            );
        }
    }
}
