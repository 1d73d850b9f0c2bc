//! The master through the FMI boundary and the same models in process give identical runs:
//! the importer passes every value through untouched, in the same order.

use crate::common;

use master::run;
use master::run::RunSpec;
use master::truck::{Strategy, Truck};

fn launch(in_process: bool, truck: Truck, strategy: Strategy) -> run::Summary {
    run::run(&RunSpec {
        strategy,
        in_process,
        ..common::run_spec(truck, "accel_0_60")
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
        let bits = |s: &master::run::Summary| s.audit.residual_fraction.map(f64::to_bits);
        assert!(bits(&fmi).is_some());
        assert_eq!(bits(&fmi), bits(&local));
    }
}
