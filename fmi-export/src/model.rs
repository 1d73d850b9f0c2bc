//! What a model implements to become an FMU. The glue handles everything FMI; the model only
//! declares its variables, builds itself from parameters and advances in time.

use crate::variables::Variable;
use crate::LogSink;
use serde::{de::DeserializeOwned, Serialize};
use std::path::Path;

/// Names, texts and data files of an FMU.
#[derive(Debug, Clone)]
pub struct ModelInfo {
    /// `modelName`: human-readable.
    pub model_name: &'static str,
    /// `modelIdentifier`: the shared-library name and the C-identifier of the FMU.
    pub model_identifier: &'static str,
    /// The model description's `description`: what the model is, in a sentence.
    pub description: &'static str,
    /// The model's version, the description's `version`.
    pub version: &'static str,
    /// Data files the FMU reads from its resources folder (names relative to the project's
    /// `data/` folder, copied by the packager with their provenance and licence).
    pub resources: &'static [&'static str],
    /// `DefaultExperiment`: (start, stop, step) in s.
    pub default_experiment: Option<(f64, f64, f64)>,
}

/// Why a step did not complete.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step cannot be taken with these inputs or this size; the master may retry smaller.
    Discard(String),
    /// The model cannot continue.
    Error(String),
    /// The model's scenario is over and it ends the simulation here: fmi2Discard, with
    /// fmi2GetBooleanStatus(fmi2Terminated) = true, at the step's start (FMI 2.0 §4.2.3).
    Terminate(String),
}

/// A simulation model exported as an FMI 2.0 Co-Simulation FMU.
///
/// The whole value is the FMU state: `Clone` gives fmi2GetFMUstate, serde gives
/// fmi2SerializeFMUstate. Inputs and parameters are fields the declared variables write;
/// outputs are fields the model updates in `initialize` and `do_step`.
pub trait FmuModel: Clone + Serialize + DeserializeOwned + Send + 'static {
    /// The longest communication step the model takes in one call \[s\]. A model that sub-steps
    /// at a fixed size sets it so one fmi2DoStep stays a bounded amount of work: the glue
    /// refuses a longer step (fmi2Discard, the master may retry smaller) instead of hanging
    /// the importer for hours.
    const MAX_COMMUNICATION_STEP: f64 = f64::INFINITY;

    /// Names, texts and data files.
    fn info() -> ModelInfo;

    /// Every variable, in value-reference order. Called once per process and cached.
    fn variables() -> Vec<Variable<Self>>;

    /// A new instance reading its default data from `resources`; the glue then applies the
    /// declared start values.
    fn instantiate(resources: &Path) -> Result<Self, String>;

    /// Called at fmi2ExitInitializationMode: parameters are final, so build the physics from
    /// them (loading replacement maps a String parameter names) and compute initial outputs.
    fn initialize(&mut self, start_time: f64, log: &LogSink) -> Result<(), String>;

    /// Advances from `t` to `t + h` with the inputs held, then updates the outputs.
    fn do_step(&mut self, t: f64, h: f64, log: &LogSink) -> Result<(), StepError>;

    /// What the model's state must hold beyond its types (a gear that exists, finite speeds,
    /// an SOC within 0–1), or why it does not: a state read back by fmi2DeSerializeFMUstate
    /// that fails it is refused, and a step that leaves one is an error. Cheap: it runs after
    /// every step.
    fn check_state(&self) -> Result<(), String> {
        Ok(())
    }
}

/// The first of `values` (named) that is not a finite number, as [`FmuModel::check_state`]
/// says it: most of a model's state is numbers that must be.
pub fn finite_state(values: &[(&str, f64)]) -> Result<(), String> {
    match values.iter().find(|(_, x)| !x.is_finite()) {
        Some((name, x)) => Err(format!("its {name} is {x}")),
        None => Ok(()),
    }
}
