//! Where the fuel goes: the energy audit of strategy 0 and strategy 1 (eco / normal / sporty)
//! on WLTC and UDDS (the analysis behind the fuel table of docs/driveability.md), and the
//! pedal-kick, 80 %-load and trace printouts used to diagnose the driveability controller.
//! An analysis that prints, not a test (≈ 4 s per WLTC run):
//!
//! `cargo run --release -p hev_controller --example fuel_analysis -- [audit|kick|load80|trace]`
//!
//! Environment: `CYCLES` (audit, default `wltc_3b,udds`), `SOC0`, `PEAKS` (kick), `CYCLE` and
//! `LAYOUT` = s0/eco/normal/sporty (trace).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

#[path = "../tests/common/mod.rs"]
mod common;
use common::{closed_loop_step, controller_inputs, cycle, plant_inputs, H, RPM};

use hev_controller::{IceState, Inputs, Outputs, Strategy};
use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_plant::{DriverMode, Plant};

#[derive(Debug, Default, Clone)]
struct Audit {
    name: String,
    fuel_g: f64,
    corrected_l_100km: f64,
    soc_end: f64,
    on_s: f64,
    starts: u32,
    /// ICE brake work while fuelled [kWh].
    e_ice_kwh: f64,
    /// Fuel-weighted mean ICE speed [rpm] and mean power while fuelled [kW].
    rpm_mean: f64,
    p_mean_kw: f64,
    /// Energy into / out of the battery terminals [kWh].
    e_chg_kwh: f64,
    e_dchg_kwh: f64,
    battery_loss_kwh: f64,
    em_loss_kwh: f64,
    eg_loss_kwh: f64,
    brake_loss_kwh: f64,
    /// Fuel spent below 15 kW / 15–30 / 30–45 / above 45 kW of ICE power [g].
    fuel_by_power: [f64; 4],
    /// Fuel [g] and ICE work [kWh] by vehicle speed: < 5, 5-10, 10-20, 20-30, > 30 m/s.
    fuel_by_speed: [f64; 5],
    work_by_speed: [f64; 5],
    /// Fuel while braking or standing (accelerator released) [g].
    fuel_idle: f64,
    /// Fuel [g] and work [kWh] while the ICE torque is below 80 % of the eCVT line's at its speed.
    fuel_off_line: f64,
    work_off_line: f64,
    /// Fuel [g], ICE work [kWh] and time [s] with the clutch locked (parallel mode).
    fuel_parallel: f64,
    work_parallel: f64,
    parallel_s: f64,
}

fn simulate(name: &str, c: &Cycle, strategy: &Strategy, soc0: f64) -> Audit {
    let data = VehicleData::default_data().unwrap();
    let plant = Plant::from_data(&data, DriverMode::FollowCycle, 1e-3, 25.0);
    let v0 = c.sample(0.0).speed;
    let mut ps = plant.initial_state(soc0, v0, v0);
    let mut hs = strategy.initial_state(soc0);
    let mut out = Outputs::default();
    let n = (c.duration() / H).round() as usize;
    let mut a = Audit { name: name.to_string(), ..Audit::default() };
    let (mut w_fuel, mut prev) = (0.0, IceState::Off);
    for k in 0..n {
        let t = k as f64 * H;
        closed_loop_step(&plant, &mut ps, strategy, &mut hs, &mut out, c, t);
        if out.ice_state == IceState::Starting && prev != IceState::Starting {
            a.starts += 1;
        }
        prev = out.ice_state;
        let r = &ps.last;
        if r.fuel_rate > 0.0 {
            let p = r.t_ice * ps.omega_ice;
            a.on_s += H;
            a.e_ice_kwh += p.max(0.0) * H / 3.6e6;
            let m = r.fuel_rate * H * 1e3;
            w_fuel += m;
            a.rpm_mean += m * ps.omega_ice / RPM;
            let bin = if p < 15e3 {
                0
            } else if p < 30e3 {
                1
            } else if p < 45e3 {
                2
            } else {
                3
            };
            a.fuel_by_power[bin] += m;
            let vb = [5.0, 10.0, 20.0, 30.0].iter().filter(|&&x| ps.v >= x).count();
            a.fuel_by_speed[vb] += m;
            a.work_by_speed[vb] += p.max(0.0) * H / 3.6e6;
            if r.t_ice < 0.8 * strategy.ecvt.line_torque_at_speed(ps.omega_ice) {
                a.fuel_off_line += m;
                a.work_off_line += p.max(0.0) * H / 3.6e6;
            }
            if hs.clutch == hev_controller::strategy::ClutchPhase::Locked {
                a.fuel_parallel += m;
                a.work_parallel += p.max(0.0) * H / 3.6e6;
                a.parallel_s += H;
            }
            if ps.last.pedal_acc <= 0.002 {
                a.fuel_idle += m;
            }
        }
        if r.p_bat < 0.0 {
            a.e_chg_kwh -= r.p_bat * H / 3.6e6;
        } else {
            a.e_dchg_kwh += r.p_bat * H / 3.6e6;
        }
    }
    a.fuel_g = ps.fuel_mass * 1e3;
    a.rpm_mean /= w_fuel.max(1e-9);
    a.p_mean_kw = a.e_ice_kwh * 3600.0 / a.on_s.max(1e-9);
    a.soc_end = ps.battery.soc;
    a.battery_loss_kwh = ps.audit.battery_loss / 3.6e6;
    a.em_loss_kwh = ps.audit.em_loss / 3.6e6;
    a.eg_loss_kwh = ps.audit.eg_loss / 3.6e6;
    a.brake_loss_kwh = ps.audit.brake_loss / 3.6e6;
    let e_bat = data.battery_energy_nominal();
    let hu = data.fuel.lower_heating_value.value;
    let corrected = ps.fuel_mass + (soc0 - a.soc_end) * e_bat / (0.35 * hu);
    a.corrected_l_100km = corrected / data.fuel.density.value * 1000.0 / (ps.distance / 1e3) * 100.0;
    a
}

fn where_the_fuel_goes_on_wltc_and_udds() {
    let data = VehicleData::default_data().unwrap();
    let names = std::env::var("CYCLES").unwrap_or("wltc_3b,udds".into());
    let cycles: Vec<(String, Cycle)> =
        names.split(',').map(|n| (n.to_uppercase(), cycle(&format!("{n}.csv")))).collect();
    let soc0: f64 = std::env::var("SOC0").map_or(0.6, |x| x.parse().unwrap());
    println!("SOC_0 = {soc0}");
    let jobs: Vec<(String, &Cycle, Strategy)> = cycles
        .iter()
        .map(|(n, c)| (n.as_str(), c))
        .flat_map(|(cn, c)| layouts(&data).into_iter().map(move |(ln, s)| (format!("{cn} {ln}"), c, s)))
        .collect();
    let runs: Vec<Audit> = std::thread::scope(|sc| {
        let hs: Vec<_> = jobs.iter().map(|(n, c, s)| sc.spawn(move || simulate(n, c, s, soc0))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    println!(
        "| run | fuel g | SOC-corr. l/100km | SOC end | ICE on s | starts | E_ICE kWh | BSFC g/kWh | mean rpm | mean kW | E_chg / E_dchg kWh | losses bat / EM / EG / brake kWh | fuel g at <15 / 15-30 / 30-45 / >45 kW |"
    );
    for a in &runs {
        println!(
            "| {} | {:.0} | {:.2} | {:.3} | {:.0} | {} | {:.2} | {:.0} | {:.0} | {:.1} | {:.2} / {:.2} | {:.2} / {:.2} / {:.2} / {:.2} | {:.0} / {:.0} / {:.0} / {:.0} |",
            a.name,
            a.fuel_g,
            a.corrected_l_100km,
            a.soc_end,
            a.on_s,
            a.starts,
            a.e_ice_kwh,
            a.fuel_g / a.e_ice_kwh.max(1e-9),
            a.rpm_mean,
            a.p_mean_kw,
            a.e_chg_kwh,
            a.e_dchg_kwh,
            a.battery_loss_kwh,
            a.em_loss_kwh,
            a.eg_loss_kwh,
            a.brake_loss_kwh,
            a.fuel_by_power[0],
            a.fuel_by_power[1],
            a.fuel_by_power[2],
            a.fuel_by_power[3]
        );
    }
    for a in &runs {
        let b: Vec<String> = (0..5)
            .map(|i| format!("{:.0} g/{:.0}", a.fuel_by_speed[i], a.fuel_by_speed[i] / a.work_by_speed[i].max(1e-9)))
            .collect();
        println!("| {} | by v <5/5-10/10-20/20-30/>30 m/s (g / g/kWh): {} | idle/braking fuel {:.0} g | below 0.8 x line torque: {:.0} g, {:.0} g/kWh | parallel: {:.0} s, {:.0} g, {:.0} g/kWh |", a.name, b.join(" | "), a.fuel_idle, a.fuel_off_line, a.fuel_off_line / a.work_off_line.max(1e-9), a.parallel_s, a.fuel_parallel, a.fuel_parallel / a.work_parallel.max(1e-9));
    }
}

/// Pedal manoeuvre from rest: (ICE start speed, peak EM mechanical power, peak EM rpm, v at end).
fn kick(strategy: &Strategy, pedal: &dyn Fn(f64) -> f64, duration: f64) -> (Option<f64>, f64, f64, f64, Vec<f64>) {
    let data = VehicleData::default_data().unwrap();
    let plant = Plant::from_data(&data, DriverMode::OpenLoop, 1e-3, 25.0);
    let mut ps = plant.initial_state(0.6, 0.0, 0.0);
    let mut hs = strategy.initial_state(0.6);
    let mut out = Outputs::default();
    let (mut start, mut p_max, mut w_max) = (None, 0.0_f64, 0.0_f64);
    let mut acc = Vec::new();
    for k in 0..(duration / H).round() as usize {
        let t = k as f64 * H;
        let p = pedal(t);
        let hin = Inputs { pedal_acc: p, pedal_brake: 0.0, ..controller_inputs(&plant, &ps, 27.8) };
        let pin = hev_plant::PlantInputs { pedal_acc_in: p, ..plant_inputs(&out, 0.0, 0.0) };
        plant.communication_step(&mut ps, &pin, H);
        out = strategy.step(&mut hs, &hin, H);
        if start.is_none() && out.ice_state == IceState::Starting {
            start = Some(ps.v);
        }
        let w_em = plant.outputs(&ps, false).w_em;
        p_max = p_max.max(ps.last.t_em * w_em);
        w_max = w_max.max(w_em / RPM);
        if k % 100 == 0 {
            acc.push(ps.last.a_veh);
        }
    }
    (start, p_max, w_max, ps.v, acc)
}

/// Strategy 0 and strategy 1 with the three fixed styles.
fn layouts(data: &VehicleData) -> [(&'static str, Strategy); 4] {
    let s1 = |x: f64| Strategy::from_data(data).with_driveability(true).with_style(Some(x));
    [("s0", Strategy::from_data(data)), ("eco", s1(0.0)), ("normal", s1(0.5)), ("sporty", s1(1.0))]
}

fn pedal_kick_sweep() {
    let data = VehicleData::default_data().unwrap();
    let layouts = layouts(&data);
    let peaks: Vec<f64> =
        std::env::var("PEAKS").unwrap_or("0.5,0.55,0.6,1.0".into()).split(',').map(|x| x.parse().unwrap()).collect();
    for &pk in &peaks {
        let prof = move |t: f64| {
            let pts = [
                (0.0, 0.0),
                (1.5, 0.0),
                (2.0, pk),
                (4.5, pk),
                (5.0, 0.8 * pk),
                (5.8, 0.8 * pk),
                (6.0, 0.0),
                (15.0, 0.0),
            ];
            let i = pts.partition_point(|q| q.0 <= t).clamp(1, pts.len() - 1);
            let (a, b) = (pts[i - 1], pts[i]);
            (a.1 + (t - a.0) / (b.0 - a.0) * (b.1 - a.1)).clamp(0.0, 1.0)
        };
        for (n, s) in &layouts {
            let (st, p, w, v, _) = kick(s, &prof, 15.0);
            println!(
                "peak {pk}: {n:7} start {:?} P_EM max {:.1} kW, EM max {:.0} rpm, v end {:.2}",
                st.map(|v| (v * 100.0).round() / 100.0),
                p / 1e3,
                w,
                v
            );
        }
    }
}

fn load_80_acceleration() {
    let data = VehicleData::default_data().unwrap();
    let layouts = layouts(&data);
    let prof = |t: f64| {
        if t < 1.0 {
            0.0
        } else if t < 1.2 {
            (t - 1.0) / 0.2 * 0.8
        } else {
            0.8
        }
    };
    for (n, s) in &layouts {
        let (st, p, w, v, acc) = kick(s, &prof, 30.0);
        println!("80 %: {n:7} start {:?} P_EM max {:.1} kW, EM max {:.0} rpm, v end {:.2}", st, p / 1e3, w, v);
        let a: Vec<String> = acc.iter().step_by(5).map(|a| format!("{a:.2}")).collect();
        println!("   a every 0.5 s: {}", a.join(" "));
    }
}

/// A 1 s trace of one run (`CYCLE`, `LAYOUT` = s0/eco/normal/sporty, `SOC0`) for diagnosis.
fn trace() {
    let data = VehicleData::default_data().unwrap();
    let c = cycle(&format!("{}.csv", std::env::var("CYCLE").unwrap_or("us06".into())));
    let want = std::env::var("LAYOUT").unwrap_or("s0".into());
    let (_, strategy) = layouts(&data).into_iter().find(|(n, _)| *n == want).unwrap();
    let soc0: f64 = std::env::var("SOC0").map_or(0.9, |x| x.parse().unwrap());
    let plant = Plant::from_data(&data, DriverMode::FollowCycle, 1e-3, 25.0);
    let v0 = c.sample(0.0).speed;
    let mut ps = plant.initial_state(soc0, v0, v0);
    let mut hs = strategy.initial_state(soc0);
    let mut out = Outputs::default();
    for k in 0..(c.duration() / H).round() as usize {
        let t = k as f64 * H;
        closed_loop_step(&plant, &mut ps, &strategy, &mut hs, &mut out, &c, t);
        if k % 1000 == 0 && ps.last.fuel_rate > 0.0 {
            println!(
                "t {t:.0} v {:.1} soc {:.3} st {:?} mode {:?} p_dem {:.1} kW w {:.0} tgt {:.0} rpm T_ice {:.0} T_eg {:.0} p_bat {:.1} win {:.1} fuel {:.2} g/s",
                ps.v,
                ps.battery.soc,
                out.ice_state,
                out.mode,
                out.p_ice_dem / 1e3,
                ps.omega_ice / RPM,
                out.w_ice_target / RPM,
                ps.last.t_ice,
                out.eg_torque_dem,
                ps.last.p_bat / 1e3,
                out.window.charge / 1e3,
                ps.last.fuel_rate * 1e3
            );
        }
    }
}

fn main() {
    match std::env::args().nth(1).as_deref().unwrap_or("audit") {
        "audit" => where_the_fuel_goes_on_wltc_and_udds(),
        "kick" => pedal_kick_sweep(),
        "load80" => load_80_acceleration(),
        "trace" => trace(),
        other => {
            eprintln!("fuel_analysis: unknown analysis '{other}' (audit, kick, load80 or trace)");
            std::process::exit(2);
        }
    }
}
