//! What the study writes before it runs: the quick cycle segment and the component
//! proposal's data file.

use super::*;

/// The last `length` seconds of the cycle or a little less, from a standstill, shifted to
/// start at 0 (for WLTC: the Extra High phase, where the ICE runs).
pub(super) fn final_segment(cycle: &Cycle, length: f64) -> Result<Cycle, String> {
    let (t, v) = (cycle.time(), cycle.speed());
    let from = cycle.duration() - length;
    let start = (0..t.len().saturating_sub(1)).find(|&i| t[i] >= from && v[i] == 0.0).unwrap_or(0);
    let part = |xs: &[f64]| xs[start..].to_vec();
    let t0 = t[start];
    Cycle::new(
        format!("{}_last_{:.0}s", cycle.name(), cycle.duration() - t0),
        t[start..].iter().map(|x| x - t0).collect(),
        part(v),
        part(cycle.grade()),
        part(cycle.speed_limit()),
    )
    .map(|c| c.with_comments(vec![format!(" {} from {t0} s to its end (hevsim study --quick)", cycle.name())]))
    .map_err(|e| e.to_string())
}

/// The default data file with the battery discharge power limit set to `watts`, keeping
/// every other line (and comment) as it is.
pub fn data_with_discharge_limit(watts: f64) -> Result<String, String> {
    let mut out = String::new();
    let mut section = String::new();
    let mut done = false;
    for line in hev_data::DEFAULT_TOML.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            section = t.to_owned();
        }
        if section == "[battery]" && t.starts_with("power_discharge_max") {
            out.push_str(&format!(
                "power_discharge_max = {{ value = {watts:.1}, unit = \"W\", source = \"hevsim study: thesis Table 4.1 \
                 proposal, battery discharge limitation {:.0} kW\" }}\n",
                watts / 1e3
            ));
            done = true;
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    if !done {
        return Err("data/hev_default.toml: no [battery] power_discharge_max".to_owned());
    }
    let data = hev_data::VehicleData::from_toml(&out, "study data").map_err(|e| e.0)?;
    if data.battery.power_discharge_max.value != watts {
        return Err("data/hev_default.toml: the modified discharge limit did not take".to_owned());
    }
    Ok(out)
}
