//! The committed FMI 3.0 modelDescription.xml against the variable table (docs/fmi3.md).

use fmi_shell::Model;
use hev_hcu::Hcu;

#[test]
fn committed_fmi3_model_description_matches_the_table() {
    let generated = fmi_shell::fmi3::description::model_description(&Hcu::INFO).unwrap();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../modelDescription/fmi3/hev_hcu.xml");
    let committed = std::fs::read_to_string(path).unwrap();
    assert!(generated == committed, "{path} is stale: run scripts/update-model-description");
}

#[test]
fn fmi3_identity_is_the_fmi2_identity() {
    let xml = fmi_shell::fmi3::description::model_description(&Hcu::INFO).unwrap();
    let guid = fmi_shell::description::guid(&Hcu::INFO);
    assert!(xml.contains(&format!("instantiationToken=\"{guid}\"")));
}
