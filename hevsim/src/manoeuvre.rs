//! The thesis's open-loop manoeuvres (full load, 80 %, 50 %, short pedal kick) as data:
//! `data/manoeuvres.toml` gives each pedal profile; the plant runs with `driver_mode = 1`.

use serde::Deserialize;

use crate::cosim::{Drive, Stimulus};

/// The manoeuvres shipped with the project.
pub const MANOEUVRES: &str = include_str!("../../data/manoeuvres.toml");

/// One manoeuvre.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manoeuvre {
    pub description: String,
    pub source: String,
    pub duration: f64,
    pub v_limit: f64,
    /// (time, accelerator, brake) points, linear between them.
    pub pedal: Vec<[f64; 3]>,
}

impl Manoeuvre {
    /// The manoeuvre `name` from `data/manoeuvres.toml`, checked.
    pub fn named(name: &str) -> Result<Self, String> {
        let all: std::collections::BTreeMap<String, Manoeuvre> =
            toml::from_str(MANOEUVRES).map_err(|e| format!("manoeuvres.toml: {e}"))?;
        let names: Vec<&str> = all.keys().map(String::as_str).collect();
        let m = all.get(name).ok_or_else(|| format!("no manoeuvre '{name}' (known: {})", names.join(", ")))?;
        if m.pedal.len() < 2 || m.pedal.windows(2).any(|w| w[1][0] <= w[0][0]) {
            return Err(format!("manoeuvre '{name}': pedal times must increase"));
        }
        if m.pedal.iter().any(|p| !(0.0..=1.0).contains(&p[1]) || !(0.0..=1.0).contains(&p[2])) {
            return Err(format!("manoeuvre '{name}': pedals must lie in [0, 1]"));
        }
        Ok(m.clone())
    }

    /// Pedals at `t` (linear between points, held at the ends).
    pub fn pedals(&self, t: f64) -> (f64, f64) {
        let p = &self.pedal;
        let i = p.partition_point(|q| q[0] <= t);
        if i == 0 {
            return (p[0][1], p[0][2]);
        }
        if i >= p.len() {
            let last = p[p.len() - 1];
            return (last[1], last[2]);
        }
        let (a, b) = (p[i - 1], p[i]);
        let f = (t - a[0]) / (b[0] - a[0]);
        (a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2]))
    }
}

impl Stimulus for Manoeuvre {
    fn at(&mut self, t: f64) -> Drive {
        Drive { v_cycle: 0.0, grade: 0.0, v_limit: self.v_limit, pedals: Some(self.pedals(t)) }
    }
    fn duration(&self) -> f64 {
        self.duration
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_manoeuvre_of_the_thesis_is_there_and_interpolates() {
        for name in ["full-load", "load-80", "load-50", "pedal-kick"] {
            let m = Manoeuvre::named(name).unwrap();
            assert!(m.duration > 10.0 && m.pedals(0.0) == (0.0, 0.0), "{name}");
        }
        let kick = Manoeuvre::named("pedal-kick").unwrap();
        assert_eq!(kick.pedals(3.0), (0.55, 0.0));
        assert!((kick.pedals(1.75).0 - 0.275).abs() < 1e-12);
        assert_eq!(kick.pedals(10.0), (0.0, 0.0));
        assert_eq!(Manoeuvre::named("load-80").unwrap().pedals(20.0).0, 0.8);
        assert!(Manoeuvre::named("moonwalk").unwrap_err().contains("known: full-load"));
    }
}
