//! The energy audit closes whatever the communication step: the FMUs' internal integration must
//! not leak or invent energy when the master steps coarsely.

mod common;

use master::truck::{self, RunSpec, Truck};

#[test]
fn the_hybrid_fuds_audit_closes_at_40_and_20_ms_steps() {
    for step in [0.04, 0.02] {
        let s = truck::run(&RunSpec {
            step,
            ..common::run_spec(Truck::Hybrid, "udds")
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
