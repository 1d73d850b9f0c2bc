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
