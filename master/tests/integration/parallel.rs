//! Instances of the same FMUs on several threads of one process give exactly the serial results:
//! the FMUs and the master keep no global state between instances.

use crate::common;

use master::run;
use master::run::RunSpec;
use master::truck::Truck;

fn launch(truck: Truck, soc: f64) -> RunSpec {
    RunSpec {
        soc_initial: soc,
        ..common::run_spec(truck, "accel_0_60")
    }
}

#[test]
fn four_runs_on_four_threads_equal_the_same_runs_in_series() {
    let specs = [
        launch(Truck::Hybrid, 0.6),
        launch(Truck::Hybrid, 0.55),
        launch(Truck::Conventional, 0.6),
        launch(Truck::Hybrid, 0.6),
    ];
    let serial: Vec<_> = specs.iter().map(|s| run::run(s).unwrap()).collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = specs
            .iter()
            .map(|s| scope.spawn(move || run::run(s).unwrap()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (a, b) in serial.iter().zip(&parallel) {
        assert_eq!(a.fuel_kg.to_bits(), b.fuel_kg.to_bits());
        assert_eq!(a.soc_end.to_bits(), b.soc_end.to_bits());
        assert_eq!(a.launch_time, b.launch_time);
    }
    // The runs differ from each other, so equal results are not a coincidence.
    assert_ne!(serial[0].fuel_kg, serial[1].fuel_kg);
    assert_eq!(serial[0].fuel_kg.to_bits(), serial[3].fuel_kg.to_bits());
}
