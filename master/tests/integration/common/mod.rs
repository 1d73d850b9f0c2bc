//! What the master's integration tests share: the packed FMUs and runs over them.

use master::run::RunSpec;
use master::truck::Truck;
use std::path::{Path, PathBuf};

/// The packed FMUs: `$HEVESIM_FMU_DIR` (tests/run sets it) or target/fmu.
pub fn fmu_dir() -> PathBuf {
    let dir = std::env::var_os("HEVESIM_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu"));
    assert!(
        dir.join("engine.fmu").is_file(),
        "{} has no FMUs: run `cargo xtask fmus` first (tests/run does)",
        dir.display()
    );
    dir
}

/// Every unit in the FMU folder by file stem: the six built-in ones and any other unit crate's,
/// found there rather than listed, so that no suite can miss one.
#[allow(dead_code)] // not every module walks every unit
pub fn units() -> Vec<String> {
    let mut units: Vec<String> = std::fs::read_dir(fmu_dir())
        .expect("the FMU folder")
        .filter_map(|e| {
            let path = e.ok()?.path();
            (path.extension()? == "fmu").then(|| path.file_stem()?.to_str().map(str::to_owned))?
        })
        .collect();
    units.sort();
    units
}

/// `truck` over `cycle` with the paper's strategy through the packed FMUs.
#[allow(dead_code)] // not every test binary runs trucks
pub fn run_spec(truck: Truck, cycle: &str) -> RunSpec {
    RunSpec::new(truck, cycle, &fmu_dir())
}
