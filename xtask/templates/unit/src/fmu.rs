//! {{description}} as an FMI 2.0 co-simulation FMU: its variables, declared once, bound to the
//! [`{{Name}}`] model.

use crate::model::{{{Name}}, {{Name}}Params};
use fmi_export::{Declare, FmuModel, LogSink, ModelInfo, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// FMU state: parameters, the input, the model once built, and the output.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct {{Name}}Fmu {
    params: {{Name}}Params,
    y_initial: f64,
    u: f64,
    model: Option<{{Name}}>,
    y: f64,
}

impl FmuModel for {{Name}}Fmu {
    fn info() -> ModelInfo {
        ModelInfo {
            model_name: "hevesim.{{Name}}",
            model_identifier: "{{identifier}}",
            description: "{{description}}",
            version: env!("CARGO_PKG_VERSION"),
            resources: &[],
            default_experiment: Some((0.0, 10.0, 0.01)),
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Declare::<Self>::default();
        let p = {{Name}}Params::default();
        vec![
            d.real("u", "1", "Input the output follows [1]")
                .input(0.0)
                .rw(|m| m.u, |m, v| m.u = v),
            d.real("y", "1", "Output, lagging the input by the time constant [1]")
                .output()
                .ro(|m| m.y),
            d.real("time_constant", "s", "Time constant of the lag [s]")
                .parameter(p.time_constant)
                .min(1e-9)
                .rw(|m| m.params.time_constant, |m, v| m.params.time_constant = v),
            d.real("y_initial", "1", "Output at the start time [1]")
                .parameter(0.0)
                .rw(|m| m.y_initial, |m, v| m.y_initial = v),
        ]
    }

    fn instantiate(_resources: &Path) -> Result<Self, String> {
        Ok({{Name}}Fmu {
            params: {{Name}}Params::default(),
            y_initial: 0.0,
            u: 0.0,
            model: None,
            y: 0.0,
        })
    }

    fn initialize(&mut self, _start_time: f64, _log: &LogSink) -> Result<(), String> {
        let model = {{Name}}::new(self.params.clone(), self.y_initial)?;
        self.y = model.output();
        self.model = Some(model);
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &LogSink) -> Result<(), StepError> {
        let model = self
            .model
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialized".into()))?;
        model.step(self.u, h);
        self.y = model.output();
        Ok(())
    }
}
