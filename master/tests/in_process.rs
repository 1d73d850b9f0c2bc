//! The master through the FMI boundary and the same models in process give identical runs:
//! the importer passes every value through untouched, in the same order.

use master::truck::{self, RunSpec, Strategy, Truck};
use std::path::{Path, PathBuf};

fn fmu_dir() -> PathBuf {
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

fn launch(in_process: bool, truck: Truck, strategy: Strategy) -> truck::Summary {
    truck::run(&RunSpec {
        truck,
        strategy,
        cycle: "accel_0_60".into(),
        soc_initial: 0.6,
        step: 0.01,
        fmu_dir: fmu_dir(),
        output: None,
        progress: false,
        overrides: Vec::new(),
        in_process,
    })
    .unwrap()
}

#[test]
fn fmi_and_in_process_runs_are_bit_identical() {
    for (truck, strategy) in [
        (Truck::Conventional, Strategy::Conventional),
        (Truck::Hybrid, Strategy::RuleBased),
    ] {
        let (fmi, local) = (
            launch(false, truck, strategy),
            launch(true, truck, strategy),
        );
        assert!(fmi.fuel_kg > 0.1, "{truck:?} burnt {} kg", fmi.fuel_kg);
        assert_eq!(fmi.fuel_kg.to_bits(), local.fuel_kg.to_bits(), "{truck:?}");
        assert_eq!(fmi.miles.to_bits(), local.miles.to_bits(), "{truck:?}");
        assert_eq!(fmi.launch_time, local.launch_time, "{truck:?}");
        assert_eq!(
            fmi.audit.residual_fraction.to_bits(),
            local.audit.residual_fraction.to_bits()
        );
    }
}
