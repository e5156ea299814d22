//! `summary.json` of a run, and the short table `hevsim run` prints.

use hev_comfort::metrics::{vector_sum, AxisFactors, Metrics};
use hev_comfort::WeightedMetrics;
use serde::Serialize;

use crate::cosim::Totals;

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
        let delta_battery = (t.soc_initial - t.soc_final) * fuel.battery_energy;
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
            distance_error_rel: if t.distance_cycle > 0.0 {
                (t.distance - t.distance_cycle) / t.distance_cycle
            } else {
                0.0
            },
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
        }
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
            ("speed error rms / max", format!("{:.3} / {:.3} m/s", self.speed_error_rms_mps, self.speed_error_max_mps)),
            ("fuel", format!("{:.3} l, {:.2} l/100 km", self.fuel_l, self.fuel_l_per_100km)),
            ("fuel, SOC-corrected", format!("{:.2} l/100 km", self.fuel_l_per_100km_soc_corrected)),
            ("SOC initial -> final", format!("{:.4} -> {:.4}", self.soc_initial, self.soc_final)),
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
                    _ => "not computed (communication step above 5 ms)".to_owned(),
                },
            ),
            (
                "wall time",
                format!("{:.2} s ({:.0}x real time)", self.wall_time_s, self.duration_s / self.wall_time_s.max(1e-9)),
            ),
        ];
        rows.iter().map(|(k, v)| format!("  {k:<24} {v}\n")).collect()
    }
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
    }
}
