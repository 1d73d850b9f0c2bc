//! One FMU instance behind a safe type that follows the FMI 2.0 state machine.

use super::fmu::Fmu;
use super::logger::InstanceLog;
use fmi_export::abi::{self, CallbackFunctions, Component, Status};
use std::ffi::{CStr, CString};
use std::sync::Arc;

/// A non-OK FMI status, with everything needed to find the cause. Shown the model's own words
/// first (what the FMU logged), then where: the instance, its FMU, the time, and the FMI call.
#[derive(Debug, thiserror::Error)]
#[error("{}{instance} ({fmu}) at t = {time} s: {function} returned {status}", message.as_ref().map(|m| format!("{m}\n  in ")).unwrap_or_default())]
pub struct FmiError {
    /// The instance's name.
    pub instance: String,
    /// The FMU's model name (or a description of a unit that is not an FMU).
    pub fmu: String,
    /// The FMI function that failed, e.g. `fmi2DoStep`.
    pub function: &'static str,
    /// The status it returned, e.g. `fmi2Error`.
    pub status: &'static str,
    /// The communication point of the call \[s\].
    pub time: f64,
    /// The last error the instance logged, in its own words.
    pub message: Option<String>,
}

/// A scalar value of any FMI type.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A Real.
    Real(f64),
    /// An Integer, or an Enumeration's value.
    Integer(i32),
    /// A Boolean.
    Boolean(bool),
    /// A String.
    String(String),
}

/// Where the instance is in the FMI state machine, as far as this master drives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initializing,
    Stepping,
    Terminated,
    Failed,
}

/// How a step ended when it did not fail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepEnd {
    /// The step was taken.
    Completed,
    /// The FMU ended the simulation (fmi2Discard with fmi2Terminated) at this time \[s\].
    Terminated(f64),
}

/// One instantiation of an [`Fmu`].
pub struct Instance {
    fmu: Arc<Fmu>,
    c: Component,
    log: Box<InstanceLog>,
    _callbacks: Box<CallbackFunctions>,
    phase: Phase,
    time: f64,
    /// States saved with fmi2GetFMUstate, by slot; freed with the instance.
    states: Vec<abi::FmuState>,
}

// The component pointer is used only from the thread that owns the instance.
unsafe impl Send for Instance {}

fn status_name(s: Status) -> &'static str {
    match s {
        abi::OK => "fmi2OK",
        abi::WARNING => "fmi2Warning",
        abi::DISCARD => "fmi2Discard",
        abi::ERROR => "fmi2Error",
        abi::FATAL => "fmi2Fatal",
        5 => "fmi2Pending",
        _ => "an unknown status",
    }
}

impl Instance {
    /// Instantiates `fmu` for co-simulation under `name`, with a real logger.
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool) -> Result<Instance, FmiError> {
        let log = InstanceLog::new(name);
        let callbacks = Box::new(log.callbacks());
        let c_name = CString::new(name).unwrap_or_default();
        let guid = CString::new(fmu.description.guid.as_str()).unwrap_or_default();
        let uri = CString::new(fmu.resource_uri()).unwrap_or_default();
        // SAFETY: every pointer stays valid for the call; callbacks and log live as long as the instance.
        let c = unsafe {
            (fmu.functions.instantiate)(
                c_name.as_ptr(),
                abi::CO_SIMULATION,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                abi::FALSE,
                logging_on as abi::Boolean,
            )
        };
        let mut inst = Instance {
            fmu,
            c,
            log,
            _callbacks: callbacks,
            phase: Phase::Instantiated,
            time: 0.0,
            states: Vec::new(),
        };
        if c.is_null() {
            inst.phase = Phase::Failed;
            return Err(inst.error("fmi2Instantiate", abi::ERROR));
        }
        Ok(inst)
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.log.name
    }

    /// The FMU this is an instance of.
    pub fn fmu(&self) -> &Arc<Fmu> {
        &self.fmu
    }

    fn error(&self, function: &'static str, status: Status) -> FmiError {
        // The FMU's words, without the call's name where it leads them (the error names it).
        let message = self.log.take_last_error().map(|m| {
            m.strip_prefix(function)
                .and_then(|rest| rest.strip_prefix(": "))
                .map_or(m.clone(), str::to_owned)
        });
        FmiError {
            instance: self.log.name.clone(),
            fmu: self.fmu.path.display().to_string(),
            function,
            status: status_name(status),
            time: self.time,
            message,
        }
    }

    #[inline]
    fn check(&mut self, function: &'static str, status: Status) -> Result<(), FmiError> {
        match status {
            abi::OK => Ok(()),
            abi::WARNING => {
                log::warn!(
                    "{}: {function} returned fmi2Warning at t = {} s",
                    self.log.name,
                    self.time
                );
                Ok(())
            }
            s => {
                self.phase = Phase::Failed;
                Err(self.error(function, s))
            }
        }
    }

    #[inline]
    fn require(&self, function: &'static str, allowed: &[Phase]) -> Result<(), FmiError> {
        if allowed.contains(&self.phase) {
            return Ok(());
        }
        Err(self.refused(function))
    }

    #[cold]
    #[inline(never)]
    fn refused(&self, function: &'static str) -> FmiError {
        let mut e = self.error(function, abi::ERROR);
        e.status = "nothing: the master refused the call";
        e.message = Some(format!("{function} is not allowed after {:?}", self.phase));
        e
    }

    /// fmi2SetupExperiment then fmi2EnterInitializationMode.
    pub fn enter_initialization(&mut self, start: f64, stop: Option<f64>) -> Result<(), FmiError> {
        self.require("fmi2SetupExperiment", &[Phase::Instantiated])?;
        self.time = start;
        let f = &self.fmu.functions;
        let s = unsafe {
            (f.setup_experiment)(
                self.c,
                abi::FALSE,
                0.0,
                start,
                stop.is_some() as abi::Boolean,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)?;
        let s = unsafe { (self.fmu.functions.enter_initialization_mode)(self.c) };
        self.check("fmi2EnterInitializationMode", s)?;
        self.phase = Phase::Initializing;
        Ok(())
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization(&mut self) -> Result<(), FmiError> {
        self.require("fmi2ExitInitializationMode", &[Phase::Initializing])?;
        let s = unsafe { (self.fmu.functions.exit_initialization_mode)(self.c) };
        self.check("fmi2ExitInitializationMode", s)?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// fmi2DoStep from communication point `time` over `h`. An fmi2Discard with
    /// fmi2Terminated = true is the FMU ending the simulation, at its last successful time.
    pub fn do_step(&mut self, time: f64, h: f64) -> Result<StepEnd, FmiError> {
        self.require("fmi2DoStep", &[Phase::Stepping])?;
        self.time = time;
        let s = unsafe { (self.fmu.functions.do_step)(self.c, time, h, abi::TRUE) };
        if s == abi::DISCARD && self.status_terminated() {
            let f = &self.fmu.functions;
            let mut last = time;
            if unsafe { (f.get_real_status)(self.c, abi::LAST_SUCCESSFUL_TIME, &mut last) }
                != abi::OK
                || !last.is_finite()
            {
                last = time;
            }
            self.time = last;
            return Ok(StepEnd::Terminated(last));
        }
        self.check("fmi2DoStep", s)?;
        self.time = time + h;
        Ok(StepEnd::Completed)
    }

    /// Whether the FMU reports fmi2Terminated (false when it cannot say).
    fn status_terminated(&self) -> bool {
        let mut value: abi::Boolean = abi::FALSE;
        let s =
            unsafe { (self.fmu.functions.get_boolean_status)(self.c, abi::TERMINATED, &mut value) };
        s == abi::OK && value != abi::FALSE
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<(), FmiError> {
        self.require("fmi2Terminate", &[Phase::Stepping])?;
        let s = unsafe { (self.fmu.functions.terminate)(self.c) };
        self.check("fmi2Terminate", s)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    const READABLE: &'static [Phase] = &[Phase::Initializing, Phase::Stepping, Phase::Terminated];
    const WRITABLE: &'static [Phase] = &[Phase::Instantiated, Phase::Initializing, Phase::Stepping];

    /// fmi2GetReal into `out`.
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), FmiError> {
        self.require("fmi2GetReal", Self::READABLE)?;
        let s = unsafe {
            (self.fmu.functions.get_real)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetReal", s)
    }

    /// fmi2SetReal.
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), FmiError> {
        self.require("fmi2SetReal", Self::WRITABLE)?;
        let s = unsafe {
            (self.fmu.functions.set_real)(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }

    /// fmi2GetInteger into `out` (also Enumerations).
    pub fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.require("fmi2GetInteger", Self::READABLE)?;
        let s = unsafe {
            (self.fmu.functions.get_integer)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetInteger", s)
    }

    /// fmi2SetInteger (also Enumerations).
    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.require("fmi2SetInteger", Self::WRITABLE)?;
        let s = unsafe {
            (self.fmu.functions.set_integer)(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        };
        self.check("fmi2SetInteger", s)
    }

    /// fmi2GetBoolean into `out`.
    pub fn get_boolean(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), FmiError> {
        self.require("fmi2GetBoolean", Self::READABLE)?;
        let s = unsafe {
            (self.fmu.functions.get_boolean)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetBoolean", s)
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vr: &[u32], values: &[i32]) -> Result<(), FmiError> {
        self.require("fmi2SetBoolean", Self::WRITABLE)?;
        let s = unsafe {
            (self.fmu.functions.set_boolean)(self.c, vr.as_ptr(), vr.len(), values.as_ptr())
        };
        self.check("fmi2SetBoolean", s)
    }

    /// fmi2GetString of one variable.
    pub fn get_string(&mut self, vr: u32) -> Result<String, FmiError> {
        self.require("fmi2GetString", Self::READABLE)?;
        let mut p: abi::FmiString = std::ptr::null();
        let s = unsafe { (self.fmu.functions.get_string)(self.c, &vr, 1, &mut p) };
        self.check("fmi2GetString", s)?;
        Ok(if p.is_null() {
            String::new()
        } else {
            unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
        })
    }

    /// fmi2SetString of one variable.
    pub fn set_string(&mut self, vr: u32, value: &str) -> Result<(), FmiError> {
        self.require("fmi2SetString", Self::WRITABLE)?;
        let c = CString::new(value).map_err(|_| {
            let mut e = self.error("fmi2SetString", abi::ERROR);
            e.message = Some("the string contains a NUL byte".into());
            e
        })?;
        let p = c.as_ptr();
        let s = unsafe { (self.fmu.functions.set_string)(self.c, &vr, 1, &p) };
        self.check("fmi2SetString", s)
    }

    /// Sets one value of any type.
    pub fn set(&mut self, vr: u32, value: &Value) -> Result<(), FmiError> {
        match value {
            Value::Real(v) => self.set_real(&[vr], &[*v]),
            Value::Integer(v) => self.set_integer(&[vr], &[*v]),
            Value::Boolean(v) => self.set_boolean(&[vr], &[*v as i32]),
            Value::String(v) => self.set_string(vr, v),
        }
    }

    /// Gets one value of `kind` (an enumeration travels as an Integer).
    pub fn get(&mut self, vr: u32, kind: model_description::ValueKind) -> Result<Value, FmiError> {
        use model_description::ValueKind;
        Ok(match kind {
            ValueKind::Real => {
                let mut v = [0.0];
                self.get_real(&[vr], &mut v)?;
                Value::Real(v[0])
            }
            ValueKind::Integer | ValueKind::Enumeration => {
                let mut v = [0];
                self.get_integer(&[vr], &mut v)?;
                Value::Integer(v[0])
            }
            ValueKind::Boolean => {
                let mut v = [0];
                self.get_boolean(&[vr], &mut v)?;
                Value::Boolean(v[0] != 0)
            }
            ValueKind::String => Value::String(self.get_string(vr)?),
        })
    }

    /// fmi2Reset: back to the state fmi2Instantiate left, for a new experiment.
    pub fn reset(&mut self) -> Result<(), FmiError> {
        self.require(
            "fmi2Reset",
            &[
                Phase::Instantiated,
                Phase::Initializing,
                Phase::Stepping,
                Phase::Terminated,
            ],
        )?;
        let s = unsafe { (self.fmu.functions.reset)(self.c) };
        self.check("fmi2Reset", s)?;
        self.phase = Phase::Instantiated;
        self.time = 0.0;
        Ok(())
    }

    /// The instance's current time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Refused unless the FMU declares canGetAndSetFMUstate, naming it.
    fn can_save(&self, function: &'static str) -> Result<(), FmiError> {
        let declared = self.fmu.description.co_simulation.as_ref();
        if declared.and_then(|cs| cs.can_get_and_set_fmu_state) == Some(true) {
            return Ok(());
        }
        let mut e = self.refused(function);
        e.message = Some(format!(
            "{} does not declare canGetAndSetFMUstate: its state cannot be saved and restored",
            self.fmu.path.display()
        ));
        Err(e)
    }

    /// fmi2GetFMUstate into `slot`, reusing the state the slot held (as the standard lets an
    /// FMU do).
    pub fn save_state(&mut self, slot: usize) -> Result<(), FmiError> {
        self.can_save("fmi2GetFMUstate")?;
        self.require("fmi2GetFMUstate", Self::READABLE)?;
        if self.states.len() <= slot {
            self.states.resize(slot + 1, std::ptr::null_mut());
        }
        let s = unsafe { (self.fmu.functions.get_fmu_state)(self.c, &mut self.states[slot]) };
        self.check("fmi2GetFMUstate", s)
    }

    /// fmi2SetFMUstate from `slot`.
    pub fn restore_state(&mut self, slot: usize) -> Result<(), FmiError> {
        self.can_save("fmi2SetFMUstate")?;
        self.require("fmi2SetFMUstate", Self::READABLE)?;
        let state = self
            .states
            .get(slot)
            .copied()
            .unwrap_or(std::ptr::null_mut());
        if state.is_null() {
            let mut e = self.refused("fmi2SetFMUstate");
            e.message = Some(format!("no state was saved in slot {slot}"));
            return Err(e);
        }
        let s = unsafe { (self.fmu.functions.set_fmu_state)(self.c, state) };
        self.check("fmi2SetFMUstate", s)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.c.is_null() {
            for state in &mut self.states {
                if !state.is_null() {
                    unsafe { (self.fmu.functions.free_fmu_state)(self.c, state) };
                }
            }
            if self.phase == Phase::Stepping {
                unsafe { (self.fmu.functions.terminate)(self.c) };
            }
            unsafe { (self.fmu.functions.free_instance)(self.c) };
        }
    }
}
