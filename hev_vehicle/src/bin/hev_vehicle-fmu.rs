//! `hev_vehicle-fmu describe DIR | package BINARY OUT.fmu [ROOT] | check`
fn main() -> std::process::ExitCode {
    fmi_shell::package::tool_main(&<hev_vehicle::VehiclePlant as fmi_shell::Model>::INFO)
}
