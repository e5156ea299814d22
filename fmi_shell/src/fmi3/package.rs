//! The FMI 3.0 `.fmu` archive: the FMI 2.0 archive's entries ([`crate::package::entries`]:
//! the same binary, resources and documentation) with the FMI 3.0 `modelDescription.xml`
//! and the binary under `binaries/<arch>-<os>/` (FMI 3.0 §2.5.1.4). Written by
//! [`crate::package::write_archive`], so the same sources give the same archive bytes.

use std::path::Path;

use crate::package::{entries, write_archive, LIBRARY_EXTENSION};
use crate::FmuInfo;

/// The archive entries (name, bytes) of the FMI 3.0 FMU, in archive order.
pub fn fmi3_entries(info: &FmuInfo, binary: &Path, workspace_root: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut out = entries(info, binary, workspace_root)?;
    let binary_name = format!("binaries/{}/{}.{LIBRARY_EXTENSION}", super::PLATFORM_TUPLE, info.model_identifier);
    for (name, bytes) in &mut out {
        if name == "modelDescription.xml" {
            *bytes = super::description::model_description(info)?.into_bytes();
        } else if name == "documentation/index.html" {
            *bytes = super::description::documentation(info).into_bytes();
        } else if name.starts_with("binaries/") {
            name.clone_from(&binary_name);
        }
    }
    Ok(out)
}

/// Writes the FMI 3.0 FMU archive to `out`.
pub fn write_fmu(info: &FmuInfo, binary: &Path, workspace_root: &Path, out: &Path) -> Result<(), String> {
    write_archive(fmi3_entries(info, binary, workspace_root)?, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::package::fixture;

    const INFO: FmuInfo = fixture::info("pkg3", "");

    #[test]
    fn the_archive_holds_the_3_0_description_and_the_same_binary() {
        let dir = fixture::sources("fmi_shell_pkg3");
        let e = fmi3_entries(&INFO, &dir.join("lib.so"), &dir).unwrap();
        let names: Vec<&str> = e.iter().map(|(n, _)| n.as_str()).collect();
        let binary = format!("binaries/{}/pkg3.{LIBRARY_EXTENSION}", crate::fmi3::PLATFORM_TUPLE);
        assert_eq!(names, ["modelDescription.xml", binary.as_str(), "documentation/index.html", "resources/data.txt"]);
        assert!(String::from_utf8_lossy(&e[0].1).contains(r#"fmiVersion="3.0""#));
        assert_eq!(e[1].1, b"\x7fELF not really");
        write_fmu(&INFO, &dir.join("lib.so"), &dir, &dir.join("a.fmu")).unwrap();
        write_fmu(&INFO, &dir.join("lib.so"), &dir, &dir.join("b.fmu")).unwrap();
        assert_eq!(std::fs::read(dir.join("a.fmu")).unwrap(), std::fs::read(dir.join("b.fmu")).unwrap());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
