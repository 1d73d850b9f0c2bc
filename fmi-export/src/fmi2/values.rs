//! fmi2Get and fmi2Set of Real, Integer, Boolean and String values, checked against the
//! declaration (family, causality and variability, state, range) before the model sees them.

use super::lifecycle::initialize;
use super::{enter, slice, slice_mut, text};
use crate::abi::*;
use crate::catalog::Catalog;
use crate::instance::Instance;
use crate::model::FmuModel;
use crate::state::{Call, State};
use crate::variables::{Access, Family, Variable};

/// The variable behind `vr`, if it exists and is of the Get/Set family `family`. Inlined into
/// every get and set loop: a bounds check and a compare per value; the message is built apart.
#[inline]
fn lookup<M: FmuModel>(
    catalog: &'static Catalog<M>,
    vr: ValueReference,
    family: Family,
) -> Result<&'static Variable<M>, String> {
    match catalog.variable(vr) {
        Some(v) if v.family() == family => Ok(v),
        found => Err(not_of_family(found, vr, family)),
    }
}

#[cold]
#[inline(never)]
fn not_of_family<M>(found: Option<&Variable<M>>, vr: ValueReference, family: Family) -> String {
    match found {
        None => format!("unknown value reference {vr}"),
        Some(v) => format!(
            "value reference {vr} (\"{}\") is a {}, not a {}",
            v.name,
            v.type_name(),
            family.name()
        ),
    }
}

unsafe fn get_values<M: FmuModel, T>(
    c: Component,
    name: &'static str,
    family: Family,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut T,
    read: impl Fn(&mut Instance<M>, &'static Variable<M>) -> T,
) -> Status {
    unsafe {
        enter::<M>(c, Call::GetValues(name), |inst| {
            let run = |inst: &mut Instance<M>| -> Result<(), String> {
                let refs = slice(vr, nvr, "vr")?;
                let out = slice_mut(value, nvr, "value")?;
                if inst.state == State::InitializationMode {
                    initialize(inst)?;
                }
                for (slot, &r) in out.iter_mut().zip(refs) {
                    let v = lookup(inst.catalog, r, family)?;
                    *slot = read(inst, v);
                }
                Ok(())
            };
            match run(inst) {
                Ok(()) => OK,
                Err(why) => inst.fail(&format!("{name}: {why}")),
            }
        })
    }
}

unsafe fn set_values<M: FmuModel, T: Copy>(
    c: Component,
    name: &'static str,
    family: Family,
    vr: *const ValueReference,
    nvr: usize,
    value: *const T,
    write: impl Fn(&mut M, &'static Variable<M>, T) -> Result<(), String>,
) -> Status {
    unsafe {
        enter::<M>(c, Call::SetValues(name), |inst| {
            let run = |inst: &mut Instance<M>| -> Result<(), String> {
                let refs = slice(vr, nvr, "vr")?;
                let vals = slice(value, nvr, "value")?;
                for (&r, &x) in refs.iter().zip(vals) {
                    let v = lookup(inst.catalog, r, family)?;
                    if !v.settable_in(inst.state) {
                        return Err(format!(
                            "\"{}\" ({:?}, {:?}) cannot be set in state {}",
                            v.name,
                            v.causality,
                            v.variability,
                            inst.state.name()
                        ));
                    }
                    write(&mut inst.model, v, x).map_err(|why| format!("\"{}\": {why}", v.name))?;
                }
                if inst.state == State::InitializationMode || inst.state == State::Instantiated {
                    inst.init_dirty = true;
                }
                Ok(())
            };
            match run(inst) {
                Ok(()) => OK,
                Err(why) => inst.fail(&format!("{name}: {why}")),
            }
        })
    }
}

/// `fmi2GetReal` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_real<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Real,
) -> Status {
    unsafe {
        get_values::<M, Real>(
            c,
            "fmi2GetReal",
            Family::Real,
            vr,
            nvr,
            value,
            |inst, v| match v.access {
                Access::Real { get, .. } => get(&inst.model),
                _ => unreachable!("family checked"),
            },
        )
    }
}

/// `fmi2GetInteger` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_integer<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Integer,
) -> Status {
    unsafe {
        get_values::<M, Integer>(
            c,
            "fmi2GetInteger",
            Family::Integer,
            vr,
            nvr,
            value,
            |inst, v| match v.access {
                Access::Integer { get, .. } => get(&inst.model),
                _ => unreachable!("family checked"),
            },
        )
    }
}

/// `fmi2GetBoolean` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_boolean<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut Boolean,
) -> Status {
    unsafe {
        get_values::<M, Boolean>(
            c,
            "fmi2GetBoolean",
            Family::Boolean,
            vr,
            nvr,
            value,
            |inst, v| match v.access {
                Access::Boolean { get, .. } => get(&inst.model) as Boolean,
                _ => unreachable!("family checked"),
            },
        )
    }
}

/// `fmi2GetString` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_string<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *mut FmiString,
) -> Status {
    if !c.is_null() {
        // Strings returned by the previous call are no longer guaranteed; free them now.
        unsafe { &mut *(c as *mut Instance<M>) }
            .returned_strings
            .clear();
    }
    unsafe {
        get_values::<M, FmiString>(
            c,
            "fmi2GetString",
            Family::String,
            vr,
            nvr,
            value,
            |inst, v| match v.access {
                Access::String { get, .. } => {
                    let s = get(&inst.model).to_owned();
                    inst.keep_string(&s)
                }
                _ => unreachable!("family checked"),
            },
        )
    }
}

/// `fmi2SetReal` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_real<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Real,
) -> Status {
    unsafe {
        set_values::<M, Real>(c, "fmi2SetReal", Family::Real, vr, nvr, value, |m, v, x| {
            v.check_real(x)?;
            match v.access {
                Access::Real { set: Some(set), .. } => {
                    set(m, x);
                    Ok(())
                }
                _ => unreachable!("settable variables have setters"),
            }
        })
    }
}

/// `fmi2SetInteger` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_integer<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Integer,
) -> Status {
    unsafe {
        set_values::<M, Integer>(
            c,
            "fmi2SetInteger",
            Family::Integer,
            vr,
            nvr,
            value,
            |m, v, x| {
                v.check_integer(x)?;
                match v.access {
                    Access::Integer { set: Some(set), .. } => {
                        set(m, x);
                        Ok(())
                    }
                    _ => unreachable!("settable variables have setters"),
                }
            },
        )
    }
}

/// `fmi2SetBoolean` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_boolean<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const Boolean,
) -> Status {
    unsafe {
        set_values::<M, Boolean>(
            c,
            "fmi2SetBoolean",
            Family::Boolean,
            vr,
            nvr,
            value,
            |m, v, x| match v.access {
                Access::Boolean { set: Some(set), .. } => {
                    set(m, x != FALSE);
                    Ok(())
                }
                _ => unreachable!("settable variables have setters"),
            },
        )
    }
}

/// `fmi2SetString` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_string<M: FmuModel>(
    c: Component,
    vr: *const ValueReference,
    nvr: usize,
    value: *const FmiString,
) -> Status {
    unsafe {
        set_values::<M, FmiString>(
            c,
            "fmi2SetString",
            Family::String,
            vr,
            nvr,
            value,
            |m, v, x| {
                let s = text(x, "the value")?;
                match v.access {
                    Access::String { set: Some(set), .. } => {
                        set(m, s);
                        Ok(())
                    }
                    _ => unreachable!("settable variables have setters"),
                }
            },
        )
    }
}
