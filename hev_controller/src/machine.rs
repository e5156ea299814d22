//! An electric machine (EM or EG) as the controller models it: the data file's machine with
//! its efficiency map prepared for the look-ups of every time step.

use std::ops::Deref;

use hev_data::tables::Grid2;
use hev_data::ElectricMachine;

/// The machine's data with η(ω, T) as a [`Grid2`], which gives the map's bilinear value bit
/// for bit with a cheaper look-up. Every other entry reads through to the data
/// (`m.torque_limit(ω)`, `m.torque_time_constant`).
#[derive(Clone, Debug, PartialEq)]
pub struct Machine {
    pub data: ElectricMachine,
    /// η(|ω|, |T|) of the data's `efficiency` map.
    pub efficiency: Grid2,
}

impl Machine {
    /// The machine of the data file's entry `data`.
    pub fn new(data: &ElectricMachine) -> Self {
        Machine { data: data.clone(), efficiency: Grid2::new(&data.efficiency) }
    }
}

impl Deref for Machine {
    type Target = ElectricMachine;
    fn deref(&self) -> &ElectricMachine {
        &self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_prepared_map_gives_the_data_files_efficiency() {
        let data = hev_data::VehicleData::default_data().unwrap_or_else(|e| panic!("{e:?}"));
        for d in [&data.traction_machine, &data.generator_machine] {
            let m = Machine::new(d);
            for i in 0..=200 {
                for j in 0..=60 {
                    let (w, t) = (i as f64 * 6.3, j as f64 * 5.3);
                    assert_eq!(m.efficiency.eval(w, t).to_bits(), d.efficiency.eval(w, t).to_bits(), "{w} {t}");
                }
            }
            assert_eq!(m.torque_limit(300.0), d.torque_limit(300.0));
        }
    }
}
