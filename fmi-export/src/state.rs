//! The FMI 2.0 co-simulation state machine: one allowed-state set per function, as the
//! Modelica Association's Reference FMUs keep it.

/// The state of an instance. Each is one bit so a function's allowed states form a mask.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u16)]
pub enum State {
    /// After fmi2Instantiate (or fmi2Reset).
    Instantiated = 1 << 0,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 1 << 1,
    /// Ready to step: after initialization, or after a step that completed.
    StepComplete = 1 << 2,
    /// In an asynchronous step (never here: steps complete before they return).
    StepInProgress = 1 << 3,
    /// After a step the model could not take (fmi2Discard).
    StepFailed = 1 << 4,
    /// After fmi2CancelStep.
    StepCanceled = 1 << 5,
    /// After fmi2Terminate.
    Terminated = 1 << 6,
    /// After a call returned fmi2Error: only reset, the getters, the FMU-state calls and free
    /// remain.
    Error = 1 << 7,
    /// After fmi2Fatal: the instance can only be freed.
    Fatal = 1 << 8,
}

impl State {
    /// The standard's name for the state, as used in log messages.
    pub fn name(self) -> &'static str {
        match self {
            State::Instantiated => "instantiated",
            State::InitializationMode => "initializationMode",
            State::StepComplete => "stepComplete",
            State::StepInProgress => "stepInProgress",
            State::StepFailed => "stepFailed",
            State::StepCanceled => "stepCanceled",
            State::Terminated => "terminated",
            State::Error => "error",
            State::Fatal => "fatal",
        }
    }
}

/// A set of states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mask(u16);

impl Mask {
    const fn of(states: &[State]) -> Mask {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i] as u16;
            i += 1;
        }
        Mask(bits)
    }

    /// True if `state` is in the set.
    pub fn contains(self, state: State) -> bool {
        self.0 & state as u16 != 0
    }
}

use State::*;

/// Every state but `fatal`: after a fatal error only `fmi2FreeInstance` is meaningful.
const ANY_BUT_FATAL: Mask = Mask::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// Where values can be read: after initialization starts, and for diagnosis after an error.
const READABLE: Mask = Mask::of(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
]);
/// Where values can be written (which variables, per state, is decided per variable).
const WRITABLE: Mask = Mask::of(&[Instantiated, InitializationMode, StepComplete]);
/// Where the asynchronous-status functions may be asked.
const STATUS: Mask = Mask::of(&[StepComplete, StepInProgress, StepFailed, Terminated]);

/// The FMI function being called, with the states it is allowed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    GetValues(&'static str),
    SetValues(&'static str),
    FmuState(&'static str),
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus(&'static str),
}

impl Call {
    /// The exported C name, for log messages.
    pub fn name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::GetValues(n) | Call::SetValues(n) | Call::FmuState(n) | Call::GetStatus(n) => n,
            Call::GetDirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetRealInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetRealOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
        }
    }

    /// The states the standard allows this call in (FMI 2.0, section 4.2.4).
    pub fn allowed(self) -> Mask {
        match self {
            Call::SetDebugLogging | Call::Reset | Call::FmuState(_) => ANY_BUT_FATAL,
            Call::SetupExperiment | Call::EnterInitializationMode => Mask::of(&[Instantiated]),
            Call::ExitInitializationMode => Mask::of(&[InitializationMode]),
            Call::Terminate => Mask::of(&[StepComplete, StepFailed]),
            Call::GetValues(_) | Call::GetDirectionalDerivative => READABLE,
            Call::SetValues(_) | Call::SetRealInputDerivatives => WRITABLE,
            Call::GetRealOutputDerivatives => {
                Mask::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error])
            }
            Call::DoStep => Mask::of(&[StepComplete]),
            Call::CancelStep => Mask::of(&[StepInProgress]),
            Call::GetStatus(_) => STATUS,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_follow_the_standard_table() {
        assert!(Call::DoStep.allowed().contains(StepComplete));
        assert!(!Call::DoStep.allowed().contains(InitializationMode));
        assert!(!Call::GetValues("fmi2GetReal")
            .allowed()
            .contains(Instantiated));
        assert!(Call::GetValues("fmi2GetReal").allowed().contains(Error));
        assert!(Call::SetValues("fmi2SetReal")
            .allowed()
            .contains(Instantiated));
        assert!(!Call::SetValues("fmi2SetReal")
            .allowed()
            .contains(Terminated));
        assert!(!Call::Reset.allowed().contains(Fatal));
        assert!(!Call::Terminate.allowed().contains(Instantiated));
    }
}
