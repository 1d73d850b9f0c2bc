//! The truck DP on the simplified model, from the packed FMUs' own data.

use master::optimal::{solve, HybridModel};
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

/// The first 300 s of FUDS (the first hill, to 56 mph, and back), as a user cycle file.
fn first_300_s() -> fmu_controller::DriveCycle {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let full = fmu_controller::DriveCycle::load("udds", &data).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("part.csv");
    let rows: Vec<String> = (0..=300)
        .map(|t| format!("{t},{}", full.speed(t as f64)))
        .collect();
    std::fs::write(&csv, format!("time_s,speed_m_s\n{}\n", rows.join("\n"))).unwrap();
    fmu_controller::DriveCycle::from_csv(&csv, "part").unwrap()
}

#[test]
fn the_dp_is_charge_sustaining_and_grid_converged() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let cycle = first_300_s();
    let (fine, socs) = solve(&model, &cycle, 0.6, 1001, 21, None).unwrap();
    let (finer, _) = solve(&model, &cycle, 0.6, 2001, 21, None).unwrap();
    for r in [&fine, &finer] {
        assert!(
            (r.soc_end - 0.6).abs() <= 1e-3 + 1e-9,
            "final SOC {}",
            r.soc_end
        );
    }
    assert!(
        fine.fuel_kg > 0.1 && fine.fuel_kg < 1.0,
        "{} kg",
        fine.fuel_kg
    );
    assert!(socs.iter().all(|s| (0.4..=0.8).contains(s)));
    // Once the grid resolves one stage's SOC change (≈ 4e-4), halving its spacing changes little.
    let change = (finer.fuel_kg / fine.fuel_kg - 1.0).abs();
    assert!(
        change < 0.01,
        "1001 points {} kg vs 2001 points {} kg",
        fine.fuel_kg,
        finer.fuel_kg
    );
}
