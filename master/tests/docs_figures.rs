//! The figures quoted in README.md, docs/ and cycles/README.md are the figures the code
//! produces today (issue #19 item 11).
//!
//! A quoted figure is marked on its line with an HTML comment (invisible when rendered):
//!
//! ```text
//! ... gives 2.16 l/100 km ... <!-- figure: hevsim run | fuel_l_per_100km=2.16 -->
//! ```
//!
//! The part before `|` is the command: `hevsim run ARGS…` or `hevsim pcs ARGS…` (run once
//! per distinct command, its `summary.json` read; any key of it, numbers or booleans), or
//! `cycle FILE` (keys `distance_km`, `duration_s`). Each `key=value` must (a) appear as
//! `value` in the visible text of the same line and (b) equal the command's figure rounded to
//! the quoted decimals. A figure that changed fails with file, line, quoted and new value;
//! `HEVSIM_UPDATE_FIGURES=1 cargo test --release -p hevsim --test docs_figures` writes the
//! new values into the marker and the line's text instead.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

const MARKER: &str = "<!-- figure:";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// One marked figure.
#[derive(Clone, Debug)]
struct Figure {
    file: PathBuf,
    line: usize,
    command: String,
    key: String,
    quoted: String,
}

/// The Markdown files that may quote figures.
fn documents() -> Vec<PathBuf> {
    let mut files = vec![root().join("README.md"), root().join("cycles").join("README.md")];
    for dir in [root().join("docs"), root().join("docs").join("components")] {
        let mut md: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "md"))
            .collect();
        md.sort();
        files.extend(md);
    }
    files
}

/// A marker's `key=value` pairs.
type Pairs = Vec<(String, String)>;

/// The marker's command and `key=value` pairs on a line, and the visible text before it.
fn parse_marker(line: &str) -> Option<(&str, String, Pairs)> {
    let start = line.find(MARKER)?;
    let rest = &line[start + MARKER.len()..];
    let end = rest.find("-->")?;
    let (command, pairs) = rest[..end].split_once('|')?;
    let pairs =
        pairs.split_whitespace().filter_map(|p| p.split_once('=').map(|(k, v)| (k.to_owned(), v.to_owned()))).collect();
    Some((&line[..start], command.trim().to_owned(), pairs))
}

fn figures() -> Vec<Figure> {
    let mut out = Vec::new();
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (i, line) in text.lines().enumerate() {
            if let Some((_, command, pairs)) = parse_marker(line) {
                assert!(!pairs.is_empty(), "{}:{}: a figure marker without key=value", file.display(), i + 1);
                for (key, quoted) in pairs {
                    out.push(Figure { file: file.clone(), line: i + 1, command: command.clone(), key, quoted });
                }
            }
        }
    }
    out
}

/// The figures a command produces, by key, as JSON values.
fn produce(command: &str, scratch: &Path) -> BTreeMap<String, serde_json::Value> {
    let words: Vec<&str> = command.split_whitespace().collect();
    match words.as_slice() {
        ["cycle", file] => {
            let c = hev_cycle::Cycle::from_csv_file(root().join(file)).unwrap();
            BTreeMap::from([
                ("distance_km".to_owned(), serde_json::json!(c.distance() / 1e3)),
                ("duration_s".to_owned(), serde_json::json!(c.duration())),
            ])
        }
        ["hevsim", sub @ ("run" | "pcs"), args @ ..] => {
            let out = scratch.join(format!("{:x}", fnv(command)));
            let fmu = root().join("target").join("fmu");
            let status = Command::new(env!("CARGO_BIN_EXE_hevsim"))
                .current_dir(root())
                .arg(sub)
                .args(args)
                .arg("--out")
                .arg(&out)
                .env("HEVSIM_FMU_DIR", &fmu)
                .output()
                .unwrap();
            assert!(status.status.success(), "{command}: {}", String::from_utf8_lossy(&status.stderr));
            let json: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
            json.as_object().unwrap().iter().map(|(k, v)| (k.clone(), v.clone())).collect()
        }
        _ => panic!("figure marker: unknown command '{command}' (hevsim run …, hevsim pcs …, cycle FILE)"),
    }
}

/// A small stable hash for scratch folder names.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3))
}

/// The produced value written as the quoted one is: the same number of decimals, or the
/// JSON text for non-numbers.
fn rendered(value: &serde_json::Value, quoted: &str) -> String {
    match value.as_f64() {
        Some(x) => {
            let decimals = quoted.split_once('.').map_or(0, |(_, d)| d.len());
            format!("{x:.decimals$}")
        }
        None => value.to_string().trim_matches('"').to_owned(),
    }
}

#[test]
fn markers_parse() {
    let (visible, command, pairs) =
        parse_marker("gives 2.16 l/100 km <!-- figure: hevsim run | a=2.16 b=0.65 -->").unwrap();
    assert_eq!((visible, command.as_str()), ("gives 2.16 l/100 km ", "hevsim run"));
    assert_eq!(pairs, vec![("a".to_owned(), "2.16".to_owned()), ("b".to_owned(), "0.65".to_owned())]);
    assert_eq!(rendered(&serde_json::json!(4.4949), "4.49"), "4.49");
    assert_eq!(rendered(&serde_json::json!(3600.0), "3600"), "3600");
    assert_eq!(rendered(&serde_json::json!(true), "true"), "true");
    assert!(parse_marker("no marker here").is_none());
}

#[test]
fn quoted_figures_are_what_the_code_produces() {
    let figures = figures();
    assert!(figures.len() >= 5, "README and docs quote figures with markers: found {}", figures.len());
    let scratch = std::env::temp_dir().join(format!("hevsim-docs-figures-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let mut produced: BTreeMap<String, BTreeMap<String, serde_json::Value>> = BTreeMap::new();
    let mut wrong = Vec::new();
    for f in &figures {
        let values = produced.entry(f.command.clone()).or_insert_with(|| produce(&f.command, &scratch));
        let where_ = format!("{}:{}", f.file.strip_prefix(root()).unwrap_or(&f.file).display(), f.line);
        let value = values.get(&f.key).unwrap_or_else(|| panic!("{where_}: '{}' gives no '{}'", f.command, f.key));
        let text = std::fs::read_to_string(&f.file).unwrap();
        let line = text.lines().nth(f.line - 1).unwrap();
        let (visible, _, _) = parse_marker(line).unwrap();
        assert!(visible.contains(&f.quoted), "{where_}: the marker's {}={} is not in the line's text", f.key, f.quoted);
        let now = rendered(value, &f.quoted);
        if now != f.quoted {
            wrong.push((f.clone(), now, where_));
        }
    }
    std::fs::remove_dir_all(&scratch).unwrap();
    if std::env::var("HEVSIM_UPDATE_FIGURES").is_ok_and(|v| v == "1") {
        for (f, now, _) in &wrong {
            let text = std::fs::read_to_string(&f.file).unwrap();
            let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
            let line = &lines[f.line - 1];
            let start = line.find(MARKER).unwrap();
            let visible = line[..start].replacen(&f.quoted, now, 1);
            let marker = line[start..].replacen(&format!("{}={}", f.key, f.quoted), &format!("{}={now}", f.key), 1);
            lines[f.line - 1] = visible + &marker;
            let ending = if text.ends_with('\n') { "\n" } else { "" };
            std::fs::write(&f.file, lines.join("\n") + ending).unwrap();
        }
        return;
    }
    let report: Vec<String> = wrong
        .iter()
        .map(|(f, now, where_)| {
            format!("{where_}: '{}' {} quoted {}, the code gives {now}", f.command, f.key, f.quoted)
        })
        .collect();
    assert!(
        report.is_empty(),
        "figures in the docs differ from the code (update them, or rerun with HEVSIM_UPDATE_FIGURES=1):\n{}",
        report.join("\n")
    );
}
