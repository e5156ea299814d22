//! `summary.json` of a run, and the short table `hevsim run` prints.

use hev_comfort::metrics::{vector_sum, AxisFactors, Metrics};
use hev_comfort::WeightedMetrics;
use serde::Serialize;

use crate::cosim::{Totals, DISTANCE_TOLERANCE, SPEED_TOLERANCE, TIME_TOLERANCE};

/// Efficiency from fuel to battery energy used to convert a change of SOC into fuel:
/// best ICE efficiency ≈ 0.38 (220 g/kWh at H_u = 42.7 MJ/kg) × generator and battery
/// charging ≈ 0.92. A run that ends with less charge than it started with is charged the
/// fuel that would have put the missing energy back through the ICE and generator; one that
/// ends with more is credited likewise.
pub const SOC_CORRECTION_EFFICIENCY: f64 = 0.35;

/// The numbers a study compares across runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub cycle: String,
    pub strategy: i32,
    pub style: String,
    pub duration_s: f64,
    pub distance_m: f64,
    pub distance_cycle_m: f64,
    pub distance_error_rel: f64,
    pub speed_error_rms_mps: f64,
    pub speed_error_max_mps: f64,
    pub fuel_kg: f64,
    pub fuel_l: f64,
    pub fuel_l_per_100km: f64,
    pub soc_initial: f64,
    pub soc_final: f64,
    pub fuel_l_per_100km_soc_corrected: f64,
    pub soc_correction_rule: String,
    pub ice_starts: u32,
    pub ice_on_time_s: f64,
    pub energy_bat_out_j: f64,
    pub energy_bat_in_j: f64,
    pub p_bat_max_w: f64,
    pub p_bat_min_w: f64,
    pub i_bat_max_a: f64,
    pub i_bat_min_a: f64,
    pub soc_min: f64,
    pub soc_max: f64,
    pub ice_restarts_within_2s: u32,
    /// Seat comfort (ISO 2631-1): x weighted Wd, z weighted Wk, and their vector sum; `None`
    /// when the communication step is too coarse for the filters (below 200 Hz).
    pub seat_x_wd: Option<SeatMetrics>,
    pub seat_z_wk: Option<SeatMetrics>,
    pub seat_vector_sum_a_wt: Option<f64>,
    pub communication_step_s: f64,
    pub steps: u64,
    pub wall_time_s: f64,
    pub wall_time_plant_s: f64,
    pub wall_time_hcu_s: f64,
    pub wall_time_exchange_s: f64,
    /// E_bat,nominal the SOC correction used [J]: what the plant ran with (its
    /// `bat_energy_nominal`: the data file and `bat_capacity`), else the data file's.
    pub battery_energy_nominal_j: f64,
    /// Fuel energy m_fuel · H_u per 100 km [kWh/100 km], uncorrected and SOC-corrected.
    pub fuel_kwh_per_100km: f64,
    pub fuel_kwh_per_100km_soc_corrected: f64,
    /// Net battery energy at the terminals (out − in) per 100 km [kWh/100 km].
    pub battery_energy_net_kwh_per_100km: f64,
    /// Whether the vehicle followed the cycle within [`Summary::cycle_band`]; `None` without a
    /// cycle to follow (open-loop manoeuvre).
    pub cycle_followed: Option<bool>,
    /// The band `cycle_followed` checks.
    pub cycle_band: String,
    /// Time of the largest speed error `speed_error_max_mps` [s].
    pub speed_error_max_time_s: f64,
    /// The largest amount by which the speed error left the band [m/s] (≤ 0: never), its
    /// time [s] and the time spent outside the band [s].
    pub speed_band_excess_max_mps: f64,
    pub speed_band_excess_time_s: f64,
    pub time_outside_speed_band_s: f64,
    /// With the predictive charging strategy: the plan and how far the run strayed from it.
    pub pcs_plan: Option<PlanReport>,
    /// Every distinct warning the FMUs logged or the master gave, prefixed with its origin.
    pub warnings: Vec<String>,
}

/// The PCS plan a run followed (strategy 2).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanReport {
    /// The planned SOC at the end of the run (`pcs_soc_plan`; the plan's final SOC when the
    /// run drove the whole cycle).
    pub soc_planned_at_end: f64,
    /// The plan's final SOC, and its fuel by the quasistatic model [kg] and per 100 km of the
    /// cycle [l/100 km] (uncorrected), when known.
    pub final_soc_planned: Option<f64>,
    pub fuel_planned_kg: Option<f64>,
    pub fuel_planned_l_per_100km: Option<f64>,
    /// The largest |soc − pcs_soc_plan| and its time [s].
    pub soc_deviation_max: f64,
    pub soc_deviation_max_time_s: f64,
}

/// The comfort metrics of one weighted seat axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[allow(non_snake_case)]
pub struct SeatMetrics {
    pub a_wT: f64,
    pub a_wS_max: f64,
    pub a_wF_max: f64,
    pub mtvv: f64,
    pub vdv: f64,
    pub crest_factor: f64,
}

impl From<Metrics> for SeatMetrics {
    fn from(m: Metrics) -> Self {
        SeatMetrics {
            a_wT: m.a_wt,
            a_wS_max: m.a_ws_max,
            a_wF_max: m.a_wf_max,
            mtvv: m.mtvv,
            vdv: m.vdv,
            crest_factor: m.crest_factor,
        }
    }
}

/// Metrics of a seat acceleration the co-simulation weighted and accumulated (`None`:
/// no samples, or a rate too low for the filter).
fn seat(stream: Option<&WeightedMetrics>) -> Option<SeatMetrics> {
    stream.and_then(WeightedMetrics::metrics).map(SeatMetrics::from)
}

/// Fuel and battery data the summary needs (from the vehicle data file).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuelData {
    /// Nominal battery energy [J].
    pub battery_energy: f64,
    pub lower_heating_value: f64,
    /// [kg/m³]
    pub density: f64,
}

impl Summary {
    /// Builds the summary from the run's totals.
    #[allow(clippy::too_many_arguments)]
    pub fn new(cycle: &str, strategy: i32, style: &str, step: f64, t: &Totals, fuel: FuelData, wall: f64) -> Self {
        let litres = |kg: f64| kg / fuel.density * 1000.0;
        let per_100km = |l: f64| if t.distance > 0.0 { l / (t.distance / 1e5) } else { 0.0 };
        let battery_energy = t.bat_energy_nominal.unwrap_or(fuel.battery_energy);
        let delta_battery = (t.soc_initial - t.soc_final) * battery_energy;
        let kwh_per_100km = |j: f64| per_100km(j / 3.6e6);
        let distance_error_rel =
            if t.distance_cycle > 0.0 { (t.distance - t.distance_cycle) / t.distance_cycle } else { 0.0 };
        let fuel_corrected = t.fuel_mass + delta_battery / (SOC_CORRECTION_EFFICIENCY * fuel.lower_heating_value);
        let seat_x = seat(t.seat_x.as_ref());
        let seat_z = seat(t.seat_z.as_ref());
        let seat_sum = match (seat_x, seat_z) {
            (Some(x), Some(z)) => Some(vector_sum(x.a_wT, 0.0, z.a_wT, AxisFactors::COMFORT_SEAT)),
            _ => None,
        };
        Summary {
            cycle: cycle.to_owned(),
            strategy,
            style: style.to_owned(),
            duration_s: t.duration,
            distance_m: t.distance,
            distance_cycle_m: t.distance_cycle,
            distance_error_rel,
            speed_error_rms_mps: if t.duration > 0.0 { (t.speed_error_sq_integral / t.duration).sqrt() } else { 0.0 },
            speed_error_max_mps: t.speed_error_max,
            fuel_kg: t.fuel_mass,
            fuel_l: litres(t.fuel_mass),
            fuel_l_per_100km: per_100km(litres(t.fuel_mass)),
            soc_initial: t.soc_initial,
            soc_final: t.soc_final,
            fuel_l_per_100km_soc_corrected: per_100km(litres(fuel_corrected)),
            soc_correction_rule: format!(
                "fuel + (soc_initial - soc_final) x E_bat,nominal / ({SOC_CORRECTION_EFFICIENCY} x H_u): \
                 battery energy valued at the fuel that would put it back through ICE and generator"
            ),
            ice_starts: t.ice_starts,
            ice_on_time_s: t.ice_on_time,
            energy_bat_out_j: t.energy_bat_out,
            energy_bat_in_j: t.energy_bat_in,
            p_bat_max_w: t.p_bat_max,
            p_bat_min_w: t.p_bat_min,
            i_bat_max_a: t.i_bat_max,
            i_bat_min_a: t.i_bat_min,
            soc_min: t.soc_min,
            soc_max: t.soc_max,
            ice_restarts_within_2s: t.ice_quick_restarts,
            seat_x_wd: seat_x,
            seat_z_wk: seat_z,
            seat_vector_sum_a_wt: seat_sum,
            communication_step_s: step,
            steps: t.steps,
            wall_time_s: wall,
            wall_time_plant_s: t.time_plant,
            wall_time_hcu_s: t.time_hcu,
            wall_time_exchange_s: t.time_exchange,
            battery_energy_nominal_j: battery_energy,
            fuel_kwh_per_100km: kwh_per_100km(t.fuel_mass * fuel.lower_heating_value),
            fuel_kwh_per_100km_soc_corrected: kwh_per_100km(fuel_corrected * fuel.lower_heating_value),
            battery_energy_net_kwh_per_100km: kwh_per_100km(t.energy_bat_out - t.energy_bat_in),
            cycle_followed: (!t.open_loop)
                .then(|| t.speed_band_excess_max <= 0.0 && distance_error_rel.abs() <= DISTANCE_TOLERANCE),
            cycle_band: format!(
                "|v_veh - v_cycle| <= {:.3} m/s (2 km/h) + {TIME_TOLERANCE} s x |dv_cycle/dt| at every step \
                 (the speed-trace tolerance of UN GTR No. 15 Annex 6, +/-2 km/h and +/-1 s), and \
                 |distance error| <= {} %",
                SPEED_TOLERANCE,
                100.0 * DISTANCE_TOLERANCE
            ),
            speed_error_max_time_s: t.speed_error_max_time,
            speed_band_excess_max_mps: t.speed_band_excess_max,
            speed_band_excess_time_s: t.speed_band_excess_time,
            time_outside_speed_band_s: t.time_outside_speed_band,
            pcs_plan: t.pcs_plan.map(|p| PlanReport {
                soc_planned_at_end: p.soc_planned_at_end,
                final_soc_planned: None,
                fuel_planned_kg: None,
                fuel_planned_l_per_100km: None,
                soc_deviation_max: p.deviation_max,
                soc_deviation_max_time_s: p.deviation_max_time,
            }),
            warnings: t.warnings.clone(),
        }
    }

    /// The warning `hevsim run` prints (and lists in `warnings`) when the vehicle did not
    /// follow the cycle; `None` when it did or there is no cycle.
    pub fn cycle_warning(&self) -> Option<String> {
        (self.cycle_followed == Some(false)).then(|| {
            format!(
                "hevsim: the vehicle did not follow the cycle: largest speed error {:.2} m/s at t = {:.1} s \
                 ({:.1} s outside the band), distance {:+.2} % (band: speed within 2 km/h and 1 s, distance within \
                 {} %); is the speed column in m/s?",
                self.speed_error_max_mps,
                self.speed_error_max_time_s,
                self.time_outside_speed_band_s,
                100.0 * self.distance_error_rel,
                100.0 * DISTANCE_TOLERANCE
            )
        })
    }

    /// The table printed at the end of a run.
    pub fn table(&self) -> String {
        let rows = [
            ("cycle", self.cycle.clone()),
            ("strategy / style", format!("{} / {}", self.strategy, self.style)),
            ("duration", format!("{:.1} s", self.duration_s)),
            (
                "distance (cycle)",
                format!(
                    "{:.3} km ({:.3} km, {:+.2} %)",
                    self.distance_m / 1e3,
                    self.distance_cycle_m / 1e3,
                    100.0 * self.distance_error_rel
                ),
            ),
            (
                "speed error rms / max",
                format!(
                    "{:.3} / {:.3} m/s (at {:.1} s)",
                    self.speed_error_rms_mps, self.speed_error_max_mps, self.speed_error_max_time_s
                ),
            ),
            (
                "cycle followed",
                match self.cycle_followed {
                    Some(true) => "yes (speed within 2 km/h and 1 s, distance within 1 %)".to_owned(),
                    Some(false) => format!("NO: {:.1} s outside the speed band", self.time_outside_speed_band_s),
                    None => "no cycle (open loop)".to_owned(),
                },
            ),
            (
                "fuel",
                format!(
                    "{:.3} l, {:.2} l/100 km, {:.1} kWh/100 km",
                    self.fuel_l, self.fuel_l_per_100km, self.fuel_kwh_per_100km
                ),
            ),
            (
                "fuel, SOC-corrected",
                format!(
                    "{:.2} l/100 km, {:.1} kWh/100 km (E_bat {:.2} kWh)",
                    self.fuel_l_per_100km_soc_corrected,
                    self.fuel_kwh_per_100km_soc_corrected,
                    self.battery_energy_nominal_j / 3.6e6
                ),
            ),
            ("SOC initial -> final", format!("{:.4} -> {:.4}", self.soc_initial, self.soc_final)),
            ("battery net energy", format!("{:.2} kWh/100 km (out - in)", self.battery_energy_net_kwh_per_100km)),
            ("ICE starts / on time", format!("{} / {:.0} s", self.ice_starts, self.ice_on_time_s)),
            ("battery out / in", format!("{:.2} / {:.2} MJ", self.energy_bat_out_j / 1e6, self.energy_bat_in_j / 1e6)),
            (
                "battery P / I range",
                format!(
                    "{:.1} .. {:.1} kW, {:.0} .. {:.0} A",
                    self.p_bat_min_w / 1e3,
                    self.p_bat_max_w / 1e3,
                    self.i_bat_min_a,
                    self.i_bat_max_a
                ),
            ),
            (
                "seat a_wT x (Wd) / z (Wk)",
                match (self.seat_x_wd, self.seat_z_wk) {
                    (Some(x), Some(z)) => format!("{:.4} / {:.4} m/s²", x.a_wT, z.a_wT),
                    _ => "not computed (communication step of 5 ms or more; see the warnings)".to_owned(),
                },
            ),
            (
                "wall time",
                format!("{:.2} s ({:.0}x real time)", self.wall_time_s, self.duration_s / self.wall_time_s.max(1e-9)),
            ),
        ];
        let mut rows: Vec<(&str, String)> = rows.into();
        if let Some(p) = &self.pcs_plan {
            let fuel = match (p.fuel_planned_kg, p.fuel_planned_l_per_100km, p.final_soc_planned) {
                (Some(kg), Some(l), Some(x)) => format!("fuel {kg:.3} kg ({l:.2} l/100 km) to SOC {x:.4}; "),
                _ => String::new(),
            };
            rows.insert(
                8,
                (
                    "PCS plan",
                    format!(
                        "{fuel}at the end SOC {:.4} planned; largest |SOC - plan| {:.4} at {:.1} s",
                        p.soc_planned_at_end, p.soc_deviation_max, p.soc_deviation_max_time_s
                    ),
                ),
            );
        }
        rows.extend(self.warnings.iter().map(|w| ("warning", w.clone())));
        rows.iter().map(|(k, v)| format!("  {k:<24} {v}\n")).collect()
    }
}

/// What `hevsim pcs` reports besides the plan's own `summary_json` fields (merged into its
/// `summary.json`), and the table it prints.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PcsReport {
    pub cycle: String,
    /// Cycle distance [m].
    pub distance_m: f64,
    pub soc_init: f64,
    pub soc_final_target: f64,
    /// The plan's final SOC by the quasistatic model.
    pub soc_final_planned: f64,
    pub fuel_kg: f64,
    pub fuel_l_per_100km: f64,
    pub ice_starts: usize,
    pub grid: usize,
    pub solve_time_s: f64,
    /// The DP's objective at the start, `cost_estimate_kg`.
    pub cost_estimate_kg: f64,
    pub cost_estimate_meaning: String,
    /// The verdict's warnings, as a run's `summary.json` has them: the final SOC misses the
    /// target window (empty: it does not).
    pub warnings: Vec<String>,
}

impl PcsReport {
    /// The report of `plan` over a cycle of `distance` [m]; `density` [kg/m³].
    pub fn new(
        cycle: &str,
        distance: f64,
        soc_init: f64,
        soc_final_target: f64,
        plan: &hev_pcs::PcsPlan,
        density: f64,
        warning: Option<String>,
    ) -> Self {
        let litres = plan.fuel / density * 1000.0;
        PcsReport {
            cycle: cycle.to_owned(),
            distance_m: distance,
            soc_init,
            soc_final_target,
            soc_final_planned: plan.final_soc,
            fuel_kg: plan.fuel,
            fuel_l_per_100km: if distance > 0.0 { litres / (distance / 1e5) } else { 0.0 },
            ice_starts: plan.starts,
            grid: plan.grid,
            solve_time_s: plan.solve_time.as_secs_f64(),
            cost_estimate_kg: plan.cost_estimate,
            cost_estimate_meaning: "the DP's cost-to-go J_0 at the initial SOC (3.84)-(3.85), interpolated on the \
                                    SOC grid: planned fuel + start penalties + final-SOC penalty, in kg"
                .to_owned(),
            warnings: warning.into_iter().collect(),
        }
    }

    /// The `summary.json` of `hevsim pcs` and of Python's `hevsim.pcs`: the plan's own
    /// `summary_json` fields with this report's merged in (one writer for both surfaces).
    pub fn summary_json(&self, plan: &hev_pcs::PcsPlan, density: f64) -> Result<String, String> {
        let mut json: serde_json::Value =
            serde_json::from_str(&plan.summary_json(density)).map_err(|e| format!("plan summary: {e}"))?;
        let extra = serde_json::to_value(self).map_err(|e| format!("PCS report: {e}"))?;
        if let (serde_json::Value::Object(map), serde_json::Value::Object(extra)) = (&mut json, extra) {
            map.extend(extra);
        }
        serde_json::to_string_pretty(&json).map(|t| t + "\n").map_err(|e| e.to_string())
    }

    /// The table `hevsim pcs` prints.
    pub fn table(&self) -> String {
        let rows = [
            ("cycle", format!("{} ({:.3} km)", self.cycle, self.distance_m / 1e3)),
            (
                "SOC start / target / end",
                format!("{:.4} / {:.4} / {:.4}", self.soc_init, self.soc_final_target, self.soc_final_planned),
            ),
            (
                "planned fuel",
                format!(
                    "{:.4} kg, {:.2} l/100 km (uncorrected: the plan ends at SOC {:.4})",
                    self.fuel_kg, self.fuel_l_per_100km, self.soc_final_planned
                ),
            ),
            ("ICE starts", self.ice_starts.to_string()),
            (
                "DP objective J_0",
                format!("{:.4} kg (fuel + start penalties + final-SOC penalty)", self.cost_estimate_kg),
            ),
            ("SOC grid / solve time", format!("{} points / {:.2} s", self.grid, self.solve_time_s)),
        ];
        let mut text: String = rows.iter().map(|(k, v)| format!("  {k:<24} {v}\n")).collect();
        for w in &self.warnings {
            text.push_str(&format!("  {:<24} {w}\n", "warning"));
        }
        text
    }
}

/// The PCS plan of `cycle` (read from `cycle_file`) with `data` and `options`, its
/// feasibility verdict and its report: what `hevsim pcs` and Python's `hevsim.pcs` run.
pub fn plan_pcs(
    data: &hev_data::VehicleData,
    cycle: &hev_cycle::Cycle,
    cycle_file: &std::path::Path,
    options: &hev_pcs::PlanOptions,
) -> Result<(hev_pcs::PcsPlan, PcsReport), String> {
    let (plan, warning) = hev_pcs::plan_cycle_verdict(data, cycle, options, None, &hev_pcs::HEVSIM_PCS_OPTIONS)
        .map_err(|e| format!("{}: {e}", cycle_file.display()))?;
    let target = options.soc_final.unwrap_or(data.pcs.soc_final.value);
    let report = PcsReport::new(
        cycle.name(),
        cycle.distance(),
        options.soc_init,
        target,
        &plan,
        data.fuel.density.value,
        warning,
    );
    Ok((plan, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn soc_correction_charges_a_battery_deficit_as_fuel() {
        let t = Totals {
            duration: 100.0,
            distance: 1e4,
            distance_cycle: 1e4,
            fuel_mass: 0.5,
            soc_initial: 0.6,
            soc_final: 0.5,
            ..Totals::default()
        };
        let fuel = FuelData { battery_energy: 24e6, lower_heating_value: 42.7e6, density: 745.0 };
        let s = Summary::new("x", 0, "auto", 1e-3, &t, fuel, 1.0);
        // 0.5 kg = 0.6711 l over 10 km = 6.711 l/100 km.
        assert!((s.fuel_l_per_100km - 0.5 / 745.0 * 1000.0 * 10.0).abs() < 1e-12);
        // Deficit 0.1 x 24 MJ = 2.4 MJ -> 2.4e6 / (0.35 x 42.7e6) = 0.1606 kg more.
        let corrected = (0.5 + 2.4e6 / (0.35 * 42.7e6)) / 745.0 * 1000.0 * 10.0;
        assert!((s.fuel_l_per_100km_soc_corrected - corrected).abs() < 1e-12);
        assert!(s.table().contains("SOC initial -> final"));
        assert_eq!(s.battery_energy_nominal_j, 24e6);
        // Fuel energy: 0.5 kg x 42.7 MJ/kg = 5.931 kWh over 10 km = 59.31 kWh/100 km.
        assert!((s.fuel_kwh_per_100km - 0.5 * 42.7e6 / 3.6e6 * 10.0).abs() < 1e-9);
        // The plant's own battery energy, when it reports one, wins over the data file's: a
        // 1.5 times larger battery scales the deficit's fuel by 1.5.
        let bigger = Totals { bat_energy_nominal: Some(36e6), ..t.clone() };
        let b = Summary::new("x", 0, "auto", 1e-3, &bigger, fuel, 1.0);
        let corrected = (0.5 + 3.6e6 / (0.35 * 42.7e6)) / 745.0 * 1000.0 * 10.0;
        assert!((b.fuel_l_per_100km_soc_corrected - corrected).abs() < 1e-12);
        assert_eq!(b.battery_energy_nominal_j, 36e6);
    }

    #[test]
    fn cycle_followed_within_the_band_only() {
        let t = Totals { duration: 100.0, distance: 1e4, distance_cycle: 1e4, ..Totals::default() };
        let fuel = FuelData { battery_energy: 24e6, lower_heating_value: 42.7e6, density: 745.0 };
        let s = Summary::new("x", 0, "auto", 1e-3, &t, fuel, 1.0);
        assert_eq!((s.cycle_followed, s.cycle_warning()), (Some(true), None));
        // 1.5 % short of the cycle's distance: outside the 1 % band.
        let short = Totals { distance: 0.985e4, ..t.clone() };
        let s = Summary::new("x", 0, "auto", 1e-3, &short, fuel, 1.0);
        assert_eq!(s.cycle_followed, Some(false));
        assert!(s.cycle_warning().is_some_and(|w| w.contains("-1.50 %")));
        // Speed once 0.1 m/s outside the band.
        let fast = Totals { speed_band_excess_max: 0.1, speed_error_max: 0.9, speed_error_max_time: 12.5, ..t.clone() };
        let s = Summary::new("x", 0, "auto", 1e-3, &fast, fuel, 1.0);
        assert_eq!(s.cycle_followed, Some(false));
        assert!(s.cycle_warning().is_some_and(|w| w.contains("0.90 m/s at t = 12.5 s")));
        // No cycle (a manoeuvre): not applicable.
        // A cycle cut inside its first standstill is still a cycle (it said "open loop").
        let standing = Totals { distance_cycle: 0.0, distance: 0.0, ..t.clone() };
        assert_eq!(Summary::new("x", 0, "auto", 1e-3, &standing, fuel, 1.0).cycle_followed, Some(true));
        let open = Totals { distance_cycle: 0.0, open_loop: true, ..t };
        assert_eq!(Summary::new("x", 0, "auto", 1e-3, &open, fuel, 1.0).cycle_followed, None);
        // The band at the cycle's slope: 2 km/h + 1 s x |a|.
        assert!((crate::cosim::speed_tolerance(-1.5) - (2.0 / 3.6 + 1.5)).abs() < 1e-15);
    }
}
