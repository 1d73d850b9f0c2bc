//! The energy audit closes whatever the communication step: the FMUs' internal integration must
//! not leak or invent energy when the master steps coarsely.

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

#[test]
fn the_hybrid_fuds_audit_closes_at_40_and_20_ms_steps() {
    for step in [0.04, 0.02] {
        let s = truck::run(&RunSpec {
            truck: Truck::Hybrid,
            strategy: Strategy::RuleBased,
            cycle: "udds".into(),
            soc_initial: 0.6,
            step,
            fmu_dir: fmu_dir(),
            output: None,
            progress: false,
            overrides: Vec::new(),
            in_process: false,
        })
        .unwrap();
        assert!(
            s.audit.residual_fraction.abs() < 2e-3,
            "at {step} s the audit misses {:.3} % of the fuel energy",
            100.0 * s.audit.residual_fraction
        );
        assert!((s.miles - 7.45).abs() < 0.05, "{} miles", s.miles);
    }
}
