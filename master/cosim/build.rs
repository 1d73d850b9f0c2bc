//! Compiles the variadic FMI logger shim (stable Rust cannot define a C variadic function).
fn main() {
    println!("cargo:rerun-if-changed=src/importer/logger.c");
    cc::Build::new()
        .file("src/importer/logger.c")
        .warnings(true)
        .compile("hevesim_fmi_logger");
}
