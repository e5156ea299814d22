//! The design file of a sweep and its expansion into the case table (`docs/sweep.md`).
//!
//! ```toml
//! name = "battery_power"
//! cycle = "../../cycles/wltc_3b_twice.csv"   # relative to this file; or "manoeuvre:full-load"
//! step = 0.001
//! stop = 600.0                                # optional: cut every case
//! trace_interval = 1.0                        # rows of the --traces files [s]
//!
//! [set]                                       # every case
//! "plant.soc_init" = 0.9
//!
//! [[grid]]                                    # full factorial; the first factor varies slowest
//! name = "data.battery.power_discharge_max"
//! values = [60000.0, 90000.0, 120000.0]
//!
//! [[case]]                                    # a list of cases (crossed with the grid)
//! "hcu.strategy" = 1
//!
//! [lhs]                                       # a Latin hypercube (crossed with both)
//! samples = 5
//! seed = 7
//! factors = [{ name = "plant.soc_init", min = 0.4, max = 0.9 }]
//! ```
//!
//! A factor is `plant.NAME` / `hcu.NAME` (an FMU parameter), `data.SECTION.KEY` (a data-file
//! entry in the file's own unit), `cycle`, `step`, or `style` (`auto`, `eco`, `normal`,
//! `sporty`: the two HCU style parameters, as `hevsim run --style`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;

use crate::case::{Case, CaseDrive};
use crate::cosim::{Setting, Threads};

/// The design file as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct DesignFile {
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    description: Option<String>,
    cycle: Option<String>,
    #[serde(default)]
    step: Option<f64>,
    #[serde(default)]
    stop: Option<f64>,
    #[serde(default)]
    trace_interval: Option<f64>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    #[serde(default)]
    grid: Vec<GridFactor>,
    #[serde(default)]
    case: Vec<BTreeMap<String, toml::Value>>,
    #[serde(default)]
    lhs: Option<Lhs>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GridFactor {
    name: String,
    values: Vec<toml::Value>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Lhs {
    samples: usize,
    seed: u64,
    factors: Vec<LhsFactor>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LhsFactor {
    name: String,
    min: f64,
    max: f64,
}

/// An expanded design: the case table.
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    pub name: String,
    pub description: String,
    /// The folder relative paths of the design are resolved in.
    pub dir: PathBuf,
    /// Settings of every case, as `(name, value)`.
    pub fixed: Vec<(String, String)>,
    /// Factor columns: `cycle`, `step`, then the design's factors in order.
    pub columns: Vec<String>,
    /// One row of values per case (same order as `columns`).
    pub cases: Vec<Vec<String>>,
    pub stop: Option<f64>,
    pub trace_interval: f64,
}

/// The default communication step [s].
pub use hev_data::DEFAULT_STEP;

/// A TOML value as the text a setting gets: floats in Rust's shortest round-trip form.
fn value_text(v: &toml::Value) -> Result<String, String> {
    Ok(match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(x) => format!("{x:?}"),
        toml::Value::Boolean(b) => b.to_string(),
        other => return Err(format!("{other:?}: a factor value is a number, a string or a boolean")),
    })
}

/// Whether `name` is a factor the sweep knows how to set (its existence in the FMU or data
/// file is checked by [`super::check_names`]).
fn check_factor_name(name: &str) -> Result<(), String> {
    let ok = matches!(name, "cycle" | "step" | "style")
        || ["plant.", "hcu.", "data."].iter().any(|p| name.strip_prefix(p).is_some_and(|n| !n.is_empty()));
    if ok {
        Ok(())
    } else {
        Err(format!(
            "factor '{name}': expected plant.NAME, hcu.NAME, data.SECTION.KEY, cycle, step or style \
             (hevsim params lists the names)"
        ))
    }
}

/// A Latin hypercube of `samples` points in `[0, 1)^dims` from `seed`: in each dimension
/// every one of the `samples` equal strata holds exactly one point (McKay, Beckman and
/// Conover 1979), at a uniform position within it. The generator is ChaCha8 (a specified,
/// portable stream: same seed, same design on every machine); strata are permuted by
/// Fisher–Yates, dimension by dimension, then the positions are drawn point by point.
pub fn latin_hypercube(samples: usize, dims: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // A uniform number in [0, 1) from the top 53 bits.
    let mut uniform = move || (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    let mut strata: Vec<Vec<usize>> = Vec::with_capacity(dims);
    for _ in 0..dims {
        let mut p: Vec<usize> = (0..samples).collect();
        for i in (1..samples).rev() {
            let j = ((uniform() * (i + 1) as f64) as usize).min(i);
            p.swap(i, j);
        }
        strata.push(p);
    }
    (0..samples).map(|i| (0..dims).map(|d| (strata[d][i] as f64 + uniform()) / samples as f64).collect()).collect()
}

impl Design {
    /// Reads and expands a design file.
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read design {}: {e}", path.display()))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        Self::from_toml(&text, &path.display().to_string(), &dir, &stem)
    }

    /// Parses and expands a design's text; `origin` names it in errors, `dir` resolves its
    /// relative paths, `default_name` names it when it has no `name`.
    pub fn from_toml(text: &str, origin: &str, dir: &Path, default_name: &str) -> Result<Self, String> {
        let err = |m: String| format!("{origin}: {m}");
        let file: DesignFile = toml::from_str(text).map_err(|e| err(e.message().to_owned()))?;
        let mut fixed = Vec::new();
        for (name, value) in &file.set {
            check_factor_name(name).map_err(err)?;
            fixed.push((name.clone(), value_text(value).map_err(err)?));
        }
        // Each part is a list of partial cases; the case table is their product.
        let mut columns: Vec<String> = vec!["cycle".into(), "step".into()];
        let add_column = |name: &str, columns: &mut Vec<String>| -> Result<(), String> {
            check_factor_name(name).map_err(err)?;
            if !columns.iter().any(|c| c == name) {
                columns.push(name.to_owned());
            }
            Ok(())
        };
        let mut parts: Vec<Vec<BTreeMap<String, String>>> = Vec::new();
        // Each factor varies in one part only: a second grid block, case key or lhs factor of
        // it would overwrite the first and silently merge cases (`[set]` is the default that
        // the parts override).
        // `style` sets hcu.style_mode and hcu.style_fixed (after the other settings), so it
        // counts as those two as well.
        let sets = |name: &str| -> Vec<String> {
            match name {
                "style" => vec!["style".into(), "hcu.style_mode".into(), "hcu.style_fixed".into()],
                other => vec![other.to_owned()],
            }
        };
        let mut given: BTreeMap<String, (&str, String)> = BTreeMap::new();
        let mut claim = |names: &mut dyn Iterator<Item = &String>, place: &'static str| -> Result<(), String> {
            let mut here = std::collections::BTreeSet::new();
            for name in names {
                for key in sets(name) {
                    if !here.insert(key.clone()) {
                        continue;
                    }
                    if let Some((before, first)) = given.insert(key, (place, name.clone())) {
                        let what = if first == *name {
                            format!("'{name}' is given twice")
                        } else {
                            format!("'{first}' and '{name}' both set the driving style")
                        };
                        return Err(err(format!(
                            "{what} (in {before} and in {place}): give each factor once, with all its values"
                        )));
                    }
                }
            }
            Ok(())
        };
        for factor in &file.grid {
            claim(&mut std::iter::once(&factor.name), "a [[grid]] block")?;
            add_column(&factor.name, &mut columns)?;
            if factor.values.is_empty() {
                return Err(err(format!("grid factor '{}' has no values", factor.name)));
            }
            let values: Result<Vec<_>, _> = factor
                .values
                .iter()
                .map(|v| value_text(v).map(|t| BTreeMap::from([(factor.name.clone(), t)])))
                .collect();
            parts.push(values.map_err(err)?);
        }
        if !file.case.is_empty() {
            claim(&mut file.case.iter().flat_map(|c| c.keys()), "the [[case]] list")?;
            if let Some(c) =
                file.case.iter().find(|c| c.contains_key("style") && c.keys().any(|k| k.starts_with("hcu.style_")))
            {
                let other = c.keys().find(|k| k.starts_with("hcu.style_")).cloned().unwrap_or_default();
                return Err(err(format!(
                    "a [[case]] gives both 'style' and '{other}': the style factor would override it"
                )));
            }
            let mut list = Vec::new();
            for case in &file.case {
                let mut row = BTreeMap::new();
                for (name, value) in case {
                    add_column(name, &mut columns)?;
                    row.insert(name.clone(), value_text(value).map_err(err)?);
                }
                list.push(row);
            }
            parts.push(list);
        }
        if let Some(lhs) = &file.lhs {
            if lhs.samples == 0 || lhs.factors.is_empty() {
                return Err(err("lhs needs samples >= 1 and at least one factor".to_owned()));
            }
            claim(&mut lhs.factors.iter().map(|f| &f.name), "[lhs]")?;
            for f in &lhs.factors {
                add_column(&f.name, &mut columns)?;
                if !(f.min.is_finite() && f.max.is_finite() && f.min <= f.max) {
                    return Err(err(format!("lhs factor '{}': min {} must not exceed max {}", f.name, f.min, f.max)));
                }
            }
            let points = latin_hypercube(lhs.samples, lhs.factors.len(), lhs.seed);
            parts.push(
                points
                    .iter()
                    .map(|p| {
                        lhs.factors
                            .iter()
                            .zip(p)
                            .map(|(f, u)| (f.name.clone(), format!("{:?}", f.min + (f.max - f.min) * u)))
                            .collect()
                    })
                    .collect(),
            );
        }
        let mut partial: Vec<BTreeMap<String, String>> = vec![BTreeMap::new()];
        for part in &parts {
            partial = partial
                .iter()
                .flat_map(|a| {
                    part.iter().map(move |b| {
                        let mut m = a.clone();
                        m.extend(b.clone());
                        m
                    })
                })
                .collect();
        }
        let cycle = file.cycle.clone().unwrap_or_default();
        let step = format!("{:?}", file.step.unwrap_or(DEFAULT_STEP));
        let cases: Vec<Vec<String>> = partial
            .iter()
            .map(|m| {
                columns
                    .iter()
                    .map(|c| match (c.as_str(), m.get(c)) {
                        (_, Some(v)) => v.clone(),
                        ("cycle", None) => cycle.clone(),
                        ("step", None) => step.clone(),
                        // A factor some cases do not set: the design's fixed value, or the FMU's default.
                        (name, None) => {
                            fixed.iter().find(|(n, _)| n == name).map(|(_, v)| v.clone()).unwrap_or_default()
                        }
                    })
                    .collect()
            })
            .collect();
        if cases.iter().any(|c| c[0].is_empty()) {
            return Err(err("no cycle: give `cycle = \"FILE\"` or a cycle factor".to_owned()));
        }
        if let Some(stop) = file.stop {
            crate::cosim::positive_time("stop", stop).map_err(err)?;
        }
        Ok(Design {
            name: file.name.clone().unwrap_or_else(|| default_name.to_owned()),
            description: file.description.clone().unwrap_or_default(),
            dir: dir.to_path_buf(),
            fixed,
            columns,
            cases,
            stop: file.stop,
            trace_interval: file.trace_interval.unwrap_or(1.0),
        })
    }

    /// Every name the design sets (fixed settings and factors), for checking.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.fixed.iter().map(|(n, _)| n.as_str()).chain(self.columns.iter().map(String::as_str))
    }

    /// The co-simulation of case `index`: the fixed settings, then the case's factors in
    /// column order (an empty value leaves the FMU's default).
    pub fn case(&self, index: usize) -> Result<Case, String> {
        let row = self.cases.get(index).ok_or_else(|| format!("no case {index}"))?;
        let special = |n: &str| matches!(n, "cycle" | "step" | "style");
        let fixed = self.fixed.iter().map(|(n, v)| (n.as_str(), v.as_str()));
        let factors = self.columns.iter().map(String::as_str).zip(row.iter().map(String::as_str));
        let mut settings: Vec<Setting> = fixed
            .clone()
            .chain(factors.clone())
            .filter(|(n, v)| !special(n) && !v.is_empty())
            .map(|(n, v)| Setting { name: n.to_owned(), value: v.to_owned() })
            .collect();
        let value_of = |name: &str| factors.clone().chain(fixed.clone()).find(|(n, _)| *n == name).map(|(_, v)| v);
        let cycle = value_of("cycle").unwrap_or_default();
        let drive = match cycle.strip_prefix("manoeuvre:") {
            Some(m) => CaseDrive::Manoeuvre(m.to_owned()),
            None => CaseDrive::Cycle(self.dir.join(cycle)),
        };
        let step_text = value_of("step").unwrap_or_default();
        let step = step_text.parse().map_err(|_| format!("step '{step_text}': not a number"))?;
        let style = value_of("style").filter(|v| !v.is_empty());
        if let Some(style) = style {
            let fixed = |x: &str| {
                [("hcu.style_mode", "1"), ("hcu.style_fixed", x)]
                    .map(|(n, v)| Setting { name: n.into(), value: v.into() })
                    .to_vec()
            };
            settings.extend(match style {
                "auto" => vec![Setting { name: "hcu.style_mode".into(), value: "0".into() }],
                "eco" => fixed("0"),
                "normal" => fixed("0.5"),
                "sporty" => fixed("1"),
                other => return Err(format!("style '{other}': expected auto, eco, normal or sporty")),
            });
        }
        Ok(Case {
            drive,
            settings,
            step,
            stop: self.stop,
            output_interval: self.trace_interval,
            style: style.map(str::to_owned),
            threads: Threads::One,
        })
    }

    /// `cases.csv`: `case` and every factor column, one row per case.
    pub fn cases_csv(&self) -> Result<String, String> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let io = |e: csv::Error| e.to_string();
        w.write_record(std::iter::once("case").chain(self.columns.iter().map(String::as_str))).map_err(io)?;
        for (i, row) in self.cases.iter().enumerate() {
            w.write_record(std::iter::once(i.to_string()).chain(row.iter().cloned())).map_err(io)?;
        }
        String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn design(text: &str) -> Design {
        Design::from_toml(text, "d.toml", Path::new("/x"), "d").unwrap()
    }

    #[test]
    fn a_grid_is_the_full_product_first_factor_slowest() {
        let d = design(
            "cycle = \"c.csv\"\n[[grid]]\nname = \"plant.soc_init\"\nvalues = [0.5, 0.9]\n\
             [[grid]]\nname = \"style\"\nvalues = [\"eco\", \"normal\", \"sporty\"]\n",
        );
        assert_eq!(d.columns, ["cycle", "step", "plant.soc_init", "style"]);
        assert_eq!(d.cases.len(), 6);
        assert_eq!(d.cases[0], ["c.csv", "0.001", "0.5", "eco"]);
        assert_eq!(d.cases[5], ["c.csv", "0.001", "0.9", "sporty"]);
        let c = d.case(4).unwrap();
        assert_eq!(c.drive, CaseDrive::Cycle(PathBuf::from("/x/c.csv")));
        assert_eq!(c.style.as_deref(), Some("normal"));
        let names: Vec<_> = c.settings.iter().map(|s| format!("{}={}", s.name, s.value)).collect();
        assert_eq!(names, ["plant.soc_init=0.9", "hcu.style_mode=1", "hcu.style_fixed=0.5"]);
        assert!(d.cases_csv().unwrap().starts_with("case,cycle,step,plant.soc_init,style\n0,c.csv,0.001,0.5,eco\n"));
    }

    #[test]
    fn a_latin_hypercube_has_one_point_per_stratum_and_a_seed() {
        let p = latin_hypercube(7, 3, 42);
        for d in 0..3 {
            let mut strata: Vec<usize> = p.iter().map(|x| (x[d] * 7.0) as usize).collect();
            strata.sort_unstable();
            assert_eq!(strata, (0..7).collect::<Vec<_>>());
        }
        assert_eq!(p, latin_hypercube(7, 3, 42));
        assert_ne!(p, latin_hypercube(7, 3, 43));
        let d = design(
            "cycle = \"c.csv\"\n[lhs]\nsamples = 5\nseed = 1\n\
             factors = [{ name = \"data.battery.capacity\", min = 10.0, max = 30.0 }]\n",
        );
        assert_eq!(d.cases.len(), 5);
        let mut x: Vec<f64> = d.cases.iter().map(|c| c[2].parse().unwrap()).collect();
        x.sort_by(f64::total_cmp);
        for (i, v) in x.iter().enumerate() {
            assert!(*v >= 10.0 + 4.0 * i as f64 && *v < 14.0 + 4.0 * i as f64, "{x:?}");
        }
    }

    #[test]
    fn lists_cross_with_grids_and_fixed_values_fill_gaps() {
        let d = design(
            "cycle = \"c.csv\"\nstep = 0.002\n[set]\n\"hcu.strategy\" = 1\n[[grid]]\nname = \"cycle\"\n\
             values = [\"a.csv\", \"manoeuvre:full-load\"]\n[[case]]\n\"plant.soc_init\" = 0.6\n\
             [[case]]\n\"hcu.strategy\" = 0\n",
        );
        assert_eq!(d.columns, ["cycle", "step", "plant.soc_init", "hcu.strategy"]);
        assert_eq!(d.cases.len(), 4);
        assert_eq!(d.cases[0], ["a.csv", "0.002", "0.6", "1"]);
        assert_eq!(d.cases[3], ["manoeuvre:full-load", "0.002", "", "0"]);
        let c = d.case(3).unwrap();
        assert_eq!(c.drive, CaseDrive::Manoeuvre("full-load".into()));
        assert_eq!(c.step, 0.002);
        let strategy = |v: &str| Setting { name: "hcu.strategy".into(), value: v.into() };
        assert_eq!(c.settings, [strategy("1"), strategy("0")]);
    }

    #[test]
    fn bad_designs_are_errors() {
        let e = Design::from_toml("cycle = \"c\"\n[[grid]]\nname = \"soc\"\nvalues = [1]\n", "d", Path::new(""), "d")
            .unwrap_err();
        assert!(e.contains("factor 'soc': expected plant.NAME"), "{e}");
        assert!(Design::from_toml("[[grid]]\nname = \"step\"\nvalues = [1]\n", "d", Path::new(""), "d")
            .unwrap_err()
            .contains("no cycle"));
        assert!(Design::from_toml("cycle = 3", "d", Path::new(""), "d").is_err());
        assert!(Design::from_toml("cycle = \"c\"\nbogus = 1", "d", Path::new(""), "d").is_err());
        // A factor given in two parts would overwrite itself and merge cases.
        let twice = |parts: &str| Design::from_toml(&format!("cycle = \"c\"\n{parts}"), "d", Path::new(""), "d");
        let grid = |values: &str| format!("[[grid]]\nname = \"plant.soc_init\"\nvalues = [{values}]\n");
        let e = twice(&(grid("0.5, 0.6") + &grid("0.8"))).unwrap_err();
        assert!(e.contains("'plant.soc_init' is given twice (in a [[grid]] block and in a [[grid]] block)"), "{e}");
        let e = twice(&(grid("0.5") + "[[case]]\n\"plant.soc_init\" = 0.7\n")).unwrap_err();
        assert!(e.contains("in a [[grid]] block and in the [[case]] list"), "{e}");
        let lhs = "[lhs]\nsamples = 2\nseed = 1\nfactors = [{ name = \"plant.soc_init\", min = 0.4, max = 0.9 }]\n";
        let e = twice(&(grid("0.5") + lhs)).unwrap_err();
        assert!(e.contains("and in [lhs]"), "{e}");
        // [set] is the default the parts override; a name in several cases is one part.
        let d = twice(&("[set]\n\"plant.soc_init\" = 0.9\n".to_owned() + &grid("0.5, 0.6"))).unwrap();
        assert_eq!(d.cases.len(), 2);
        let two_cases = "[[case]]\n\"plant.soc_init\" = 0.5\n[[case]]\n\"plant.soc_init\" = 0.6\n";
        assert_eq!(twice(two_cases).unwrap().cases.len(), 2);
        // `style` sets hcu.style_fixed: the two in different parts, or in one case, would merge.
        let styles = "[[grid]]\nname = \"style\"\nvalues = [\"eco\", \"sporty\"]\n";
        let e = twice(&(styles.to_owned() + "[[case]]\n\"hcu.style_fixed\" = 0.25\n")).unwrap_err();
        assert!(e.contains("'style' and 'hcu.style_fixed' both set the driving style"), "{e}");
        let e = twice("[[case]]\nstyle = \"eco\"\n\"hcu.style_fixed\" = 0.25\n").unwrap_err();
        assert!(e.contains("a [[case]] gives both 'style' and 'hcu.style_fixed'"), "{e}");
    }
}
