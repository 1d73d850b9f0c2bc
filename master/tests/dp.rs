//! The truck DP on the simplified model, from the packed FMUs' own data.

mod common;
use common::fmu_dir;

use master::optimal::{rule_based, solve, solve_to, HybridDp, HybridModel, Penalties};
use master::truck::{self, RunSpec, Strategy, Truck};
use std::path::{Path, PathBuf};

/// The first 300 s of FUDS (the first hill, to 56 mph, and back) as a cycle file in `dir`.
fn first_300_s_file(dir: &Path) -> PathBuf {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let full = fmu_controller::DriveCycle::load("udds", &data).unwrap();
    let csv = dir.join("part.csv");
    let rows: Vec<String> = (0..=300)
        .map(|t| format!("{t},{}", full.speed(t as f64)))
        .collect();
    std::fs::write(&csv, format!("time_s,speed_m_s\n{}\n", rows.join("\n"))).unwrap();
    csv
}

fn first_300_s() -> fmu_controller::DriveCycle {
    let dir = tempfile::tempdir().unwrap();
    fmu_controller::DriveCycle::from_csv(&first_300_s_file(dir.path()), "part").unwrap()
}

#[test]
fn the_dp_is_charge_sustaining_and_grid_converged() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let cycle = first_300_s();
    let problem = |n| HybridDp::for_cycle(&model, &cycle, n, 21);
    let (fine, plan) = solve(&problem(1001), 0.6, None).unwrap();
    let (finer, _) = solve(&problem(2001), 0.6, None).unwrap();
    for r in [&fine, &finer] {
        // At least the initial SOC, and no more than one grid spacing above it.
        assert!(
            r.soc_end >= 0.6 - 1e-9 && r.soc_end < 0.6 + 4e-4,
            "final SOC {}",
            r.soc_end
        );
    }
    assert!(
        fine.fuel_kg > 0.1 && fine.fuel_kg < 1.0,
        "{} kg",
        fine.fuel_kg
    );
    assert!(plan.iter().all(|s| (0.4..=0.8).contains(&s.soc)));
    // Once the grid resolves one stage's SOC change (≈ 4e-4), halving its spacing changes little.
    let change = (finer.fuel_kg / fine.fuel_kg - 1.0).abs();
    assert!(
        change < 0.01,
        "1001 points {} kg vs 2001 points {} kg",
        fine.fuel_kg,
        finer.fuel_kg
    );
}

#[test]
fn the_dp_beats_the_rules_on_the_same_simplified_model() {
    let model = HybridModel::load(&fmu_dir()).unwrap();
    let mut problem = HybridDp::for_cycle(&model, &first_300_s(), 1001, 21);
    let c = fmu_controller::ControllerParams::default();
    let rules = rule_based(&problem, &model, &c.thresholds, c.engine_min_on_time, 0.6);
    assert_eq!(rules.infeasible_stages, 0);
    let no_worse = dp::Target {
        lo: rules.soc_end,
        hi: f64::INFINITY,
    };
    let (dp, _) = solve_to(&problem, 0.6, no_worse, None).unwrap();
    assert!(dp.soc_end >= rules.soc_end - 1e-9);
    // On the objective both pay (fuel + the same shift and start penalties), and on fuel alone
    // once the penalties are dropped: the rules' trajectory is one the DP could have taken.
    assert!(
        dp.cost_kg < rules.cost_kg,
        "DP {} kg vs rules {} kg",
        dp.cost_kg,
        rules.cost_kg
    );
    problem.set_penalties(Penalties {
        shift: 0.0,
        start: 0.0,
    });
    let rules = rule_based(&problem, &model, &c.thresholds, c.engine_min_on_time, 0.6);
    let (fuel_only, _) = solve_to(&problem, 0.6, no_worse, None).unwrap();
    assert!(
        fuel_only.fuel_kg < rules.fuel_kg,
        "DP {} kg vs rules {} kg",
        fuel_only.fuel_kg,
        rules.fuel_kg
    );
}

#[test]
fn the_replayed_policy_keeps_the_full_truck_on_the_planned_soc() {
    let dir = fmu_dir();
    let model = HybridModel::load(&dir).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let cycle_file = first_300_s_file(tmp.path());
    let cycle = fmu_controller::DriveCycle::from_csv(&cycle_file, "part").unwrap();
    let policy = tmp.path().join("policy.bin");
    let (dp, plan) = solve(
        &HybridDp::for_cycle(&model, &cycle, 1001, 41),
        0.6,
        Some(&policy),
    )
    .unwrap();
    let results = tmp.path().join("replay.csv");
    let spec = RunSpec {
        strategy: Strategy::Dp,
        output: Some((results.clone(), 1.0)),
        overrides: vec![format!("controller.dp_policy_file={}", policy.display())],
        ..RunSpec::new(Truck::Hybrid, &cycle_file.display().to_string(), &dir)
    };
    let run = truck::run(&spec).unwrap();
    let mut reader = csv::Reader::from_path(&results).unwrap();
    let column = reader
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "battery.soc")
        .unwrap();
    let mut worst: (f64, usize) = (0.0, 0);
    for (k, row) in reader.records().enumerate().take(plan.len()) {
        let soc: f64 = row.unwrap()[column].parse().unwrap();
        let off = soc - plan[k].soc;
        if off.abs() > worst.0.abs() {
            worst = (off, k);
        }
    }
    // Over FUDS the replay stays within 0.0050 of the plan; on this piece 0.0073, at the
    // 196–207 s climb to 47 mph where the engine is at full load in both and only the full
    // model's slower shifts (0.4 s without torque, the motor covering) draw the battery more.
    assert!(
        worst.0.abs() <= 0.008,
        "replayed SOC off the plan by {:.4} at {} s",
        worst.0,
        worst.1
    );
    assert!((run.soc_end - dp.soc_end).abs() <= 0.005);
    // The full model burns more than the plan (starts, shifts, the driver's corrections) but
    // not wildly more.
    assert!(
        run.fuel_kg > dp.fuel_kg && run.fuel_kg < 1.15 * dp.fuel_kg,
        "replay {} kg vs plan {} kg",
        run.fuel_kg,
        dp.fuel_kg
    );
}
