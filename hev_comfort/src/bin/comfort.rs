//! Stand-alone entry of the comfort report until it is wired into `hevsim comfort`:
//! `comfort FILE.csv --column NAME --weighting Wk [--rate HZ]`.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match hev_comfort::cli(&args) {
        Ok(json) => {
            println!("{json}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("comfort: {e}");
            ExitCode::FAILURE
        }
    }
}
