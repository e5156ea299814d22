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
//! per distinct command, two at a time, its `summary.json` read; any key of it, numbers or
//! booleans), or `cycle FILE` (keys `distance_km`, `duration_s`). A line may carry several
//! markers (a table row comparing runs; there the separator is written `\|`, as GitHub's
//! tables need). Each `key=value` must (a) appear as `value` in the
//! visible text of the same line (the line without its markers) and (b) equal the command's
//! figure rounded to the quoted decimals. A figure that changed fails with file, line, quoted and new value;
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
    /// Which marker of the line (0 for the first).
    marker: usize,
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

/// One marker on a line: the text between the previous marker (or the line's start) and
/// this one, where its figures must be quoted, then the marker's command and pairs.
#[derive(Clone, Debug, PartialEq)]
struct Marker {
    text: String,
    command: String,
    pairs: Pairs,
}

/// The markers on a line, in order; empty for a line without one. An unclosed marker or one
/// without `|` ends the list (and is then reported as a marker without figures).
fn parse_markers(line: &str) -> Vec<Marker> {
    let mut markers = Vec::new();
    let mut rest = line;
    while let Some(start) = rest.find(MARKER) {
        let body = &rest[start + MARKER.len()..];
        let Some(end) = body.find("-->") else { break };
        let (command, pairs) = body[..end].split_once('|').unwrap_or((&body[..end], ""));
        let pairs = pairs
            .split_whitespace()
            .filter_map(|p| p.split_once('=').map(|(k, v)| (k.to_owned(), v.to_owned())))
            .collect();
        // In a table row the separator is written `\|` (GFM would split the cell at a bare `|`).
        let command = command.trim().trim_end_matches('\\').trim().to_owned();
        markers.push(Marker { text: rest[..start].to_owned(), command, pairs });
        rest = &body[end + 3..];
    }
    markers
}

fn figures() -> Vec<Figure> {
    let mut out = Vec::new();
    for file in documents() {
        let text = std::fs::read_to_string(&file).unwrap();
        for (i, line) in text.lines().enumerate() {
            if line.contains(MARKER) && parse_markers(line).len() != line.matches(MARKER).count() {
                panic!("{}:{}: a figure marker without '|' or '-->'", file.display(), i + 1);
            }
            for (m, marker) in parse_markers(line).into_iter().enumerate() {
                assert!(!marker.pairs.is_empty(), "{}:{}: a figure marker without key=value", file.display(), i + 1);
                for (key, quoted) in marker.pairs {
                    let command = marker.command.clone();
                    out.push(Figure { file: file.clone(), line: i + 1, marker: m, command, key, quoted });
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

/// Every distinct command's figures, produced two at a time (the runs are independent).
fn produce_all(figures: &[Figure], scratch: &Path) -> BTreeMap<String, BTreeMap<String, serde_json::Value>> {
    let mut commands: Vec<&str> = figures.iter().map(|f| f.command.as_str()).collect();
    commands.sort_unstable();
    commands.dedup();
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(BTreeMap::new());
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(command) = commands.get(i) else { break };
                let values = produce(command, scratch);
                results.lock().unwrap().insert((*command).to_owned(), values);
            });
        }
    });
    results.into_inner().unwrap()
}

/// `line` with the figure `f` rewritten to `now`, in its marker and in the text before it
/// (the first occurrence of the quoted value there).
fn updated(line: &str, f: &Figure, now: &str) -> String {
    let mut out = String::new();
    let mut rest = line;
    let mut index = 0;
    while let Some(start) = rest.find(MARKER) {
        let end = rest[start..].find("-->").map_or(rest.len(), |e| start + e + 3);
        let (text, marker) = (&rest[..start], &rest[start..end]);
        if index == f.marker {
            out.push_str(&text.replacen(&f.quoted, now, 1));
            let pair = format!("{}={}", f.key, f.quoted);
            out.push_str(&marker.replacen(&pair, &format!("{}={now}", f.key), 1));
        } else {
            out.push_str(text);
            out.push_str(marker);
        }
        rest = &rest[end..];
        index += 1;
    }
    out.push_str(rest);
    out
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
    let pair = |k: &str, v: &str| (k.to_owned(), v.to_owned());
    let markers = parse_markers("gives 2.16 l/100 km <!-- figure: hevsim run | a=2.16 b=0.65 -->");
    let one = Marker {
        text: "gives 2.16 l/100 km ".to_owned(),
        command: "hevsim run".to_owned(),
        pairs: vec![pair("a", "2.16"), pair("b", "0.65")],
    };
    assert_eq!(markers, vec![one]);
    // A table row: each cell's figure before its own marker.
    let row = r"| 1.5 <!-- figure: hevsim run \| x=1.5 --> | 12 <!-- figure: hevsim pcs \| n=12 --> |";
    let markers = parse_markers(row);
    assert_eq!(markers.len(), 2);
    assert_eq!((markers[1].text.as_str(), markers[1].command.as_str()), (" | 12 ", "hevsim pcs"));
    assert_eq!(markers[1].pairs, vec![pair("n", "12")]);
    let f = |marker, key: &str, quoted: &str, command: &str| Figure {
        file: PathBuf::new(),
        line: 1,
        marker,
        command: command.to_owned(),
        key: key.to_owned(),
        quoted: quoted.to_owned(),
    };
    assert_eq!(
        updated(row, &f(1, "n", "12", "hevsim pcs"), "13"),
        r"| 1.5 <!-- figure: hevsim run \| x=1.5 --> | 13 <!-- figure: hevsim pcs \| n=13 --> |"
    );
    assert_eq!(
        updated(row, &f(0, "x", "1.5", "hevsim run"), "1.25"),
        r"| 1.25 <!-- figure: hevsim run \| x=1.25 --> | 12 <!-- figure: hevsim pcs \| n=12 --> |"
    );
    assert!(parse_markers("<!-- figure: hevsim run | a=1").is_empty(), "an unclosed marker");
    assert!(parse_markers("no marker here").is_empty());
    assert_eq!(rendered(&serde_json::json!(4.4949), "4.49"), "4.49");
    assert_eq!(rendered(&serde_json::json!(3600.0), "3600"), "3600");
    assert_eq!(rendered(&serde_json::json!(true), "true"), "true");
}

#[test]
fn quoted_figures_are_what_the_code_produces() {
    let figures = figures();
    assert!(figures.len() >= 5, "README and docs quote figures with markers: found {}", figures.len());
    let scratch = std::env::temp_dir().join(format!("hevsim-docs-figures-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let produced = produce_all(&figures, &scratch);
    let mut wrong = Vec::new();
    for f in &figures {
        let values = &produced[&f.command];
        let where_ = format!("{}:{}", f.file.strip_prefix(root()).unwrap_or(&f.file).display(), f.line);
        let value = values.get(&f.key).unwrap_or_else(|| panic!("{where_}: '{}' gives no '{}'", f.command, f.key));
        let text = std::fs::read_to_string(&f.file).unwrap();
        let line = text.lines().nth(f.line - 1).unwrap();
        let text_before = &parse_markers(line)[f.marker].text;
        assert!(
            text_before.contains(&f.quoted),
            "{where_}: the marker's {}={} is not in the text before it",
            f.key,
            f.quoted
        );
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
            lines[f.line - 1] = updated(&lines[f.line - 1], f, now);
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
