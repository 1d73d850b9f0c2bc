//! A model driven from Rust the way the FMI functions drive it — declared start values
//! applied, variables by value reference, initialization, then steps — without the C boundary:
//! the baseline an importer's cost is measured against, and a way to run the very same models
//! inside a Rust program. A value is checked as fmi2SetReal and its kin check it (finite,
//! within the declared range, settable in the present state), so a model never sees in
//! process what its FMU would have refused.

use crate::catalog::Catalog;
use crate::core::apply_starts;
use crate::model::{FmuModel, StepError};
use crate::variables::{Access, Variable};
use crate::{LogSink, State};
use std::path::Path;

/// One instance of `M`, in this process.
pub struct InProcess<M: FmuModel> {
    model: M,
    catalog: &'static Catalog<M>,
    log: LogSink,
    /// In initialization mode (from `enter_initialization` to `exit_initialization`).
    initializing: bool,
    /// Values were set since the outputs were last computed (as the glue's `init_dirty`).
    dirty: bool,
    start_time: f64,
    /// The FMI state the calls have brought the model to: what may be set depends on it.
    state: State,
}

impl<M: FmuModel> InProcess<M> {
    /// Instantiates `M` with its data files from `resources` and applies the start values.
    pub fn new(resources: &Path, name: &str) -> Result<Self, String> {
        let catalog = Catalog::<M>::get()?;
        let mut model = M::instantiate(resources)?;
        apply_starts(&mut model, &catalog.variables);
        Ok(InProcess {
            model,
            catalog,
            log: LogSink::new(None, name, false),
            initializing: false,
            dirty: true,
            start_time: 0.0,
            state: State::Instantiated,
        })
    }

    /// The model description the FMU of `M` carries.
    pub fn description(&self) -> &'static model_description::ModelDescription {
        &self.catalog.description
    }

    fn access(&self, vr: u32) -> Option<&'static Access<M>> {
        self.catalog.variables.get(vr as usize).map(|v| &v.access)
    }

    /// The variable at `vr` if it may be set now, else why not (in the glue's words).
    fn settable(&self, vr: u32) -> Result<&'static Variable<M>, String> {
        let v = self
            .catalog
            .variables
            .get(vr as usize)
            .ok_or_else(|| format!("unknown value reference {vr}"))?;
        if !v.settable_in(self.state) {
            return Err(format!(
                "\"{}\" ({:?}, {:?}) cannot be set in state {}",
                v.name,
                v.causality,
                v.variability,
                self.state.name()
            ));
        }
        Ok(v)
    }

    /// The Real at `vr`; `None` if there is no Real there.
    #[inline]
    pub fn get_real(&self, vr: u32) -> Option<f64> {
        match self.access(vr)? {
            Access::Real { get, .. } => Some(get(&self.model)),
            _ => None,
        }
    }

    /// The Integer (or Enumeration) at `vr`.
    #[inline]
    pub fn get_integer(&self, vr: u32) -> Option<i32> {
        match self.access(vr)? {
            Access::Integer { get, .. } => Some(get(&self.model)),
            _ => None,
        }
    }

    /// The Boolean at `vr`.
    #[inline]
    pub fn get_boolean(&self, vr: u32) -> Option<bool> {
        match self.access(vr)? {
            Access::Boolean { get, .. } => Some(get(&self.model)),
            _ => None,
        }
    }

    /// The String at `vr`.
    pub fn get_string(&self, vr: u32) -> Option<&str> {
        match self.access(vr)? {
            Access::String { get, .. } => Some(get(&self.model)),
            _ => None,
        }
    }

    /// Sets the Real at `vr`, checked as fmi2SetReal checks it; the error names the variable.
    #[inline]
    pub fn set_real(&mut self, vr: u32, x: f64) -> Result<(), String> {
        let v = self.settable(vr)?;
        match v.access {
            Access::Real { set: Some(set), .. } => {
                v.check_real(x)
                    .map_err(|why| format!("\"{}\": {why}", v.name))?;
                set(&mut self.model, x);
                self.dirty = true;
                Ok(())
            }
            _ => Err(format!("\"{}\" is a {}, not a Real", v.name, v.type_name())),
        }
    }

    /// Sets the Integer (or Enumeration) at `vr`, checked as fmi2SetInteger checks it.
    #[inline]
    pub fn set_integer(&mut self, vr: u32, x: i32) -> Result<(), String> {
        let v = self.settable(vr)?;
        match v.access {
            Access::Integer { set: Some(set), .. } => {
                v.check_integer(x)
                    .map_err(|why| format!("\"{}\": {why}", v.name))?;
                set(&mut self.model, x);
                self.dirty = true;
                Ok(())
            }
            _ => Err(format!(
                "\"{}\" is a {}, not an Integer",
                v.name,
                v.type_name()
            )),
        }
    }

    /// Sets the Boolean at `vr`.
    #[inline]
    pub fn set_boolean(&mut self, vr: u32, x: bool) -> Result<(), String> {
        let v = self.settable(vr)?;
        match v.access {
            Access::Boolean { set: Some(set), .. } => {
                set(&mut self.model, x);
                self.dirty = true;
                Ok(())
            }
            _ => Err(format!(
                "\"{}\" is a {}, not a Boolean",
                v.name,
                v.type_name()
            )),
        }
    }

    /// Sets the String at `vr`.
    pub fn set_string(&mut self, vr: u32, x: &str) -> Result<(), String> {
        let v = self.settable(vr)?;
        match v.access {
            Access::String { set: Some(set), .. } => {
                set(&mut self.model, x);
                self.dirty = true;
                Ok(())
            }
            _ => Err(format!(
                "\"{}\" is a {}, not a String",
                v.name,
                v.type_name()
            )),
        }
    }

    /// Enters initialization mode at `start_time`.
    pub fn enter_initialization(&mut self, start_time: f64) {
        self.start_time = start_time;
        self.initializing = true;
        self.dirty = true;
        self.state = State::InitializationMode;
    }

    /// In initialization mode, rebuilds the physics and outputs from the values set since the
    /// last time, as the FMI getters do; otherwise nothing.
    #[inline]
    pub fn refresh(&mut self) -> Result<(), String> {
        if self.initializing && self.dirty {
            self.model.initialize(self.start_time, &self.log)?;
            self.dirty = false;
        }
        Ok(())
    }

    /// Leaves initialization mode with the physics built from the final parameters.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        self.refresh()?;
        self.initializing = false;
        self.state = State::StepComplete;
        Ok(())
    }

    /// The model itself, e.g. once initialized, to use its physics from Rust.
    pub fn into_model(self) -> M {
        self.model
    }

    /// Advances from `t` to `t + h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        crate::core::checked_step(&mut self.model, t, h, &self.log)
    }

    /// A copy of the instance's state, as fmi2GetFMUstate takes it: the model and where the
    /// calls have brought it.
    pub fn save(&self) -> Saved<M> {
        Saved {
            model: self.model.clone(),
            initializing: self.initializing,
            dirty: self.dirty,
            state: self.state,
        }
    }

    /// Puts the instance back where [`Self::save`] found it, as fmi2SetFMUstate does.
    pub fn restore(&mut self, saved: &Saved<M>) {
        self.model.clone_from(&saved.model);
        self.initializing = saved.initializing;
        self.dirty = saved.dirty;
        self.state = saved.state;
    }
}

/// A saved state of an [`InProcess`] instance.
#[derive(Clone)]
pub struct Saved<M> {
    model: M,
    initializing: bool,
    dirty: bool,
    state: State,
}
