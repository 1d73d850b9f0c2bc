//! What the master steps: anything with an FMI 2.0 co-simulation interface and a model
//! description — an imported FMU's [`Instance`], or a model running in this process.

use super::instance::{FmiError, Instance, StepEnd, Value};
use model_description::ModelDescription;

/// One steppable component, with the FMI 2.0 co-simulation calls the master makes.
pub trait Unit: Send {
    /// The instance name.
    fn name(&self) -> &str;
    /// Its model description (variables, units, structure).
    fn description(&self) -> &ModelDescription;
    /// Gets Reals by value reference into `out`.
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), FmiError>;
    /// Sets Reals by value reference.
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), FmiError>;
    /// Integers and Enumerations.
    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError>;
    /// Sets Integers and Enumerations by value reference.
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError>;
    /// Gets Booleans (0 or 1) by value reference into `out`.
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError>;
    /// Sets Booleans (0 or 1) by value reference.
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError>;
    /// Gets one String.
    fn get_string(&mut self, vr: u32) -> Result<String, FmiError>;
    /// Sets one String.
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), FmiError>;
    /// Sets one value of any type.
    fn set(&mut self, vr: u32, value: &Value) -> Result<(), FmiError>;
    /// Sets up the experiment and enters initialization mode.
    fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmiError>;
    /// Leaves initialization mode: the unit is ready to step.
    fn exit_initialization(&mut self) -> Result<(), FmiError>;
    /// One communication step from communication point `time` over `h`.
    fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, FmiError>;
    /// Ends the unit's run (fmi2Terminate); the unit can then only be read and freed.
    fn terminate(&mut self) -> Result<(), FmiError>;
    /// Saves the unit's whole state in `slot` (fmi2GetFMUstate), replacing what the slot held;
    /// the unit keeps its slots until it is freed.
    fn save_state(&mut self, slot: usize) -> Result<(), FmiError>;
    /// Puts the unit back in the state saved in `slot` (fmi2SetFMUstate).
    fn restore_state(&mut self, slot: usize) -> Result<(), FmiError>;
}

impl Unit for Instance {
    fn name(&self) -> &str {
        Instance::name(self)
    }
    fn description(&self) -> &ModelDescription {
        &self.fmu().description
    }
    #[inline]
    fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        Instance::get_real(self, vr, out)
    }
    #[inline]
    fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), FmiError> {
        Instance::set_real(self, vr, values)
    }
    #[inline]
    fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        Instance::get_integer(self, vr, out)
    }
    #[inline]
    fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        Instance::set_integer(self, vr, values)
    }
    #[inline]
    fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        Instance::get_boolean(self, vr, out)
    }
    #[inline]
    fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        Instance::set_boolean(self, vr, values)
    }
    fn get_string(&mut self, vr: u32) -> Result<String, FmiError> {
        Instance::get_string(self, vr)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), FmiError> {
        Instance::set_string(self, vr, value)
    }
    fn set(&mut self, vr: u32, value: &Value) -> Result<(), FmiError> {
        Instance::set(self, vr, value)
    }
    fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmiError> {
        Instance::enter_initialization(self, start, stop)
    }
    fn exit_initialization(&mut self) -> Result<(), FmiError> {
        Instance::exit_initialization(self)
    }
    #[inline]
    fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, FmiError> {
        Instance::do_step(self, time, h)
    }
    fn terminate(&mut self) -> Result<(), FmiError> {
        Instance::terminate(self)
    }
    fn save_state(&mut self, slot: usize) -> Result<(), FmiError> {
        Instance::save_state(self, slot)
    }
    fn restore_state(&mut self, slot: usize) -> Result<(), FmiError> {
        Instance::restore_state(self, slot)
    }
}
