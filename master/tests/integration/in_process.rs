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

#[test]
fn a_saved_state_restored_runs_on_as_it_ran_through_the_fmus_and_in_process() {
    for in_process in [false, true] {
        let spec = RunSpec {
            in_process,
            ..common::run_spec(Truck::Hybrid, "udds")
        };
        let mut t = run::start(&spec).unwrap();
        let step = |t: &mut run::Started, n: usize| {
            for _ in 0..n {
                run::step_within_cycle(&mut t.sim, None).unwrap();
            }
            (t.fuel_used(), t.soc(), t.speed_behind(), t.sim.time)
        };
        // Into the first hill, the engine running: save, go on 3 s, come back, go on again.
        step(&mut t, 3000);
        t.sim.save_state(0).unwrap();
        let first = step(&mut t, 300);
        assert!(first.0 > 0.0, "fuel burnt by 33 s");
        t.sim.restore_state(0).unwrap();
        assert_eq!(t.sim.time, 30.0);
        let again = step(&mut t, 300);
        assert_eq!(
            format!("{first:?}"),
            format!("{again:?}"),
            "in process: {in_process}"
        );
        // A slot never saved is refused, naming it.
        let e = t.sim.restore_state(3).unwrap_err().to_string();
        assert!(e.contains("no state was saved in slot 3"), "{e}");
    }
}

#[test]
fn the_lithium_ion_unit_swapped_in_runs_in_process_as_through_its_fmu() {
    let dir = master::truck::swap::stage(
        &common::fmu_dir(),
        &["battery=li_ion".to_string()],
        &[Truck::Hybrid],
    )
    .unwrap()
    .dir;
    let run = |in_process: bool| {
        run::run(&RunSpec {
            in_process,
            ..RunSpec::new(Truck::Hybrid, "accel_0_60", &dir)
        })
        .unwrap()
    };
    let (fmi, local) = (run(false), run(true));
    assert!(fmi.fuel_kg > 0.05, "{} kg", fmi.fuel_kg);
    assert_eq!(fmi.fuel_kg.to_bits(), local.fuel_kg.to_bits());
    assert_eq!(fmi.soc_end.to_bits(), local.soc_end.to_bits());
}

#[test]
fn a_folder_of_units_not_the_compiled_models_is_refused_by_what_runs_those_models() {
    // An engine that is another unit (another declaration, another GUID), no manifest saying so.
    let dir = tempfile::tempdir().unwrap();
    for entry in std::fs::read_dir(common::fmu_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "fmu") {
            std::fs::copy(&path, dir.path().join(path.file_name().unwrap())).unwrap();
        }
    }
    std::fs::copy(dir.path().join("motor.fmu"), dir.path().join("engine.fmu")).unwrap();
    let e = run::run(&RunSpec {
        in_process: true,
        ..RunSpec::new(Truck::Conventional, "accel_0_60", dir.path())
    })
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("engine.fmu is another build of the engine") && e.contains("a run in process"),
        "{e}"
    );
    let e = master::optimal::HybridModel::load(dir.path())
        .err()
        .unwrap();
    assert!(
        e.contains("the DP's simplified model runs the models compiled into this hevesim"),
        "{e}"
    );
}
