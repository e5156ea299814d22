//! `[battery]`: high-voltage battery, its equivalent circuit, thermal model and BMS limits
//! (thesis §3.1.4, (3.15)–(3.18), Table 3.1).
//!
//! The pack is one string of `cells_series` identical cells. The circuit data are per cell
//! (as a cell data sheet gives them) and scale to the pack: U_oc and resistances × cells,
//! capacitance ÷ cells; the capacity of the string is the cell capacity. The thermal data
//! (`heat_capacity`, `thermal_resistance`) are for the whole pack.
//!
//! ```toml
//! [battery.ocv]            # also r_ohmic, r_charge_transfer, r_diffusion (z_unit "Ohm")
//! x_unit = "1"             # SOC
//! y_unit = "degC"          # cell temperature
//! z_unit = "V"             # z[i][j] at SOC x[i], temperature y[j]
//! ```

use serde::Deserialize;

use crate::tables::{Grid2, Map2};
use crate::{DataError, Quantity};

/// High-voltage battery: cell equivalent circuit, pack thermal model and BMS limits.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Battery {
    /// Cells in series [1].
    pub cells_series: Quantity,
    /// Nominal cell voltage (rating; the energy rating is cells × this × capacity) [V].
    pub cell_voltage_nominal: Quantity,
    /// Cell (= pack, one string) capacity Q_nom of (3.18) [A.h].
    pub capacity: Quantity,
    /// Cell capacitance C of the RC element (3.16) [F].
    pub capacitance: Quantity,
    /// Pack heat capacity (cells + modules) [J/K].
    pub heat_capacity: Quantity,
    /// Pack thermal resistance to the ambient (cooling air) [K/W].
    pub thermal_resistance: Quantity,
    /// Maximum charging power P_lim,chg (negative) [W].
    pub power_charge_max: Quantity,
    /// Maximum discharging power P_lim,dchg [W].
    pub power_discharge_max: Quantity,
    /// Maximum charging current I_lim,chg (negative) [A].
    pub current_charge_max: Quantity,
    /// Maximum discharging current I_lim,dchg [A].
    pub current_discharge_max: Quantity,
    /// Lower SOC limit SOC_min [1].
    pub soc_min: Quantity,
    /// Upper SOC limit SOC_max [1].
    pub soc_max: Quantity,
    /// Cell open-circuit voltage U_oc(SOC, ϑ) [V over 1 × degC].
    pub ocv: Map2,
    /// Cell ohmic resistance R_o(SOC, ϑ) of (3.15) [Ohm over 1 × degC].
    pub r_ohmic: Map2,
    /// Cell charge-transfer resistance R_ct(SOC, ϑ) of (3.15) [Ohm over 1 × degC].
    pub r_charge_transfer: Map2,
    /// Cell diffusion resistance R_d(SOC, ϑ) of (3.15) [Ohm over 1 × degC].
    pub r_diffusion: Map2,
}

/// Checks a map over SOC × temperature: units, values in `[min, max]`, SOC axis within
/// [0, 1], temperature axis within [-60, 100] degC.
fn check_soc_temp_map(map: &Map2, key: &str, z_unit: &str, min: f64, max: f64) -> Result<(), DataError> {
    map.check(key, "1", "degC", z_unit, min, max)?;
    let (first, last) = (map.x[0], map.x[map.x.len() - 1]);
    if first < 0.0 || last > 1.0 {
        return Err(DataError(format!("{key}: SOC axis x must lie within [0, 1] (has {first} .. {last})")));
    }
    let (first, last) = (map.y[0], map.y[map.y.len() - 1]);
    if first < -60.0 || last > 100.0 {
        return Err(DataError(format!(
            "{key}: temperature axis y must lie within [-60, 100] degC (has {first} .. {last})"
        )));
    }
    Ok(())
}

impl Battery {
    /// Checks units, plausible ranges and sources; `section` is the TOML table name.
    pub fn check(&self, section: &str) -> Result<(), DataError> {
        self.cells_series.check_whole(&format!("{section}.cells_series"), "1", 1.0, 300.0, "a whole number")?;
        self.cell_voltage_nominal.check(&format!("{section}.cell_voltage_nominal"), "V", 1.0, 5.0)?;
        self.capacity.check(&format!("{section}.capacity"), "A.h", 1.0, 500.0)?;
        self.capacitance.check(&format!("{section}.capacitance"), "F", 1.0, 1e7)?;
        self.heat_capacity.check(&format!("{section}.heat_capacity"), "J/K", 100.0, 1e7)?;
        self.thermal_resistance.check(&format!("{section}.thermal_resistance"), "K/W", 1e-4, 100.0)?;
        self.power_charge_max.check(&format!("{section}.power_charge_max"), "W", -500e3, -1e3)?;
        self.power_discharge_max.check(&format!("{section}.power_discharge_max"), "W", 1e3, 500e3)?;
        self.current_charge_max.check(&format!("{section}.current_charge_max"), "A", -2000.0, -1.0)?;
        self.current_discharge_max.check(&format!("{section}.current_discharge_max"), "A", 1.0, 2000.0)?;
        self.soc_min.check(&format!("{section}.soc_min"), "1", 0.0, 1.0)?;
        self.soc_max.check(&format!("{section}.soc_max"), "1", 0.0, 1.0)?;
        if self.soc_min.value >= self.soc_max.value {
            return Err(DataError(format!(
                "{section}.soc_min {} must be below {section}.soc_max {}",
                self.soc_min.value, self.soc_max.value
            )));
        }
        let key = format!("{section}.ocv");
        check_soc_temp_map(&self.ocv, &key, "V", 1.0, 5.0)?;
        // U_oc must rise with SOC at every temperature: the SOC-voltage relation is then
        // one-to-one and the open-circuit voltage never drops while charging.
        for j in 0..self.ocv.y.len() {
            for i in 1..self.ocv.x.len() {
                if self.ocv.z[i][j] <= self.ocv.z[i - 1][j] {
                    return Err(DataError(format!(
                        "{key}: must rise strictly with SOC (z[{}][{j}] = {} V, z[{i}][{j}] = {} V at {} degC)",
                        i - 1,
                        self.ocv.z[i - 1][j],
                        self.ocv.z[i][j],
                        self.ocv.y[j]
                    )));
                }
            }
        }
        check_soc_temp_map(&self.r_ohmic, &format!("{section}.r_ohmic"), "Ohm", 1e-6, 1.0)?;
        check_soc_temp_map(&self.r_charge_transfer, &format!("{section}.r_charge_transfer"), "Ohm", 1e-6, 1.0)?;
        check_soc_temp_map(&self.r_diffusion, &format!("{section}.r_diffusion"), "Ohm", 1e-6, 1.0)?;
        Ok(())
    }

    /// Pack open-circuit voltage U_oc(SOC, ϑ) of (3.17) [V] ([`pack_voltage`] of the cell
    /// map).
    pub fn open_circuit_voltage(&self, soc: f64, temp: f64) -> f64 {
        pack_voltage(self.cells_series.value, self.ocv.eval(soc, temp))
    }

    /// Pack internal resistance R_i = R_d + R_ct + R_o (3.15) [Ohm]: the steady-state
    /// (DC) resistance between U_oc and the terminals ([`pack_resistance`] of the cell maps).
    pub fn internal_resistance(&self, soc: f64, temp: f64) -> f64 {
        pack_resistance(
            self.cells_series.value,
            self.r_diffusion.eval(soc, temp),
            self.r_charge_transfer.eval(soc, temp),
            self.r_ohmic.eval(soc, temp),
        )
    }

    /// Steady-state terminal power [W] at `current` [A, > 0 discharging]:
    /// (U_oc − R_i·I)·I.
    pub fn steady_state_power(&self, soc: f64, temp: f64, current: f64) -> f64 {
        (self.open_circuit_voltage(soc, temp) - self.internal_resistance(soc, temp) * current) * current
    }

    /// Energy the pack delivers from SOC 1 to 0 at open-circuit voltage and `temp` [J]:
    /// Q·∫U_oc dSOC (trapezoidal over the SOC axis of the OCV map).
    pub fn energy_at_ocv(&self, temp: f64) -> f64 {
        let x = &self.ocv.x;
        let mut integral = 0.0;
        for i in 1..x.len() {
            let (a, b) = (self.open_circuit_voltage(x[i - 1], temp), self.open_circuit_voltage(x[i], temp));
            integral += 0.5 * (a + b) * (x[i] - x[i - 1]);
        }
        integral * self.capacity.value * 3600.0
    }
}

/// The pack's open-circuit voltage U_oc of (3.17) from the cell's: `cells` in series × the
/// cell's [V]. The one formula of [`Battery::open_circuit_voltage`] and
/// [`PackMaps::open_circuit_voltage`].
#[inline]
pub fn pack_voltage(cells: f64, cell_ocv: f64) -> f64 {
    cells * cell_ocv
}

/// The pack's internal resistance R_i = R_d + R_ct + R_o of (3.15) from the cell's three
/// resistances: `cells` in series × their sum, summed in this order [Ohm]. The one formula
/// of [`Battery::internal_resistance`] and [`PackMaps::internal_resistance`].
#[inline]
pub fn pack_resistance(cells: f64, r_diffusion: f64, r_charge_transfer: f64, r_ohmic: f64) -> f64 {
    cells * (r_diffusion + r_charge_transfer + r_ohmic)
}

/// The pack's circuit at one operating point, as the plant's one-RC model splits it
/// (thesis (3.15)–(3.17) with the ohmic part in series; `hev_plant`'s battery module).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PackCircuit {
    /// Open-circuit voltage U_oc [V] ([`pack_voltage`]).
    pub u_oc: f64,
    /// Series (ohmic) resistance R_o = cells × R_o,cell [Ohm].
    pub r_o: f64,
    /// RC-element resistance R_rc = cells × (R_d + R_ct) [Ohm].
    pub r_rc: f64,
}

/// The battery's four circuit maps prepared for look-ups in a time step
/// ([`Grid2`], cell values) and the number of cells in series: U_oc and R_i of the pack,
/// [`Battery::open_circuit_voltage`] and [`Battery::internal_resistance`] bit for bit. The
/// plant's battery and the controller's battery window both read them here.
#[derive(Clone, Debug, PartialEq)]
pub struct PackMaps {
    cells: f64,
    ocv: Grid2,
    r_ohmic: Grid2,
    r_charge_transfer: Grid2,
    r_diffusion: Grid2,
    /// The four maps share their axes (one search per operating point).
    shared_axes: bool,
}

impl PackMaps {
    /// The prepared maps of a (checked) battery section.
    pub fn new(b: &Battery) -> Self {
        PackMaps {
            cells: b.cells_series.value,
            ocv: Grid2::new(&b.ocv),
            r_ohmic: Grid2::new(&b.r_ohmic),
            r_charge_transfer: Grid2::new(&b.r_charge_transfer),
            r_diffusion: Grid2::new(&b.r_diffusion),
            shared_axes: b.ocv.same_axes(&b.r_ohmic)
                && b.ocv.same_axes(&b.r_charge_transfer)
                && b.ocv.same_axes(&b.r_diffusion),
        }
    }

    /// Cells in series [1].
    pub fn cells(&self) -> f64 {
        self.cells
    }

    /// Pack open-circuit voltage U_oc(SOC, ϑ) of (3.17) [V].
    pub fn open_circuit_voltage(&self, soc: f64, temp: f64) -> f64 {
        pack_voltage(self.cells, self.ocv.eval(soc, temp))
    }

    /// Pack internal resistance R_i = R_d + R_ct + R_o (3.15) [Ohm].
    pub fn internal_resistance(&self, soc: f64, temp: f64) -> f64 {
        self.voltage_and_resistance(soc, temp).1
    }

    /// U_oc (3.17) and R_i (3.15) at one operating point, with one search of the axes when
    /// the maps share them (the same numbers as the two methods).
    pub fn voltage_and_resistance(&self, soc: f64, temp: f64) -> (f64, f64) {
        let n = self.cells;
        if self.shared_axes {
            let p = self.ocv.locate(soc, temp);
            return (
                pack_voltage(n, self.ocv.eval_at(p)),
                pack_resistance(
                    n,
                    self.r_diffusion.eval_at(p),
                    self.r_charge_transfer.eval_at(p),
                    self.r_ohmic.eval_at(p),
                ),
            );
        }
        (
            pack_voltage(n, self.ocv.eval(soc, temp)),
            pack_resistance(
                n,
                self.r_diffusion.eval(soc, temp),
                self.r_charge_transfer.eval(soc, temp),
                self.r_ohmic.eval(soc, temp),
            ),
        )
    }

    /// The pack circuit at (SOC, ϑ) split as the plant's model has it ([`PackCircuit`]),
    /// with one search of the axes when the maps share them.
    pub fn circuit(&self, soc: f64, temp: f64) -> PackCircuit {
        let n = self.cells;
        if self.shared_axes {
            let p = self.ocv.locate(soc, temp);
            return PackCircuit {
                u_oc: pack_voltage(n, self.ocv.eval_at(p)),
                r_o: n * self.r_ohmic.eval_at(p),
                r_rc: n * (self.r_diffusion.eval_at(p) + self.r_charge_transfer.eval_at(p)),
            };
        }
        PackCircuit {
            u_oc: pack_voltage(n, self.ocv.eval(soc, temp)),
            r_o: n * self.r_ohmic.eval(soc, temp),
            r_rc: n * (self.r_diffusion.eval(soc, temp) + self.r_charge_transfer.eval(soc, temp)),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::test_support::replace;
    use crate::VehicleData;

    fn default_battery() -> super::Battery {
        VehicleData::default_data().unwrap().battery
    }

    /// SPEC §6: 80 kW must be reachable at ≤ 300 A over the usable SOC range at 25 °C,
    /// including the full (steady-state) resistive drop R_i·I. Solves (U_oc − R_i I) I = P for
    /// the smaller root at every 0.005 of SOC in [0.3, 0.95] (hand-checkable: at SOC 0.3 the
    /// table gives U_oc = 96 × 3.53 = 338.88 V, R_i = 96 × 1.482 mΩ = 0.1423 Ω, I = 265.7 A).
    #[test]
    fn discharge_power_limit_is_reachable_within_the_current_limit() {
        let b = default_battery();
        let (p, i_max) = (b.power_discharge_max.value, b.current_discharge_max.value);
        let mut worst: f64 = 0.0;
        for k in 0..=130 {
            let soc = 0.3 + 0.005 * k as f64;
            let (u, r) = (b.open_circuit_voltage(soc, 25.0), b.internal_resistance(soc, 25.0));
            let disc = u * u - 4.0 * r * p;
            assert!(disc > 0.0, "{p} W is beyond the maximum power at SOC {soc}");
            let i = 2.0 * p / (u + disc.sqrt());
            assert!((b.steady_state_power(soc, 25.0, i) - p).abs() < 1e-6 * p);
            assert!(i <= i_max, "SOC {soc}: {i} A needed for {p} W");
            worst = worst.max(i);
        }
        // The hand calculation at SOC 0.3 (the worst point), 0.1 A.
        assert!((worst - 265.7).abs() < 0.1, "{worst}");
        // And the charge limit: -50 kW at SOC 0.95 needs less than 148 A.
        let (u, r) = (b.open_circuit_voltage(0.95, 25.0), b.internal_resistance(0.95, 25.0));
        let p = b.power_charge_max.value;
        let i = 2.0 * p / (u + (u * u - 4.0 * r * p).sqrt());
        assert!(i < 0.0 && i >= b.current_charge_max.value, "{i}");
    }

    /// The OCV table and the capacity hold the rated 6.7 kWh within 1 %.
    #[test]
    fn energy_at_ocv_matches_the_rating() {
        let b = default_battery();
        let kwh = b.energy_at_ocv(25.0) / 3.6e6;
        assert!((kwh - 6.7).abs() < 0.067, "{kwh} kWh");
    }

    #[test]
    fn internal_resistance_is_the_sum_of_3_15() {
        let b = default_battery();
        // Grid point SOC 0.5, 25 degC: 96 x (0.75 + 0.30 + 0.35) mOhm.
        assert!((b.internal_resistance(0.5, 25.0) - 96.0 * 1.40e-3).abs() < 1e-12);
        // Colder is more resistive (Arrhenius data), at every SOC grid point.
        for &soc in &b.ocv.x {
            assert!(b.internal_resistance(soc, 0.0) > 1.5 * b.internal_resistance(soc, 25.0));
        }
    }

    /// The prepared maps give the data's U_oc and R_i bit for bit (inside, at and beyond the
    /// axes; NaN), with shared axes (one search) and without, and the plant's split circuit
    /// adds up to R_i within rounding.
    #[test]
    fn prepared_maps_give_the_datas_voltage_and_resistance_bit_for_bit() {
        let shared = default_battery();
        let mut apart = shared.clone();
        // Another temperature axis for R_o: the four maps no longer share their axes.
        apart.r_ohmic.y = apart.r_ohmic.y.iter().map(|t| t + 1.5).collect();
        for b in [&shared, &apart] {
            let maps = super::PackMaps::new(b);
            assert_eq!(maps.shared_axes, std::ptr::eq(b, &shared));
            assert_eq!(maps.cells(), 96.0);
            let mut points = vec![(f64::NAN, 25.0), (0.5, f64::NAN), (-1.0, -100.0), (2.0, 200.0)];
            for i in 0..=200 {
                for temp in [-30.0, -20.0, -5.0, 0.0, 12.5, 25.0, 33.0, 45.0, 60.0, 80.0] {
                    points.push((-0.2 + 1.4 * f64::from(i) / 200.0, temp));
                }
            }
            points.extend(b.ocv.x.iter().flat_map(|&soc| b.ocv.y.iter().map(move |&temp| (soc, temp))));
            for (soc, temp) in points {
                let (u, r) = (b.open_circuit_voltage(soc, temp), b.internal_resistance(soc, temp));
                assert_eq!(maps.open_circuit_voltage(soc, temp).to_bits(), u.to_bits(), "{soc} {temp}");
                assert_eq!(maps.internal_resistance(soc, temp).to_bits(), r.to_bits(), "{soc} {temp}");
                let both = maps.voltage_and_resistance(soc, temp);
                assert_eq!((both.0.to_bits(), both.1.to_bits()), (u.to_bits(), r.to_bits()), "{soc} {temp}");
                let c = maps.circuit(soc, temp);
                assert_eq!(c.u_oc.to_bits(), u.to_bits(), "{soc} {temp}");
                assert!((c.r_o + c.r_rc - r).abs() <= 4.0 * f64::EPSILON * r, "{soc} {temp}");
                assert!(c.r_o > 0.0 && c.r_rc > 0.0, "{soc} {temp}");
            }
        }
    }

    #[test]
    fn errors_name_the_key() {
        let e = VehicleData::from_toml(&replace("unit = \"K/W\"", "unit = \"W/K\""), "x.toml").unwrap_err();
        assert_eq!(e.0, "x.toml: battery.thermal_resistance: unit 'W/K' given, 'K/W' expected");
        // OCV falling with SOC somewhere.
        let e = VehicleData::from_toml(&replace("[3.5345, 3.5325", "[3.4000, 3.5325"), "x.toml").unwrap_err();
        assert!(e.0.contains("battery.ocv: must rise strictly with SOC (z[3][0]"), "{e}");
        // A resistance map in mOhm by mistake.
        let e = VehicleData::from_toml(&replace("[2.3046e-3,", "[2.3046,"), "x.toml").unwrap_err();
        assert!(e.0.contains("battery.r_ohmic"), "{e}");
        let e = VehicleData::from_toml(&replace("z_unit = \"Ohm\"", "z_unit = \"mOhm\""), "x.toml").unwrap_err();
        assert!(e.0.contains("battery.r_ohmic: z_unit 'mOhm' given, 'Ohm' expected"), "{e}");
        let e = VehicleData::from_toml(&replace("cells_series = { value = 96.0", "cells_series = { value = 96.5"), "x")
            .unwrap_err();
        assert!(e.0.contains("battery.cells_series: 96.5 is not a whole number"), "{e}");
    }
}
