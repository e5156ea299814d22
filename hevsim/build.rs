//! Compiles the C shim that gives the FMUs a variadic `fmi2CallbackLogger` (Rust cannot
//! define C-variadic functions on stable).
fn main() {
    println!("cargo:rerun-if-changed=shim/logger.c");
    cc::Build::new().file("shim/logger.c").warnings(true).compile("hevsim_logger");
}
