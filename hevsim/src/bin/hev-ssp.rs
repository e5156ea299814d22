//! `hev-ssp FMU_DIR OUT.ssp [ROOT]`: writes the SSP package of the coupled system from
//! `FMU_DIR/hev_vehicle.fmu`, `FMU_DIR/hev_hcu.fmu` and, relative to ROOT (default: the
//! current folder), `data/connections.txt`, `data/hev_default.toml` and `cycles/wltc_3b.csv`
//! (run by `scripts/build-fmus`).

use std::path::Path;
use std::process::ExitCode;

fn package(fmu_dir: &Path, out: &Path, root: &Path) -> Result<(), String> {
    let connections_file = root.join("data").join("connections.txt");
    let connections = std::fs::read_to_string(&connections_file)
        .map_err(|e| format!("cannot read {}: {e}", connections_file.display()))?;
    let cycle_file = root.join("cycles").join("wltc_3b.csv");
    let cycle = hev_cycle::Cycle::from_csv_file(&cycle_file).map_err(|e| e.to_string())?;
    let sources = hevsim::ssp::write::Sources {
        plant_fmu: &fmu_dir.join("hev_vehicle.fmu"),
        hcu_fmu: &fmu_dir.join("hev_hcu.fmu"),
        connections: &connections,
        connections_origin: &connections_file.display().to_string(),
        vehicle_data: &root.join("data").join(hev_data::DEFAULT_FILE_NAME),
        pcs_cycle: &cycle_file,
        stop_time: cycle.duration(),
        step: 1e-3,
    };
    hevsim::ssp::write::write_package(&sources, out)
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.as_slice() {
        [dir, out] => package(Path::new(dir), Path::new(out), Path::new(".")),
        [dir, out, root] => package(Path::new(dir), Path::new(out), Path::new(root)),
        _ => Err("usage: hev-ssp FMU_DIR OUT.ssp [ROOT]".to_owned()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hev-ssp: {e}");
            ExitCode::FAILURE
        }
    }
}
