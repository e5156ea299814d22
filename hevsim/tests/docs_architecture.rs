//! `docs/architecture.md` stays true to the code (issue #14 item 7): every function, type,
//! macro, module and crate it names in backticks is declared somewhere in the sources, every
//! FMI function it names is exported by the shell, every FMI variable it names is in a
//! variable table, and every file or folder it names exists. A rename that leaves the page
//! behind fails here with the name and its line.

// Test helpers may unwrap: a failure there is a failed test.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The Rust sources of the workspace and of the Python package (not `target/`, not this
/// test).
fn rust_sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            if !(name == "target" || name.starts_with('.') || name == "node_modules") {
                rust_sources(&path, out);
            }
        } else if name.ends_with(".rs") && name != "docs_architecture.rs" {
            // (not this file: its own examples of missing names would count as present)
            out.push(path);
        }
    }
}

fn is_ident_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

fn identifiers(line: &str) -> Vec<&str> {
    line.split(|c: char| !is_ident_char(c)).filter(|w| !w.is_empty()).collect()
}

/// What the sources declare and what they spell out.
struct Sources {
    /// Names after `fn`, `struct`, `enum`, `trait`, `type`, `mod`, `const`, `static` and
    /// `macro_rules!`, plus module files (`observe.rs`, `ffi/mod.rs`).
    declared: BTreeSet<String>,
    /// Identifiers in string literals (the variable tables' names).
    quoted: BTreeSet<String>,
    /// All of it, for the FMI function names the export macros spell out.
    text: String,
}

fn sources() -> Sources {
    let mut files = Vec::new();
    rust_sources(&root(), &mut files);
    assert!(files.len() > 50, "found only {} Rust files under {}", files.len(), root().display());
    let (mut declared, mut quoted, mut text) = (BTreeSet::new(), BTreeSet::new(), String::new());
    for file in &files {
        let stem = file.file_stem().unwrap().to_string_lossy().into_owned();
        if stem == "mod" {
            let parent = file.parent().unwrap().file_name().unwrap();
            declared.insert(parent.to_string_lossy().into_owned());
        } else {
            declared.insert(stem);
        }
        let body = std::fs::read_to_string(file).unwrap();
        for line in body.lines() {
            let words = identifiers(line);
            for pair in words.windows(2) {
                if matches!(
                    pair[0],
                    "fn" | "struct" | "enum" | "trait" | "type" | "mod" | "const" | "static" | "macro_rules"
                ) {
                    declared.insert(pair[1].to_owned());
                }
            }
            for (k, literal) in line.split('"').enumerate() {
                if k % 2 == 1 && !literal.is_empty() && literal.chars().all(is_ident_char) {
                    quoted.insert(literal.to_owned());
                }
            }
        }
        text.push_str(&body);
    }
    Sources { declared, quoted, text }
}

/// Spans in backticks that name no code item: prose, placeholders, commands, outputs.
const NOT_CODE: &[&str] = &["crate::module::item", "grep", "<=", "=>", "hevsim run", "summary.json", "t + h"];

fn is_camel(s: &str) -> bool {
    s.starts_with(|c: char| c.is_ascii_uppercase())
}

/// Why `span` (a backticked name on the page) is not found, or `None` if it is.
fn missing(span: &str, src: &Sources) -> Option<String> {
    // `fmi2DoStep(plant, t, h)`, `read_inputs(io)`, `export_fmi3!`: the name before the call.
    let name = span.split('(').next().unwrap_or(span).trim_end_matches('!');
    if name.starts_with("fmi2") || name.starts_with("fmi3") {
        // `fmi2…`, `fmi2Get…`: the family, named on the page by its prefix.
        let stem = name.trim_end_matches('…');
        return (!src.text.contains(stem)).then(|| format!("no FMI function {stem}… in the sources"));
    }
    if !name.chars().all(|c| is_ident_char(c) || c == ':') || name.len() < 2 {
        return None; // a list of variables, a formula or one-letter symbol: not a name
    }
    let segments: Vec<&str> = name.split("::").collect();
    for (k, segment) in segments.iter().enumerate() {
        let last = k + 1 == segments.len();
        let found = if k == 0 && root().join(segment).join("Cargo.toml").is_file() {
            true // a crate, named by its folder
        } else if is_camel(segment) && segments.len() == 1 && !src.declared.contains(*segment) {
            // `GetInteger`, `SetBoolean`: the page's short form of fmi2GetInteger …
            src.text.contains(&format!("fmi2{segment}"))
        } else if last && segments.len() == 1 && !src.declared.contains(*segment) {
            // A single snake_case name: a function, or an FMI variable of a table.
            src.quoted.contains(*segment)
        } else {
            src.declared.contains(*segment)
        };
        if !found {
            return Some(format!("`{segment}` (of `{span}`) is declared nowhere in the sources"));
        }
    }
    None
}

/// Words on the page that name a file or folder of the tree (`hev_pcs/src/follower.rs`,
/// `scripts/build-fmus`, `hevsim/`).
fn named_paths(line: &str) -> Vec<String> {
    line.split(|c: char| c.is_whitespace() || "`(),;:".contains(c))
        .map(|w| w.trim_end_matches('.'))
        .filter(|w| {
            w.contains('/')
                && w.starts_with(|c: char| c.is_ascii_lowercase())
                && (w.ends_with(".rs")
                    || w.ends_with(".md")
                    || w.ends_with(".toml")
                    || w.ends_with('/')
                    || w.starts_with("scripts/"))
        })
        .map(str::to_owned)
        .collect()
}

#[test]
fn every_name_on_the_architecture_page_is_in_the_code() {
    let page = root().join("docs").join("architecture.md");
    let text = std::fs::read_to_string(&page).unwrap();
    let src = sources();
    let (mut problems, mut checked) = (Vec::new(), 0);
    for (n, line) in text.lines().enumerate() {
        for (k, span) in line.split('`').enumerate() {
            if k % 2 == 0 || span.is_empty() || NOT_CODE.contains(&span) {
                continue;
            }
            checked += 1;
            if let Some(why) = missing(span, &src) {
                problems.push(format!("docs/architecture.md:{}: {why}", n + 1));
            }
        }
        for path in named_paths(line) {
            checked += 1;
            if !root().join(&path).exists() {
                problems.push(format!("docs/architecture.md:{}: `{path}` does not exist", n + 1));
            }
        }
    }
    assert!(checked > 60, "only {checked} names checked: has the page lost its names?");
    assert!(problems.is_empty(), "the architecture page names what the code no longer has:\n{}", problems.join("\n"));
}

/// The check is not vacuous: a renamed function, a type that is gone, a variable no table
/// has, an FMI function no shell exports are each reported.
#[test]
fn names_that_are_not_in_the_code_are_reported() {
    let src = sources();
    for span in
        ["Plant::stepp", "Plnt::step", "hev_plant::Nothing::step", "no_such_variable_x", "fmi2Undefined", "GetNothing"]
    {
        assert!(missing(span, &src).is_some(), "{span} passed as present");
    }
    for span in [
        "Plant::step",
        "hev_pcs::Follower::follow",
        "read_inputs(io)",
        "export_fmi3!",
        "pcs_soc_plan",
        "GetInteger",
        "fmi2Get…",
    ] {
        assert_eq!(missing(span, &src), None, "{span}");
    }
    assert_eq!(
        named_paths("see hev_pcs/src/follower.rs: and start/stop, hevsim/ (x)"),
        ["hev_pcs/src/follower.rs", "hevsim/"]
    );
}

/// One row of the page's crate table.
#[derive(Debug)]
struct CrateRow {
    line: usize,
    layer: u32,
    name: String,
    folder: String,
    uses: BTreeSet<String>,
}

/// The rows of the table under "## Crates": `| layer | crate | folder | what | uses |`.
fn crate_table(page: &str) -> Vec<CrateRow> {
    let unquote = |s: &str| s.trim().trim_matches('`').to_owned();
    let section = page.split("## Crates").nth(1).and_then(|s| s.split("\n## ").next()).unwrap_or("");
    let first = page.lines().position(|l| l.starts_with("## Crates")).unwrap_or(0);
    section
        .lines()
        .enumerate()
        .filter_map(|(k, l)| {
            let cells: Vec<&str> = l.trim().strip_prefix('|')?.strip_suffix('|')?.split('|').collect();
            let layer = cells.first()?.trim().parse().ok()?;
            let [_, name, folder, _, uses] = cells[..] else { return None };
            let uses = uses.split(',').map(unquote).filter(|u| !u.is_empty() && u != "—").collect();
            Some(CrateRow { line: first + k + 1, layer, name: unquote(name), folder: unquote(folder), uses })
        })
        .collect()
}

/// A crate's package name and the workspace crates of its `[dependencies]`.
fn cargo_dependencies(folder: &Path, workspace: &BTreeSet<String>) -> (String, BTreeSet<String>) {
    let text = std::fs::read_to_string(folder.join("Cargo.toml")).unwrap();
    let manifest: toml::Table = text.parse().unwrap();
    let name = manifest["package"]["name"].as_str().unwrap().to_owned();
    let deps = manifest
        .get("dependencies")
        .and_then(|d| d.as_table())
        .map(|d| d.keys().filter(|k| workspace.contains(*k)).cloned().collect())
        .unwrap_or_default();
    (name, deps)
}

#[test]
fn the_crate_table_is_the_dependency_graph_and_runs_only_down() {
    let page = std::fs::read_to_string(root().join("docs").join("architecture.md")).unwrap();
    let rows = crate_table(&page);
    let workspace: toml::Table = std::fs::read_to_string(root().join("Cargo.toml")).unwrap().parse().unwrap();
    let mut folders: Vec<String> = workspace["workspace"]["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| format!("{}/", m.as_str().unwrap()))
        .collect();
    folders.push("python/".into());
    let names: BTreeSet<String> = rows.iter().map(|r| r.name.clone()).collect();
    let mut in_table: Vec<String> = rows.iter().map(|r| r.folder.clone()).collect();
    in_table.sort();
    folders.sort();
    assert_eq!(in_table, folders, "the table's folders are not the workspace's crates and python/");
    let layer_of = |name: &str| rows.iter().find(|r| r.name == name).map(|r| r.layer);
    let mut problems = Vec::new();
    for row in &rows {
        let (package, deps) = cargo_dependencies(&root().join(&row.folder), &names);
        if package != row.name {
            problems.push(format!("line {}: {} is package {package}", row.line, row.folder));
        }
        if deps != row.uses {
            problems.push(format!(
                "line {}: {} uses {deps:?} (Cargo.toml), the page says {:?}",
                row.line, row.name, row.uses
            ));
        }
        for dep in &deps {
            if !matches!(layer_of(dep), Some(l) if l < row.layer) {
                problems.push(format!(
                    "line {}: {} (layer {}) uses {dep} of layer {:?}",
                    row.line,
                    row.name,
                    row.layer,
                    layer_of(dep)
                ));
            }
        }
    }
    assert!(problems.is_empty(), "docs/architecture.md, crate table:\n{}", problems.join("\n"));
}

/// The table reader takes layer, crate, folder and uses from each row of the section (a
/// "—" is no use) and nothing from the sections after it.
#[test]
fn the_crate_table_reader_sees_a_wrong_row() {
    let page = "## Crates\n| layer | crate | folder | what | uses |\n|---|---|---|---|---|\n\
                | 0 | `a` | `a/` | x | — |\n| 1 | `b` | `b/` | y, with a comma-free text | `a`, `c` |\n## Next\n| 9 | `z` | `z/` | no | — |\n";
    let rows = crate_table(page);
    assert_eq!(rows.len(), 2, "{rows:?}");
    assert_eq!((rows[1].layer, rows[1].name.as_str(), rows[1].folder.as_str()), (1, "b", "b/"));
    assert_eq!(rows[1].uses, BTreeSet::from(["a".to_owned(), "c".to_owned()]));
    assert!(rows[0].uses.is_empty());
}
