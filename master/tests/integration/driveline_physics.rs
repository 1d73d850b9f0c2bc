//! The driveline's physics over whole cycles: no converter table the loader accepts makes the
//! truck diverge, and the shift schedule keeps the V8 inside its measured map.

use crate::common;

use master::run;
use master::run::{RunSpec, Summary};
use master::truck::Truck;
use std::path::Path;

fn run(truck: Truck, cycle: &str, overrides: &[String]) -> Summary {
    let spec = RunSpec {
        overrides: overrides.to_vec(),
        ..common::run_spec(truck, cycle)
    };
    run::run(&spec).unwrap_or_else(|e| panic!("{truck:?} over {cycle} with {overrides:?}: {e}"))
}

fn assert_sane(s: &Summary, what: &str, residual: f64) {
    assert!(
        s.fuel_kg.is_finite() && s.fuel_kg > 0.5 && s.fuel_kg < 10.0,
        "{what}: {} kg of fuel",
        s.fuel_kg
    );
    // A converter of half the capacity (K × 2) is too loose to follow the cycle everywhere.
    assert!((s.miles - 7.45).abs() < 0.3, "{what}: {} miles", s.miles);
    let closes = s.audit.residual_fraction.expect("every term known");
    assert!(
        closes.abs() < residual,
        "{what}: audit residual {:.3} %",
        100.0 * closes
    );
}

#[test]
fn fuds_runs_for_converters_from_0_45_to_2_times_the_capacity_factor() {
    for (truck, scales) in [
        (Truck::Conventional, &[0.45, 0.7, 1.4, 2.0][..]),
        (Truck::Hybrid, &[0.45, 2.0][..]),
    ] {
        for &k in scales {
            let set = [format!("driveline.converter_k_scale={k}")];
            let s = run(truck, "udds", &set);
            // A converter 2 to 5 times as stiff as the truck's loses up to 1 % of the audit
            // to the coupling of engine and driveline at 10 ms; it does not diverge.
            assert_sane(&s, &format!("{truck:?}, K x {k}"), 2e-2);
        }
    }
}

/// The shipped drive table up to speed ratio 0.9, then `rows` (speed ratio, torque ratio, K).
fn steep_table(dir: &Path, rows: &[&str]) -> std::path::PathBuf {
    let shipped =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/torque_converter_medium_duty.csv");
    let text = std::fs::read_to_string(&shipped).unwrap();
    let mut lines: Vec<&str> = text
        .lines()
        .filter(|l| {
            l.starts_with('#')
                || l.starts_with("speed_ratio")
                || l.split(',')
                    .next()
                    .and_then(|v| v.parse::<f64>().ok())
                    .is_some_and(|sr| sr <= 0.9)
        })
        .collect();
    lines.extend(rows);
    let path = dir.join("steep.csv");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    path
}

/// A coupling region as steep as the loader accepts (capacity twice the stall value at
/// SR 0.975, then to zero at SR 1): an explicit coupling of the engine to such a converter
/// oscillated; integrated against the converter's slope, both trucks run FUDS.
#[test]
fn fuds_runs_with_the_steepest_coupling_the_loader_accepts() {
    let dir = tempfile::tempdir().unwrap();
    // Stall K 7.2811: 1.5 and 2 times the stall capacity are K 5.945 and 5.149.
    let path = steep_table(dir.path(), &["0.95,1,5.945", "0.975,1,5.149"]);
    let set = [format!(
        "driveline.converter_drive_table={}",
        path.display()
    )];
    for truck in [Truck::Conventional, Truck::Hybrid] {
        let s = run(truck, "udds", &set);
        assert_sane(&s, &format!("{truck:?}, steep coupling"), 5e-3);
    }
}

/// Steeper than that is refused at initialization, with the file and the reason: a capacity
/// rising a hundredfold to SR 0.999 (of the kind that made the old driveline diverge to a
/// turbine speed of −8.8e14 rad/s), and a capacity within 4 × the stall value that falls to
/// zero over the last 0.5 % of slip.
#[test]
fn a_coupling_steeper_than_a_fluid_coupling_is_refused_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for (rows, reason) in [
        (
            &["0.95,1,6", "0.99,1,2", "0.999,1,1"][..],
            "times the stall capacity",
        ),
        (&["0.95,1,6", "0.995,1,4"][..], "per unit speed ratio"),
    ] {
        let path = steep_table(dir.path(), rows);
        let spec = RunSpec {
            overrides: vec![format!(
                "driveline.converter_drive_table={}",
                path.display()
            )],
            ..common::run_spec(Truck::Conventional, "udds")
        };
        let e = run::run(&spec).expect_err("refused").to_string();
        assert!(
            e.contains("steep.csv") && e.contains("stall capacity") && e.contains(reason),
            "{e}"
        );
    }
}

#[test]
fn the_v8_stays_within_its_measured_map_over_fuds_and_the_launch() {
    let above: f64 = ["udds", "accel_0_60"]
        .iter()
        .map(|c| {
            let o = run(Truck::Conventional, c, &[]).operation;
            assert_eq!(o.engine_governed_speed_rpm.map(f64::round), Some(2700.0));
            o.engine_seconds_above_governed_speed.unwrap()
        })
        .sum();
    assert!(above < 1.0, "{above} s above 2700 rpm, the map's end");
}

#[test]
fn shifts_are_counted_timed_and_their_clutch_energy_audited() {
    let s = run(Truck::Conventional, "udds", &[]);
    assert!(s.shifts > 40);
    // Each shift is a torque phase and an inertia phase: 0.15 + 0.4 s nominal.
    let per_shift = s.operation.shift_seconds / s.shifts as f64;
    assert!((0.3..0.9).contains(&per_shift), "{per_shift} s per shift");
    // Each shift's clutches dissipate the slip energy of an inertia phase: of the order of
    // ½·J_t·Δω² plus the input torque over the slip, 0.5–20 kJ, never nothing.
    let per_shift = s.audit.shift_losses / s.shifts as f64;
    assert!(
        (500.0..20e3).contains(&per_shift),
        "{per_shift} J per shift"
    );
}
