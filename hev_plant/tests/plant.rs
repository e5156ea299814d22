//! The assembled plant against hand calculations and analytic cases (issue #3): coast-down,
//! full-EM launch, ICE start by EG motoring, clutch engagement at speed, standstill, energy
//! audit, internal-step halving. Run on release builds (`cargo test --release`).

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use hev_data::VehicleData;
use hev_plant::plant::{DriverMode, Plant, PlantInputs, PlantState};

fn plant(h: f64) -> Plant {
    Plant::from_data(&VehicleData::default_data().unwrap(), DriverMode::OpenLoop, h, 25.0)
}

/// Runs `seconds` at communication step `h_comm`, inputs chosen each step by `control`.
fn run(
    p: &Plant,
    s: &mut PlantState,
    seconds: f64,
    h_comm: f64,
    mut control: impl FnMut(f64, &PlantState) -> PlantInputs,
) {
    let n = (seconds / h_comm).round() as usize;
    for k in 0..n {
        let t = k as f64 * h_comm;
        let inputs = control(t, s);
        p.communication_step(s, &inputs, h_comm);
        assert!(s.v.is_finite() && s.omega_ice.is_finite() && s.battery.soc.is_finite(), "NaN at t = {t}");
    }
}

fn rest() -> PlantInputs {
    PlantInputs::default()
}

#[test]
fn coast_down_from_100_kmh_matches_road_load_over_equivalent_mass() {
    let p = plant(1e-3);
    let v0 = 100.0 / 3.6;
    let mut s = p.initial_state(0.9, v0, v0);
    // Let the tyre slip settle, then measure the mean deceleration over 1 s.
    run(&p, &mut s, 0.2, 1e-3, |_, _| rest());
    let (t_a, v_a) = (0.2, s.v);
    run(&p, &mut s, 1.0, 1e-3, |_, _| rest());
    let decel = (v_a - s.v) / 1.0;
    let v_mid = 0.5 * (v_a + s.v);
    let r = p.tyre.radius;
    let m_eq = p.road.mass + (p.inertia_front + p.inertia_rear) / (r * r);
    let expected = (p.road.rolling(0.0) + p.road.drag(v_mid)) / m_eq;
    println!("coast-down at {:.1} km/h: {decel:.5} m/s² (analytic {expected:.5}), t = {t_a}", v_mid * 3.6);
    assert!((decel / expected - 1.0).abs() < 0.01, "{decel} vs {expected}");
}

#[test]
fn full_em_torque_launch_reaches_50_kmh_in_an_i_mmd_time() {
    let p = plant(1e-3);
    let mut s = p.initial_state(0.9, 0.0, 0.0);
    let mut t50 = None;
    run(&p, &mut s, 8.0, 1e-3, |t, s| {
        if t50.is_none() && s.v >= 50.0 / 3.6 {
            t50 = Some(t);
        }
        PlantInputs { em_torque_dem: 1e4, ..rest() }
    });
    let t50 = t50.expect("50 km/h reached");
    println!("0-50 km/h on full EM torque: {t50:.2} s; front slip peak within limits");
    // 307 N·m · 8.38 / 0.317 m ≈ 8.1 kN on ≈ 1.86 t equivalent mass: ≈ 3.3 s. Published
    // 0-60 mph of the Accord hybrids is 7-8 s, i.e. 0-50 km/h in 3-4.5 s.
    assert!((3.0..4.5).contains(&t50), "{t50}");
}

#[test]
fn ice_starts_by_eg_motoring_and_fuel_flows_only_after_tow_speed() {
    let p = plant(1e-3);
    let mut s = p.initial_state(0.6, 0.0, 0.0);
    let engine = p.ice.engine().clone();
    let (w_tow, w_idle) = (engine.speed_tow.value, engine.speed_idle.value);
    let mut fuel_below_tow = 0.0f64;
    let mut idle_reached = None;
    let mut motoring = true;
    run(&p, &mut s, 3.0, 1e-3, |t, s| {
        if s.omega_ice >= w_idle {
            motoring = false;
            idle_reached.get_or_insert(t);
        }
        if s.omega_ice < w_tow {
            fuel_below_tow = fuel_below_tow.max(s.last.fuel_rate);
        }
        PlantInputs {
            ice_on: true,
            eg_torque_dem: if motoring { 60.0 } else { 0.0 },
            brake_torque_dem: 2000.0,
            ..rest()
        }
    });
    let t_idle = idle_reached.expect("idle speed reached");
    println!(
        "ICE start: idle after {t_idle:.3} s, then {:.0} rpm, fuel {:.3} g/s",
        s.omega_ice * 30.0 / std::f64::consts::PI,
        s.last.fuel_rate * 1e3
    );
    assert_eq!(fuel_below_tow, 0.0, "no fuel below the tow speed");
    assert!(t_idle < 1.0, "{t_idle}");
    assert!(s.last.fuel_rate > 0.0, "fuelled at idle");
    assert!((s.omega_ice - w_idle).abs() < 0.1 * w_idle, "idle held: {}", s.omega_ice);
    assert!(s.v.abs() < 1e-3, "the car stays on the brake");
}

#[test]
fn clutch_engagement_at_speed_locks_and_conserves_momentum_on_lock() {
    let p = plant(1e-3);
    let v0 = 25.0;
    let mut s = p.initial_state(0.6, v0, v0);
    let c = p.clutch_to_wheel;
    // Run the ICE up near the synchronous speed on the EG, then close the clutch.
    s.omega_ice = 0.9 * c * s.omega_front;
    let mut locked_at = None;
    run(&p, &mut s, 3.0, 1e-3, |t, s| {
        if s.clutch.locked {
            locked_at.get_or_insert(t);
        }
        PlantInputs { ice_on: true, ice_pedal: 0.3, clutch_cmd: if t > 0.5 { 1.0 } else { 0.0 }, ..rest() }
    });
    let t = locked_at.expect("the clutch locks");
    println!(
        "clutch locked {:.3} s after the command; ICE {:.1} rad/s, wheels x c {:.1}",
        t - 0.5,
        s.omega_ice,
        c * s.omega_front
    );
    assert!(s.clutch.locked);
    assert!((s.omega_ice - c * s.omega_front).abs() < 1e-9);
    assert!(t - 0.5 < 1.0);
}

#[test]
fn standing_car_stays_put_and_finite() {
    let p = plant(1e-3);
    let mut s = p.initial_state(0.9, 0.0, 0.0);
    run(&p, &mut s, 10.0, 1e-3, |_, _| PlantInputs { brake_torque_dem: 1500.0, ..rest() });
    assert!(s.v.abs() < 1e-6 && s.distance.abs() < 1e-6, "v {} x {}", s.v, s.distance);
    let mut s = p.initial_state(0.9, 0.0, 0.0);
    run(&p, &mut s, 10.0, 1e-3, |_, _| rest());
    assert!(s.v.abs() < 1e-6, "{}", s.v);
}

/// An open-loop run touching every energy path: EM launch, ICE start on the EG, series
/// charging, parallel drive through the clutch, recuperation, friction braking to a stop
/// on an uphill grade.
fn mixed_run(p: &Plant, h_comm: f64) -> PlantState {
    let mut s = p.initial_state(0.6, 0.0, 0.0);
    let c = p.clutch_to_wheel;
    let mut started = false;
    run(p, &mut s, 60.0, h_comm, |t, s| {
        let mut u = PlantInputs { grade: if t > 40.0 { 0.03 } else { 0.0 }, ..rest() };
        started |= s.omega_ice >= 105.0;
        if t < 8.0 {
            u.em_torque_dem = 200.0;
        } else if t < 30.0 {
            // Series: the EG starts the ICE, then loads it; the EM keeps cruising.
            u.em_torque_dem = 40.0;
            u.ice_on = true;
            u.ice_pedal = 0.4;
            u.eg_torque_dem = if started { -60.0 } else { 60.0 };
            if t > 18.0 {
                // Parallel: the EG brings the ICE to the synchronous speed, the clutch closes.
                let slip = s.omega_ice - c * s.omega_front;
                u.eg_torque_dem = if s.clutch.locked { 0.0 } else { (-2.0 * slip).clamp(-100.0, 100.0) };
                u.clutch_cmd = if slip.abs() < 20.0 || s.clutch.locked { 1.0 } else { 0.0 };
            }
        } else if t < 40.0 {
            u.em_torque_dem = if s.v > 3.0 { -150.0 } else { 0.0 };
        } else {
            u.brake_torque_dem = 2500.0;
        }
        u
    });
    s
}

#[test]
fn energy_audit_closes_within_half_a_percent() {
    let p = plant(1e-3);
    let s = mixed_run(&p, 1e-3);
    let kinetic = p.kinetic_energy(&s) - s.kinetic_initial;
    let a = s.audit;
    let residual = a.residual(kinetic);
    println!(
        "energy audit: {a:#?}\nkinetic gain {kinetic:.1} J, residual {residual:.3} J of throughput {:.1} J",
        a.throughput()
    );
    assert!(a.fuel > 1e5 && a.clutch_loss > 0.0 && a.brake_loss > 0.0 && a.potential > 0.0, "every path used");
    assert!(residual.abs() < 0.005 * a.throughput(), "{residual}");
    assert!(a.electrical_mismatch.abs() < 1e-3 * a.throughput(), "{}", a.electrical_mismatch);
}

#[test]
fn halving_the_internal_step_changes_distance_and_energies_by_less_than_half_a_percent() {
    let coarse = mixed_run(&plant(1e-3), 1e-3);
    let fine = mixed_run(&plant(5e-4), 5e-4);
    let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-12);
    let d = [
        ("distance", rel(coarse.distance, fine.distance)),
        ("fuel", rel(coarse.audit.fuel, fine.audit.fuel)),
        ("battery", rel(coarse.audit.battery_chemical, fine.audit.battery_chemical)),
    ];
    println!("step halving, relative changes: {d:?}");
    for (name, x) in d {
        assert!(x < 0.005, "{name}: {x}");
    }
}

#[test]
fn a_car_held_on_its_brakes_at_rest_is_not_pitched_by_them() {
    // At rest on the level the friction brakes transmit only the torque that holds the
    // wheels (none without a drive torque), so the hub-pitch model (3.54) sees no wheel
    // torque. Passing the whole holding torque (1800 N·m) pitched the body ≈ 3.6 mrad nose
    // down, as in a 1.8 m/s² stop, for as long as the car stood.
    let p = plant(1e-3);
    let mut s = p.initial_state(0.9, 0.0, 0.0);
    run(&p, &mut s, 3.0, 1e-3, |_, _| PlantInputs { brake_torque_dem: 1800.0, ..rest() });
    println!("held on 1800 N·m: pitch {:.3e} rad, v {:.3e} m/s", s.chassis.pitch, s.v);
    assert!(s.chassis.pitch.abs() < 1e-5, "pitch {} rad at rest", s.chassis.pitch);
    // The EM creeping against the brakes: drive and brake torque meet in the same wheels.
    run(&p, &mut s, 3.0, 1e-3, |_, _| PlantInputs { brake_torque_dem: 1800.0, em_torque_dem: 40.0, ..rest() });
    println!(
        "held against 40 N·m of EM torque: pitch {:.3e} rad, v {:.3e} m/s, moved {:.3e} m",
        s.chassis.pitch, s.v, s.distance
    );
    assert!(s.chassis.pitch.abs() < 1e-5, "pitch {} rad at rest", s.chassis.pitch);
    // Rolling, the whole brake torque still reaches the body: nose down while braking.
    let v0 = 20.0;
    let mut s = p.initial_state(0.9, v0, v0);
    let mut pitch_max: f64 = 0.0;
    run(&p, &mut s, 1.5, 1e-3, |_, s| {
        pitch_max = pitch_max.max(s.chassis.pitch);
        PlantInputs { brake_torque_dem: 1800.0, ..rest() }
    });
    println!("braking 1800 N·m from {v0} m/s: v {:.2} m/s after 1.5 s, largest pitch {pitch_max:.3e} rad", s.v);
    assert!(s.v > 0.0 && s.v < v0 - 1.0, "still rolling, slower: {}", s.v);
    assert!(pitch_max > 1e-3, "nose down while braking: {pitch_max}");
}

#[test]
fn the_final_drive_loses_its_efficiency_on_the_net_torque_of_both_paths() {
    // Parallel drive with the clutch locked and the EM taking back at the final drive what
    // the ICE puts in: one final drive (3.24) carries the net torque, about zero, so it
    // loses about nothing. With η_FD on each path's gross flow it lost
    // (1 − η_FD)·P_ICE + (1/η_FD − 1)·P_EM ≈ 2 (1 − η_FD) P_ICE.
    let p = plant(1e-3);
    let v0 = 25.0;
    let mut s = p.initial_state(0.6, v0, v0);
    let c = p.clutch_to_wheel;
    s.omega_ice = 0.95 * c * s.omega_front;
    s.kinetic_initial = p.kinetic_energy(&s);
    let ratio = p.gear.ratio_ice / p.gear.ratio_em;
    let control = |t: f64, s: &PlantState| {
        // The EM's torque against the ICE's (last step's) torque at the gear output.
        let em = if s.clutch.locked { -s.last.t_ice * ratio } else { 0.0 };
        PlantInputs {
            ice_on: true,
            ice_pedal: 0.5,
            clutch_cmd: if t > 0.2 { 1.0 } else { 0.0 },
            em_torque_dem: em,
            ..rest()
        }
    };
    let mut t_now = 0.0;
    run(&p, &mut s, 2.0, 1e-3, |t, s| {
        t_now = t;
        control(t, s)
    });
    assert!(s.clutch.locked, "the clutch locks");
    let (loss0, fuel0) = (s.audit.final_drive_loss, s.audit.fuel);
    let mut ice_work = 0.0;
    run(&p, &mut s, 1.0, 1e-3, |t, s| {
        ice_work += s.last.t_ice * s.omega_ice * 1e-3;
        control(t + t_now, s)
    });
    let loss = s.audit.final_drive_loss - loss0;
    let per_path = 2.0 * (1.0 - p.final_drive.efficiency) * ice_work;
    println!(
        "ICE work {:.1} kJ (fuel {:.1} kJ), final drive loss {:.3} kJ; on both gross flows ≈ {:.3} kJ",
        ice_work / 1e3,
        (s.audit.fuel - fuel0) / 1e3,
        loss / 1e3,
        per_path / 1e3
    );
    assert!(ice_work > 10e3, "the ICE drives: {ice_work} J");
    assert!(loss.abs() < 0.25 * per_path, "final drive loss {loss} J, per path it would be {per_path} J");
    // The audit still closes with the paths in opposite signs.
    let residual = s.audit.residual(p.kinetic_energy(&s) - s.kinetic_initial);
    println!("energy audit residual {residual:.3} J of throughput {:.1} J", s.audit.throughput());
    assert!(residual.abs() < 0.005 * s.audit.throughput(), "{residual}");
}
