//! The FMI 2.0 Co-Simulation C API: the 34 common and co-simulation functions, generic over
//! the model, over the instance core (the state machine, clock, snapshot and logging of
//! [`crate::instance`] and [`crate::state`], the declaration's checks of [`crate::variables`]).
//! It may use that core and the model; the core never uses it, so another standard's API
//! (FMI 3.0) sits beside it over the same core.
//!
//! Every function that takes an instance checks its state against the standard's allowed set,
//! runs its body under `catch_unwind` (a panic becomes fmi2Fatal and the instance is then only
//! freeable), and turns every refusal into fmi2Error with a log line naming the reason. Any
//! fmi2Error return leaves the instance in the error state, from which fmi2Reset, the
//! FMU-state functions, the getters and fmi2FreeInstance remain.

#![allow(clippy::missing_safety_doc)]

mod fmu_state;
mod lifecycle;
mod step;
mod values;

pub use fmu_state::*;
pub use lifecycle::*;
pub use step::*;
pub use values::*;

use crate::abi::*;
use crate::instance::Instance;
use crate::model::FmuModel;
use crate::state::{Call, State};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Reads a C string argument; `what` names it in the error.
unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, String> {
    if p.is_null() {
        return Err(format!("{what} is NULL"));
    }
    // SAFETY: the importer passes a NUL-terminated string, as the standard requires.
    unsafe { CStr::from_ptr(p) }
        .to_str()
        .map_err(|_| format!("{what} is not valid UTF-8"))
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `body` on the instance behind `c` if `call` is allowed in its state.
unsafe fn enter<M: FmuModel>(
    c: Component,
    call: Call,
    body: impl FnOnce(&mut Instance<M>) -> Status,
) -> Status {
    if c.is_null() {
        return ERROR;
    }
    let ptr = c as *mut Instance<M>;
    // SAFETY: a non-null component is one we returned from fmi2Instantiate and not yet freed.
    let inst = unsafe { &mut *ptr };
    if !call.allowed().contains(inst.state) {
        let why = match inst.state {
            State::Fatal => format!(
                "{}: the instance had a fatal error and can only be freed",
                call.name()
            ),
            s => format!("{} is not allowed in state {}", call.name(), s.name()),
        };
        return inst.fail(&why);
    }
    match catch_unwind(AssertUnwindSafe(|| body(unsafe { &mut *ptr }))) {
        Ok(status) => status,
        Err(payload) => {
            let inst = unsafe { &mut *ptr };
            inst.state = State::Fatal;
            let why = format!(
                "{}: internal error: {}; the instance can only be freed",
                call.name(),
                panic_text(&*payload)
            );
            inst.log.status(FATAL, &why);
            FATAL
        }
    }
}

/// Borrows `n` elements at `p`, refusing NULL (unless `n` is 0) and impossible lengths.
unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(format!("{what} is NULL but its length is {n}"));
    }
    if n > isize::MAX as usize / std::mem::size_of::<T>().max(1) {
        return Err(format!("{what}: length {n} cannot be an array"));
    }
    // SAFETY: non-null, and the importer promises n elements.
    Ok(unsafe { std::slice::from_raw_parts(p, n) })
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    unsafe { slice(p as *const T, n, what) }
        .map(|s| unsafe { std::slice::from_raw_parts_mut(s.as_ptr() as *mut T, s.len()) })
}
