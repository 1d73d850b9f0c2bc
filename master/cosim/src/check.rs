//! Whether an FMU works on this machine: every call a co-simulation importer makes, once each
//! way. [`exercise`] loads the FMU's binary for this platform, instantiates it, sets up and
//! initializes it, gets every variable and sets back each one the standard lets an importer
//! set (in initialization mode: inputs and variables with an exact start, as parameters have;
//! while stepping: inputs and tunable parameters), takes the steps, resets it, runs it
//! again to its first step, terminates and frees it. Each value set is the one just read, so
//! the FMU runs its own defaults; what is proven is that each call is answered with fmi2OK.

use crate::importer::{Fmu, Instance, PLATFORM};
use model_description::{Causality, Initial, ScalarVariable, ValueKind, Variability};
use std::path::Path;
use std::sync::Arc;

/// What [`exercise`] did to one FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Exercised {
    /// The model's name.
    pub model: String,
    /// The binaries folder its library was loaded from (linux64, win64, …).
    pub platform: &'static str,
    /// Variables got at each point (all of them).
    pub variables: usize,
    /// Values set in initialization mode.
    pub set_initializing: usize,
    /// Values set before each step.
    pub set_stepping: usize,
    /// Communication steps taken before the reset.
    pub steps: usize,
}

/// Settable in initialization mode (FMI 2.0 section 3.2.3: not constant, and an input or with
/// an exact start, which a parameter's is by default).
fn settable_initializing(v: &ScalarVariable) -> bool {
    v.variability != Variability::Constant
        && (v.causality == Causality::Input
            || v.initial == Some(Initial::Exact)
            || (v.initial.is_none() && v.causality == Causality::Parameter))
}

/// Settable while stepping: inputs and tunable parameters.
fn settable_stepping(v: &ScalarVariable) -> bool {
    v.causality == Causality::Input
        || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
}

/// One variable as the exercise handles it: where it lives, how it travels, when it may be set.
struct Handled {
    vr: u32,
    kind: ValueKind,
    initializing: bool,
    stepping: bool,
}

/// Gets every variable; sets back those `settable` says.
fn get_and_set(
    instance: &mut Instance,
    variables: &[Handled],
    settable: impl Fn(&Handled) -> bool,
) -> Result<usize, String> {
    let mut set = 0;
    for v in variables {
        let value = instance.get(v.vr, v.kind).map_err(|e| e.to_string())?;
        if settable(v) {
            instance.set(v.vr, &value).map_err(|e| e.to_string())?;
            set += 1;
        }
    }
    Ok(set)
}

/// Runs `path` through every importer call: `steps` communication steps of `h` seconds, a
/// reset, a second initialization and one more step. An error names the call and carries the
/// FMU's own message.
pub fn exercise(path: &Path, steps: usize, h: f64) -> Result<Exercised, String> {
    let platform = PLATFORM.map_or("none", |(p, _)| p);
    let fmu = Arc::new(Fmu::load(path).map_err(|e| e.to_string())?);
    let mut kinds = Vec::new();
    for v in &fmu.description.model_variables.variables {
        let kind = v
            .value_kind()
            .map_err(|e| format!("variable {}: {e}", v.name))?
            .access();
        kinds.push(Handled {
            vr: v.value_reference,
            kind,
            initializing: settable_initializing(v),
            stepping: settable_stepping(v),
        });
    }
    let model = fmu.description.model_name.clone();
    let mut instance =
        Instance::new(Arc::clone(&fmu), "check", false).map_err(|e| e.to_string())?;
    let stop = steps as f64 * h;
    instance
        .enter_initialization(0.0, Some(stop))
        .map_err(|e| e.to_string())?;
    let set_initializing = get_and_set(&mut instance, &kinds, |v| v.initializing)?;
    instance.exit_initialization().map_err(|e| e.to_string())?;
    let mut set_stepping = 0;
    for k in 0..steps {
        set_stepping = get_and_set(&mut instance, &kinds, |v| v.stepping)?;
        instance
            .do_step(k as f64 * h, h)
            .map_err(|e| e.to_string())?;
    }
    get_and_set(&mut instance, &kinds, |_| false)?;
    instance.reset().map_err(|e| e.to_string())?;
    instance
        .enter_initialization(0.0, Some(stop))
        .map_err(|e| e.to_string())?;
    instance.exit_initialization().map_err(|e| e.to_string())?;
    instance.do_step(0.0, h).map_err(|e| e.to_string())?;
    get_and_set(&mut instance, &kinds, |_| false)?;
    instance.terminate().map_err(|e| e.to_string())?;
    drop(instance);
    Ok(Exercised {
        model,
        platform,
        variables: kinds.len(),
        set_initializing,
        set_stepping,
        steps,
    })
}
