//! Fixed-step Gauss–Seidel co-simulation of a [`System`], with probes on any variable and
//! results streamed to CSV.
//!
//! Each step visits the components in the system's order: their inputs are set from the latest
//! values of the outputs connected to them (already advanced for components earlier in the
//! order), then they step, then their outputs are read. Value references are resolved once; a
//! step makes one get and one set call per component and type, with no allocation.

use crate::importer::{FmiError, StepEnd};
use crate::system::{System, SystemError};
use model_description::ValueKind;
use std::path::PathBuf;

/// A variable whose value the simulation keeps after every step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Probe {
    kind: ValueKind,
    slot: usize,
}

impl Probe {
    /// The kind of value it reads (never a String).
    pub fn kind(self) -> ValueKind {
        self.kind
    }
}

/// Why a run stopped.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    /// An FMU call failed.
    Fmi(#[from] FmiError),
    #[error(transparent)]
    /// The system could not be built or set up.
    System(#[from] SystemError),
    #[error("results file {path}: {source}")]
    /// The results file could not be written.
    Output {
        /// The results file.
        path: PathBuf,
        /// Why it could not be written.
        source: std::io::Error,
    },
    #[error("{0}")]
    /// The run was asked something it cannot do; the text says what.
    Invalid(String),
    /// A stopping signal arrived (see [`crate::interrupt`]).
    #[error("interrupted by {} at t = {time:.3} s", crate::interrupt::name(*.signal))]
    Interrupted {
        /// The signal's number.
        signal: i32,
        /// The time the run stopped at \[s\].
        time: f64,
    },
    /// A run cut short after it had started writing results, which are kept.
    #[error("{source}; {} holds every row up to there", results.display())]
    Stopped {
        /// The results file, which holds every row up to the stop.
        results: PathBuf,
        /// Why the run stopped.
        source: Box<RunError>,
    },
}

impl RunError {
    /// The signal that interrupted the run, looking through a [`RunError::Stopped`].
    pub fn signal(&self) -> Option<i32> {
        match self {
            RunError::Interrupted { signal, .. } => Some(*signal),
            RunError::Stopped { source, .. } => source.signal(),
            _ => None,
        }
    }
}

/// Per component: what it reads and writes, as value references and cache slots.
#[derive(Default)]
struct Wiring {
    set_real: (Vec<u32>, Vec<usize>),
    set_int: (Vec<u32>, Vec<usize>),
    set_bool: (Vec<u32>, Vec<usize>),
    get_real: (Vec<u32>, Vec<usize>),
    get_int: (Vec<u32>, Vec<usize>),
    get_bool: (Vec<u32>, Vec<usize>),
    /// Strings one at a time, (value reference, slot).
    set_string: Vec<(u32, usize)>,
    get_string: Vec<(u32, usize)>,
}

/// What a step of the whole system did.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// Every component took the step.
    Stepped,
    /// `component` ended the simulation (fmi2Discard with fmi2Terminated) at `time` \[s\]; the
    /// components after it in the order did not take the step.
    Ended {
        /// The component that ended it.
        component: String,
        /// When \[s\].
        time: f64,
    },
}

/// A running co-simulation.
pub struct Simulation {
    /// The system being stepped.
    pub system: System,
    wiring: Vec<Wiring>,
    slots: Vec<((usize, u32), Probe)>,
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<i32>,
    strings: Vec<String>,
    scratch_real: Vec<f64>,
    scratch_int: Vec<i32>,
    /// The current communication point \[s\]: `origin + count · step`, never a running sum, so
    /// 136 900 steps of 10 ms end at 1369 s exactly.
    pub time: f64,
    /// The communication step \[s\].
    pub step: f64,
    origin: f64,
    count: u64,
    initialized: bool,
    /// The master's side of each saved state, by slot ([`Self::save_state`]).
    saved: Vec<Option<Buffers>>,
}

/// What the master holds of a system between steps: the latest value of every output it
/// reads, and where it is in time.
#[derive(Clone)]
struct Buffers {
    real: Vec<f64>,
    int: Vec<i32>,
    boolean: Vec<i32>,
    strings: Vec<String>,
    time: f64,
    origin: f64,
    count: u64,
}

impl Simulation {
    /// Prepares `system` for steps of `step` seconds from `start`.
    pub fn new(system: System, start: f64, step: f64) -> Result<Simulation, RunError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(RunError::Invalid(format!(
                "communication step {step} must be positive"
            )));
        }
        let mut sim = Simulation {
            wiring: (0..system.components.len())
                .map(|_| Wiring::default())
                .collect(),
            system,
            slots: Vec::new(),
            real: Vec::new(),
            int: Vec::new(),
            boolean: Vec::new(),
            strings: Vec::new(),
            scratch_real: Vec::new(),
            scratch_int: Vec::new(),
            time: start,
            step,
            origin: start,
            count: 0,
            initialized: false,
            saved: Vec::new(),
        };
        let links = sim.system.links.clone();
        for l in &links {
            let slot = sim.slot(l.from.component, l.from.vr, l.from.kind);
            let w = &mut sim.wiring[l.to.component];
            if l.to.kind == ValueKind::String {
                w.set_string.push((l.to.vr, slot.slot));
                continue;
            }
            let list = match l.to.kind.access() {
                ValueKind::Real => &mut w.set_real,
                ValueKind::Boolean => &mut w.set_bool,
                _ => &mut w.set_int,
            };
            list.0.push(l.to.vr);
            list.1.push(slot.slot);
        }
        Ok(sim)
    }

    /// The cache slot of an output, created (and read after every step) on first use.
    fn slot(&mut self, component: usize, vr: u32, kind: ValueKind) -> Probe {
        let kind = kind.access();
        if let Some(&(_, p)) = self
            .slots
            .iter()
            .find(|(key, p)| *key == (component, vr) && p.kind == kind)
        {
            return p;
        }
        let w = &mut self.wiring[component];
        if kind == ValueKind::String {
            self.strings.push(String::new());
            let slot = self.strings.len() - 1;
            w.get_string.push((vr, slot));
            let probe = Probe { kind, slot };
            self.slots.push(((component, vr), probe));
            return probe;
        }
        let (list, slot) = match kind {
            ValueKind::Real => {
                self.real.push(0.0);
                (&mut w.get_real, self.real.len() - 1)
            }
            ValueKind::Boolean => {
                self.boolean.push(0);
                (&mut w.get_bool, self.boolean.len() - 1)
            }
            _ => {
                self.int.push(0);
                (&mut w.get_int, self.int.len() - 1)
            }
        };
        list.0.push(vr);
        list.1.push(slot);
        let probe = Probe { kind, slot };
        self.slots.push(((component, vr), probe));
        probe
    }

    /// Sizes the get/set buffers for the longest list of any component, once all probes exist.
    fn size_scratch(&mut self) {
        let longest =
            |f: fn(&Wiring) -> [usize; 2]| self.wiring.iter().flat_map(f).max().unwrap_or(0);
        let real = longest(|w| [w.set_real.0.len(), w.get_real.0.len()]);
        let int = longest(|w| [w.set_int.0.len(), w.get_int.0.len()])
            .max(longest(|w| [w.set_bool.0.len(), w.get_bool.0.len()]));
        self.scratch_real.resize(real, 0.0);
        self.scratch_int.resize(int, 0);
    }

    /// A probe on `component.variable`; must be made before [`Self::initialize`].
    pub fn probe(&mut self, name: &str) -> Result<Probe, RunError> {
        let (comp, var) = name
            .split_once('.')
            .ok_or_else(|| RunError::Invalid(format!("\"{name}\" is not component.variable")))?;
        let k = self
            .system
            .component(comp)
            .ok_or_else(|| RunError::Invalid(format!("no component \"{comp}\" (in \"{name}\")")))?;
        let md = self.system.components[k].instance.description();
        let (v, kind) = crate::system::variable(md, var).ok_or_else(|| {
            RunError::Invalid(format!("component \"{comp}\" has no variable \"{var}\""))
        })?;
        if kind == ValueKind::String {
            return Err(RunError::Invalid(format!(
                "\"{name}\" is a String and cannot be recorded"
            )));
        }
        if self.initialized {
            return Err(RunError::Invalid(
                "probes must be made before initialization".into(),
            ));
        }
        Ok(self.slot(k, v.value_reference, kind))
    }

    /// The unit of `component.variable` as its model description declares it (on the variable
    /// or its declared type), for column headers; `None` for unitless or unknown names.
    pub fn unit(&self, name: &str) -> Option<String> {
        let (comp, var) = name.split_once('.')?;
        let md = self.system.components[self.system.component(comp)?]
            .instance
            .description();
        let (v, _) = crate::system::variable(md, var)?;
        md.unit_of(v).map(str::to_owned)
    }

    /// The value of a probe after the last step (integers and booleans as numbers).
    #[inline]
    pub fn value(&self, p: Probe) -> f64 {
        match p.kind {
            ValueKind::Real => self.real[p.slot],
            ValueKind::Boolean => self.boolean[p.slot] as f64,
            _ => self.int[p.slot] as f64,
        }
    }

    fn read_outputs(&mut self, k: usize) -> Result<(), FmiError> {
        let w = &self.wiring[k];
        let inst = &mut self.system.components[k].instance;
        if !w.get_real.0.is_empty() {
            let buf = &mut self.scratch_real[..w.get_real.0.len()];
            inst.get_real(&w.get_real.0, buf)?;
            for (v, &s) in buf.iter().zip(&w.get_real.1) {
                self.real[s] = *v;
            }
        }
        if !w.get_int.0.is_empty() {
            let buf = &mut self.scratch_int[..w.get_int.0.len()];
            inst.get_integer(&w.get_int.0, buf)?;
            for (v, &s) in buf.iter().zip(&w.get_int.1) {
                self.int[s] = *v;
            }
        }
        if !w.get_bool.0.is_empty() {
            let buf = &mut self.scratch_int[..w.get_bool.0.len()];
            inst.get_boolean(&w.get_bool.0, buf)?;
            for (v, &s) in buf.iter().zip(&w.get_bool.1) {
                self.boolean[s] = *v;
            }
        }
        for &(vr, s) in &w.get_string {
            self.strings[s] = inst.get_string(vr)?;
        }
        Ok(())
    }

    fn write_inputs(&mut self, k: usize) -> Result<(), FmiError> {
        let w = &self.wiring[k];
        let inst = &mut self.system.components[k].instance;
        if !w.set_real.0.is_empty() {
            let buf = &mut self.scratch_real[..w.set_real.0.len()];
            for (b, &s) in buf.iter_mut().zip(&w.set_real.1) {
                *b = self.real[s];
            }
            inst.set_real(&w.set_real.0, buf)?;
        }
        if !w.set_int.0.is_empty() {
            let buf = &mut self.scratch_int[..w.set_int.0.len()];
            for (b, &s) in buf.iter_mut().zip(&w.set_int.1) {
                *b = self.int[s];
            }
            inst.set_integer(&w.set_int.0, buf)?;
        }
        if !w.set_bool.0.is_empty() {
            let buf = &mut self.scratch_int[..w.set_bool.0.len()];
            for (b, &s) in buf.iter_mut().zip(&w.set_bool.1) {
                *b = self.boolean[s];
            }
            inst.set_boolean(&w.set_bool.0, buf)?;
        }
        for &(vr, s) in &w.set_string {
            inst.set_string(vr, &self.strings[s])?;
        }
        Ok(())
    }

    /// Sets parameters, enters initialization, propagates initial outputs along the
    /// connections (twice, in stepping order) and leaves initialization.
    pub fn initialize(&mut self, stop: Option<f64>) -> Result<(), RunError> {
        self.size_scratch();
        let start = self.time;
        for c in &mut self.system.components {
            for (vr, v) in &c.parameters {
                c.instance.set(*vr, v)?;
            }
            c.instance.enter_initialization(start, stop)?;
        }
        let order = self.system.order.clone();
        for _ in 0..2 {
            for &k in &order {
                self.write_inputs(k)?;
                self.read_outputs(k)?;
            }
        }
        for &k in &order {
            self.system.components[k].instance.exit_initialization()?;
            self.read_outputs(k)?;
        }
        self.initialized = true;
        Ok(())
    }

    /// One communication step of every component, in order; refused once a stopping signal
    /// has arrived. A component may end the simulation instead ([`Progress::Ended`]).
    pub fn advance(&mut self) -> Result<Progress, RunError> {
        if let Some(ended) = self.step_all(self.step)? {
            return Ok(ended);
        }
        self.count += 1;
        self.time = self.origin + self.count as f64 * self.step;
        Ok(Progress::Stepped)
    }

    /// One step that ends exactly at `end`, no longer than a communication step: the last,
    /// shorter step of a run whose stop time is not a multiple of the step. Every component
    /// must declare canHandleVariableCommunicationStepSize (see [`Self::fixed_step_components`]).
    pub fn advance_to(&mut self, end: f64) -> Result<Progress, RunError> {
        let h = end - self.time;
        if !(h > 0.0 && h <= self.step * (1.0 + 1e-9)) {
            return Err(RunError::Invalid(format!(
                "a step from t = {} s to {end} s is not within one communication step of {} s",
                self.time, self.step
            )));
        }
        if let Some(ended) = self.step_all(h)? {
            return Ok(ended);
        }
        self.origin = end;
        self.count = 0;
        self.time = end;
        Ok(Progress::Stepped)
    }

    /// Saves the whole system's state in `slot`: every component's (fmi2GetFMUstate, refused
    /// for a component that does not declare canGetAndSetFMUstate) and the master's own (the
    /// outputs it holds, the time), replacing what the slot held.
    pub fn save_state(&mut self, slot: usize) -> Result<(), RunError> {
        if !self.initialized {
            return Err(RunError::Invalid(
                "a state can be saved only once the system is initialized".into(),
            ));
        }
        for c in &mut self.system.components {
            c.instance.save_state(slot)?;
        }
        if self.saved.len() <= slot {
            self.saved.resize_with(slot + 1, || None);
        }
        let buffers = Buffers {
            real: self.real.clone(),
            int: self.int.clone(),
            boolean: self.boolean.clone(),
            strings: self.strings.clone(),
            time: self.time,
            origin: self.origin,
            count: self.count,
        };
        self.saved[slot] = Some(buffers);
        Ok(())
    }

    /// Puts the whole system back in the state saved in `slot` ([`Self::save_state`]): the
    /// steps after it then run as they did from there.
    pub fn restore_state(&mut self, slot: usize) -> Result<(), RunError> {
        let Some(Some(b)) = self.saved.get(slot) else {
            return Err(RunError::Invalid(format!(
                "no state was saved in slot {slot}"
            )));
        };
        self.real.clone_from(&b.real);
        self.int.clone_from(&b.int);
        self.boolean.clone_from(&b.boolean);
        self.strings.clone_from(&b.strings);
        (self.time, self.origin, self.count) = (b.time, b.origin, b.count);
        for c in &mut self.system.components {
            c.instance.restore_state(slot)?;
        }
        Ok(())
    }

    /// Ends every component's run (fmi2Terminate), in stepping order.
    pub fn terminate(&mut self) -> Result<(), RunError> {
        for &k in &self.system.order {
            self.system.components[k].instance.terminate()?;
        }
        Ok(())
    }

    /// The components that do not declare canHandleVariableCommunicationStepSize, and so
    /// cannot take a shorter last step.
    pub fn fixed_step_components(&self) -> Vec<&str> {
        self.system
            .components
            .iter()
            .filter(|c| {
                let cs = c.instance.description().co_simulation.as_ref();
                !cs.and_then(|cs| cs.can_handle_variable_communication_step_size)
                    .unwrap_or(false)
            })
            .map(|c| c.name.as_str())
            .collect()
    }

    /// Steps every component by `h`; stops at a component that ends the simulation, whose
    /// time becomes the simulation's.
    fn step_all(&mut self, h: f64) -> Result<Option<Progress>, RunError> {
        if let Some(signal) = crate::interrupt::requested() {
            return Err(RunError::Interrupted {
                signal,
                time: self.time,
            });
        }
        for i in 0..self.system.order.len() {
            let k = self.system.order[i];
            self.write_inputs(k)?;
            let end = self.system.components[k].instance.do_step(self.time, h)?;
            self.read_outputs(k)?;
            if let StepEnd::Terminated(time) = end {
                (self.origin, self.count, self.time) = (time, 0, time);
                return Ok(Some(Progress::Ended {
                    component: self.system.components[k].name.clone(),
                    time,
                }));
            }
        }
        Ok(None)
    }
}
