//! The FMI 2.0 functions of an instance's life: the platform and version, logging,
//! instantiation and freeing, the experiment's setup, initialization, termination and reset.

use super::{enter, slice, text};
use crate::abi::*;
use crate::catalog::Catalog;
use crate::core::apply_starts;
use crate::instance::{Instance, LogSink};
use crate::model::FmuModel;
use crate::state::{Call, State};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::ptr::null_mut;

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
pub(super) fn initialize<M: FmuModel>(inst: &mut Instance<M>) -> Result<(), String> {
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
