//! The 34 FMI 2.0 common and co-simulation functions, generic over the model.
//!
//! Every function that takes an instance checks its state against the standard's allowed set,
//! runs its body under `catch_unwind` (a panic becomes fmi2Fatal and the instance is then only
//! freeable), and turns every refusal into fmi2Error with a log line naming the reason. Any
//! fmi2Error return leaves the instance in the error state, from which fmi2Reset, the
//! FMU-state functions, the getters and fmi2FreeInstance remain.

#![allow(clippy::missing_safety_doc)]

use crate::abi::*;
use crate::catalog::Catalog;
use crate::instance::{Instance, LogSink, Snapshot};
use crate::model::{FmuModel, StepError};
use crate::state::{Call, State};
use crate::variables::{Access, Family, Variable};
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr::null_mut;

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

/// `fmi2GetTypesPlatform` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_types_platform<M: FmuModel>() -> FmiString {
    c"default".as_ptr()
}

/// `fmi2GetVersion` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_version<M: FmuModel>() -> FmiString {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_debug_logging<M: FmuModel>(
    c: Component,
    logging_on: Boolean,
    n_categories: usize,
    categories: *const FmiString,
) -> Status {
    unsafe {
        enter::<M>(c, Call::SetDebugLogging, |inst| {
            let names: Result<Option<Vec<String>>, String> = (|| {
                if n_categories == 0 {
                    return Ok(None);
                }
                let ptrs = slice(categories, n_categories, "categories")?;
                ptrs.iter()
                    .map(|&p| text(p, "a category name").map(str::to_owned))
                    .collect::<Result<_, _>>()
                    .map(Some)
            })();
            match names.and_then(|n| inst.log.set_categories(logging_on != FALSE, n.as_deref())) {
                Ok(()) => OK,
                Err(why) => inst.fail(&format!("fmi2SetDebugLogging: {why}")),
            }
        })
    }
}

/// The resources folder from the `file:` URI the importer passes.
fn resource_dir(location: &str) -> Result<PathBuf, String> {
    let url = url::Url::parse(location)
        .map_err(|e| format!("fmuResourceLocation \"{location}\" is not a URI: {e}"))?;
    if url.scheme() != "file" {
        return Err(format!(
            "fmuResourceLocation \"{location}\": only file: URIs are supported"
        ));
    }
    let dir = url
        .to_file_path()
        .map_err(|_| format!("fmuResourceLocation \"{location}\" is not a local path"))?;
    if !dir.is_dir() {
        return Err(format!("resources folder {} does not exist", dir.display()));
    }
    Ok(dir)
}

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

#[allow(clippy::too_many_arguments)]
/// `fmi2Instantiate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn instantiate<M: FmuModel>(
    instance_name: FmiString,
    fmu_type: FmuType,
    guid: FmiString,
    resource_location: FmiString,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: the standard requires a valid callback struct; we copy it.
        let callbacks = unsafe { functions.as_ref() }.copied();
        let name = unsafe { text(instance_name, "instanceName") };
        let log = LogSink::new(
            callbacks.as_ref(),
            name.as_ref().map_or("(unnamed)", |n| n),
            logging_on != FALSE,
        );
        let result = (|| {
            if callbacks.is_none() {
                return Err("functions (the callback struct) is NULL".to_string());
            }
            let name = name?;
            if name.is_empty() {
                return Err("instanceName is empty".into());
            }
            if fmu_type != CO_SIMULATION {
                return Err(format!(
                    "fmuType {fmu_type} requested; this FMU implements Co-Simulation (1) only"
                ));
            }
            let catalog = Catalog::<M>::get()?;
            let given = unsafe { text(guid, "fmuGUID") }?;
            if given != catalog.guid {
                return Err(format!(
                    "GUID mismatch: the importer read \"{given}\" but this binary is \"{}\"; modelDescription.xml and binary are from different builds",
                    catalog.guid
                ));
            }
            let resources =
                resource_dir(unsafe { text(resource_location, "fmuResourceLocation") }?)?;
            let mut model = M::instantiate(&resources)?;
            apply_starts(&mut model, &catalog.variables);
            Ok((model, catalog))
        })();
        match result {
            Ok((model, catalog)) => Box::into_raw(Box::new(Instance {
                state: State::Instantiated,
                clock: Default::default(),
                fresh: model.clone(),
                model,
                log,
                catalog,
                returned_strings: Vec::new(),
                init_dirty: true,
            })) as Component,
            Err(why) => {
                log.status(ERROR, &format!("fmi2Instantiate: {why}"));
                null_mut()
            }
        }
    }));
    made.unwrap_or(null_mut())
}

/// `fmi2FreeInstance` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn free_instance<M: FmuModel>(c: Component) {
    if !c.is_null() {
        // SAFETY: c came from fmi2Instantiate; after this call the importer must not use it.
        let _ = catch_unwind(|| drop(unsafe { Box::from_raw(c as *mut Instance<M>) }));
    }
}

/// `fmi2SetupExperiment` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn setup_experiment<M: FmuModel>(
    c: Component,
    _tolerance_defined: Boolean,
    _tolerance: Real,
    start_time: Real,
    stop_time_defined: Boolean,
    stop_time: Real,
) -> Status {
    unsafe {
        enter::<M>(c, Call::SetupExperiment, |inst| {
            if !start_time.is_finite() {
                return inst.fail(&format!(
                    "fmi2SetupExperiment: startTime {start_time} is not finite"
                ));
            }
            let stop = (stop_time_defined != FALSE).then_some(stop_time);
            if let Some(stop) = stop {
                if stop.is_nan() || stop < start_time {
                    return inst.fail(&format!(
                        "fmi2SetupExperiment: stopTime {stop} is before startTime {start_time}"
                    ));
                }
            }
            inst.clock.start_time = start_time;
            inst.clock.stop_time = stop;
            OK
        })
    }
}

/// `fmi2EnterInitializationMode` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn enter_initialization_mode<M: FmuModel>(c: Component) -> Status {
    unsafe {
        enter::<M>(c, Call::EnterInitializationMode, |inst| {
            inst.clock.time = inst.clock.start_time;
            inst.clock.last_successful_time = inst.clock.start_time;
            inst.state = State::InitializationMode;
            inst.init_dirty = true;
            OK
        })
    }
}

/// Brings outputs up to date with the parameters and inputs set during initialization.
fn initialize<M: FmuModel>(inst: &mut Instance<M>) -> Result<(), String> {
    if inst.init_dirty {
        inst.model
            .initialize(inst.clock.start_time, &inst.log)
            .map_err(|why| format!("initialization failed: {why}"))?;
        inst.init_dirty = false;
    }
    Ok(())
}

/// `fmi2ExitInitializationMode` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn exit_initialization_mode<M: FmuModel>(c: Component) -> Status {
    unsafe {
        enter::<M>(c, Call::ExitInitializationMode, |inst| {
            match initialize(inst) {
                Ok(()) => {
                    inst.state = State::StepComplete;
                    OK
                }
                Err(why) => inst.fail(&format!("fmi2ExitInitializationMode: {why}")),
            }
        })
    }
}

/// `fmi2Terminate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn terminate<M: FmuModel>(c: Component) -> Status {
    unsafe {
        enter::<M>(c, Call::Terminate, |inst| {
            inst.state = State::Terminated;
            OK
        })
    }
}

/// `fmi2Reset` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn reset<M: FmuModel>(c: Component) -> Status {
    unsafe {
        enter::<M>(c, Call::Reset, |inst| {
            inst.model = inst.fresh.clone();
            inst.clock = Default::default();
            inst.init_dirty = true;
            inst.state = State::Instantiated;
            OK
        })
    }
}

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

/// `fmi2GetFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn get_fmu_state<M: FmuModel>(c: Component, state: *mut FmuState) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2GetFMUstate"), |inst| {
            if state.is_null() {
                return inst.fail("fmi2GetFMUstate: FMUstate is NULL");
            }
            let snap = inst.snapshot();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as FmuState;
            } else {
                // The importer hands back a state we made earlier: overwrite it in place.
                *(*state as *mut Snapshot<M>) = snap;
            }
            OK
        })
    }
}

/// `fmi2SetFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn set_fmu_state<M: FmuModel>(c: Component, state: FmuState) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2SetFMUstate"), |inst| {
            if state.is_null() {
                return inst.fail("fmi2SetFMUstate: FMUstate is NULL");
            }
            let snap = &*(state as *const Snapshot<M>);
            inst.model = snap.model.clone();
            inst.clock = snap.clock;
            inst.state = snap.state;
            inst.init_dirty = snap.init_dirty;
            OK
        })
    }
}

/// `fmi2FreeFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn free_fmu_state<M: FmuModel>(c: Component, state: *mut FmuState) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2FreeFMUstate"), |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot<M>));
                *state = null_mut();
            }
            OK
        })
    }
}

/// Serialized states start with this tag and the FMU's GUID, so a state from another FMU or
/// another build is refused instead of misread.
/// (2: the snapshot holds whether values set in Initialization Mode are pending.)
pub(crate) const STATE_TAG: &[u8] = b"hevesim-fmu-state-2\0";

fn serialize<M: FmuModel>(catalog: &Catalog<M>, snap: &Snapshot<M>) -> Result<Vec<u8>, String> {
    let mut bytes = STATE_TAG.to_vec();
    bytes.extend_from_slice(catalog.guid.as_bytes());
    postcard::to_extend(snap, bytes).map_err(|e| format!("cannot serialize the FMU state: {e}"))
}

/// `fmi2SerializedFMUstateSize` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn serialized_fmu_state_size<M: FmuModel>(
    c: Component,
    state: FmuState,
    size: *mut usize,
) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2SerializedFMUstateSize"), |inst| {
            if state.is_null() || size.is_null() {
                return inst.fail("fmi2SerializedFMUstateSize: FMUstate or size is NULL");
            }
            match serialize(inst.catalog, &*(state as *const Snapshot<M>)) {
                Ok(b) => {
                    *size = b.len();
                    OK
                }
                Err(why) => inst.fail(&why),
            }
        })
    }
}

/// `fmi2SerializeFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn serialize_fmu_state<M: FmuModel>(
    c: Component,
    state: FmuState,
    bytes: *mut Byte,
    size: usize,
) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2SerializeFMUstate"), |inst| {
            if state.is_null() {
                return inst.fail("fmi2SerializeFMUstate: FMUstate is NULL");
            }
            let run = || -> Result<(), String> {
                let data = serialize(inst.catalog, &*(state as *const Snapshot<M>))?;
                if size < data.len() {
                    return Err(format!(
                        "buffer of {size} bytes is smaller than the state ({} bytes)",
                        data.len()
                    ));
                }
                let out = slice_mut(bytes as *mut u8, data.len(), "serializedState")?;
                out.copy_from_slice(&data);
                Ok(())
            };
            match run() {
                Ok(()) => OK,
                Err(why) => inst.fail(&format!("fmi2SerializeFMUstate: {why}")),
            }
        })
    }
}

/// `fmi2DeSerializeFMUstate` of the model `M`, as [`crate::export_fmu!`] exports it.
pub unsafe extern "C" fn deserialize_fmu_state<M: FmuModel>(
    c: Component,
    bytes: *const Byte,
    size: usize,
    state: *mut FmuState,
) -> Status {
    unsafe {
        enter::<M>(c, Call::FmuState("fmi2DeSerializeFMUstate"), |inst| {
            let run = || -> Result<Snapshot<M>, String> {
                if state.is_null() {
                    return Err("FMUstate is NULL".into());
                }
                let data = slice(bytes as *const u8, size, "serializedState")?;
                let header_len = STATE_TAG.len() + inst.catalog.guid.len();
                if data.len() < header_len || &data[..STATE_TAG.len()] != STATE_TAG {
                    return Err("the bytes are not a serialized state of this FMU".into());
                }
                if &data[STATE_TAG.len()..header_len] != inst.catalog.guid.as_bytes() {
                    return Err("the state was serialized by an FMU with another GUID".into());
                }
                crate::shared::take_missing();
                let snap: Snapshot<M> = postcard::from_bytes(&data[header_len..]).map_err(|e| {
                    crate::shared::take_missing()
                        .unwrap_or_else(|| format!("corrupt serialized state: {e}"))
                })?;
                snap.clock
                    .check()
                    .map_err(|why| format!("corrupt serialized state: {why}"))?;
                snap.model
                    .check_state()
                    .map_err(|why| format!("corrupt serialized state: {why}"))?;
                Ok(snap)
            };
            match run() {
                Ok(snap) => {
                    if (*state).is_null() {
                        *state = Box::into_raw(Box::new(snap)) as FmuState;
                    } else {
                        *(*state as *mut Snapshot<M>) = snap;
                    }
                    OK
                }
                Err(why) => inst.fail(&format!("fmi2DeSerializeFMUstate: {why}")),
            }
        })
    }
}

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
