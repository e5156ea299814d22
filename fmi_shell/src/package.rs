//! Writes an `.fmu` archive: `modelDescription.xml`, `binaries/linux64/<id>.so`,
//! `resources/`, `documentation/index.html`. Entries are written in a fixed order with a
//! fixed timestamp and permissions, so the same sources give the same archive bytes.

use std::io::Write;
use std::path::Path;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::{description, FmuInfo};

/// The platform folder of the binary (FMI 2.0 §2.4 names).
pub const PLATFORM: &str = if cfg!(all(target_os = "linux", target_pointer_width = "64")) {
    "linux64"
} else if cfg!(all(target_os = "windows", target_pointer_width = "64")) {
    "win64"
} else if cfg!(target_os = "macos") {
    "darwin64"
} else {
    "unknown"
};

/// File extension of a shared library on this platform.
pub const LIBRARY_EXTENSION: &str = std::env::consts::DLL_EXTENSION;

/// The archive entries (name, bytes) of the FMU, in archive order.
pub fn entries(info: &FmuInfo, binary: &Path, workspace_root: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let read = |p: &Path| std::fs::read(p).map_err(|e| format!("cannot read {}: {e}", p.display()));
    let mut out = vec![
        ("modelDescription.xml".to_owned(), description::model_description(info)?.into_bytes()),
        (format!("binaries/{PLATFORM}/{}.{LIBRARY_EXTENSION}", info.model_identifier), read(binary)?),
        ("documentation/index.html".to_owned(), description::documentation(info).into_bytes()),
    ];
    for (name, source) in info.resources {
        out.push((format!("resources/{name}"), read(&workspace_root.join(source))?));
    }
    Ok(out)
}

/// Writes the FMU archive to `out`.
pub fn write_fmu(info: &FmuInfo, binary: &Path, workspace_root: &Path, out: &Path) -> Result<(), String> {
    write_archive(entries(info, binary, workspace_root)?, out)
}

/// Writes `entries` (name, bytes) in their order to the zip archive `out`, with a fixed
/// timestamp and fixed permissions (755 for binaries, 644 otherwise).
pub fn write_archive(entries: Vec<(String, Vec<u8>)>, out: &Path) -> Result<(), String> {
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let file = std::fs::File::create(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut zip = ZipWriter::new(file);
    for (name, bytes) in entries {
        let mode = if name.starts_with("binaries/") { 0o755 } else { 0o644 };
        let options = SimpleFileOptions::default()
            .compression_method(CompressionMethod::Deflated)
            .last_modified_time(DateTime::default())
            .unix_permissions(mode);
        zip.start_file(name.as_str(), options).map_err(|e| format!("{}: {e}", out.display()))?;
        zip.write_all(&bytes).map_err(|e| format!("{}: {e}", out.display()))?;
    }
    zip.finish().map_err(|e| format!("{}: {e}", out.display()))?;
    Ok(())
}

/// The command-line tool each FMU crate ships as `<id>-fmu`:
///
/// - `describe DIR`: writes `DIR/<id>.xml` and `DIR/fmi3/<id>.xml`, the FMI 2.0 and 3.0
///   modelDescription.xml committed in the repo;
/// - `package BINARY OUT.fmu [ROOT]`: writes the FMU archive (resources relative to ROOT,
///   default: the current folder);
/// - `package3 BINARY OUT.fmu ROOT`: the same as an FMI 3.0 FMU ([`crate::fmi3::package`]);
/// - `check`: checks the variable table and prints the GUID.
pub fn tool_main(info: &FmuInfo) -> std::process::ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let result = match args.as_slice() {
        ["describe", dir] => describe(info, Path::new(dir)),
        ["package3", binary, out, root] => {
            crate::fmi3::package::write_fmu(info, Path::new(binary), Path::new(root), Path::new(out))
        }
        ["package", binary, out] => write_fmu(info, Path::new(binary), Path::new("."), Path::new(out)),
        ["package", binary, out, root] => write_fmu(info, Path::new(binary), Path::new(root), Path::new(out)),
        ["check"] => {
            let problems = crate::variables::check_table(info.variables);
            if problems.is_empty() {
                println!(
                    "{} {}: {} variables, table ok",
                    info.model_identifier,
                    description::guid(info),
                    info.variables.len()
                );
                Ok(())
            } else {
                Err(problems.join("\n"))
            }
        }
        _ => Err(format!(
            "usage: {id}-fmu describe DIR | package BINARY OUT.fmu [ROOT] | package3 BINARY OUT.fmu ROOT | check",
            id = info.model_identifier
        )),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{}-fmu: {e}", info.model_identifier);
            std::process::ExitCode::FAILURE
        }
    }
}

fn describe(info: &FmuInfo, dir: &Path) -> Result<(), String> {
    write_description(dir, info.model_identifier, &description::model_description(info)?)?;
    write_description(&dir.join("fmi3"), info.model_identifier, &crate::fmi3::description::model_description(info)?)
}

/// Writes `xml` to `DIR/<id>.xml`.
fn write_description(dir: &Path, id: &str, xml: &str) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = dir.join(format!("{id}.xml"));
    std::fs::write(&path, xml).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// What the packaging tests of both standards package: one output, one resource, a fake
/// binary.
#[cfg(test)]
pub(crate) mod fixture {
    use std::path::PathBuf;

    use crate::variables::{Causality, Variable};
    use crate::FmuInfo;

    const VARS: &[Variable] = &[Variable::real("y", Causality::Output, "output").unit("m")];

    /// An FMU named `id` with the documentation `documentation_html`.
    pub(crate) const fn info(id: &'static str, documentation_html: &'static str) -> FmuInfo {
        FmuInfo {
            resources: &[("data.txt", "data.txt")],
            documentation_html,
            ..FmuInfo::test_model(id, "packaging test", VARS)
        }
    }

    /// A fresh folder `name` (per process) with `lib.so` (not really ELF) and `data.txt`.
    pub(crate) fn sources(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("{name}_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("lib.so"), b"\x7fELF not really").unwrap();
        std::fs::write(dir.join("data.txt"), b"resource").unwrap();
        dir
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const INFO: FmuInfo = fixture::info("pkgtest", "<p>doc</p>");

    #[test]
    fn same_inputs_give_the_same_archive_bytes() {
        let dir = fixture::sources("fmi_shell_pkg");
        write_fmu(&INFO, &dir.join("lib.so"), &dir, &dir.join("a.fmu")).unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1100)); // a clock tick later
        write_fmu(&INFO, &dir.join("lib.so"), &dir, &dir.join("b.fmu")).unwrap();
        let (a, b) = (std::fs::read(dir.join("a.fmu")).unwrap(), std::fs::read(dir.join("b.fmu")).unwrap());
        assert_eq!(a, b);
        let names: Vec<String> = entries(&INFO, &dir.join("lib.so"), &dir).unwrap().into_iter().map(|e| e.0).collect();
        assert_eq!(
            names,
            [
                "modelDescription.xml",
                &format!("binaries/{PLATFORM}/pkgtest.{LIBRARY_EXTENSION}"),
                "documentation/index.html",
                "resources/data.txt"
            ]
        );
        let missing = write_fmu(&INFO, &dir.join("nope.so"), &dir, &dir.join("c.fmu")).unwrap_err();
        assert!(missing.contains("nope.so"), "{missing}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
