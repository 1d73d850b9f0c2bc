//! The energy audit closes whatever the communication step: the FMUs' internal integration must
//! not leak or invent energy when the master steps coarsely.

use crate::common;

use master::run;
use master::run::RunSpec;
use master::truck::Truck;

#[test]
fn the_hybrid_fuds_audit_closes_at_40_and_20_ms_steps() {
    // 0.2 % at 20 ms; at 40 ms the power shifts' 0.15 s torque phase and the engine's
    // engagements from neutral are resolved by four communication points only: 0.5 %.
    for (step, bound) in [(0.04, 5e-3), (0.02, 2e-3)] {
        let s = run::run(&RunSpec {
            step,
            ..common::run_spec(Truck::Hybrid, "udds")
        })
        .unwrap();
        let residual = s.audit.residual_fraction.expect("every term known");
        assert!(
            residual.abs() < bound,
            "at {step} s the audit misses {:.3} % of the fuel energy",
            100.0 * residual
        );
        assert!((s.miles - 7.45).abs() < 0.05, "{} miles", s.miles);
    }
}

/// Every numerical fallback a unit counts is read into the summary (0 in a sound run), and a
/// run with any fails its checks, saying which and what it means (issue 41, item 15): the
/// explicit steps of a singular implicit matrix and a pack driven past empty or full.
#[test]
fn a_run_with_a_numerical_fallback_says_so_and_is_not_trusted() {
    let s = run::run(&RunSpec {
        in_process: true,
        ..common::run_spec(Truck::Hybrid, "udds")
    })
    .unwrap();
    let names: Vec<&str> = s.fallbacks.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "battery.soc_held_steps",
            "driveline.explicit_steps",
            "vehicle.explicit_steps"
        ]
    );
    assert!(s.fallbacks.values().all(|&n| n == 0), "{:?}", s.fallbacks);
    assert!(s.trusted, "{:?}", s.warnings);
    let mut held = s.clone();
    held.fallbacks.insert("battery.soc_held_steps".into(), 3);
    let held = held.checked();
    assert!(!held.trusted);
    let w = held.warnings.iter().find(|w| w.contains("soc_held_steps"));
    assert!(
        w.is_some_and(|w| w.contains("= 3: 3 step(s) drove the pack past empty or full")),
        "{:?}",
        held.warnings
    );
}

/// The benchmark's physics reference is what the truck gives, to the bit: a change of physics
/// or numerics fails here until the reference moves in its own commit, with the reason (the
/// bench once tolerated 0.1 % where commits claimed bit-identity).
#[test]
fn the_physics_is_the_benchmarks_reference_to_the_bit() {
    use master::run::reference::{REFERENCE_FUEL_KG, REFERENCE_RESIDUAL};
    let s = run::run(&common::run_spec(Truck::Hybrid, "udds")).unwrap();
    let residual = s.audit.residual_fraction.unwrap();
    assert_eq!(
        (s.fuel_kg.to_bits(), residual.to_bits()),
        (REFERENCE_FUEL_KG.to_bits(), REFERENCE_RESIDUAL.to_bits()),
        "{:?} kg, residual {residual:?}",
        s.fuel_kg
    );
}
