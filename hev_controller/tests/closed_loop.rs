//! Closed-loop test bench without FMI: the plant `hev_plant::Plant` (driver following a
//! synthetic speed profile) and the strategy coupled at a 1 ms step in a Jacobi exchange
//! (both advance from the values at the same communication point; the plant applies the
//! HCU's outputs of the previous point). Run on release builds:
//! `cargo test --release -p hev_controller --test closed_loop -- --nocapture`.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;
use common::{controller_inputs, plant_inputs, BatteryExtremes};

use hev_controller::{IceState, Inputs, Mode, Outputs, Strategy};
use hev_data::VehicleData;
use hev_plant::{DriverMode, Plant, PlantState};

const H: f64 = 1e-3;

/// A speed profile: piecewise linear (time [s], speed [km/h]) with a constant grade [rad].
struct Profile {
    points: Vec<(f64, f64)>,
    grade: f64,
}

impl Profile {
    fn speed(&self, t: f64) -> f64 {
        let p = &self.points;
        if t <= p[0].0 {
            return p[0].1 / 3.6;
        }
        for w in p.windows(2) {
            if t <= w[1].0 {
                let f = (t - w[0].0) / (w[1].0 - w[0].0);
                return (w[0].1 + f * (w[1].1 - w[0].1)) / 3.6;
            }
        }
        p[p.len() - 1].1 / 3.6
    }
    fn duration(&self) -> f64 {
        self.points[self.points.len() - 1].0
    }
}

#[derive(Debug, Default)]
struct Figures {
    /// Largest |v − v_cycle| outside physical limits [km/h].
    speed_error_max: f64,
    /// Largest |v − v_cycle| anywhere [km/h].
    speed_error_max_all: f64,
    /// Time spent at a physical limit (pedal saturated) [s].
    limit_time: f64,
    battery: BatteryExtremes,
    soc_final: f64,
    ice_starts: u32,
    /// Starts within 2 s of a stop not forced by a TC / the SOC guard.
    chatter_starts: u32,
    /// Shortest stop-to-start interval [s].
    min_off_interval: f64,
    ice_on_time: f64,
    parallel_time: f64,
    series_time: f64,
    electric_time: f64,
    fuel_kg: f64,
    distance_m: f64,
    /// Longest start routine (Starting → On) and stop routine (Stopping → Off) [s].
    start_duration_max: f64,
    stop_duration_max: f64,
    /// Changes of the `mode` output.
    mode_changes: u32,
}

fn inputs_of(p: &Plant, s: &PlantState) -> Inputs {
    controller_inputs(p, s, 0.0)
}

fn simulate(profile: &Profile, soc0: f64) -> Figures {
    simulate_with(profile, soc0, |_, _, _, _| {})
}

fn simulate_with(
    profile: &Profile,
    soc0: f64,
    mut probe: impl FnMut(f64, &PlantState, &Outputs, &Strategy),
) -> Figures {
    let data = VehicleData::default_data().unwrap();
    let plant = Plant::from_data(&data, DriverMode::FollowCycle, 1e-3, 25.0);
    let strategy = Strategy::from_data(&data);
    let v0 = profile.speed(0.0);
    let mut ps = plant.initial_state(soc0, v0, v0);
    let mut hs = strategy.initial_state(soc0);
    let mut out = Outputs::default();
    let mut f = Figures { battery: BatteryExtremes::new(soc0), min_off_interval: f64::INFINITY, ..Figures::default() };
    let n = (profile.duration() / H).round() as usize;
    let mut last_stop: Option<f64> = None;
    let mut prev_state = IceState::Off;
    let mut limit_until = -1.0;
    let mut entered = 0.0;
    let mut prev_mode = Mode::Standstill;
    for k in 0..n {
        let t = k as f64 * H;
        let v_cycle = profile.speed(t);
        // Jacobi: both from the values at t.
        let hin = inputs_of(&plant, &ps);
        plant.communication_step(&mut ps, &plant_inputs(&out, v_cycle, profile.grade), H);
        out = strategy.step(&mut hs, &hin, H);
        probe(t + H, &ps, &out, &strategy);
        let t1 = t + H;
        // Figures at t + H.
        let err = (ps.v - profile.speed(t1)).abs() * 3.6;
        let at_limit = ps.last.pedal_acc >= 0.999 || ps.last.pedal_brake >= 0.999;
        if at_limit {
            limit_until = t1 + 3.0;
            f.limit_time += H;
        }
        f.speed_error_max_all = f.speed_error_max_all.max(err);
        if t1 > limit_until && t1 > 1.0 {
            f.speed_error_max = f.speed_error_max.max(err);
        }
        f.battery.observe(&ps);
        let state = out.ice_state;
        if state == IceState::Stopping && prev_state != IceState::Stopping {
            last_stop = Some(t1);
        }
        if state == IceState::Starting && prev_state != IceState::Starting {
            f.ice_starts += 1;
            if let Some(ts) = last_stop {
                let gap = t1 - ts;
                f.min_off_interval = f.min_off_interval.min(gap);
                let forced = matches!(
                    hs.ice.last_reason,
                    hev_controller::ccu::Reason::Tc1 | hev_controller::ccu::Reason::SocLow
                );
                // The layout's minimum off time (strategy 0's free engine: 1 s, §4.3).
                if gap < strategy.ice.min_off_time && !forced {
                    f.chatter_starts += 1;
                }
            }
        }
        if state != prev_state {
            match prev_state {
                IceState::Starting => f.start_duration_max = f.start_duration_max.max(t1 - entered),
                IceState::Stopping if state == IceState::Off => {
                    f.stop_duration_max = f.stop_duration_max.max(t1 - entered)
                }
                _ => {}
            }
            entered = t1;
        }
        if out.mode != prev_mode {
            f.mode_changes += 1;
            prev_mode = out.mode;
        }
        prev_state = state;
        if out.ice_on {
            f.ice_on_time += H;
        }
        match out.mode {
            Mode::Parallel => f.parallel_time += H,
            Mode::Series => f.series_time += H,
            Mode::Electric => f.electric_time += H,
            _ => {}
        }
        assert!(ps.v.is_finite() && ps.battery.soc.is_finite(), "NaN at {t}");
    }
    f.soc_final = ps.battery.soc;
    f.fuel_kg = ps.fuel_mass;
    f.distance_m = ps.distance;
    f
}

/// Checks the common figures: battery limits within 1 %, SOC within [0.3, 0.95], no chatter.
fn check_common(name: &str, f: &Figures) {
    println!("{name}: {f:#?}");
    f.battery.assert_within_table_3_1(name);
    assert_eq!(f.chatter_starts, 0, "{name}: ICE restarted within the minimum off time of a stop without a TC");
    // Start routine: the EG motors the ICE to idle speed within 0.6 s; stop (from up to 6200 rpm,
    // the EG giving way to recuperation) within 3 s.
    assert!(f.start_duration_max < 0.6, "{name}: start took {} s", f.start_duration_max);
    assert!(f.stop_duration_max < 3.0, "{name}: stop took {} s", f.stop_duration_max);
}

fn city() -> Profile {
    // Three stop-and-go blocks: gentle, brisk, and a 70 km/h stretch.
    let mut pts = vec![(0.0, 0.0), (3.0, 0.0)];
    let mut t = 3.0;
    for &(v, acc_s, cruise_s, brake_s) in
        &[(30.0, 8.0, 15.0, 6.0), (50.0, 9.0, 20.0, 8.0), (70.0, 14.0, 30.0, 10.0), (50.0, 6.0, 10.0, 5.0)]
    {
        pts.push((t + acc_s, v));
        pts.push((t + acc_s + cruise_s, v));
        pts.push((t + acc_s + cruise_s + brake_s, 0.0));
        t += acc_s + cruise_s + brake_s + 8.0;
        pts.push((t, 0.0));
    }
    Profile { points: pts, grade: 0.0 }
}

#[test]
fn city_stop_and_go_at_soc_0_9() {
    let f = simulate(&city(), 0.9);
    check_common("city 0.9", &f);
    assert!(f.speed_error_max <= 2.0, "speed error {} km/h", f.speed_error_max);
}

#[test]
fn highway_cruise_at_120_kmh_engages_parallel() {
    let p = Profile {
        points: vec![
            (0.0, 0.0),
            (2.0, 0.0),
            (22.0, 100.0),
            (32.0, 120.0),
            (130.0, 120.0),
            (150.0, 60.0),
            (160.0, 60.0),
        ],
        grade: 0.0,
    };
    let f = simulate(&p, 0.6);
    check_common("highway 0.6", &f);
    assert!(f.speed_error_max <= 2.0, "speed error {} km/h", f.speed_error_max);
    assert!(f.parallel_time > 60.0, "parallel for {} s", f.parallel_time);
}

#[test]
fn kickdown_starts_the_ice_by_tc1() {
    let p = Profile { points: vec![(0.0, 0.0), (1.0, 0.0), (9.0, 100.0), (20.0, 100.0)], grade: 0.0 };
    let mut tc1_seen = false;
    let f = simulate_with(&p, 0.9, |_, _, o, _| {
        if o.ice_state == IceState::Starting {
            tc1_seen = true;
        }
    });
    check_common("kickdown 0.9", &f);
    assert!(tc1_seen && f.ice_starts >= 1);
}

#[test]
fn long_uphill_at_low_soc_keeps_soc_above_soc_min_with_the_ice_on() {
    let p = Profile { points: vec![(0.0, 0.0), (2.0, 0.0), (17.0, 80.0), (400.0, 80.0)], grade: 0.05 };
    let mut ice_off_after_start = 0.0;
    let f = simulate_with(&p, 0.31, |t, _, o, _| {
        if t > 5.0 && !o.ice_on {
            ice_off_after_start += H;
        }
    });
    check_common("uphill 0.31", &f);
    assert!(f.battery.soc_min >= 0.3, "{}", f.battery.soc_min);
    assert!(ice_off_after_start < 0.5, "ICE off for {ice_off_after_start} s");
    assert!(f.soc_final > 0.31);
}

#[test]
fn start_at_soc_0_95_does_not_overcharge() {
    // Downhill braking and city driving from a full battery.
    let mut p = city();
    p.grade = -0.02;
    let f = simulate(&p, 0.95);
    check_common("city downhill 0.95", &f);
    assert!(f.battery.soc_max <= 0.95);
}

#[test]
fn city_stop_and_go_at_soc_0_31_keeps_soc_above_soc_min() {
    let f = simulate(&city(), 0.31);
    check_common("city 0.31", &f);
    assert!(f.speed_error_max <= 2.0, "speed error {} km/h", f.speed_error_max);
    assert!(f.battery.soc_min >= 0.3);
}

#[test]
fn aggressive_accelerations_and_braking_stay_within_the_battery_limits() {
    // US06-like: hard accelerations to 130 km/h, hard braking, at a mid SOC.
    let p = Profile {
        points: vec![
            (0.0, 0.0),
            (1.0, 0.0),
            (11.0, 100.0),
            (20.0, 130.0),
            (35.0, 130.0),
            (43.0, 30.0),
            (50.0, 30.0),
            (58.0, 90.0),
            (70.0, 90.0),
            (78.0, 0.0),
            (85.0, 0.0),
            (95.0, 80.0),
            (105.0, 40.0),
            (115.0, 110.0),
            (125.0, 0.0),
            (130.0, 0.0),
        ],
        grade: 0.0,
    };
    for soc in [0.5, 0.9] {
        let f = simulate(&p, soc);
        check_common(&format!("aggressive {soc}"), &f);
        assert!(f.speed_error_max <= 2.0, "speed error {} km/h", f.speed_error_max);
    }
}

#[test]
fn closed_loop_is_deterministic() {
    let p = Profile {
        points: vec![(0.0, 0.0), (1.0, 0.0), (9.0, 100.0), (15.0, 100.0), (25.0, 0.0), (27.0, 0.0)],
        grade: 0.0,
    };
    let a = format!("{:?}", simulate(&p, 0.6));
    let b = format!("{:?}", simulate(&p, 0.6));
    assert_eq!(a, b);
}
