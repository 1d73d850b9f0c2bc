//! What every standard's API does to a model the same way: its declared start values applied
//! to a fresh instance, and a step checked for the state it leaves. The FMI 2.0 functions and
//! the in-process path both use it.

use crate::model::{FmuModel, StepError};
use crate::variables::{Access, Variable};

/// Writes every declared start value into a fresh model.
pub(crate) fn apply_starts<M>(model: &mut M, variables: &[Variable<M>]) {
    for v in variables {
        match &v.access {
            Access::Real {
                start: Some(s),
                set: Some(set),
                ..
            } => set(model, *s),
            Access::Integer {
                start: Some(s),
                set: Some(set),
                ..
            } => set(model, *s),
            Access::Boolean {
                start: Some(s),
                set: Some(set),
                ..
            } => set(model, *s),
            Access::String {
                start: Some(s),
                set: Some(set),
                ..
            } => set(model, s),
            _ => {}
        }
    }
}

/// The model's step from `t` by `h`, and the check of the state it leaves
/// ([`FmuModel::check_state`]): a step that leaves one the model cannot go on from (a speed
/// that is not a number, an SOC outside 0–1) is an error naming the state, not the next unit's
/// refusal of a NaN input. fmi2DoStep and the in-process path both step through it.
pub(crate) fn checked_step<M: FmuModel>(
    model: &mut M,
    t: f64,
    h: f64,
    log: &crate::LogSink,
) -> Result<(), StepError> {
    model.do_step(t, h, log)?;
    model.check_state().map_err(|why| {
        StepError::Error(format!(
            "the step left the model in a state it cannot go on from: {why}"
        ))
    })
}
