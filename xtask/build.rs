//! The unit crates the packager builds and packs: every dependency of xtask named `fmu-*` (each
//! names its model `FmuUnit` through `fmi_export::export_fmu!`). `cargo xtask new-unit` adds a
//! new crate here, and a test holds the list to the workspace's `fmu-*` crates.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let manifest = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let toml = manifest.join("Cargo.toml");
    println!("cargo:rerun-if-changed={}", toml.display());
    let text = std::fs::read_to_string(&toml).expect("xtask's Cargo.toml");
    let doc: toml::Table = text.parse().expect("xtask's Cargo.toml parses");
    let mut units: Vec<&String> = doc["dependencies"]
        .as_table()
        .expect("a [dependencies] table")
        .keys()
        .filter(|k| k.starts_with("fmu-"))
        .collect();
    units.sort();
    let mut code = String::from(
        "/// Every unit crate xtask depends on, by package name: (package, file stem, model info, model description).\n\
         pub fn crates() -> Vec<crate::FmuCrate> {\n    use fmi_export::FmuModel;\n    vec![\n",
    );
    for package in units {
        let krate = package.replace('-', "_");
        let stem = package.trim_start_matches("fmu-").replace('-', "_");
        writeln!(
            code,
            "        crate::FmuCrate {{ package: {package:?}, file_stem: {stem:?}, info: {krate}::FmuUnit::info(), model_description: fmi_export::model_description_xml::<{krate}::FmuUnit> }},"
        )
        .unwrap();
    }
    code.push_str("    ]\n}\n");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("units.rs");
    std::fs::write(out, code).expect("OUT_DIR is writable");
}
