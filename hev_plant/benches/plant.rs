//! Wall time of the plant alone over 1800 s (the length of WLTC class 3b) at the default
//! internal and communication step of 1 ms, driven open loop through a repeating pattern
//! of EM launch, series operation with the ICE, recuperation and braking.
//!
//! `cargo bench -p hev_plant --bench plant`; `PLANT_BENCH_STEPS=N` runs N steps instead
//! (for instruction counts under `valgrind --tool=callgrind`, where 1 800 000 takes long).

use std::time::Instant;

use hev_data::VehicleData;
use hev_plant::plant::{DriverMode, Plant, PlantInputs};

fn main() {
    let data = match VehicleData::default_data() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            return;
        }
    };
    let plant = Plant::from_data(&data, DriverMode::OpenLoop, 1e-3, 25.0);
    let h = 1e-3;
    let steps = std::env::var("PLANT_BENCH_STEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(1_800_000usize);
    let repeats = if steps < 1_800_000 { 1 } else { 3 };
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let mut s = plant.initial_state(0.6, 0.0, 0.0);
        let start = Instant::now();
        for k in 0..steps {
            let phase = (k / 1000) % 60; // a 60 s pattern
            let mut u = PlantInputs::default();
            match phase {
                0..=14 => u.em_torque_dem = 150.0,
                15..=34 => {
                    u.em_torque_dem = 30.0;
                    u.ice_on = true;
                    u.ice_pedal = 0.3;
                    u.eg_torque_dem = if s.omega_ice < 105.0 { 60.0 } else { -40.0 };
                }
                35..=49 => u.em_torque_dem = if s.v > 2.0 { -120.0 } else { 0.0 },
                _ => u.brake_torque_dem = 1500.0,
            }
            plant.communication_step(&mut s, &u, h);
        }
        let wall = start.elapsed().as_secs_f64();
        best = best.min(wall);
        println!(
            "plant alone, {:.0} s at 1 ms: {wall:.3} s wall, {:.0} x real time, {:.1} ns/step (distance {:.0} m)",
            steps as f64 * h,
            steps as f64 * h / wall,
            wall / steps as f64 * 1e9,
            s.distance
        );
    }
    println!("best: {best:.3} s");
}
