//! Closed-loop runs of a whole cycle in-process (`hev_plant::Plant` with its driver following
//! the cycle, the strategy at a 1 ms step in a Jacobi exchange): fuel, SOC-corrected fuel,
//! engine-speed tracking and its correlation with v, battery extremes, ICE starts. Used by
//! the driveability tests (which assert on them) and the survey example (which prints them).

use hev_controller::{IceState, Mode, Outputs, Strategy};
use hev_cycle::Cycle;
use hev_data::VehicleData;
use hev_plant::{DriverMode, Plant, PlantState};

use super::{closed_loop_step, BatteryExtremes, H, RPM};

/// Which controller: strategy 0, or strategy 1 with a fixed style or the classifier.
#[derive(Clone, Copy, Debug)]
pub enum Controller {
    Initial,
    Fixed(f64),
    Classified,
}

#[derive(Debug, Default, Clone)]
pub struct Run {
    pub name: String,
    pub fuel_kg: f64,
    /// SOC-corrected fuel [l/100 km].
    pub fuel_corrected_l_100km: f64,
    pub fuel_l_100km: f64,
    pub soc0: f64,
    pub soc_end: f64,
    pub distance_km: f64,
    /// RMS of ω_ICE − f(v, style) in series mode outside start transients [rpm].
    pub rms_rpm: f64,
    pub rms_samples: usize,
    /// Pearson correlation of ω_ICE with v while the ICE runs fuelled in series.
    pub correlation: f64,
    /// Mean style after the first 60 s.
    pub style_mean: f64,
    pub battery: BatteryExtremes,
    pub speed_error_max_kmh: f64,
    pub ice_starts: u32,
    pub series_s: f64,
    /// Time the ICE burns fuel [s].
    pub ice_on_s: f64,
}

pub fn simulate(c: &Cycle, layout: Controller, soc0: f64) -> Run {
    let data = VehicleData::default_data().unwrap();
    let plant = Plant::from_data(&data, DriverMode::FollowCycle, 1e-3, 25.0);
    let strategy = match layout {
        Controller::Initial => Strategy::from_data(&data),
        Controller::Fixed(s) => Strategy::from_data(&data).with_driveability(true).with_style(Some(s)),
        Controller::Classified => Strategy::from_data(&data).with_driveability(true),
    };
    let v0 = c.sample(0.0).speed;
    let mut ps: PlantState = plant.initial_state(soc0, v0, v0);
    let mut hs = strategy.initial_state(soc0);
    let mut out = Outputs::default();
    let n = (c.duration() / H).round() as usize;
    let mut r = Run { soc0, battery: BatteryExtremes::new(soc0), ..Run::default() };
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
        r.battery.observe(&ps);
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

pub fn print(runs: &[Run]) {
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
            r.battery.p_bat_max / 1e3,
            r.battery.p_bat_min / 1e3,
            r.battery.i_bat_max,
            r.battery.i_bat_min,
            r.speed_error_max_kmh,
            r.ice_starts,
            r.ice_on_s
        );
    }
}

pub fn run_all(jobs: Vec<(String, Cycle, Controller)>, soc0: f64) -> Vec<Run> {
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
