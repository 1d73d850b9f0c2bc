//! Every FMU loads, initializes and steps in rust-fmi's importer (the `fmi` crate), an FMI 2.0
//! importer we did not write, with its start values: outputs finite, every call fmi2OK.

use crate::common;
use common::fmu_dir;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};

#[test]
fn every_fmu_steps_in_rust_fmi() {
    for name in &crate::common::units() {
        let path = fmu_dir().join(format!("{name}.fmu"));
        let md = cosim::importer::read_description(&path).unwrap();
        let outputs: Vec<u32> = md
            .model_variables
            .variables
            .iter()
            .filter(|v| {
                v.causality == model_description::Causality::Output
                    && v.value_kind().ok() == Some(model_description::ValueKind::Real)
            })
            .map(|v| v.value_reference)
            .collect();
        assert!(!outputs.is_empty(), "{name} has no Real outputs");
        let import: Fmi2Import = fmi::import::from_path(&path).unwrap();
        let mut inst = import.instantiate_cs(name, false, false).unwrap();
        inst.setup_experiment(None, 0.0, None).unwrap();
        inst.enter_initialization_mode().unwrap();
        inst.exit_initialization_mode().unwrap();
        for k in 0..100 {
            inst.do_step(k as f64 * 0.01, 0.01, true)
                .unwrap_or_else(|e| panic!("{name}: doStep {k}: {e:?}"));
        }
        let mut values = vec![f64::NAN; outputs.len()];
        inst.get_real(&outputs, &mut values).unwrap();
        assert!(values.iter().all(|v| v.is_finite()), "{name}: {values:?}");
        inst.terminate().unwrap();
    }
}
