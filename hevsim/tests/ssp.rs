//! The SSP package (`hev-ssp`, `hevsim run --ssp`) on the FMUs built by `scripts/build-fmus`:
//! its connections are those of data/connections.txt, its bytes are reproducible, a run from
//! the package equals the run from the FMUs and the connection list bit for bit (every
//! shipped parameter set), and malformed packages are errors naming the file and the element.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

use hevsim::ssp::read::Package;
use hevsim::ssp::write::{write_package, Sources};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hevsim-ssp-test-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes the package of the built FMUs to `out`.
fn package(out: &Path) {
    let r = root();
    let connections = std::fs::read_to_string(r.join("data/connections.txt")).unwrap();
    let sources = Sources {
        plant_fmu: &r.join("target/fmu/hev_vehicle.fmu"),
        hcu_fmu: &r.join("target/fmu/hev_hcu.fmu"),
        connections: &connections,
        connections_origin: "data/connections.txt",
        vehicle_data: &r.join("data/hev_default.toml"),
        pcs_cycle: &r.join("cycles/wltc_3b.csv"),
        stop_time: 1800.0,
        step: 1e-3,
    };
    write_package(&sources, out).unwrap();
}

/// Archive entries: (name, bytes).
type Entries = Vec<(String, Vec<u8>)>;

/// The entries of a zip archive, in order.
fn entries(path: &Path) -> Entries {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    (0..zip.len())
        .map(|i| {
            let mut f = zip.by_index(i).unwrap();
            let mut bytes = Vec::new();
            f.read_to_end(&mut bytes).unwrap();
            (f.name().unwrap().into_owned(), bytes)
        })
        .collect()
}

/// A copy of the package at `src` with `edit` applied to its entries.
fn altered(src: &Path, out: &Path, edit: impl Fn(&mut Entries)) {
    let mut e = entries(src);
    edit(&mut e);
    let mut zip = zip::ZipWriter::new(std::fs::File::create(out).unwrap());
    for (name, bytes) in e {
        zip.start_file(name.as_str(), zip::write::SimpleFileOptions::default()).unwrap();
        zip.write_all(&bytes).unwrap();
    }
    zip.finish().unwrap();
}

fn replace_in(entries: &mut [(String, Vec<u8>)], file: &str, from: &str, to: &str) {
    let e = entries.iter_mut().find(|e| e.0 == file).unwrap();
    let text = String::from_utf8(e.1.clone()).unwrap();
    assert!(text.contains(from), "{file} has no '{from}'");
    e.1 = text.replacen(from, to, 1).into_bytes();
}

#[test]
fn the_package_wires_what_the_connection_list_says_and_is_reproducible() {
    let dir = temp("wiring");
    package(&dir.join("a.ssp"));
    package(&dir.join("b.ssp"));
    assert_eq!(std::fs::read(dir.join("a.ssp")).unwrap(), std::fs::read(dir.join("b.ssp")).unwrap());
    let names: Vec<String> = entries(&dir.join("a.ssp")).into_iter().map(|e| e.0).collect();
    for want in ["SystemStructure.ssd", "resources/hev_vehicle.fmu", "resources/hev_hcu.fmu", "resources/vehicle.ssv"] {
        assert!(names.iter().any(|n| n == want), "{want} missing: {names:?}");
    }
    for layout in hevsim::ssp::LAYOUTS {
        assert!(names.contains(&format!("resources/{}.ssv", layout.key)), "{}", layout.key);
    }
    // The package's FMU-to-FMU connections, read back, are the lines of data/connections.txt.
    let p = Package::open(&dir.join("a.ssp"), None).unwrap();
    let mut from_package: Vec<String> = p.connections.lines().map(str::to_owned).collect();
    let list = std::fs::read_to_string(root().join("data/connections.txt")).unwrap();
    let mut from_list: Vec<String> = list
        .lines()
        .map(|l| l.split('#').next().unwrap().trim())
        .filter(|l| !l.is_empty())
        .map(|l| l.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect();
    from_package.sort();
    from_list.sort();
    assert_eq!(from_package, from_list);
    assert_eq!(from_list.len(), 18);
    assert_eq!(p.parameter_set, "initial");
    assert_eq!(p.strategy(), 0);
    // eco is applied after the SSD's own bindings (vehicle, initial): its values win.
    let eco = Package::open(&dir.join("a.ssp"), Some("eco")).unwrap();
    assert_eq!(eco.strategy(), 1);
    assert_eq!(eco.settings.iter().rev().find(|s| s.name == "hcu.style_fixed").unwrap().value, "0.0");
    // pcs names the package's cycle, handed to the FMU as an absolute path.
    let pcs = Package::open(&dir.join("a.ssp"), Some("pcs")).unwrap();
    let file = &pcs.settings.iter().find(|s| s.name == "hcu.pcs_cycle_file").unwrap().value;
    assert!(Path::new(file).is_absolute() && Path::new(file).is_file(), "{file}");
    drop((p, eco, pcs));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn hevsim(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hevsim")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Every shipped parameter set and the direct run it stands for (docs/ssp.md's table).
const SAME_RUN: &[(&str, &[&str])] = &[
    ("initial", &["--strategy", "0", "--style", "auto"]),
    ("eco", &["--strategy", "1", "--style", "eco"]),
    ("normal", &["--strategy", "1", "--style", "normal"]),
    ("sporty", &["--strategy", "1", "--style", "sporty"]),
    ("auto", &["--strategy", "1", "--style", "auto"]),
    // The PCS plans over the cycle it drives: the package's copy of WLTC, or cycles/wltc_3b.csv.
    ("pcs", &["--strategy", "2", "--style", "auto"]),
];

#[test]
fn a_run_from_the_package_equals_the_run_from_the_fmus() {
    let dir = temp("run");
    let ssp = dir.join("hev_system.ssp");
    package(&ssp);
    let fmu_dir = root().join("target/fmu").display().to_string();
    let cycle = root().join("cycles/wltc_3b.csv").display().to_string();
    let names: Vec<&str> = SAME_RUN.iter().map(|r| r.0).collect();
    let shipped: Vec<&str> = hevsim::ssp::LAYOUTS.iter().map(|l| l.key).collect();
    assert_eq!(names, shipped, "every shipped parameter set is run");
    // The first 40 s of WLTC (it starts to move at 11 s) from SOC 0.4, where the ICE runs.
    let common = ["run", "--cycle", &cycle, "--stop", "40", "--step", "0.002", "--set", "plant.soc_init=0.4"];
    let mut results = Vec::new();
    for &(set, direct) in SAME_RUN {
        let a = dir.join(format!("direct-{set}"));
        let b = dir.join(format!("ssp-{set}"));
        let (ok, err) = hevsim(&[&common[..], direct, &["--fmu-dir", &fmu_dir, "--out", a.to_str().unwrap()]].concat());
        assert!(ok, "{err}");
        let ssp_args = ["--ssp", ssp.to_str().unwrap(), "--parameter-set", set, "--out", b.to_str().unwrap()];
        let (ok, err) = hevsim(&[&common[..], &ssp_args].concat());
        assert!(ok, "{err}");
        let read = |d: &Path| std::fs::read(d.join("results.csv")).unwrap();
        assert!(read(&a) == read(&b), "parameter set {set}: results differ from {direct:?}");
        // So are the summaries, but for the style column (the set's name) and the wall times.
        let summary = |d: &Path| {
            let text = std::fs::read_to_string(d.join("summary.json")).unwrap();
            let mut json: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&text).unwrap();
            json.retain(|k, _| k != "style" && !k.starts_with("wall_time"));
            json
        };
        assert_eq!(summary(&a), summary(&b), "parameter set {set}");
        assert!(read(&a).iter().filter(|&&c| c == b'\n').count() > 400, "{set}");
        results.push((set, read(&a)));
    }
    // The sets do differ (auto is normal here: in 40 s the classifier keeps its default style).
    for (i, (x, rx)) in results.iter().enumerate() {
        for (y, ry) in &results[i + 1..] {
            assert_eq!(rx == ry, (*x, *y) == ("normal", "auto"), "{x} vs {y}");
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn malformed_packages_are_errors_naming_the_file_and_the_element() {
    let dir = temp("malformed");
    let good = dir.join("good.ssp");
    package(&good);
    let err = |name: &str, edit: &dyn Fn(&mut Entries), set: Option<&str>| {
        let bad = dir.join(name);
        altered(&good, &bad, edit);
        let e = Package::open(&bad, set).unwrap_err();
        assert!(e.contains(name), "{e}");
        e
    };
    let e = err("no-fmu.ssp", &|e| e.retain(|x| x.0 != "resources/hev_hcu.fmu"), None);
    assert!(e.contains("SystemStructure.ssd") && e.contains("<ssd:Component") && e.contains("name=\"hcu\""), "{e}");
    assert!(e.contains("resources/hev_hcu.fmu is not in the package"), "{e}");
    let e = err(
        "unknown-variable.ssp",
        &|e| replace_in(e, "SystemStructure.ssd", "startConnector=\"w_eg\"", "startConnector=\"w_gen\""),
        None,
    );
    assert!(e.contains("<ssd:Connection") && e.contains("has no variable 'w_gen'"), "{e}");
    let e = err(
        "unknown-parameter.ssp",
        &|e| replace_in(e, "resources/eco.ssv", "name=\"hcu.style_mode\"", "name=\"hcu.style_mood\""),
        Some("eco"),
    );
    assert!(e.contains("resources/eco.ssv") && e.contains("<ssv:Parameter") && e.contains("'style_mood'"), "{e}");
    let e = err(
        "wrong-type.ssp",
        &|e| replace_in(e, "resources/initial.ssv", "<ssv:Integer value=\"0\"/>", "<ssv:Real value=\"0.0\"/>"),
        None,
    );
    assert!(e.contains("resources/initial.ssv") && e.contains("expected <ssv:Integer>"), "{e}");
    let e = err(
        "system-input.ssp",
        &|e| {
            replace_in(
                e,
                "SystemStructure.ssd",
                "endElement=\"hcu\" endConnector=\"v_limit\"",
                "endElement=\"hcu\" endConnector=\"soc\"",
            )
        },
        None,
    );
    assert!(e.contains("startConnector=\"v_limit\"") && e.contains("hcu.v_limit"), "{e}");
    let e = Package::open(&good, Some("turbo")).unwrap_err();
    assert!(e.contains("no parameter set 'turbo'") && e.contains("eco"), "{e}");
    // The same through the command line, with the program's prefix.
    let bad = dir.join("no-fmu.ssp");
    let (ok, stderr) =
        hevsim(&["run", "--ssp", bad.to_str().unwrap(), "--stop", "1", "--out", dir.join("o").to_str().unwrap()]);
    assert!(!ok && stderr.starts_with("hevsim: ") && stderr.contains("no-fmu.ssp"), "{stderr}");
    let (ok, stderr) = hevsim(&["run", "--ssp", dir.join("absent.ssp").to_str().unwrap()]);
    assert!(!ok && stderr.contains("absent.ssp"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}
