//! Timing of the cycle reader: parses a cycle file (default `cycles/wltc_3b.csv`, 1800 s at
//! 1 Hz) many times and prints the median and the fastest time per parse.
//!
//! `cargo run --release -p hev_cycle --example parse_speed [file] [repeats]`

use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| concat!(env!("CARGO_MANIFEST_DIR"), "/../cycles/wltc_3b.csv").to_owned());
    let repeats: usize = args.next().map_or(Ok(2000), |s| s.parse())?;
    let text = std::fs::read_to_string(&path)?;
    let mut times = Vec::with_capacity(repeats);
    let mut samples = 0;
    for _ in 0..repeats {
        let start = Instant::now();
        let cycle = hev_cycle::Cycle::from_csv_str(std::hint::black_box(&text), &path)?;
        times.push(start.elapsed().as_secs_f64());
        samples = cycle.time().len();
    }
    times.sort_by(f64::total_cmp);
    println!(
        "{path}: {samples} samples, {} lines; per parse: median {:.1} us, fastest {:.1} us ({repeats} repeats)",
        text.lines().count(),
        times[times.len() / 2] * 1e6,
        times[0] * 1e6
    );
    Ok(())
}
