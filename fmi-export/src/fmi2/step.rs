//! fmi2DoStep and the status queries, and the derivative functions this FMU does not
//! provide (each says so).

use super::enter;
use crate::abi::*;
use crate::core::checked_step;
use crate::model::{FmuModel, StepError};
use crate::state::Call;

/// `fmi2GetDirectionalDerivative` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_directional_derivative<M: FmuModel>(
    c: Component,
    _unknown: *const ValueReference,
    _n_unknown: usize,
    _known: *const ValueReference,
    _n_known: usize,
    _dv_known: *const Real,
    _dv_unknown: *mut Real,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetDirectionalDerivative, |inst| {
            inst.fail("fmi2GetDirectionalDerivative is not supported (providesDirectionalDerivative=\"false\")")
        })
    }
}

/// `fmi2SetRealInputDerivatives` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_real_input_derivatives<M: FmuModel>(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const Integer,
    _value: *const Real,
) -> Status {
    unsafe {
        enter::<M>(c, Call::SetRealInputDerivatives, |inst| {
            inst.fail(
                "fmi2SetRealInputDerivatives is not supported (canInterpolateInputs=\"false\")",
            )
        })
    }
}

/// `fmi2GetRealOutputDerivatives` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_real_output_derivatives<M: FmuModel>(
    c: Component,
    _vr: *const ValueReference,
    _nvr: usize,
    _order: *const Integer,
    _value: *mut Real,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetRealOutputDerivatives, |inst| {
            inst.fail(
                "fmi2GetRealOutputDerivatives is not supported (maxOutputDerivativeOrder=\"0\")",
            )
        })
    }
}

/// Relative tolerance when matching the importer's communication point with our time.
const TIME_TOLERANCE: f64 = 1e-9;

/// `fmi2DoStep` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn do_step<M: FmuModel>(
    c: Component,
    current_communication_point: Real,
    communication_step_size: Real,
    _no_set_fmu_state_prior: Boolean,
) -> Status {
    unsafe {
        enter::<M>(c, Call::DoStep, |inst| {
            let (t, h) = (current_communication_point, communication_step_size);
            let eps = TIME_TOLERANCE * inst.clock.time.abs().max(1.0);
            if !(h.is_finite() && h > 0.0) {
                return inst.fail(&format!(
                    "fmi2DoStep: communicationStepSize {h} must be a positive number"
                ));
            }
            if h > M::MAX_COMMUNICATION_STEP {
                return inst.discard(&format!(
                    "fmi2DoStep: communicationStepSize {h} s is longer than this FMU's limit of {} s; take shorter steps",
                    M::MAX_COMMUNICATION_STEP
                ));
            }
            if !t.is_finite() || (t - inst.clock.time).abs() > eps {
                return inst.fail(&format!(
                    "fmi2DoStep: currentCommunicationPoint {t} is not the FMU's current time {}",
                    inst.clock.time
                ));
            }
            if let Some(stop) = inst.clock.stop_time {
                if t + h > stop + eps {
                    return inst.fail(&format!(
                        "fmi2DoStep: a step to {} goes past stopTime {stop}",
                        t + h
                    ));
                }
            }
            match checked_step(&mut inst.model, t, h, &inst.log) {
                Ok(()) => {
                    inst.clock.time = t + h;
                    inst.clock.last_successful_time = t + h;
                    OK
                }
                Err(StepError::Discard(why)) => {
                    inst.discard(&format!("fmi2DoStep at t={t}, h={h}: {why}"))
                }
                Err(StepError::Error(why)) => {
                    inst.fail(&format!("fmi2DoStep at t={t}, h={h}: {why}"))
                }
                Err(StepError::Terminate(why)) => {
                    inst.clock.terminated = true;
                    inst.discard(&format!(
                        "fmi2DoStep at t={t}: the simulation ends here (fmi2Terminated): {why}"
                    ))
                }
            }
        })
    }
}

/// `fmi2CancelStep` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn cancel_step<M: FmuModel>(c: Component) -> Status {
    unsafe {
        enter::<M>(c, Call::CancelStep, |inst| {
            inst.fail("fmi2CancelStep: no asynchronous step is running")
        })
    }
}

/// `fmi2GetStatus` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_status<M: FmuModel>(
    c: Component,
    kind: StatusKind,
    _value: *mut Status,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetStatus("fmi2GetStatus"), |inst| {
            inst.unavailable(&format!("fmi2GetStatus: status kind {kind} is not available; this FMU never returns fmi2Pending"))
        })
    }
}

/// `fmi2GetRealStatus` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_real_status<M: FmuModel>(
    c: Component,
    kind: StatusKind,
    value: *mut Real,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetStatus("fmi2GetRealStatus"), |inst| {
            if kind != LAST_SUCCESSFUL_TIME {
                return inst.unavailable(&format!("fmi2GetRealStatus: only fmi2LastSuccessfulTime (2) is available, got kind {kind}"));
            }
            if value.is_null() {
                return inst.fail("fmi2GetRealStatus: value is NULL");
            }
            *value = inst.clock.last_successful_time;
            OK
        })
    }
}

/// `fmi2GetIntegerStatus` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_integer_status<M: FmuModel>(
    c: Component,
    kind: StatusKind,
    _value: *mut Integer,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetStatus("fmi2GetIntegerStatus"), |inst| {
            inst.unavailable(&format!(
                "fmi2GetIntegerStatus: the standard defines no integer status; got kind {kind}"
            ))
        })
    }
}

/// `fmi2GetBooleanStatus` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_boolean_status<M: FmuModel>(
    c: Component,
    kind: StatusKind,
    value: *mut Boolean,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetStatus("fmi2GetBooleanStatus"), |inst| {
            if kind != TERMINATED {
                return inst.unavailable(&format!(
                    "fmi2GetBooleanStatus: only fmi2Terminated (3) is available, got kind {kind}"
                ));
            }
            if value.is_null() {
                return inst.fail("fmi2GetBooleanStatus: value is NULL");
            }
            *value = if inst.clock.terminated { TRUE } else { FALSE };
            OK
        })
    }
}

/// `fmi2GetStringStatus` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_string_status<M: FmuModel>(
    c: Component,
    kind: StatusKind,
    _value: *mut FmiString,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetStatus("fmi2GetStringStatus"), |inst| {
            inst.unavailable(&format!("fmi2GetStringStatus: status kind {kind} is not available; this FMU never returns fmi2Pending"))
        })
    }
}
